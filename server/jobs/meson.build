# The job pool: worker threads, fair scheduling, cancellation, checkpoints,
# crash-resume and the result cache, over the store and the engine.
hc_jobs_lib = static_library('hc_jobs',
  files('scheduler.c', 'pool.c', 'runner.c', 'storage.c', 'checkpoint.c',
        'run_files.c', 'slurm.c', 'slurm_cmd.c', 'sweeps.c', 'derive.c'),
  include_directories : inc,
  dependencies : [hc_store_dep, hc_json_dep, hc_sweep_dep, hc_analysis_dep,
                  hc_engine_dep, jansson_dep, thread_dep, m_dep])
hc_jobs_dep = declare_dependency(link_with : hc_jobs_lib,
  include_directories : inc,
  dependencies : [hc_store_dep, hc_json_dep, hc_sweep_dep, hc_analysis_dep,
                  hc_engine_dep, jansson_dep, thread_dep, m_dep])
