# The pure library first (engine, then analyses: no HTTP, JSON or SQL in
# them), then the modules around it, then the daemon that links them all.
subdir('common')     # hc_common_dep  (clock, text buffer, sha256, status table)
subdir('engine')     # hc_engine_dep
subdir('analysis')   # hc_analysis_dep
# libhertzchain: the engine and the analyses (with the small common
# helpers they use) as one installed shared library, for programs of
# their own: #include <hertzchain/sim.h>, `pkg-config --cflags --libs
# hertzchain` (tests/install builds an example against the installed
# files).  Only the public hc_ API is exported (hertzchain.map).  Not in
# the libFuzzer build, whose instrumented objects need the fuzzer's
# runtime at link time.
if not get_option('fuzz')
  hc_map = files('hertzchain.map')
  libhertzchain = shared_library('hertzchain',
    link_whole : [hc_engine_lib, hc_analysis_lib, hc_common_lib],
    link_args : ['-Wl,--version-script=' + (meson.current_source_dir() / 'hertzchain.map')],
    link_depends : hc_map,
    dependencies : [gsl_dep, fftw_dep, fftw_threads_dep, thread_dep, m_dep],
    version : meson.project_version(),
    soversion : '0',
    install : true)
  import('pkgconfig').generate(libhertzchain,
    name : 'hertzchain',
    filebase : 'hertzchain',
    description : 'Hertzian granular chain simulation engine and the paper\'s analyses')
endif
subdir('json')       # hc_json_dep    (jansson <-> C structs)
subdir('sweep')      # hc_sweep_dep   (sweep requests, expansion, tables, fits)
subdir('store')      # hc_store_dep   (SQLite)
subdir('jobs')       # hc_jobs_dep    (worker pool, scheduling, checkpoints)
subdir('http')       # hc_http_dep    (libmicrohttpd routing and handlers)

hertzchaind_sources = files(
  'main.c',
  'cmd_run.c',
  'cmd_serve.c',
  'serve_options.c',
  'serve_example.c',
  'cmd_user.c',
  'cmd_prune.c',
  'cmd_paths.c',
  'cmd_check.c',
  'cmd_backup.c',
)

hertzchaind = executable('hertzchaind', hertzchaind_sources + hc_roff_src,
  include_directories : [inc, config_inc],
  dependencies : [hc_common_dep, hc_engine_dep, hc_analysis_dep, hc_json_dep, hc_store_dep,
                  hc_jobs_dep, hc_http_dep, hc_sweep_dep, thread_dep],
  install : true)
