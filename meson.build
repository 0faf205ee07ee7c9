# hertzchain — Hertzian granular chains on a shared simulation server.
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
project('hertzchain', 'c',
  version : '0.1.0',
  license : 'GPL-3.0-or-later',
  meson_version : '>=1.0',
  default_options : [
    'c_std=c11',
    'warning_level=2',
    'werror=true',
    'buildtype=debugoptimized',
  ])

cc = meson.get_compiler('c')

# C11 plus the POSIX.1-2008 interfaces the daemon uses (threads, clocks,
# file locks).  No GNU extensions.
add_project_arguments('-D_POSIX_C_SOURCE=200809L', language : 'c')

# Stricter warnings, all errors (werror above), for every target: server
# (engine, analysis, common, json, sweep, store, jobs, http, commands),
# client, tests and benchmarks.  -Wconversion (with -Wsign-conversion and
# -Wfloat-conversion, which it implies for C) is clean in every directory,
# so it is pinned project-wide too; a narrowing that can overflow is
# checked where it happens, not cast away.  -Wnull-dereference only sees
# what the optimiser proves, so it bites in the default debugoptimized
# build.
add_project_arguments(cc.get_supported_arguments(
  '-Wshadow', '-Wcast-qual', '-Wnull-dereference', '-Wconversion'),
  language : 'c')

m_dep = cc.find_library('m', required : true)
thread_dep = dependency('threads')
gsl_dep = dependency('gsl')
fftw_dep = dependency('fftw3')
jansson_dep = dependency('jansson')
sqlite_dep = dependency('sqlite3')
# Stored chunks are compressed with zstd (server/store/chunk_codec.c).
zstd_dep = dependency('libzstd')
mhd_dep = dependency('libmicrohttpd')
curl_dep = dependency('libcurl')
cmocka_dep = dependency('cmocka', required : get_option('tests'))

inc = include_directories('include', 'server')

# -Dfuzz=true: libFuzzer targets (tests/fuzz).  Every object gets coverage
# instrumentation and ASan + UBSan (undefined behaviour aborts, so the
# fuzzer sees it as a crash); only the targets link libFuzzer's main.
if get_option('fuzz')
  if cc.get_id() != 'clang'
    error('-Dfuzz=true needs clang: CC=clang meson setup build-fuzz -Dfuzz=true')
  endif
  fuzz_flags = ['-fsanitize=address,undefined', '-fno-sanitize-recover=all',
                '-fno-omit-frame-pointer']
  # clang's -Wsign-conversion (implied by -Wconversion) also flags enum to
  # int conversions that gcc's does not; the tree is kept clean for gcc, the
  # warnings' reference, so the clang-only fuzz build leaves that one out.
  add_project_arguments(fuzz_flags + ['-fsanitize=fuzzer-no-link',
                                      '-Wno-sign-conversion'], language : 'c')
  add_project_link_arguments(fuzz_flags, language : 'c')
endif

conf = configuration_data()
conf.set_quoted('HC_VERSION', meson.project_version())
conf.set_quoted('HC_SOURCE_WEB_DIR', meson.project_source_root() / 'web')
conf.set_quoted('HC_SOURCE_SCHEMA_DIR', meson.project_source_root() / 'schema')
conf.set_quoted('HC_INSTALL_WEB_DIR', get_option('prefix') / get_option('datadir') / 'hertzchain' / 'web')
conf.set_quoted('HC_INSTALL_SCHEMA_DIR', get_option('prefix') / get_option('datadir') / 'hertzchain' / 'schema')
conf.set_quoted('HC_INSTALL_SYSCONF_DIR', get_option('prefix') / get_option('sysconfdir'))
# The installed daemon's own path: a binary running from there serves the
# installed web files, one running from the build tree the source tree's.
conf.set_quoted('HC_INSTALL_DAEMON_PATH', get_option('prefix') / get_option('bindir') / 'hertzchaind')
configure_file(output : 'hc_config.h', configuration : conf)
config_inc = include_directories('.')

subdir('server')
subdir('client')
subdir('dist')       # systemd unit, serve.conf, man pages, completion
if get_option('tests')
  subdir('tests')
endif
if get_option('fuzz')
  subdir('tests/fuzz')
endif

install_subdir('web', install_dir : get_option('datadir') / 'hertzchain')
install_subdir('schema', install_dir : get_option('datadir') / 'hertzchain')
install_subdir('include/hertzchain', install_dir : get_option('includedir'))
