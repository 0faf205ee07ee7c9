# The CLI client (issue 5): a thin layer over the daemon's HTTP API
# (schema/api-v1.md), libcurl + jansson (+ server/common's text_safe for
# escaping what it prints).  It does not link the engine:
# the materials list and every check of a spec come from the server.
hc_client_sources = files(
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
) + hc_json_build_src

# Everything but main() as a static library, so that the fuzz target of the
# reply handling (tests/fuzz) links the very objects the CLI runs.
hc_client_lib = static_library('hc_client', hc_client_sources,
  include_directories : [inc, config_inc],
  dependencies : [hc_common_dep, curl_dep, jansson_dep, m_dep])
hc_client_dep = declare_dependency(link_with : hc_client_lib,
  include_directories : [inc, config_inc, include_directories('.')],
  dependencies : [hc_common_dep, curl_dep, jansson_dep, m_dep])

hertzchain = executable('hertzchain', ['main.c', 'cmd_completion.c'] + hc_roff_src,
  dependencies : [hc_client_dep],
  install : true)

subdir('python')     # the Python client, installed for Debian's python3
