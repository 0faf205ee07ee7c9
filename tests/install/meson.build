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
