# tests/install — what `meson install` puts in a prefix works from there.
# test_install_python: meson install --destdir into a temporary folder, then
# python3 imports hertzchain from the installed dist-packages only and
# fetches a series from the installed daemon as a NumPy array equal to the
# CSV (issue 16, "Done when", the Python part).
if python3.found()
  test('install_python', python3,
    args : [files('test_install_python.py'), meson.project_build_root(),
            get_option('prefix'), py_installation.get_install_dir(),
            py_installation.full_path()],
    suite : 'install', timeout : 300, is_parallel : false)
endif

# test_install: `meson install` into a temporary prefix from a build of
# its own (-Dtests=false), then checks against the installed tree only:
# the systemd unit verifies, the installed daemon serves its installed web
# UI and reads the installed serve.conf, `man hertzchain` and `man -l`
# work and list every option --help does, a program builds and runs
# against the installed libhertzchain with pkg-config, the installed
# bash completion completes.  Minutes of compiling on a busy machine,
# hence its own suite and a long timeout.
if python3.found()
  test('install', python3,
    args : [files('test_install.py'), meson.project_source_root()],
    suite : 'install',
    timeout : 1800,
    is_parallel : false)
endif
