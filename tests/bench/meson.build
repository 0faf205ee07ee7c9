# Benchmarks print figures; they run only under `meson test --benchmark`.
engine_bench = executable('engine_bench', 'engine_bench.c',
  dependencies : [hc_engine_dep, hc_analysis_dep])
benchmark('engine_speed_accuracy', engine_bench, suite : 'bench', timeout : 1800)

# The paper's scenes at their dt against a ten times finer dt (schema/scenes/README.md).
sweep_bench = executable('sweep_bench', 'sweep_bench.c',
  include_directories : [inc, config_inc],
  dependencies : [hc_sweep_dep, hc_json_dep, hc_analysis_dep, hc_engine_dep])
benchmark('sweep_scenes', sweep_bench, suite : 'bench', timeout : 7200)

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

# A 10 000-run sweep POST against the real daemon: one transaction for the
# sweep and all its jobs (meson test --benchmark --suite sweep).
if python3.found()
  benchmark('sweep_submit', python3,
    args : [files('sweep_submit_bench.py'), hertzchaind],
    suite : 'sweep',
    timeout : 600)
endif

# Stored and streamed series: compression ratio of a full-rate job, four
# concurrent full downloads (RSS, MB/s), decimated reads of 10^6 rows, RSS
# after the load test (meson test --benchmark --suite stream).
if python3.found()
  benchmark('stream', python3,
    args : [files('stream_bench.py'), hertzchaind],
    suite : 'stream',
    timeout : 1800)
endif

# Issue 15, item 5: the engine against the plain C reference loop on the
# reference scene (series every 1 us, process start included), run
# alternately as processes (meson test --benchmark --suite bench).  The
# reference is built with the engine's optimisation flags, for baseline
# x86-64 (no target_clones).
reference_loop = executable('reference_loop', 'reference_loop.c',
  c_args : hc_engine_c_args, dependencies : [m_dep])
engine_refscene = executable('engine_refscene', 'engine_refscene.c',
  dependencies : [hc_engine_dep])
if python3.found()
  benchmark('engine_vs_reference_loop', python3,
    args : [files('speed_bench.py'), engine_refscene, reference_loop],
    suite : 'bench', timeout : 600)
endif

# Issue 15, items 2-3: cost against accuracy for both integrators and both
# precisions on the reference scene and its extremes, the tolerance rule's
# choices; writes pareto.csv, pareto.md and pareto.png (python3-matplotlib)
# into this build directory.
pareto_bench = executable('pareto_bench', 'pareto_bench.c',
  dependencies : [hc_engine_dep])
if python3.found()
  benchmark('pareto', python3,
    args : [files('pareto_plot.py'), pareto_bench, meson.current_build_dir()],
    suite : 'bench', timeout : 3600)
endif

# Ensemble jobs against the single runs they replace (issue 14): wall
# time per core and CPU seconds of 8 replicas in one job vs 8 single jobs
# (meson test --benchmark --suite bench ensemble_cost).
ensemble_bench = executable('ensemble_bench', 'ensemble_bench.c',
  include_directories : inc,
  dependencies : [hc_jobs_dep, hc_store_dep])
benchmark('ensemble_cost', ensemble_bench, suite : 'bench', timeout : 900)
# Issue 15: the homogeneous-materials scene against one of its points (one
# dimensionless system: 5 runs, 85 derived) and its (rho D)^0.4 laws; the
# paper's seven scenes through the daemon with 2 workers, per scene and in
# all (meson test --benchmark --suite bench homogeneous_materials -v).
if python3.found()
  benchmark('homogeneous_materials', python3,
    args : [files('homogeneous_bench.py'), hertzchaind],
    suite : 'bench', timeout : 1800)
  benchmark('seven_scenes', python3,
    args : [files('scenes_bench.py'), hertzchaind],
    suite : 'bench', timeout : 3600)
endif
