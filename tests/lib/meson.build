hc_test_util_lib = static_library('hc_test_util', files('hc_test_util.c'),
  include_directories : inc, dependencies : [hc_engine_dep])
hc_test_util_dep = declare_dependency(link_with : hc_test_util_lib,
  include_directories : include_directories('.'), dependencies : [hc_engine_dep])
