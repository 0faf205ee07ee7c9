# Small helpers shared by the daemon modules (no engine, no I/O libraries).
hc_common_lib = static_library('hc_common',
  files('sha256.c'),
  include_directories : inc)
hc_common_dep = declare_dependency(link_with : hc_common_lib,
  include_directories : inc)
