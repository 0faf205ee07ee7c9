# tests/web — the browser UI.
#
#   web-unit  node checks of the pages' pure helpers (SSE parser, log colour
#             scale, raster binning, fit-curve interpolation, readable axis
#             ticks, presets = schema/examples).
#   web-e2e   headless Chromium (Debian's /usr/bin/chromium, driven by
#             playwright-core; never a browser download) against the real
#             daemon: sign in, submit from the form, watch, plots, errors.
#   web-unit-sweep  node checks of web/js/sweep/figures.js (which points go
#             into which figure, walls' mean, why not drawn, power laws).
#   web-e2e-users  two users: another user's cache hit never shows a job
#             id ("results of an identical earlier job", not "job
#             undefined"); an ensemble job's figures over its replicas.
#   web-e2e-sweep  the same harness for the Sweeps pages (issue 7): a form
#             error at its axis field, a small D_w sweep watched to the end,
#             table = GET /v1/sweeps/{id}, job links, log–log figures, a
#             scene started and cancelled.
#
# playwright-core comes from npm with the lock file in this folder:
#     npm ci --prefix tests/web
# (.ci/run does this).  Option web_tests: 'enabled' (CI) makes a missing
# chromium or node_modules a failure; 'auto' skips (exit 77); 'disabled'
# registers nothing.  Screenshots: <builddir>/tests/web/artifacts/.
web_opt = get_option('web_tests')
if not web_opt.disabled()
  node = find_program('node', 'nodejs', required : web_opt)
  if node.found()
    web_env = environment()
    web_env.set('HC_SOURCE_ROOT', meson.project_source_root())
    web_env.set('HC_WEB_TESTS', web_opt.enabled() ? 'enabled' : 'auto')
    web_env.set('HC_WEB_ARTIFACTS', meson.current_build_dir() / 'artifacts')
    test('web-unit', node,
      args : [files('unit.mjs')],
      env : web_env, suite : 'web', timeout : 60)
    test('web-unit-sweep', node,
      args : [files('unit_sweep.mjs')],
      env : web_env, suite : 'web', timeout : 60)
    test('web-e2e', node,
      args : [files('e2e.mjs'), hertzchaind, meson.project_source_root() / 'web'],
      env : web_env, suite : 'web', timeout : 400, is_parallel : false,
      depends : hertzchaind)
    test('web-e2e-users', node,
      args : [files('e2e_users.mjs'), hertzchaind, meson.project_source_root() / 'web'],
      env : web_env, suite : 'web', timeout : 180, is_parallel : false,
      depends : hertzchaind)
    test('web-e2e-sweep', node,
      args : [files('e2e_sweep.mjs'), hertzchaind, meson.project_source_root() / 'web'],
      env : web_env, suite : 'web', timeout : 180, is_parallel : false,
      depends : hertzchaind)
  endif
endif
