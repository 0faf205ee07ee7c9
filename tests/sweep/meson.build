# tests/sweep — sweep requests, expansion, tables and fits (pure logic on
# synthetic results with known answers).
test_sweep = executable('test_sweep', 'test_sweep.c',
  include_directories : [inc, config_inc],
  dependencies : [hc_sweep_dep, hc_json_dep, hc_jobs_dep, cmocka_dep, m_dep])
test('sweep', test_sweep, protocol : 'tap', env : cmocka_env, suite : 'sweep')

# End to end through the real daemon and client (loopback, fresh SQLite).
if python3.found()
  test('e2e_sweep', python3,
    args : [files('e2e_sweep.py'), hertzchaind, hertzchain],
    suite : 'sweep',
    timeout : 300,
    is_parallel : false)
endif

# kill -9 in the middle of a 10 000-run sweep POST: the whole sweep or
# nothing.
if python3.found()
  test('e2e_sweep_crash', python3,
    args : [files('e2e_sweep_crash.py'), hertzchaind],
    suite : 'sweep',
    timeout : 900,
    is_parallel : false)
endif

# The store's sweep tables on a real SQLite file.
test_store_sweeps = executable('test_store_sweeps', 'test_store_sweeps.c',
  include_directories : inc,
  dependencies : [test_store_common_dep, hc_store_dep, sqlite_dep, cmocka_dep])
test('store_sweeps', test_store_sweeps, protocol : 'tap', env : cmocka_env, suite : 'sweep')
