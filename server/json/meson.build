# The only module where JSON meets the engine's structs: the v1 job spec
# (strict parsing, canonical form, cache hash), results.json and curves.
# The analysis sections of results.json come from analysis_json.c, written
# by the analysis module; it is compiled in (and HC_HAVE_ANALYSES defined
# for this library and everything that uses it) as soon as it exists.
fs = import('fs')
hc_json_sources = files('json_build.c', 'spec_json.c', 'results_json.c')
hc_json_args = []
if fs.exists('analysis_json.c')
  hc_json_sources += files('analysis_json.c')
  hc_json_args += ['-DHC_HAVE_ANALYSES=1']
endif
hc_json_lib = static_library('hc_json', hc_json_sources,
  include_directories : inc,
  c_args : hc_json_args,
  dependencies : [hc_common_dep, hc_engine_dep, hc_analysis_dep, jansson_dep])
hc_json_dep = declare_dependency(link_with : hc_json_lib,
  include_directories : inc,
  compile_args : hc_json_args,
  dependencies : [hc_common_dep, hc_engine_dep, hc_analysis_dep, jansson_dep])
