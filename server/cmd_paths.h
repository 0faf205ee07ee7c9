/* hertzchain — where the daemon's files live by default (XDG base dirs).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 *   database  $XDG_DATA_HOME/hertzchain/hertzchain.db
 *             (else ~/.local/share/hertzchain/hertzchain.db)
 *   token     $XDG_CONFIG_HOME/hertzchain/token
 *             (else ~/.config/hertzchain/token), mode 0600
 */
#ifndef HC_CMD_PATHS_H
#define HC_CMD_PATHS_H

#include <stdbool.h>
#include <stddef.h>

/* The default database path into buf; false (with a message on stderr)
 * when neither XDG_DATA_HOME nor HOME is set or the path is too long. */
bool hc__default_db_path(char *buf, size_t len);

/* The token file path into buf; false as above. */
bool hc__token_file_path(char *buf, size_t len);

/* Create every missing parent folder of path (mode 0700); false with a
 * message on stderr on failure. */
bool hc__make_parent_dirs(const char *path);

/* Write token plus a newline to path with mode 0600, atomically (a
 * temporary file renamed over it); false with a message on stderr. */
bool hc__write_token_file(const char *path, const char *token);

#endif
