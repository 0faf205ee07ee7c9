# Sweeps: request parsing, expansion into point specs (validated with the
# JSON module), the sweep table (JSON, CSV) and the power-law fits across
# it (hc_power_law_fit of the analysis library).  No HTTP, no SQL.
# The scenes of schema/scenes are compiled in (hc_embed_files), as the
# store does with its migrations: the binary serves the scenes it was built
# with.  A new scene: add its file to the list below.
hc_scene_files = files(
  '../../schema/scenes/reference-dw19.json',
  '../../schema/scenes/wall-softness.json',
  '../../schema/scenes/homogeneous-materials.json',
  '../../schema/scenes/chain-length-dw19.json',
  '../../schema/scenes/chain-length-homogeneous.json',
  '../../schema/scenes/toy-n39.json',
  '../../schema/scenes/toy-n40.json',
)
hc_scenes_c = custom_target('hc_scenes_c',
  input : hc_scene_files,
  output : 'scenes_data.c',
  command : [hc_embed_files, '@OUTPUT@', 'hc__scene_table', '.json', '@INPUT@'])

hc_sweep_lib = static_library('hc_sweep',
  hc_scenes_c,
  files(
    'scenes.c',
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
