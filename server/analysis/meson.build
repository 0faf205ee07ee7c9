# The paper's measurements: a pure static library (GSL + FFTW, no HTTP, JSON
# or SQL).  libfftw3_threads provides fftw_make_planner_thread_safe(), which
# dct.c calls once because the daemon plans DCTs on several worker threads.
fftw_threads_dep = cc.find_library('fftw3_threads', required : true)

hc_analysis_lib = static_library('hc_analysis',
  files(
    'analysis.c',
    'collector.c',
    'canonical.c',
    'collector_state.c',
    'contacts.c',
    'dbuf.c',
    'dct.c',
    'energy_partition.c',
    'ergodicity.c',
    'erfc_fit.c',
    'ke_fluctuation.c',
    'maxwell_boltzmann.c',
    'nlinear.c',
    'power_law.c',
    'results.c',
    'uncertainty.c',
    'wall_impulse.c',
    'wall_rebound.c',
  ),
  include_directories : inc,
  dependencies : [hc_engine_dep, gsl_dep, fftw_dep, fftw_threads_dep, thread_dep, m_dep])

hc_analysis_dep = declare_dependency(link_with : hc_analysis_lib,
  include_directories : inc,
  dependencies : [hc_engine_dep, gsl_dep, fftw_dep, fftw_threads_dep, thread_dep, m_dep])
