/* hertzchain — the sub-commands of `hertzchaind`.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Each command gets the arguments after its own name (argv[0] is the
 * command name) and returns the process exit status.  Exit codes shared by
 * all commands: 0 success, 1 an I/O error, 2 invalid input or usage, 3 a
 * run that failed.
 */
#ifndef HC_COMMANDS_H
#define HC_COMMANDS_H

enum {
    HC_EXIT_OK = 0,
    HC_EXIT_IO = 1,
    HC_EXIT_USAGE = 2,
    HC_EXIT_RUN_FAILED = 3
};

/* `hertzchaind run SPEC.json --out DIR [--quiet]` (server/cmd_run.c). */
int hc_cmd_run(int argc, char **argv);

/* `hertzchaind serve [--listen HOST:PORT] [--db PATH] [--workers N]
 * [--web DIR] …` (server/cmd_serve.c). */
int hc_cmd_serve(int argc, char **argv);

/* `hertzchaind user add|list|revoke …` and `token new NAME`
 * (server/cmd_user.c). */
int hc_cmd_user(int argc, char **argv);
int hc_cmd_token(int argc, char **argv);

#endif
