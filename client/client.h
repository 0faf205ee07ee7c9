/* hertzchain — the CLI client's shared declarations (internal to client/).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The client is a thin layer over the daemon's HTTP API (schema/api-v1.md):
 * it builds requests from arguments, maps replies to stable exit codes and
 * prints either machine output (--json) or human tables.  No physics here.
 *
 * Ownership: the hc__cli context lives on main's stack and owns the server
 * URL, the token and the HTTP handle; commands borrow it.
 */
#ifndef HC_CLIENT_H
#define HC_CLIENT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "common/exit_codes.h"

struct json_t;

/* Stable exit codes, documented in `hertzchain help`: the table both
 * binaries share (common/exit_codes.h). */
enum {
    HC__EXIT_OK = HC_EXIT_OK,         /* success */
    HC__EXIT_JOB = HC_EXIT_JOB_FAILED, /* a job failed or was cancelled */
    HC__EXIT_USAGE = HC_EXIT_USAGE,   /* bad arguments, bad spec, unknown id */
    HC__EXIT_SERVER = HC_EXIT_IO,     /* server or network error */
    HC__EXIT_AUTH = HC_EXIT_AUTH      /* missing, wrong or insufficient token */
};

#define HC__DEFAULT_SERVER "http://127.0.0.1:8080"

/* What went wrong, printed once by main on stderr. */
typedef struct hc__failure {
    int exit_code;          /* one of HC__EXIT_* */
    long http_status;       /* 0 when no HTTP reply was received */
    char code[48];          /* the server's error code, or "" */
    char field[256];        /* the server's JSON pointer, or "" */
    char message[1024];     /* one line for a human */
    char hint[256];         /* an optional second line */
} hc__failure;

typedef struct hc__http hc__http;

typedef struct hc__cli {
    char *server;           /* base URL without trailing '/', owned */
    char *token;            /* bearer token or NULL, owned */
    const char *token_source; /* "--token", "HERTZCHAIN_TOKEN", a path, or NULL */
    const char *server_arg; /* raw --server value (borrowed from argv) */
    const char *token_arg;  /* raw --token value (borrowed from argv) */
    const char *cacert_arg; /* raw --cacert value (borrowed from argv) */
    bool json;              /* --json: machine output on stdout */
    bool quiet;             /* -q: no progress bar */
    bool help;              /* --help seen */
    hc__http *http;         /* created on first use, owned */
    hc__failure fail;
} hc__cli;

/* ---- failures (failure.c) ---------------------------------------------- */

