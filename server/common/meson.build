# Small helpers shared by the daemon modules and the client (no engine, no
# I/O libraries): sha256, text_safe (terminal escaping, CSV guards).
hc_common_lib = static_library('hc_common',
  files('sha256.c', 'text_safe.c'),
  include_directories : inc)
# Build tool: text files of schema/ as C tables (embedded_file.h).
hc_embed_files = executable('hc_embed_files', 'embed_files.c', native : true)

hc_common_dep = declare_dependency(link_with : hc_common_lib,
  include_directories : inc)
