# Benchmarks print figures; they run only under `meson test --benchmark`.
engine_bench = executable('engine_bench', 'engine_bench.c',
  dependencies : [hc_engine_dep])
benchmark('engine_speed_accuracy', engine_bench, suite : 'bench', timeout : 1800)
