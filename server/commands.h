/* hertzchain — the sub-commands of `hertzchaind`.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Each command gets the arguments after its own name (argv[0] is the
 * command name) and returns the process exit status, one of the codes
 * both binaries share (common/exit_codes.h): 0 success, 1 a run that
 * failed, 2 invalid input or usage, 3 an I/O or database error.
 */
#ifndef HC_COMMANDS_H
#define HC_COMMANDS_H

#include "common/exit_codes.h"

/* `hertzchaind run SPEC.json --out DIR [--quiet]` (server/cmd_run.c). */
int hc_cmd_run(int argc, char **argv);

/* `hertzchaind serve [--listen HOST:PORT] [--db PATH] [--workers N]
 * [--web DIR] …` (server/cmd_serve.c). */
int hc_cmd_serve(int argc, char **argv);

/* `hertzchaind user add|list|revoke …` and `token new NAME`
 * (server/cmd_user.c). */
int hc_cmd_user(int argc, char **argv);
int hc_cmd_token(int argc, char **argv);

/* `hertzchaind prune --older-than DAYS [--state S,…] [--db PATH]`
 * (server/cmd_prune.c). */
int hc_cmd_prune(int argc, char **argv);

/* `hertzchaind check [--db PATH]`: PRAGMA integrity_check
 * (server/cmd_check.c). */
int hc_cmd_check(int argc, char **argv);

/* `hertzchaind backup [--db PATH] OUT`: an online backup while serving
 * (server/cmd_backup.c). */
int hc_cmd_backup(int argc, char **argv);

#endif
