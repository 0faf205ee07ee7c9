# Sweeps: request parsing, expansion into point specs (validated with the
# JSON module), the sweep table (JSON, CSV) and the power-law fits across
# it (hc_power_law_fit of the analysis library).  No HTTP, no SQL.
hc_sweep_lib = static_library('hc_sweep',
  files(
    'sweep_expand.c',
    'sweep_fits.c',
    'sweep_paths.c',
    'sweep_request.c',
    'sweep_table.c',
  ),
  include_directories : inc,
  dependencies : [hc_json_dep, hc_analysis_dep, hc_engine_dep, jansson_dep, m_dep])
hc_sweep_dep = declare_dependency(link_with : hc_sweep_lib,
  include_directories : inc,
  dependencies : [hc_json_dep, hc_analysis_dep, hc_engine_dep, jansson_dep, m_dep])
