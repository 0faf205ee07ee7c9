/* hertzchain — `hertzchaind`, the daemon binary: a dispatcher over its
 * sub-commands.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Adding a command is one line in the table below (plus its function in
 * commands.h).
 */
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "commands.h"
#include "hc_config.h"
#include "hertzchain/sim.h"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *usage;   /* arguments, after the command name */
    const char *summary; /* one line for `help` */
} command;

static int cmd_version(int argc, char **argv);
static int cmd_help(int argc, char **argv);

static const command commands[] = {
    {"run", hc_cmd_run, "SPEC.json|- --out DIR [--quiet]",
     "run a job spec in this process and write its results to DIR"},
    {"serve", hc_cmd_serve,
     "[--listen HOST:PORT] [--db PATH] [--init] [--workers N] [--web DIR] "
     "…",
     "run the shared job server (HTTP API, worker pool, SQLite store)"},
    {"user", hc_cmd_user,
     "add NAME [--admin] | list | revoke NAME | quota NAME --storage-gb GB "
     "[--db PATH]",
     "manage users directly on the database (also while serving)"},
    {"token", hc_cmd_token, "new NAME [--db PATH]",
     "issue another token for a user"},
    {"prune", hc_cmd_prune,
     "--older-than DAYS [--state succeeded,failed,cancelled] [--db PATH]",
     "delete old finished jobs and return the freed pages"},
    {"check", hc_cmd_check, "[--db PATH]",
     "run SQLite's full integrity check on the database"},
    {"version", cmd_version, "", "print the version and the engine version"},
    {"help", cmd_help, "", "print this help"},
};

#define N_COMMANDS (sizeof commands / sizeof commands[0])

/* Print the usage of every command to out. */
static void print_usage(FILE *out)
{
    fprintf(out, "usage: hertzchaind COMMAND [ARGS]\n\ncommands:\n");
    for (size_t i = 0; i < N_COMMANDS; i++)
        fprintf(out, "  %-8s %s\n           %s\n", commands[i].name,
                commands[i].usage, commands[i].summary);
    fprintf(out, "\nexit status (the same codes as hertzchain's):\n");
#define HC__EXIT_HELP(name, value, daemon, client)                            \
    if (value != HC_EXIT_AUTH)                                                \
        fprintf(out, "  %d  %s\n", value, daemon);
    HC_EXIT_TABLE(HC__EXIT_HELP)
#undef HC__EXIT_HELP
}

/* `hertzchaind version`: what built this binary and which engine it runs. */
static int cmd_version(int argc, char **argv)
{
    (void)argv;
    if (argc > 1) {
        fprintf(stderr, "hertzchaind: version takes no arguments\n");
        return HC_EXIT_USAGE;
    }
    printf("hertzchaind %s (%s)\n", HC_VERSION, HC_ENGINE_VERSION);
    return HC_EXIT_OK;
}

/* `hertzchaind help`: every command with its usage, to stdout. */
static int cmd_help(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    print_usage(stdout);
    return HC_EXIT_OK;
}

/* Dispatch on the first argument; no command or an unknown one is a usage
 * error (exit 2). */
int main(int argc, char **argv)
{
    if (argc < 2) {
        print_usage(stderr);
        return HC_EXIT_USAGE;
    }
    const char *name = argv[1];
    if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0)
        name = "help";
    else if (strcmp(name, "--version") == 0)
        name = "version";
    /* The commands that create or write the database (and token files)
     * make them for this account only, -wal and -shm included; `run`
     * writes the user's own result files with the user's umask. */
    if (strcmp(name, "run") != 0)
        umask(077);
    for (size_t i = 0; i < N_COMMANDS; i++)
        if (strcmp(name, commands[i].name) == 0)
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "hertzchaind: unknown command \"%s\" (try "
                    "\"hertzchaind help\")\n",
            argv[1]);
    return HC_EXIT_USAGE;
}
