# Benchmarks print figures; they run only under `meson test --benchmark`.
engine_bench = executable('engine_bench', 'engine_bench.c',
  dependencies : [hc_engine_dep])
benchmark('engine_speed_accuracy', engine_bench, suite : 'bench', timeout : 1800)

# HTTP: wrk at 64 connections on GET /v1/jobs/{id} while the workers are
# busy (meson test --benchmark --suite http).
if python3.found()
  benchmark('http_get_job', python3,
    args : [files('http_bench.py'), hertzchaind],
    suite : 'http',
    timeout : 120)
endif

# The SQLite store: synchronous FULL vs NORMAL, checkpoint transactions,
# decimated reads (meson test --benchmark --suite store).
store_bench = executable('store_bench', 'store_bench.c',
  include_directories : inc,
  dependencies : [hc_store_dep])
benchmark('store', store_bench, suite : 'store', timeout : 300)
