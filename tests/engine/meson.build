engine_tests = {
  'materials' : 'test_materials.c',
  'physics' : 'test_physics.c',
  'determinism' : 'test_determinism.c',
  'dt_rule' : 'test_dt_rule.c',
  'extremes' : 'test_extremes.c',
}
foreach name, src : engine_tests
  exe = executable('test_engine_' + name, src,
    dependencies : [hc_test_util_dep, cmocka_dep, m_dep, thread_dep])
  test('engine_' + name, exe, protocol : 'tap', env : cmocka_env,
    suite : 'engine', timeout : 300)
endforeach
