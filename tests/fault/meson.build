# tests/fault — injected faults, SQLite-style: a VFS shim failing the N-th
# read/write/sync, and allocation countdowns (SQLite's allocator, jansson's),
# over a job's life, a sweep submission and the spec parser.  Real SQLite
# files in a temporary directory, the real pool and HTTP handler.
test_fault_io = executable('test_fault_io',
  files('test_fault_io.c', 'fault_vfs.c'),
  include_directories : [inc, config_inc, include_directories('../daemon')],
  dependencies : [hc_http_dep, hc_jobs_dep, hc_store_dep, hc_json_dep,
                  hc_test_util_dep, cmocka_dep, curl_dep, jansson_dep,
                  sqlite_dep])
test('fault_io', test_fault_io, protocol : 'tap', env : cmocka_env,
  suite : 'fault', timeout : 600, is_parallel : false)
