# tests/daemon

# End-to-end tests of the HTTP daemon (python3 stdlib only): each starts the
# real hertzchaind on 127.0.0.1:0 with a fresh SQLite file.
if python3.found()
  foreach t : [['e2e_api', 240], ['e2e_crash', 300], ['e2e_load', 300],
               ['e2e_example', 300], ['e2e_connections', 240],
               ['e2e_storage', 300], ['e2e_derived', 300]]
    test(t[0], python3,
      args : [files(t[0] + '.py'), hertzchaind],
      suite : 'e2e',
      timeout : t[1],
      is_parallel : false)
  endforeach
  test('e2e_hardening', python3,
    args : [files('e2e_hardening.py'), hertzchaind, hertzchain],
    suite : 'e2e', timeout : 240, is_parallel : false)
  test('e2e_files', python3,
    args : [files('e2e_files.py'), hertzchaind, hertzchain],
    suite : 'e2e', timeout : 240, is_parallel : false)
endif

# Unit tests of the store and the job pool (owned by the store/jobs
# module): cmocka, real SQLite files in a temporary directory.
foreach t : ['test_store_db', 'test_store_users', 'test_store_rows',
             'test_store_stmts', 'test_store_chunks',
             'test_jobs_pool', 'test_jobs_resume', 'test_jobs_ensemble']
  exe = executable(t, files(t + '.c'),
    include_directories : inc,
    dependencies : [test_store_common_dep, hc_jobs_dep, hc_store_dep,
                    hc_test_util_dep, cmocka_dep,
                    jansson_dep, sqlite_dep])
  test(t, exe, protocol : 'tap', env : cmocka_env, suite : 'store',
    timeout : 120, is_parallel : false)
endforeach

# The HTTP routing table, Bearer parsing and content types (server/http).
test_http_router = executable('test_http_router', files('test_http_router.c'),
  include_directories : [inc, config_inc],
  dependencies : [hc_http_dep, cmocka_dep])
test('http_router', test_http_router, protocol : 'tap', env : cmocka_env,
  suite : 'http')

# Every route of the table, end to end: unknown query parameters are 400s
# naming them, declared ones are accepted, strict bodies name their unknown
# fields.  The routes come from the daemon's own table (route_table_dump).
route_table_dump = executable('route_table_dump', files('route_table_dump.c'),
  include_directories : [inc, config_inc],
  dependencies : [hc_http_dep])
if python3.found()
  test('e2e_routes', python3,
    args : [files('e2e_routes.py'), hertzchaind, route_table_dump],
    suite : 'e2e', timeout : 240, is_parallel : false)
endif

# The .npy stream format: NumPy reads format=npy replies as the CSV's rows
# bit for bit (all three streams, windows, decimation, 0 rows), the
# header's validity at widths and row counts no job reaches (judged by
# NumPy's own parser on npy_header_dump's output), the daemon's memory
# while 10^6 rows stream, and the CLI's --npy.
npy_header_dump = executable('npy_header_dump', files('npy_header_dump.c'),
  include_directories : inc,
  dependencies : [hc_common_dep])
if python3.found()
  test('e2e_npy', python3,
    args : [files('e2e_npy.py'), hertzchaind, npy_header_dump, hertzchain],
    suite : 'e2e', timeout : 300, is_parallel : false)
endif

# The one status table of every layer (server/common/status.h): stable
# stored values, one name per code, replies as api-v1.md lists them.
test_status_table = executable('test_status_table',
  files('test_status_table.c'),
  include_directories : inc,
  dependencies : [hc_common_dep, cmocka_dep])
test('status_table', test_status_table, protocol : 'tap', env : cmocka_env,
  args : [files('../../schema/api-v1.md')], suite : 'http')

# The stream replies' number text: byte for byte printf("%.17g").
test_num_text = executable('test_num_text', files('test_num_text.c'),
  include_directories : [inc, config_inc],
  dependencies : [hc_http_dep, cmocka_dep])
test('num_text', test_num_text, protocol : 'tap', env : cmocka_env,
  suite : 'http')

# serve's option table: --help, --config FILE keys and flags from the same
# rows; --listen host names and [::1] (tests/daemon/e2e_config.py).
if python3.found()
  test('e2e_config', python3,
    args : [files('e2e_config.py'), hertzchaind],
    suite : 'e2e', timeout : 240, is_parallel : false)
endif

# The first-start token as a service hands it over: only to
# STATE_DIRECTORY/admin-token under systemd, never printed unless stdout is
# a terminal (tests/daemon/e2e_service.py).
if python3.found()
  test('e2e_service', python3,
    args : [files('e2e_service.py'), hertzchaind],
    suite : 'e2e', timeout : 120, is_parallel : false)
endif

# hertzchaind backup while serving, restored into a daemon that lists every
# job and resumes the running one (tests/daemon/e2e_backup.py).
if python3.found()
  test('e2e_backup', python3,
    args : [files('e2e_backup.py'), hertzchaind],
    suite : 'e2e', timeout : 400, is_parallel : false)
endif
