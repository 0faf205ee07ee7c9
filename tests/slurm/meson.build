# The Slurm executor end to end: the real daemon and a real one-node Slurm
# cluster (SLURM_CONF, or one this test starts when it can: root, slurm-wlm
# and munge installed; tests/slurm/cluster.sh).  Without a cluster the test
# is skipped (77), except under HC_REQUIRE_SLURM=1 (.ci/run), where that is a
# failure.
if python3.found()
  test('e2e_slurm', python3,
    args : [files('e2e_slurm.py'), hertzchaind],
    suite : 'slurm',
    timeout : 900,
    is_parallel : false)
endif

# Ensembles on Slurm (one job array per ensemble job, task r = replica r):
# bytes and aggregates equal the local executor's, progress, cancel, kill -9
# re-attach, a sweep with replicas within the throttle.
if python3.found()
  test('e2e_slurm_ensemble', python3,
    args : [files('e2e_slurm_ensemble.py'), hertzchaind],
    suite : 'slurm',
    timeout : 600,
    is_parallel : false)
endif

# Slurm's commands counted and disturbed through PATH wrappers: sbatch
# retried on a transient failure, one squeue per poll interval whatever the
# jobs in flight, sacct disabled (the fallback) and enabled (a double).
if python3.found()
  test('e2e_slurm_calls', python3,
    args : [files('e2e_slurm_calls.py'), hertzchaind],
    suite : 'slurm',
    timeout : 600,
    is_parallel : false)
endif

# The benchmark (meson test --benchmark --suite slurm -v): a 200-run sweep
# through Slurm vs the local pool, and Slurm client calls per minute.
if python3.found()
  benchmark('slurm_bench', python3,
    args : [files('slurm_bench.py'), hertzchaind],
    suite : 'slurm',
    timeout : 1800)
  # Fig. 4 with error bars: 28 points x 5 replicas, an ensemble job (one
  # Slurm array) per point; short runs, so the executor's own cost shows.
  benchmark('slurm_bench_fig4', python3,
    args : [files('slurm_bench.py'), hertzchaind, '28', '5', '5000'],
    suite : 'slurm',
    timeout : 1800)
endif
