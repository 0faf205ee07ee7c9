hc_json_dep = declare_dependency(dependencies : [hc_engine_dep, hc_analysis_dep, jansson_dep])
