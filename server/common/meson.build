# Small helpers shared by the daemon modules (no engine, no I/O libraries).
hc_common_lib = static_library('hc_common',
  files('sha256.c'),
  include_directories : inc)
# Build tool: text files of schema/ as C tables (embedded_file.h).
hc_embed_files = executable('hc_embed_files', 'embed_files.c', native : true)

hc_common_dep = declare_dependency(link_with : hc_common_lib,
  include_directories : inc)
