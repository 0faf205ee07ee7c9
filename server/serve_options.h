/* hertzchain — the options of `hertzchaind serve` in one table.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * One row per option: its name (the flag is --NAME, the config-file key is
 * NAME), its argument, its default, its help text and the parser that
 * checks a value and stores it in hc__serve_args.  Everything that lists
 * the options is generated from the rows: `serve --help`, the keys
 * `--config FILE` accepts, and the OPTIONS of hertzchaind(8).  So a new
 * option is one row (and its field); it cannot be missing from one of them.
 *
 * Precedence: the table's defaults, then the config file, then the flags
 * (a flag overrides the file's key).  An unparsable default is a bug the
 * test suite catches (every --help runs the defaults through the parsers).
 */
#ifndef HC_SERVE_OPTIONS_H
#define HC_SERVE_OPTIONS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* A repeatable option's values, in the order given. */
#define HC__SERVE_LIST_MAX 64
typedef struct hc__serve_list {
    const char *items[HC__SERVE_LIST_MAX];
    size_t n;
} hc__serve_list;

/* What serve was asked to do.  Numbers are doubles as parsed; cmd_serve
 * converts them where it hands them on.  A 0 left in a number means "the
 * module's own default" (only for rows whose default is not a value, e.g.
 * --workers: one per core). */
typedef struct hc__serve_args {
    const char *listen;
    const char *db;
    const char *web;
    const char *config;          /* --config FILE (flag only) */
    double workers;              /* 0: the pool's default (online CPUs) */
    double max_queued;
    double max_job_size;
    double checkpoint_every_s;
    double max_job_storage_mb;
    double storage_quota_gb;
    double min_free_disk_mb;
    double max_connections;
    double max_per_address;
    double header_timeout_s;
    double body_timeout_s;
    bool example;                /* --example: the README's main job */
    bool init;                   /* --init: make a new database */
    bool metrics_public;         /* --metrics-public */
    bool help;                   /* -h, --help (flag only) */
    const char *tls_cert;        /* --tls-cert FILE (PEM) */
    const char *tls_key;         /* --tls-key FILE (PEM) */
    /* The executor (jobs.h hc_slurm_config; README "Scaling out"). */
    bool slurm;                  /* --executor slurm */
    const char *slurm_partition;
    const char *slurm_spool;
    double slurm_max_in_flight;  /* 0: the pool's default */
    double slurm_poll_s;         /* 0: the pool's default */
    bool slurm_account_per_user;
    hc__serve_list slurm_sbatch_args;
    char *config_text;           /* the config file's text: the strings
                                    above may point into it (owned) */
} hc__serve_args;

typedef struct hc__serve_option hc__serve_option;

/* Check text as a value of option o and store it at field (inside an
 * hc__serve_args); false with why set to the reason, without the option's
 * name ("'x' is not a number in (0, 1024]"). */
typedef bool (*hc__serve_parse_fn)(const hc__serve_option *o,
                                   const char *text, void *field, char *why,
                                   size_t why_len);

enum {
    HC__SERVE_FLAG = 1u,   /* given as --NAME on the command line */
    HC__SERVE_KEY = 2u,    /* given as NAME = VALUE in --config FILE */
    HC__SERVE_REPEAT = 4u, /* may be given more than once (an
                              hc__serve_list); flags replace the file's */
};

struct hc__serve_option {
    const char *name;     /* "listen": the flag --listen, the key listen */
    const char *arg;      /* its argument in help ("HOST:PORT"); NULL: a
                             switch (no argument; the key takes true/false) */
    const char *value;    /* the default, parsed like a given value before
                             the file and the flags; NULL: none */
    const char *shown;    /* the default as help words it when it is not a
                             value ("one per core"); NULL: value or none */
    const char *help;     /* one paragraph; help and the man page wrap it */
    size_t offset;        /* offsetof(hc__serve_args, its field) */
    hc__serve_parse_fn parse;
    double max;           /* the largest value the number parsers take */
    unsigned where;       /* HC__SERVE_FLAG | HC__SERVE_KEY */
};

/* The rows, in the order help lists them. */
extern const hc__serve_option hc__serve_options[];
extern const size_t hc__serve_n_options;

/* Notes after the options, in help and in the man page's DESCRIPTION of
 * serve: plain text, paragraphs separated by a blank line. */
extern const char hc__serve_notes[];

/* Fill a with the table's defaults; false (message on stderr) if one does
 * not parse. */
bool hc__serve_args_init(hc__serve_args *a);

/* Free what the args own (the config file's text). */
void hc__serve_args_finish(hc__serve_args *a);

/* Parse argv (argv[0] is "serve"): defaults, then --config FILE if given,
 * then the flags.  Returns -1 to go on, else the exit code (after --help,
 * or a usage error already printed on stderr). */
int hc__serve_parse(int argc, char **argv, hc__serve_args *a);

/* Parse the config file at path into a (its text is kept in a): `key =
 * value` lines, blank lines and lines starting with '#' ignored.  False
 * with the error on stderr naming the file, the line and the key. */
bool hc__serve_parse_config(const char *path, hc__serve_args *a);

/* `serve --help` on out. */
void hc__serve_help(FILE *out);

/* A config file with every key commented out at its default, each after
 * its help text as a comment (installed as sysconfdir/hertzchain/
 * serve.conf; `hertzchaind help --config`). */
void hc__serve_config_template(FILE *out);

/* The options as a man page's .TP list (roff) on out. */
void hc__serve_man_options(FILE *out);

#endif
