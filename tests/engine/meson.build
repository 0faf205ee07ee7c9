engine_tests = {
  'materials' : 'test_materials.c',
  'physics' : 'test_physics.c',
  'determinism' : 'test_determinism.c',
  'dt_rule' : 'test_dt_rule.c',
  'extremes' : 'test_extremes.c',
  'storage' : 'test_storage.c',
  'bounds' : 'test_bounds.c',
  'integrators' : 'test_integrators.c',
}
foreach name, src : engine_tests
  exe = executable('test_engine_' + name, src,
    dependencies : [hc_test_util_dep, cmocka_dep, m_dep, thread_dep])
  test('engine_' + name, exe, protocol : 'tap', env : cmocka_env,
    suite : 'engine', timeout : 300)
endforeach

# The hot loop's instruction-set variants give the same bits: the engine as
# built (target_clones picks AVX-512, AVX or SSE2 at load time) against the
# same sources compiled for plain x86-64 only.
hc_engine_plain_lib = static_library('hc_engine_plain', hc_engine_sources,
  include_directories : inc,
  c_args : hc_engine_c_args + ['-DHC_NO_TARGET_CLONES'],
  dependencies : [hc_common_dep, m_dep])
hc_test_util_plain_lib = static_library('hc_test_util_plain',
  files('../lib/hc_test_util.c'),
  include_directories : inc, link_with : hc_engine_plain_lib)
fingerprint_clones = executable('engine_fingerprint', 'engine_fingerprint.c',
  dependencies : [hc_test_util_dep, m_dep])
fingerprint_plain = executable('engine_fingerprint_plain', 'engine_fingerprint.c',
  include_directories : [inc, include_directories('../lib')],
  link_with : [hc_test_util_plain_lib, hc_engine_plain_lib],
  dependencies : [hc_common_dep, m_dep])
if python3.found()
  test('engine_clones_agree', python3,
    args : ['-c', '''
import subprocess, sys
a, b = (subprocess.run([p], capture_output=True, text=True, check=True).stdout
        for p in sys.argv[1:3])
print(a, end="")
if a != b or "fingerprint" not in a:
    print("the target_clones engine and the plain x86-64 engine differ:\n" + b)
    sys.exit(1)
''', fingerprint_clones, fingerprint_plain],
    suite : 'engine')
endif
