# Small helpers shared by the daemon modules (no engine library, no I/O
# libraries; status.c reads the engine's error table from its header).
hc_common_lib = static_library('hc_common',
  files('sha256.c', 'status.c'),
  include_directories : inc)
# Build tool: text files of schema/ as C tables (embedded_file.h).
hc_embed_files = executable('hc_embed_files', 'embed_files.c', native : true)

hc_common_dep = declare_dependency(link_with : hc_common_lib,
  include_directories : inc)
