# The only module where JSON meets the engine's structs: the v1 job spec
# (strict parsing, canonical form, cache hash), results.json and curves.
# The analysis sections of results.json come from analysis_json.c, written
# by the analysis module, so that results_json.c need not know each
# section's layout.
# json_build.c needs only jansson: the client compiles it too, for the
# shortest round-trip reals of its --json output.
hc_json_build_src = files('json_build.c')
hc_json_sources = hc_json_build_src + files('spec_json.c', 'results_json.c',
                                            'analysis_json.c', 'json_text.c',
                                            'ensemble_json.c', 'derive_json.c')
hc_json_lib = static_library('hc_json', hc_json_sources,
  include_directories : inc,
  dependencies : [hc_common_dep, hc_engine_dep, hc_analysis_dep, jansson_dep])
hc_json_dep = declare_dependency(link_with : hc_json_lib,
  include_directories : inc,
  dependencies : [hc_common_dep, hc_engine_dep, hc_analysis_dep, jansson_dep])
