/* hertzchain — the command-line client of a hertzchaind server.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * main parses the global options, looks the command up in the table below
 * and runs it; the command returns an exit code and records at most one
 * failure, which main prints on stderr.  stdout carries only the command's
 * output, so `--json` output can always be piped to a parser.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <curl/curl.h>

#include "client.h"
#include "cmd_sweep.h"
#include "common/exit_codes.h"
#include "common/roff.h"
#include "hc_config.h"
#include "http.h"

static const hc__command commands[] = {
    {"submit", "submit a job spec (a file, -, or flags); --wait to wait",
     hc__usage_submit, hc__cmd_submit},
    {"list", "list jobs, newest first", hc__usage_list, hc__cmd_list},
    {"show", "show a job: spec, state, timings, results", hc__usage_show,
     hc__cmd_show},
    {"wait", "wait for jobs to finish, with a progress bar", hc__usage_wait,
     hc__cmd_wait},
    {"results", "print a job's results", hc__usage_results, hc__cmd_results},
    {"series", "download a job's energy/force series (CSV, JSON or .npy)",
     hc__usage_series, hc__cmd_series},
    {"ke-density", "download a job's kinetic-energy density matrix",
     hc__usage_ke_density, hc__cmd_ke_density},
    {"grain-velocities", "download the velocities of a job's listed grains",
     hc__usage_grain_velocities, hc__cmd_grain_velocities},
    {"cancel", "cancel jobs", hc__usage_cancel, hc__cmd_cancel},
    {"delete", "delete jobs and what they stored", hc__usage_delete,
     hc__cmd_delete},
    {"sweep", "run, show, wait for or cancel a sweep; list the scenes",
     hc__usage_sweep, hc__cmd_sweep},
    {"report", "run the paper's scenes and print their tables beside the paper",
     hc__usage_report, hc__cmd_report},
    {"materials", "list the materials the server knows", hc__usage_materials,
     hc__cmd_materials},
    {"health", "check that the server is up", hc__usage_health,
     hc__cmd_health},
    {"me", "who you are, what you store and use, your limits", hc__usage_me,
     hc__cmd_me},
    {"user", "admin: add, list or revoke users", hc__usage_user,
     hc__cmd_user},
    {"token", "admin: create a new token for a user", hc__usage_token,
     hc__cmd_token},
    {"completion", "print a bash completion script (or your job ids)",
     hc__usage_completion, hc__cmd_completion},
};

#define NCOMMANDS (sizeof commands / sizeof *commands)

const char hc__global_help[] =
    "Global options (before or after the command):\n"
    "  --server URL   the server (else HERTZCHAIN_URL, else " HC__DEFAULT_SERVER ")\n"
    "  --token T      the bearer token (else HERTZCHAIN_TOKEN, else the file\n"
    "                 hertzchaind wrote for this server's address,\n"
    "                 ~/.config/hertzchain/tokens/HOST_PORT, else\n"
    "                 ~/.config/hertzchain/token; $XDG_CONFIG_HOME for\n"
    "                 ~/.config when set)\n"
    "  --cacert FILE  trust this CA (PEM) for an https:// server, e.g. a\n"
    "                 self-signed certificate (else HERTZCHAIN_CACERT)\n"
    "  --json         machine output (JSON) on stdout\n"
    "  -q, --quiet    no progress bar\n"
    "  -h, --help     help of the command\n"
    "\n"
    "Exit status: 0 success; 1 a job failed or was cancelled; 2 usage error\n"
    "(bad arguments, invalid spec, unknown job); 3 server or network error;\n"
    "4 authentication (missing, wrong or insufficient token).  Errors go to\n"
    "stderr with the server's message and the field at fault.\n";

const hc__command *hc__commands(size_t *count)
{
    *count = NCOMMANDS;
    return commands;
}

const hc__command *hc__command_find(const char *name)
{
    for (size_t i = 0; i < NCOMMANDS; i++)
        if (strcmp(commands[i].name, name) == 0)
            return &commands[i];
    return NULL;
}

void hc__command_help(const hc__command *c)
{
    fputs(c->usage, stdout);
    fputc('\n', stdout);
    fputs(hc__global_help, stdout);
}

/* The list of commands, on f. */
static void general_help(FILE *f)
{
    fprintf(f, "usage: hertzchain [--server URL] [--token T] [--json] [-q] "
               "COMMAND [ARGS]\n\n"
               "hertzchain %s: the client of a hertzchaind simulation server.\n\n"
               "Commands:\n", HC_VERSION);
    for (size_t i = 0; i < NCOMMANDS; i++)
        fprintf(f, "  %-17s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "  %-17s %s\n\n", "help [COMMAND]", "this text, or a command's");
    fputs(hc__global_help, f);
}

/* hertzchain(1) in roff, from the very strings `help` and `help CMD`
 * print (the build generates the installed page with `help --man`, so the
 * two cannot drift).  No date: the page of one version is reproducible. */
static void print_man(FILE *f)
{
    fprintf(f, ".TH HERTZCHAIN 1 \"\" \"hertzchain %s\" \"User Commands\"\n"
               ".SH NAME\nhertzchain \\- the command-line client of a "
               "hertzchaind simulation server\n"
               ".SH SYNOPSIS\n.B hertzchain\n", HC_VERSION);
    hc__roff_text(f, "[--server URL] [--token T] [--json] [-q] COMMAND "
                     "[ARGS]\n");
    fputs(".SH DESCRIPTION\n"
          "hertzchain submits Hertzian granular chain simulations to a\n"
          ".BR hertzchaind (8)\n"
          "server, waits for them, and prints or downloads their results "
          "and series.  stdout carries only a command's output (JSON with "
          "\\-\\-json); errors go to stderr.\n"
          ".SH COMMANDS\n", f);
    for (size_t i = 0; i < NCOMMANDS; i++) {
        fputs(".SS ", f);
        hc__roff_text(f, commands[i].name);
        fputc('\n', f);
        hc__roff_text(f, commands[i].summary);
        fputc('\n', f);
        hc__roff_verbatim(f, commands[i].usage);
    }
    fputs(".SS help [COMMAND]\nthis text, or a command's; "
          "\\-\\-man: this manual page (roff)\n"
          ".SH OPTIONS\n", f);
    hc__roff_verbatim(f, hc__global_help);
    fputs(".SH EXIT STATUS\n", f);
#define HC__EXIT_MAN(name, value, daemon, client)                            \
    fprintf(f, ".TP\n%d\n", value);                                            \
    hc__roff_text(f, client);                                                 \
    fputc('\n', f);
    HC_EXIT_TABLE(HC__EXIT_MAN)
#undef HC__EXIT_MAN
    fputs(".SH ENVIRONMENT\n"
          ".TP\nHERTZCHAIN_URL\nthe server, unless \\-\\-server\n"
          ".TP\nHERTZCHAIN_TOKEN\nthe token, unless \\-\\-token\n"
          ".TP\nHERTZCHAIN_CACERT\na CA to trust, unless \\-\\-cacert\n"
          ".SH FILES\n.TP\n.I ~/.config/hertzchain/tokens/HOST_PORT\n"
          "the token hertzchaind wrote for the server at that address\n"
          ".TP\n.I ~/.config/hertzchain/token\n"
          "the token of the account's first server\n"
          ".SH SEE ALSO\n.BR hertzchaind (8)\n", f);
}

/* Whether args hold -h/--help before a "--". */
static bool asks_help(int argc, char **argv)
{
    for (int i = 0; i < argc; i++) {
        if (strcmp(argv[i], "--") == 0)
            return false;
        if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0)
            return true;
    }
    return false;
}

