# The simulation engine: a pure static library (libm only).  Compiled with
# -fno-math-errno so that sqrt vectorises (results are unchanged: sqrt is
# correctly rounded either way) and -ffp-contract=off so that no build
# contracts a*b+c into an FMA and changes the last bits of a trajectory.
hc_engine_sources = files('error.c', 'material.c', 'spec.c', 'system.c',
  'sim.c', 'record_plan.c', 'record_cost.c')
hc_engine_c_args = ['-O3', '-fno-math-errno', '-ffp-contract=off']
hc_engine_lib = static_library('hc_engine', hc_engine_sources,
  include_directories : inc,
  c_args : hc_engine_c_args,
  dependencies : [hc_common_dep, m_dep])
hc_engine_dep = declare_dependency(link_with : hc_engine_lib,
  include_directories : inc, dependencies : [hc_common_dep, m_dep])
