# The one home of the small helpers shared by the engine, the daemon's
# modules, the client and the tests: the monotonic clock, the growable
# text buffer with a hard maximum and the escaping that writes into it,
# text_safe (terminal escaping, the CSV formula guard),
# SHA-256, the status table, the .npy header (npy.h).  No engine library,
# no I/O libraries, no I/O but clock_gettime (so the pure engine and analyses may link it);
# status.c reads the engine's error table from its header.
hc_common_lib = static_library('hc_common',
  files('clock.c', 'npy.c', 'sha256.c', 'status.c', 'text_safe.c',
        'textbuf.c'),
  include_directories : inc)
# Build tool: text files of schema/ as C tables (embedded_file.h).
hc_embed_files = executable('hc_embed_files', 'embed_files.c', native : true)

hc_common_dep = declare_dependency(link_with : hc_common_lib,
  include_directories : inc)

# Help text as roff for the generated man pages: it writes to a FILE, so
# it stays out of hc_common (no I/O there) and is compiled into the two
# binaries that print man pages.
hc_roff_src = files('roff.c')