/* Run the command line; returns the exit code with cli->fail recorded. */
static int run(hc__cli *cli, int argc, char **argv)
{
    /* Global options before the command: everything up to the first word
     * that is not an option or the value of --server/--token/--cacert. */
    int k = 1;
    while (k < argc && argv[k][0] == '-' && strcmp(argv[k], "-") != 0) {
        if (strcmp(argv[k], "--version") == 0) {
            printf("hertzchain %s\n", HC_VERSION);
            return 0;
        }
        if (strcmp(argv[k], "--server") == 0 ||
            strcmp(argv[k], "--token") == 0 || strcmp(argv[k], "--cacert") == 0)
            k++;
        k++;
    }
    if (k > argc)
        k = argc;
    hc__args pre;
    int rc = hc__args_parse(cli, "hertzchain", NULL, 0, k - 1, argv + 1, &pre);
    if (rc)
        return rc;
    hc__args_free(&pre);
    if (k == argc) {
        if (cli->help) {
            general_help(stdout);
            return 0;
        }
        general_help(stderr);
        return hc__usage(cli, "missing command");
    }
    const char *name = argv[k];
    if (strcmp(name, "help") == 0) {
        if (k + 1 >= argc) {
            general_help(stdout);
            return 0;
        }
        if (strcmp(argv[k + 1], "--man") == 0) {
            print_man(stdout);
            return 0;
        }
        const hc__command *c = hc__command_find(argv[k + 1]);
        if (!c)
            return hc__usage(cli, "help: unknown command '%s' (see hertzchain "
                                  "help)", argv[k + 1]);
        hc__command_help(c);
        return 0;
    }
    const hc__command *c = hc__command_find(name);
    if (!c)
        return hc__usage(cli, "unknown command '%s' (see hertzchain help)",
                         name);
    if (cli->help || asks_help(argc - k - 1, argv + k + 1)) {
        hc__command_help(c);
        return 0;
    }
    return c->run(cli, argc - k - 1, argv + k + 1);
}

int main(int argc, char **argv)
{
    hc__cli cli;
    memset(&cli, 0, sizeof cli);
    if (curl_global_init(CURL_GLOBAL_DEFAULT) != CURLE_OK) {
        fputs("hertzchain: cannot initialise libcurl\n", stderr);
        return HC__EXIT_SERVER;
    }
    int rc = run(&cli, argc, argv);
    if (fflush(stdout) != 0 && rc == 0)
        rc = hc__failf(&cli, HC__EXIT_SERVER, "writing the output failed");
    if (rc)
        hc__failure_print(&cli.fail, stderr);
    hc__http_free(cli.http);
    free(cli.server);
    free(cli.token);
    curl_global_cleanup();
    return rc;
}
