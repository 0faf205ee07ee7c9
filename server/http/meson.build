# The HTTP front: libmicrohttpd routing, handlers, event streams, metrics and
# static files.  A static library so that the daemon and the tests link the
# same objects.
hc_http_lib = static_library('hc_http',
  files('http_server.c', 'router.c', 'reply.c', 'query.c',
        'body.c', 'auth.c', 'static_files.c', 'metrics.c', 'job_json.c',
        'handlers_jobs.c', 'handlers_streams.c', 'handlers_users.c',
        'handlers_misc.c', 'sse.c', 'handlers_sweeps.c', 'conn_guard.c',
        'log_limit.c', 'num_text.c', 'sweep_json.c'),
  include_directories : [inc, config_inc],
  dependencies : [hc_engine_dep, hc_json_dep, hc_store_dep, hc_jobs_dep,
                  hc_sweep_dep, mhd_dep, jansson_dep, thread_dep])
hc_http_dep = declare_dependency(link_with : hc_http_lib,
  include_directories : inc,
  dependencies : [hc_store_dep, hc_jobs_dep, hc_sweep_dep, mhd_dep, jansson_dep, thread_dep])
