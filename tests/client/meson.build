# tests/client — the hertzchain CLI driven as a user would, by python3 (stdlib
# only).  'offline' needs no server (usage errors, help, unreachable server);
# 'server' starts the real hertzchaind on a loopback port with a fresh SQLite
# file and temporary HOME/XDG directories.
if python3.found()
  client_test = files('test_client.py')
  test('client_offline', python3,
    args : [client_test, '--client', hertzchain, '--group', 'offline'],
    suite : 'client',
    timeout : 120)
  test('client_server', python3,
    args : [client_test, '--client', hertzchain, '--daemon', hertzchaind,
            '--group', 'server'],
    suite : 'client',
    is_parallel : false,
    timeout : 600)
endif

# The escaping of what the CLI prints and the CSV formula guard
# (server/common/text_safe.c), as a unit.
test_text_safe = executable('test_text_safe', 'test_text_safe.c',
  include_directories : inc,
  dependencies : [hc_common_dep, cmocka_dep])
test('text_safe', test_text_safe, protocol : 'tap', env : cmocka_env,
  suite : 'client')

# hertzchain completion bash, run in a real bash against the real daemon.
if python3.found()
  test('client_completion', python3,
    args : [files('test_completion.py'), hertzchain, hertzchaind],
    suite : 'client', is_parallel : false, timeout : 180)
endif
