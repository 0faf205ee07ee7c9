# The pure library first (engine, then analyses: no HTTP, JSON or SQL in
# them), then the modules around it, then the daemon that links them all.
subdir('common')     # hc_common_dep  (clock, text buffer, sha256, status table)
subdir('engine')     # hc_engine_dep
subdir('analysis')   # hc_analysis_dep
subdir('json')       # hc_json_dep    (jansson <-> C structs)
subdir('sweep')      # hc_sweep_dep   (sweep requests, expansion, tables, fits)
subdir('store')      # hc_store_dep   (SQLite)
subdir('jobs')       # hc_jobs_dep    (worker pool, scheduling, checkpoints)
subdir('http')       # hc_http_dep    (libmicrohttpd routing and handlers)

hertzchaind_sources = files(
  'main.c',
  'cmd_run.c',
  'cmd_serve.c',
  'serve_example.c',
  'cmd_user.c',
  'cmd_prune.c',
  'cmd_paths.c',
  'cmd_check.c',
)

hertzchaind = executable('hertzchaind', hertzchaind_sources,
  include_directories : [inc, config_inc],
  dependencies : [hc_common_dep, hc_engine_dep, hc_analysis_dep, hc_json_dep, hc_store_dep,
                  hc_jobs_dep, hc_http_dep, hc_sweep_dep, thread_dep],
  install : true)
