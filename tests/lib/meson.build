hc_test_util_lib = static_library('hc_test_util', files('hc_test_util.c'),
  include_directories : inc, dependencies : [hc_engine_dep])
hc_test_util_dep = declare_dependency(link_with : hc_test_util_lib,
  include_directories : include_directories('.'), dependencies : [hc_engine_dep])

# The store tests' fixture (a temporary directory, a real SQLite file, the
# users alice and bob, direct SQL to check what the store wrote): used by
# tests/daemon and tests/sweep.
test_store_common = static_library('test_store_common',
  files('test_store_common.c'),
  include_directories : inc,
  dependencies : [hc_store_dep, sqlite_dep])
test_store_common_dep = declare_dependency(link_with : test_store_common,
  include_directories : include_directories('.'),
  dependencies : [hc_store_dep, sqlite_dep])
