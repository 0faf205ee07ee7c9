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
#include "common/roff.h"
#include "hc_config.h"
#include "hertzchain/sim.h"
#include "serve_options.h"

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
    {"backup", hc_cmd_backup, "[--db PATH] OUT",
     "copy the database to OUT while the daemon serves it (online backup; "
     "restore: serve the copy)"},
    {"version", cmd_version, "", "print the version and the engine version"},
    {"help", cmd_help, "[--man | --config]",
     "print this help; --man: as the man page hertzchaind(8) (roff), "
     "--config: a serve config file with every key at its default"},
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

/* hertzchaind(8) in roff, from the very strings `help` and `serve --help`
 * print (the build generates the installed page with `help --man`, so the
 * two cannot drift).  No date: the page of one version is reproducible. */
static void print_man(FILE *out)
{
    fprintf(out, ".TH HERTZCHAIND 8 \"\" \"hertzchain %s\" "
                 "\"System Manager's Manual\"\n", HC_VERSION);
    fputs(".SH NAME\nhertzchaind \\- the hertzchain simulation server "
          "(Hertzian granular chains) and its database tools\n"
          ".SH SYNOPSIS\n", out);
    for (size_t i = 0; i < N_COMMANDS; i++) {
        fputs(".B hertzchaind ", out);
        hc__roff_text(out, commands[i].name);
        fputc('\n', out);
        if (commands[i].usage[0]) {
            hc__roff_text(out, commands[i].usage);
            fputc('\n', out);
        }
        fputs(".br\n", out);
    }
    fputs(".SH DESCRIPTION\n"
          "hertzchaind runs 1-D Hertzian granular chain simulations for its "
          "users over an HTTP API (with a web UI and the\n.BR hertzchain (1)\n"
          "client), keeps jobs and results in one SQLite database, and "
          "administers that database.\n"
          ".SH COMMANDS\n", out);
    for (size_t i = 0; i < N_COMMANDS; i++) {
        fputs(".TP\n\\fB", out);
        hc__roff_text(out, commands[i].name);
        fputs("\\fR ", out);
        hc__roff_text(out, commands[i].usage);
        fputc('\n', out);
        hc__roff_text(out, commands[i].summary);
        fputc('\n', out);
    }
    fputs(".SH SERVE OPTIONS\n"
          "Each option is also a key of\n.B \\-\\-config\n.IR FILE "
          "(the name without its dashes); a flag overrides the file's "
          "key.\n", out);
    hc__serve_man_options(out);
    fputs(".PP\n", out);
    for (const char *p = hc__serve_notes; *p;) {
        size_t n = strcspn(p, "\n");
        char para[2048];
        snprintf(para, sizeof para, "%.*s", (int)n, p);
        if (n)
            hc__roff_text(out, para), fputc('\n', out);
        else
            fputs(".PP\n", out);
        p += n + (p[n] == '\n');
    }
    fputs(".SH EXIT STATUS\n", out);
#define HC__EXIT_MAN(name, value, daemon, client)                            \
    if (value != HC_EXIT_AUTH) {                                              \
        fprintf(out, ".TP\n%d\n", value);                                     \
        hc__roff_text(out, daemon);                                           \
        fputc('\n', out);                                                     \
    }
    HC_EXIT_TABLE(HC__EXIT_MAN)
#undef HC__EXIT_MAN
    fputs(".SH FILES\n"
          ".TP\n.I " HC_INSTALL_SYSCONF_DIR "/hertzchain/serve.conf\n"
          "the options of the system service (hertzchaind.service)\n"
          ".TP\n.I /var/lib/hertzchain/\n"
          "the service's state directory: hertzchain.db and the first "
          "start's admin\\-token\n"
          ".TP\n.I " HC_INSTALL_WEB_DIR "\n"
          "the web UI the installed daemon serves\n"
          ".SH SEE ALSO\n.BR hertzchain (1),\n.BR systemd.exec (5),\n"
          ".BR sqlite3 (1)\n", out);
}

/* `hertzchaind help [--man | --config]`: every command with its usage,
 * the man page, or a config file, to stdout. */
static int cmd_help(int argc, char **argv)
{
    if (argc == 2 && strcmp(argv[1], "--man") == 0) {
        print_man(stdout);
        return HC_EXIT_OK;
    }
    if (argc == 2 && strcmp(argv[1], "--config") == 0) {
        hc__serve_config_template(stdout);
        return HC_EXIT_OK;
    }
    if (argc > 1) {
        fprintf(stderr, "hertzchaind help: unknown argument '%s' (--man or "
                        "--config)\n", argv[1]);
        return HC_EXIT_USAGE;
    }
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
