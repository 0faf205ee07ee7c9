/* hertzchain — where the daemon's files live by default (XDG base dirs).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 *   database  $XDG_DATA_HOME/hertzchain/hertzchain.db
 *             (else ~/.local/share/hertzchain/hertzchain.db)
 *   tokens    $XDG_CONFIG_HOME/hertzchain/tokens/HOST_PORT, one per
 *             server address (else under ~/.config), and the single
 *             $XDG_CONFIG_HOME/hertzchain/token of the account's first
 *             server; mode 0600, never overwritten
 */
#ifndef HC_CMD_PATHS_H
#define HC_CMD_PATHS_H

#include <stdbool.h>
#include <stddef.h>

typedef struct hc_store hc_store;

/* The default database path into buf; false (with a message on stderr)
 * when neither XDG_DATA_HOME nor HOME is set or the path is too long. */
bool hc__default_db_path(char *buf, size_t len);

/* The token file path into buf; false as above. */
bool hc__token_file_path(char *buf, size_t len);

/* Create every missing parent folder of path (mode 0700); false with a
 * message on stderr on failure. */
bool hc__make_parent_dirs(const char *path);

/* The token file of the server at url ("http://127.0.0.1:8080" →
 * ".../hertzchain/tokens/127.0.0.1_8080"; a wildcard address is written
 * as the loopback one the local client uses).  The client computes the
 * same name from the URL it talks to (client/config.c).  False when the
 * URL has no usable host and port or no config folder is known. */
bool hc__server_token_file_path(const char *url, char *buf, size_t len);

/* Write token plus a newline to path with mode 0600, complete or not at
 * all, and never over an existing file.  1 written, 0 the file existed
 * (left as it was), -1 error (message on stderr). */
int hc__write_token_file(const char *path, const char *token);

/* The database path an offline command works on: db_arg (its --db) or
 * the default path, into path (len bytes).  False with the message on
 * stderr ("hertzchaind CMD: ...") when it is too long or no default is
 * known. */
bool hc__command_db_path(const char *cmd, const char *db_arg, char *path,
                         size_t len);

/* Open the database an offline command works on (`user`, `token`,
 * `prune`, …), by the same rule as `serve`: an explicit --db PATH
 * (db_arg) must already hold a hertzchain database — a typo never makes
 * a new, empty one — unless init (the command's own --init) asks for a
 * new one; the default path may be created.  The path opened goes into
 * path (len bytes).  NULL with the message on stderr (prefixed
 * "hertzchaind CMD: ") and *exit_code set. */
hc_store *hc__open_command_db(const char *cmd, const char *db_arg, bool init,
                              char *path, size_t len, int *exit_code);

#endif
