# tests/analysis: every analysis on synthetic input with a known answer,
# then on real engine runs, and the erfc fit cross-checked with scipy.
analysis_unit_tests = {
  'fits' : 'test_fits.c',
  'measures' : 'test_measures.c',
  'threads' : 'test_threads.c',
  'uncertainty' : 'test_uncertainty.c',
}
foreach name, src : analysis_unit_tests
  exe = executable('test_analysis_' + name, src,
    dependencies : [hc_analysis_dep, cmocka_dep, gsl_dep, m_dep, thread_dep])
  test('analysis_' + name, exe, protocol : 'tap', env : cmocka_env,
    suite : 'analysis', timeout : 120)
endforeach

# The collector, the driver and the results.json mapping.
exe = executable('test_analysis_collector', 'test_collector.c',
  dependencies : [hc_analysis_dep, hc_json_dep, cmocka_dep, gsl_dep, jansson_dep, m_dep, thread_dep])
test('analysis_collector', exe, protocol : 'tap', env : cmocka_env,
  suite : 'analysis', timeout : 120)

# The collector's checkpoint: interrupted and resumed runs give the same
# results, bit for bit.
analysis_run_lib = static_library('hc_test_analysis_run', files('analysis_run.c'),
  include_directories : inc, dependencies : [hc_analysis_dep])
exe = executable('test_analysis_collector_state', 'test_collector_state.c',
  link_with : analysis_run_lib,
  dependencies : [hc_analysis_dep, hc_json_dep, cmocka_dep, gsl_dep, jansson_dep, m_dep, thread_dep])
test('analysis_collector_state', exe, protocol : 'tap', env : cmocka_env,
  suite : 'analysis', timeout : 120)

# Real engine runs (a few seconds each at tolerance 1e-6).
exe = executable('test_analysis_real_runs', 'test_real_runs.c',
  link_with : analysis_run_lib,
  dependencies : [hc_analysis_dep, hc_test_util_dep, cmocka_dep, m_dep, thread_dep])
test('analysis_real_runs', exe, protocol : 'tap', env : cmocka_env,
  suite : 'analysis', timeout : 300)

# The erfc fit against an independent implementation (scipy's curve_fit)
# on the same exported points.
erfc_export = executable('erfc_export', 'erfc_export.c',
  link_with : analysis_run_lib,
  dependencies : [hc_analysis_dep, hc_test_util_dep, gsl_dep, m_dep, thread_dep])
if python3.found()
  test('analysis_erfc_scipy', python3,
    args : [files('erfc_scipy_check.py'), erfc_export.full_path()],
    depends : erfc_export, protocol : 'tap', suite : 'analysis', timeout : 300)
endif

# Single-run errors against 8 nudged replicas, the issue's false fits on
# real runs, and the ML temperature across dt (issue 14).
exe = executable('test_analysis_honest_runs', 'test_honest_runs.c',
  link_with : analysis_run_lib,
  dependencies : [hc_analysis_dep, hc_test_util_dep, cmocka_dep, m_dep, thread_dep])
test('analysis_honest_runs', exe, protocol : 'tap', env : cmocka_env,
  suite : 'analysis', timeout : 600)

# The dimensionless canonical form and derived results (issue 15): derived
# K(t) against a direct run within 2x its discretisation error, one form for
# the 18 homogeneous materials, T ~ (rho D)^(2/5), every result's unit.
exe = executable('test_analysis_canonical', 'test_canonical.c',
  dependencies : [hc_analysis_dep, hc_json_dep, hc_test_util_dep, cmocka_dep,
                  jansson_dep, m_dep, thread_dep])
test('analysis_canonical', exe, protocol : 'tap', env : cmocka_env,
  suite : 'analysis', timeout : 300)
