# tests/spec — the job-spec module, the common helpers (SHA-256, text
# buffer, clock), and `hertzchaind run`.
test_sha256 = executable('test_sha256', 'test_sha256.c',
  include_directories : inc,
  dependencies : [hc_common_dep, cmocka_dep])
test('sha256', test_sha256, protocol : 'tap', env : cmocka_env, suite : 'spec')

# The shared text buffer and escaping of server/common (used by the daemon
# and the client), read back by independent parsers.
test_textbuf = executable('test_textbuf', 'test_textbuf.c',
  include_directories : inc,
  dependencies : [hc_common_dep, jansson_dep, cmocka_dep])
test('textbuf', test_textbuf, protocol : 'tap', env : cmocka_env, suite : 'spec')

test_spec_json = executable('test_spec_json', 'test_spec_json.c',
  include_directories : inc,
  dependencies : [hc_json_dep, cmocka_dep])
test('spec_json', test_spec_json, protocol : 'tap', env : cmocka_env, suite : 'spec')

# `hertzchaind run` end to end: files, header row, results.json keys, exit
# codes 0/1/2/3, and that invalid specs write nothing.
if python3.found()
  test('cli_run', python3,
    args : [files('test_cli_run.py'), hertzchaind],
    protocol : 'tap', suite : 'spec', timeout : 120)
endif

test_schema_sync = executable('test_schema_sync', 'test_schema_sync.c',
  include_directories : [inc, config_inc],
  dependencies : [hc_json_dep, cmocka_dep])
test('schema_sync', test_schema_sync, protocol : 'tap', env : cmocka_env, suite : 'spec')

if python3.found()
  test('schema_examples', python3,
    args : [files('test_schema_examples.py'), meson.project_source_root() / 'schema'],
    suite : 'spec')
endif
