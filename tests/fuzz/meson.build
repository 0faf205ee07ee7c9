# tests/fuzz — libFuzzer targets (-Dfuzz=true with clang; see README.md,
# "Fuzzing").  Each links the same static libraries as the daemon or the
# CLI; corpus/<target>/ holds the checked-in seeds.  Not meson tests: the
# smoke run (tests/fuzz/run.sh, CI) and the long run drive them.
fuzz_targets = {
  'fuzz_spec' : [hc_json_dep],
  'fuzz_sweep_request' : [hc_sweep_dep, hc_common_dep],
  'fuzz_router' : [hc_http_dep],
  'fuzz_bearer' : [hc_http_dep],
  'fuzz_client_reply' : [hc_client_dep],
}
foreach name, deps : fuzz_targets
  executable(name, name + '.c',
    include_directories : [inc, config_inc],
    dependencies : deps,
    link_args : ['-fsanitize=fuzzer'])
endforeach
