# The CLI client (issue 5): a thin layer over the daemon's HTTP API
# (schema/api-v1.md), libcurl + jansson only.  It does not link the engine:
# the materials list and every check of a spec come from the server.
hertzchain_sources = files(
  'main.c',
  'failure.c',
  'args.c',
  'config.c',
  'http.c',
  'table.c',
  'progress.c',
  'cmd_submit.c',
  'cmd_list.c',
  'cmd_show.c',
  'cmd_wait.c',
  'cmd_fetch.c',
  'cmd_cancel.c',
  'cmd_admin.c',
  'cmd_misc.c',
  'cmd_sweep.c',
)

hertzchain = executable('hertzchain', hertzchain_sources,
  include_directories : [inc, config_inc],
  dependencies : [hc_common_dep, curl_dep, jansson_dep, m_dep],
  install : true)
