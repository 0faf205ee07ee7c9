# tests/analysis: every analysis on synthetic input with a known answer,
# then on real engine runs, and the erfc fit cross-checked with scipy.
analysis_unit_tests = {
  'fits' : 'test_fits.c',
  'measures' : 'test_measures.c',
}
foreach name, src : analysis_unit_tests
  exe = executable('test_analysis_' + name, src,
    dependencies : [hc_analysis_dep, cmocka_dep, gsl_dep, m_dep, thread_dep])
  test('analysis_' + name, exe, protocol : 'tap', env : cmocka_env,
    suite : 'analysis', timeout : 120)
endforeach