/* Record a usage error (exit 2) with a printf-style message; returns 2. */
int hc__usage(hc__cli *cli, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Record a failure with the given exit code; returns that code. */
int hc__failf(hc__cli *cli, int exit_code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Fill fail with exit_code and a printf-style message (no HTTP status, no
 * server code); returns exit_code.  The other two wrap it. */
int hc__failf_raw(hc__failure *fail, int exit_code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Print fail on f (main: stderr) as "hertzchain: message (field F; HTTP S code)" plus
 * the hint on its own line. */
void hc__failure_print(const hc__failure *fail, FILE *f);

/* ---- configuration (config.c) -------------------------------------- */

/* Resolve the server URL and token from the command line, the environment
 * and the token file, in that order.  Fills cli->server / cli->token.
 * Returns 0, or an exit code with cli->fail set. */
int hc__config_resolve(hc__cli *cli);

/* The token file's path ($XDG_CONFIG_HOME or ~/.config + /hertzchain/token),
 * newly allocated, or NULL when neither variable is usable. */
char *hc__config_token_path(void);
/* The token file the daemon at url wrote for its address
 * (.../hertzchain/tokens/HOST_PORT, port 80/443 when the URL gives none),
 * with as_host in place of the URL's host when not NULL; malloc'ed, NULL
 * when the URL has no usable host. */
char *hc__config_server_token_path(const char *url, const char *as_host);

/* The HTTP handle of cli, resolving configuration and creating it on first
 * use.  Returns NULL with cli->fail set on failure.  Borrowed. */
hc__http *hc__cli_http(hc__cli *cli);

/* ---- argument parsing (args.c) -------------------------------------- */

#define HC__MAX_OPTS 32

typedef struct hc__optspec {
    const char *name;       /* long name without "--" */
    char short_name;        /* single-letter alias or 0 */
    bool takes_value;
    bool repeatable;        /* otherwise a second occurrence is an error */
} hc__optspec;

typedef struct hc__args {
    const hc__optspec *specs;
    size_t nspecs;
    int count[HC__MAX_OPTS];
    const char **values[HC__MAX_OPTS]; /* count[i] values, owned array */
    char **pos;             /* positionals, owned array of borrowed strings */
    int npos;
} hc__args;

/* Parse argv[0..argc) (after the command name) against specs, also
 * accepting the global options (--server, --token, --json, -q, --help),
 * which are applied to cli.  Returns 0 or 2 with cli->fail set; on success
 * the caller frees with hc__args_free. */
int hc__args_parse(hc__cli *cli, const char *command, const hc__optspec *specs,
                   size_t nspecs, int argc, char **argv, hc__args *out);

/* Free what hc__args_parse allocated; accepts a zeroed struct. */
void hc__args_free(hc__args *a);

/* Index of option name in a's specs, or -1. */
int hc__args_index(const hc__args *a, const char *name);

/* Whether option name was given at least once. */
bool hc__args_has(const hc__args *a, const char *name);

/* Last value of option name, or NULL.  Borrowed from argv. */
const char *hc__args_get(const hc__args *a, const char *name);

/* Parse text as a finite double / a positive-or-zero long; on failure
 * record a usage error naming what and return 2. */
int hc__parse_double(hc__cli *cli, const char *what, const char *text,
                     double *out);
int hc__parse_long(hc__cli *cli, const char *what, const char *text,
                   long *out);

/* Parse a job id (a positive integer); usage error naming it otherwise. */
int hc__parse_job_id(hc__cli *cli, const char *text, long *out);

/* ---- jobs (cmd_wait.c, cmd_show.c) -------------------------------- */

/* GET /v1/jobs/{id} into *job (new reference).  Returns 0 or an exit code
 * with cli->fail set (a 404 names the id). */
int hc__job_get(hc__cli *cli, long id, struct json_t **job);

/* Whether a state string is final (succeeded, failed, cancelled). */
bool hc__job_state_final(const char *state);

/* The exit code a final job maps to: 0 succeeded, 1 failed or cancelled. */
int hc__job_exit_code(const struct json_t *job);

/* The job IDs that are cmd's positional arguments (at least one), every
 * one checked before any request is made: *ids gets a.npos entries
 * (malloc'ed) and *jobs a new, empty array for the replies; the caller
 * frees both, also on failure.  0, or the exit code of the usage error or
 * failure already recorded in cli. */
int hc__job_ids_parse(hc__cli *cli, const char *cmd, const hc__args *a,
                      long **ids, struct json_t **jobs);

/* The --json output of a command over several jobs: {"jobs": [job…]} on
 * stdout.  0, or HC__EXIT_SERVER with cli->fail set. */
int hc__print_jobs_json(hc__cli *cli, struct json_t *jobs);

/* Poll job id every ~200 ms until it reaches a final state, drawing the
 * progress bar on stderr when cli allows it.  *final receives the final job
 * object (new reference).  Returns 0 (whatever the job's outcome) or an
 * exit code with cli->fail set when the server could not be asked. */
int hc__job_wait(hc__cli *cli, long id, struct json_t **final);

/* GET /v1/jobs/{id}/results into *results (new reference). */
int hc__job_results(hc__cli *cli, long id, struct json_t **results);

/* Print a job for a human: identity, state, timings, error, progress; its
 * spec when with_spec; and results when not NULL. */
void hc__print_job(FILE *f, const struct json_t *job, bool with_spec,
                   const struct json_t *results);

/* Print the short form of a job's results: the run's figures (dt, steps,
 * energy errors, timings) and the names of the analysis sections. */
void hc__print_results_summary(FILE *f, long id, const struct json_t *results);
/* results.json in readable form; an ensemble's as replica 0's document
 * and then every scalar over the replicas (hc__print_ensemble). */
void hc__print_results_readable(FILE *f, const struct json_t *results,
                                int indent);
/* An ensemble job's aggregate as a table: figure, mean ± stderr, std, n
 * of K; nothing for a single run. */
void hc__print_ensemble(FILE *f, const struct json_t *results, int indent);

/* After a submission with --wait (cmd_submit.c; submit --scene too): print
 * the id line, wait for job id, print the final job and the results
 * summary (--json: {"job", "results"}).  0, 1 when the job failed or was
 * cancelled, or another exit code with cli->fail set. */
int hc__submit_wait_print(hc__cli *cli, long id);

/* ---- commands (cmd_*.c) --------------------------------------------- */

typedef int (*hc__command_fn)(hc__cli *cli, int argc, char **argv);

typedef struct hc__command {
    const char *name;
    const char *summary;    /* one line for `hertzchain help` */
    const char *usage;      /* full text for `hertzchain help CMD` */
    hc__command_fn run;
} hc__command;

/* The command table (main.c); NULL when name is unknown. */
const hc__command *hc__command_find(const char *name);

/* The whole command table and its length (main.c). */
const hc__command *hc__commands(size_t *count);

/* The global options' help text, after every command's (main.c). */
extern const char hc__global_help[];

/* `hertzchain completion bash|job-ids` (cmd_completion.c, linked into the
 * executable with main.c: it reads the command table). */
extern const char hc__usage_completion[];
int hc__cmd_completion(hc__cli *cli, int argc, char **argv);

/* Print the help of command c on stdout. */
void hc__command_help(const hc__command *c);

int hc__cmd_submit(hc__cli *cli, int argc, char **argv);
int hc__cmd_list(hc__cli *cli, int argc, char **argv);
int hc__cmd_show(hc__cli *cli, int argc, char **argv);
int hc__cmd_wait(hc__cli *cli, int argc, char **argv);
int hc__cmd_results(hc__cli *cli, int argc, char **argv);
int hc__cmd_series(hc__cli *cli, int argc, char **argv);
int hc__cmd_ke_density(hc__cli *cli, int argc, char **argv);
int hc__cmd_grain_velocities(hc__cli *cli, int argc, char **argv);
int hc__cmd_cancel(hc__cli *cli, int argc, char **argv);
int hc__cmd_delete(hc__cli *cli, int argc, char **argv);
int hc__cmd_me(hc__cli *cli, int argc, char **argv);
int hc__cmd_materials(hc__cli *cli, int argc, char **argv);
int hc__cmd_health(hc__cli *cli, int argc, char **argv);
int hc__cmd_user(hc__cli *cli, int argc, char **argv);
int hc__cmd_token(hc__cli *cli, int argc, char **argv);

extern const char hc__usage_submit[], hc__usage_list[], hc__usage_show[],
    hc__usage_wait[], hc__usage_results[], hc__usage_series[],
    hc__usage_ke_density[], hc__usage_grain_velocities[],
    hc__usage_cancel[], hc__usage_materials[], hc__usage_health[],
    hc__usage_user[], hc__usage_token[], hc__usage_delete[], hc__usage_me[];

#endif
