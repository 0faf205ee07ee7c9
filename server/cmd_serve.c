/* hertzchain — `hertzchaind serve`: the shared job server.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Start-up order: block SIGINT/SIGTERM (so that every thread created later
 * inherits the mask and main alone receives them through sigwait — no
 * signal handler, no global flag), take the single-daemon lock, open the
 * database (migrations), start the worker pool (which re-queues jobs a
 * crash left running), bind and start the HTTP server, and only then create
 * the first admin on an empty database.  Shutdown runs the same list backwards: stop accepting
 * requests, let the pool checkpoint running jobs, close, exit 0.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/clock.h"
#include "cmd_paths.h"
#include "commands.h"
#include "hc_config.h"
#include "http/http_server.h"
#include "jobs/jobs.h"
#include "serve_example.h"
#include "store/store.h"

typedef struct serve_args {
    const char *listen;
    const char *db;
    const char *web;
    int workers;                 /* 0: the pool's default (online CPUs) */
    int64_t max_queued;          /* 0: default */
    double max_job_size;         /* 0: default */
    double checkpoint_every_s;   /* 0: default */
    double max_job_storage_mb;   /* 0: default */
    double storage_quota_gb;     /* 0: default */
    double min_free_disk_mb;     /* 0: default */
    bool example;                /* --example: the README's main job */
    bool init;                   /* --init: make a new database */
    bool metrics_public;         /* --metrics-public */
    const char *tls_cert;        /* --tls-cert FILE (PEM) */
    const char *tls_key;         /* --tls-key FILE (PEM) */
    unsigned max_connections;    /* 0: HC_HTTP_MAX_CONNECTIONS */
    unsigned max_per_address;    /* 0: HC_HTTP_MAX_PER_ADDRESS */
    double header_timeout_s;     /* 0: HC_HTTP_HEADER_TIMEOUT_S */
    double body_timeout_s;       /* 0: HC_HTTP_BODY_TIMEOUT_S */
    /* The executor (jobs.h hc_slurm_config; README "Scaling out"). */
    bool slurm;                  /* --executor slurm */
    const char *slurm_partition;
    const char *slurm_spool;
    int slurm_max_in_flight;     /* 0: default */
    double slurm_poll_s;         /* 0: default */
    bool slurm_account_per_user;
    const char *slurm_sbatch_args[64];
    size_t n_slurm_sbatch_args;
} serve_args;

static void serve_usage(FILE *out)
{
    fprintf(out,
            "usage: hertzchaind serve [--listen HOST:PORT] [--db PATH] "
            "[--workers N] [--web DIR] [--example]\n"
            "                         [--max-queued N] [--max-job-size "
            "GRAIN_STEPS] [--checkpoint-every S]\n"
            "                         [--max-job-storage-mb MB] "
            "[--storage-quota-gb GB] [--min-free-disk-mb MB]\n"
            "                         [--max-connections N] "
            "[--max-connections-per-address N]\n"
            "                         [--header-timeout S] [--body-timeout "
            "S]\n"
            "                         [--tls-cert FILE --tls-key FILE] "
            "[--metrics-public] [--init]\n"
            "\n"
            "  --listen HOST:PORT   numeric address to listen on (default "
            "127.0.0.1:8080;\n"
            "                       port 0 picks a free one); the URL is "
            "printed as\n"
            "                       \"listening on http://HOST:PORT\"\n"
            "  --db PATH            the SQLite database (default "
            "$XDG_DATA_HOME/hertzchain/hertzchain.db,\n"
            "                       else "
            "~/.local/share/hertzchain/hertzchain.db)\n"
            "  --workers N          simulation threads (default: one per "
            "core)\n"
            "  --web DIR            static files served at / (default: the "
            "source or installed web/)\n"
            "  --max-queued N       queued jobs per user (default 1000; "
            "more answer 429)\n"
            "  --max-job-size X     grains x steps per job (default 1e11; "
            "more answer 413)\n"
            "  --checkpoint-every S wall seconds between checkpoints of a "
            "running job (default 5)\n"
            "  --max-job-storage-mb MB  predicted storage per job (default "
            "512; more answer 413)\n"
            "  --storage-quota-gb GB    storage per user unless set with "
            "`user quota` (default 10)\n"
            "  --min-free-disk-mb MB    free disk kept beside the database "
            "(default 1024)\n"
            "                       (MB = 2^20 bytes, GB = 2^30)\n"
            "  --max-connections N  open connections at once (default 2048, "
            "capped by the\n"
            "                       descriptor limit); more get 503 at once\n"
            "  --max-connections-per-address N\n"
            "                       of them from one client address "
            "(default 128); more\n"
            "                       are closed at once\n"
            "  --header-timeout S   a request's headers must be complete S "
            "seconds after\n"
            "                       the connection opened or its previous "
            "reply (default 10)\n"
            "  --body-timeout S     and its body S seconds after the headers "
            "(default 60)\n"
            "  --init               make a new database at --db (missing or "
            "0 bytes; never\n"
            "                       over an existing one); without it a "
            "missing --db is an\n"
            "                       error, while the default path is created "
            "on first use\n"
            "  --tls-cert FILE      serve HTTPS with this PEM certificate "
            "(chain) ...\n"
            "  --tls-key FILE       ... and its PEM private key (both or "
            "neither)\n"
            "  --metrics-public     serve /metrics without a token (default: "
            "an admin's token)\n"
            "  --executor local|slurm  where jobs run: this machine's "
            "workers (default) or\n"
            "                       one Slurm batch job each (README "
            "\"Scaling out\"):\n"
            "  --slurm-spool DIR    directory the compute nodes share "
            "(specs, outputs)\n"
            "  --slurm-partition P  sbatch --partition (default: the "
            "cluster's)\n"
            "  --slurm-max-in-flight K  jobs handed to Slurm at once "
            "(default 256)\n"
            "  --slurm-poll-s S     least seconds between squeue calls "
            "(default 5)\n"
            "  --slurm-sbatch-arg ARG  one more sbatch argument "
            "(repeatable)\n"
            "  --slurm-account-per-user  sbatch --account=<hertzchain "
            "user>\n"
            "  --example            on a database without jobs, run the "
            "paper's steel-grain/\n"
            "                       rubber-wall chain and print where to "
            "see it\n"
            "\n"
            "On a new database an admin user is created; its token is "
            "printed once and\n"
            "written, mode 0600, to $XDG_CONFIG_HOME/hertzchain/tokens/"
            "HOST_PORT (else under\n"
            "~/.config) and to .../hertzchain/token when that does not exist "
            "yet; an existing\n"
            "token file is never overwritten.  A 0-byte or non-SQLite file "
            "is refused, and a\n"
            "database failing PRAGMA quick_check (bounded to 5 s) too "
            "(hertzchaind check\n"
            "--db PATH runs the full integrity_check).  Files are created "
            "0600, folders 0700.\n"
            "SIGTERM or SIGINT: stop accepting, checkpoint running jobs, "
            "exit 0; the next\n"
            "start resumes them.\n");
}

/* The value of option name at argv[*i] ("--name VALUE" or "--name=VALUE");
 * NULL when argv[*i] is not that option.  *missing is set when the option
 * is there but its value is not. */
static const char *option_value(int argc, char **argv, int *i,
                                const char *name, bool *missing)
{
    size_t n = strlen(name);
    const char *a = argv[*i];
    if (strncmp(a, name, n) != 0)
        return NULL;
    if (a[n] == '=')
        return a + n + 1;
    if (a[n] != '\0')
        return NULL;
    if (*i + 1 >= argc) {
        *missing = true;
        return NULL;
    }
    return argv[++*i];
}

/* Parse a positive number of a flag; false with a message. */
static bool parse_positive(const char *flag, const char *v, double max,
                           double *out)
{
    char *end = NULL;
    errno = 0;
    double x = strtod(v, &end);
    if (v[0] == '\0' || *end != '\0' || errno == ERANGE || !(x > 0) ||
        x > max) {
        fprintf(stderr, "hertzchaind serve: %s: '%s' is not a number in "
                        "(0, %g]\n",
                flag, v, max);
        return false;
    }
    *out = x;
    return true;
}

/* Parse the arguments of serve; returns -1 to go on, else an exit code. */
static int parse_args(int argc, char **argv, serve_args *a)
{
    for (int i = 1; i < argc; i++) {
        bool missing = false;
        const char *v;
        double x;
        if (strcmp(argv[i], "--example") == 0) {
            a->example = true;
        } else if (strcmp(argv[i], "--init") == 0) {
            a->init = true;
        } else if (strcmp(argv[i], "--metrics-public") == 0) {
            a->metrics_public = true;
        } else if ((v = option_value(argc, argv, &i, "--tls-cert",
                                     &missing))) {
            a->tls_cert = v;
        } else if ((v = option_value(argc, argv, &i, "--tls-key",
                                     &missing))) {
            a->tls_key = v;
        } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            serve_usage(stdout);
            return HC_EXIT_OK;
        } else if ((v = option_value(argc, argv, &i, "--listen", &missing))) {
            a->listen = v;
        } else if ((v = option_value(argc, argv, &i, "--db", &missing))) {
            a->db = v;
        } else if ((v = option_value(argc, argv, &i, "--web", &missing))) {
            a->web = v;
        } else if ((v = option_value(argc, argv, &i, "--workers",
                                     &missing))) {
            if (!parse_positive("--workers", v, 1024, &x))
                return HC_EXIT_USAGE;
            if (x != (int)x) {
                fprintf(stderr, "hertzchaind serve: --workers: '%s' is not "
                                "a whole number\n",
                        v);
                return HC_EXIT_USAGE;
            }
            a->workers = (int)x;
        } else if ((v = option_value(argc, argv, &i, "--max-queued",
                                     &missing))) {
            if (!parse_positive("--max-queued", v, 1e9, &x))
                return HC_EXIT_USAGE;
            a->max_queued = (int64_t)x;
        } else if ((v = option_value(argc, argv, &i, "--max-job-size",
                                     &missing))) {
            if (!parse_positive("--max-job-size", v, 1e18, &x))
                return HC_EXIT_USAGE;
            a->max_job_size = x;
        } else if ((v = option_value(argc, argv, &i, "--max-job-storage-mb",
                                     &missing))) {
            if (!parse_positive("--max-job-storage-mb", v, 1e12, &x))
                return HC_EXIT_USAGE;
            a->max_job_storage_mb = x;
        } else if ((v = option_value(argc, argv, &i, "--storage-quota-gb",
                                     &missing))) {
            if (!parse_positive("--storage-quota-gb", v, 1e9, &x))
                return HC_EXIT_USAGE;
            a->storage_quota_gb = x;
        } else if ((v = option_value(argc, argv, &i, "--min-free-disk-mb",
                                     &missing))) {
            if (!parse_positive("--min-free-disk-mb", v, 1e12, &x))
                return HC_EXIT_USAGE;
            a->min_free_disk_mb = x;
        } else if ((v = option_value(argc, argv, &i, "--checkpoint-every",
                                     &missing))) {
            if (!parse_positive("--checkpoint-every", v, 3600, &x))
                return HC_EXIT_USAGE;
            a->checkpoint_every_s = x;
        } else if ((v = option_value(argc, argv, &i, "--max-connections",
                                     &missing))) {
            if (!parse_positive("--max-connections", v, 1e6, &x))
                return HC_EXIT_USAGE;
            a->max_connections = (unsigned)x;
        } else if ((v = option_value(argc, argv, &i,
                                     "--max-connections-per-address",
                                     &missing))) {
            if (!parse_positive("--max-connections-per-address", v, 1e6, &x))
                return HC_EXIT_USAGE;
            a->max_per_address = (unsigned)x;
        } else if ((v = option_value(argc, argv, &i, "--header-timeout",
                                     &missing))) {
            if (!parse_positive("--header-timeout", v, 3600, &x))
                return HC_EXIT_USAGE;
            a->header_timeout_s = x;
        } else if ((v = option_value(argc, argv, &i, "--body-timeout",
                                     &missing))) {
            if (!parse_positive("--body-timeout", v, 3600, &x))
                return HC_EXIT_USAGE;
            a->body_timeout_s = x;
        } else if ((v = option_value(argc, argv, &i, "--executor",
                                     &missing))) {
            if (strcmp(v, "local") != 0 && strcmp(v, "slurm") != 0) {
                fprintf(stderr, "hertzchaind serve: --executor: '%s' is not "
                                "local or slurm\n", v);
                return HC_EXIT_USAGE;
            }
            a->slurm = strcmp(v, "slurm") == 0;
        } else if ((v = option_value(argc, argv, &i, "--slurm-partition",
                                     &missing))) {
            a->slurm_partition = v;
        } else if ((v = option_value(argc, argv, &i, "--slurm-spool",
                                     &missing))) {
            a->slurm_spool = v;
        } else if ((v = option_value(argc, argv, &i, "--slurm-max-in-flight",
                                     &missing))) {
            if (!parse_positive("--slurm-max-in-flight", v, 100000, &x))
                return HC_EXIT_USAGE;
            a->slurm_max_in_flight = (int)x;
        } else if ((v = option_value(argc, argv, &i, "--slurm-poll-s",
                                     &missing))) {
            if (!parse_positive("--slurm-poll-s", v, 3600, &x) || x < 0.1) {
                fprintf(stderr, "hertzchaind serve: --slurm-poll-s: at "
                                "least 0.1\n");
                return HC_EXIT_USAGE;
            }
            a->slurm_poll_s = x;
        } else if ((v = option_value(argc, argv, &i, "--slurm-sbatch-arg",
                                     &missing))) {
            if (a->n_slurm_sbatch_args == 64) {
                fprintf(stderr, "hertzchaind serve: --slurm-sbatch-arg: at "
                                "most 64\n");
                return HC_EXIT_USAGE;
            }
            a->slurm_sbatch_args[a->n_slurm_sbatch_args++] = v;
        } else if (strcmp(argv[i], "--slurm-account-per-user") == 0) {
            a->slurm_account_per_user = true;
        } else if (missing) {
            fprintf(stderr, "hertzchaind serve: %s needs a value\n",
                    argv[i]);
            return HC_EXIT_USAGE;
        } else {
            fprintf(stderr, "hertzchaind serve: unknown argument '%s' (see "
                            "hertzchaind serve --help)\n",
                    argv[i]);
            return HC_EXIT_USAGE;
        }
    }
    return -1;
}

/* Raise the soft descriptor limit to the hard one (each connection is a
 * descriptor) and return the connection cap that fits in it: the asked
 * one, or fewer (with a warning) when even the hard limit is too low. */
static unsigned fit_connections(unsigned asked)
{
    /* Descriptors besides connections: SQLite files (3 per connection,
     * pool and workers), the listening socket, epoll, logs. */
    const rlim_t reserve = 256;
    struct rlimit rl;
    if (getrlimit(RLIMIT_NOFILE, &rl) != 0)
        return asked;
    if (rl.rlim_cur < rl.rlim_max) {
        rl.rlim_cur = rl.rlim_max;
        if (setrlimit(RLIMIT_NOFILE, &rl) != 0)
            getrlimit(RLIMIT_NOFILE, &rl);
    }
    if (rl.rlim_cur == RLIM_INFINITY || rl.rlim_cur >= (rlim_t)asked + reserve)
        return asked;
    unsigned fit = rl.rlim_cur > reserve + 16 ? (unsigned)(rl.rlim_cur - reserve)
                                               : 16;
    fprintf(stderr, "hertzchaind serve: warning: the descriptor limit is %lu "
                    "(ulimit -n); serving at most %u connections instead of "
                    "%u\n",
            (unsigned long)rl.rlim_cur, fit, asked);
    return fit;
}

/* The bounded start-up check: PRAGMA quick_check for at most this long
 * (about 1 GiB of database on this machine; a larger one is checked in
 * part and the full check left to `hertzchaind check`). */
#define HC_START_CHECK_S 5.0

/* Refuse a damaged database before anything writes to it. */
static bool check_at_start(const char *db_path)
{
    hc_error err;
    hc_error_clear(&err);
    bool finished = false;
    double t0 = hc__now_monotonic();
    if (hc_store_check_integrity(db_path, HC_START_CHECK_S, &finished,
                                 &err) != HC_OK) {
        fprintf(stderr, "hertzchaind serve: %s\n", err.message);
        return false;
    }
    if (!finished)
        fprintf(stderr, "hertzchaind serve: warning: PRAGMA quick_check of "
                        "%s did not finish in %.0f s and was stopped; run "
                        "hertzchaind check --db %s (daemon stopped) for the "
                        "full check\n",
                db_path, HC_START_CHECK_S, db_path);
    else if (hc__now_monotonic() - t0 > 1.0)
        fprintf(stderr, "hertzchaind serve: quick_check of %s: ok (%.1f s)\n",
                db_path, hc__now_monotonic() - t0);
    return true;
}

/* A database made before files were created 0600 may be readable by
 * others: say so and take the group's and others' bits away (its -wal and
 * -shm, made by SQLite with the database's mode, follow). */
static void tighten_mode(const char *db_path)
{
    struct stat st;
    if (stat(db_path, &st) == 0 && (st.st_mode & 077) &&
        chmod(db_path, st.st_mode & 0700) == 0)
        fprintf(stderr, "hertzchaind serve: %s was mode %04o; now %04o "
                        "(readable by this account only)\n",
                db_path, (unsigned)(st.st_mode & 07777),
                (unsigned)(st.st_mode & 0700));
    char side[4200];
    static const char *const ext[] = {"-wal", "-shm"};
    for (int i = 0; i < 2; i++) {
        snprintf(side, sizeof side, "%s%s", db_path, ext[i]);
        if (stat(side, &st) == 0 && (st.st_mode & 077))
            chmod(side, st.st_mode & 0700);
    }
}

/* The whole of a small file (a PEM key or certificate) as a string, or
 * NULL with a message naming the flag. */
static char *read_pem(const char *flag, const char *path)
{
    FILE *f = fopen(path, "re");
    if (!f) {
        fprintf(stderr, "hertzchaind serve: %s %s: %s\n", flag, path,
                strerror(errno));
        return NULL;
    }
    const size_t max = (size_t)1 << 20;
    char *buf = malloc(max + 1);
    size_t n = buf ? fread(buf, 1, max + 1, f) : 0;
    fclose(f);
    if (!buf || n == 0 || n > max || !strstr(buf, "-----BEGIN ")) {
        fprintf(stderr, "hertzchaind serve: %s %s: %s\n", flag, path,
                !buf ? "out of memory"
                : n > max ? "larger than 1 MiB: not a PEM file"
                          : "not a PEM file (no -----BEGIN line)");
        free(buf);
        return NULL;
    }
    buf[n] = '\0';
    return buf;
}

/* Whether a --listen address is on the loopback interface. */
static bool is_loopback(const char *listen)
{
    return strncmp(listen, "127.", 4) == 0 || strncmp(listen, "[::1]", 5) == 0;
}

/* Whether path is a folder. */
static bool is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* First start: create the admin user, print its token once and write it to
 * the token file.  False on a database error. */
static bool bootstrap_admin(hc_store *db, const char *url)
{
    char token[HC_TOKEN_HEX_LEN + 1];
    bool created = false;
    hc_user admin;
    hc_error err;
    hc_error_clear(&err);
    if (hc_store_bootstrap(db, "admin", &created, token, &admin, &err) !=
        HC_OK) {
        fprintf(stderr, "hertzchaind serve: cannot create the first user: "
                        "%s\n",
                err.message);
        return false;
    }
    if (!created)
        return true;
    printf("created user \"admin\" (administrator) on this new database\n"
           "admin token: %s\n",
           token);
    /* One file for this server's address, where the client looks first
     * for the URL it talks to, and the single file of earlier versions
     * when there is none yet (the first server of this account).  Neither
     * is ever overwritten: another server's token stays valid. */
    char path[4096];
    bool written = false;
    if (hc__server_token_file_path(url, path, sizeof path)) {
        int w = hc__write_token_file(path, token);
        if (w > 0) {
            printf("token written to %s (mode 0600)\n", path);
            written = true;
        } else if (w == 0) {
            printf("%s exists (another database served here before?) and is "
                   "left as it is: use the token above for this server\n",
                   path);
        }
    }
    if (hc__token_file_path(path, sizeof path) &&
        hc__write_token_file(path, token) > 0) {
        printf("token written to %s (mode 0600)\n", path);
        written = true;
    }
    if (!written)
        printf("the token was NOT written to a file: keep the line above\n");
    memset(token, 0, sizeof token);
    fflush(stdout);
    return true;
}

/* Remove the database this start created and could not use (the lock is
 * still held, so no other daemon has it): the file and SQLite's companions.
 * Leaves nothing behind for a retry to mistake for a used database. */
static void remove_new_database(const char *db_path)
{
    static const char *const suffix[] = {"", "-wal", "-shm", "-journal"};
    for (size_t i = 0; i < sizeof suffix / sizeof *suffix; i++) {
        char p[4200];
        snprintf(p, sizeof p, "%s%s", db_path, suffix[i]);
        unlink(p);
    }
}

int hc_cmd_serve(int argc, char **argv)
{
    serve_args a = {.listen = "127.0.0.1:8080"};
    int rc = parse_args(argc, argv, &a);
    if (rc >= 0)
        return rc;

    if (!a.tls_cert != !a.tls_key) {
        fprintf(stderr, "hertzchaind serve: --tls-cert and --tls-key go "
                        "together\n");
        return HC_EXIT_USAGE;
    }
    /* Every file and folder this daemon creates (the database, its -wal
     * and -shm, token files) is for this account only. */
    umask(077);
    char db_path[4096];
    if (a.db) {
        snprintf(db_path, sizeof db_path, "%s", a.db);
    } else if (!hc__default_db_path(db_path, sizeof db_path)) {
        return HC_EXIT_USAGE;
    }
    /* A missing database is made only on request (--init) or at the
     * default path, where the README's first command starts: a typo in
     * --db must not quietly make a new database with a new admin. */
    bool is_new = false;
    /* Whether the file was there before this start: a start that fails
     * (a busy port) removes only what it created itself. */
    bool existed = access(db_path, F_OK) == 0;
    hc_error err;
    hc_error_clear(&err);
    if (hc_store_check_file(db_path,
                            a.init ? HC_STORE_FILE_INIT
                                   : a.db ? HC_STORE_FILE_EXISTING
                                          : HC_STORE_FILE_OR_NEW,
                            &is_new, &err) != HC_OK) {
        fprintf(stderr, "hertzchaind serve: %s\n", err.message);
        return err.code == HC_EINVAL ? HC_EXIT_USAGE : HC_EXIT_IO;
    }
    if (is_new && !hc__make_parent_dirs(db_path))
        return HC_EXIT_IO;
    const char *web = a.web;
    if (!web)
        web = is_dir(HC_SOURCE_WEB_DIR) ? HC_SOURCE_WEB_DIR
                                        : HC_INSTALL_WEB_DIR;
    if (!is_dir(web))
        fprintf(stderr, "hertzchaind serve: warning: web folder %s does not "
                        "exist; serving the API only\n",
                web);

    /* Every thread created from here on inherits this mask. */
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, NULL);
    signal(SIGPIPE, SIG_IGN);

    int exit_code = HC_EXIT_IO;
    hc_store_lock *lock = hc_store_lock_new(db_path, &err);
    if (!lock) {
        fprintf(stderr, "hertzchaind serve: %s\n", err.message);
        goto fail;
    }
    if (!is_new && !check_at_start(db_path))
        goto fail_lock;
    tighten_mode(db_path);
    hc_store *db = hc_store_open(db_path, &err);
    if (!db) {
        fprintf(stderr, "hertzchaind serve: %s: %s\n", db_path, err.message);
        goto fail_lock;
    }
    hc_pool_config pc;
    hc_pool_config_init(&pc);
    pc.db_path = db_path;
    if (a.workers)
        pc.workers = a.workers;
    if (a.max_queued)
        pc.max_queued_per_user = a.max_queued;
    if (a.max_job_size > 0)
        pc.max_job_size = a.max_job_size;
    if (a.checkpoint_every_s > 0)
        pc.checkpoint_every_s = a.checkpoint_every_s;
    if (a.max_job_storage_mb > 0)
        pc.max_job_storage_bytes = a.max_job_storage_mb * 1048576.0;
    if (a.storage_quota_gb > 0)
        pc.storage_quota_bytes = a.storage_quota_gb * 1073741824.0;
    if (a.min_free_disk_mb > 0)
        pc.min_free_disk_bytes = a.min_free_disk_mb * 1048576.0;
    if (a.slurm) {
        pc.executor = HC_EXECUTOR_SLURM;
        pc.slurm.spool_dir = a.slurm_spool;
        pc.slurm.partition = a.slurm_partition;
        if (a.slurm_max_in_flight > 0)
            pc.slurm.max_in_flight = a.slurm_max_in_flight;
        if (a.slurm_poll_s > 0)
            pc.slurm.poll_s = a.slurm_poll_s;
        pc.slurm.sbatch_args = a.slurm_sbatch_args;
        pc.slurm.n_sbatch_args = a.n_slurm_sbatch_args;
        pc.slurm.account_per_user = a.slurm_account_per_user;
        pc.slurm.run_checkpoint_s = pc.checkpoint_every_s;
    } else if (a.slurm_spool || a.slurm_partition || a.slurm_max_in_flight ||
               a.slurm_poll_s > 0 || a.n_slurm_sbatch_args ||
               a.slurm_account_per_user) {
        fprintf(stderr, "hertzchaind serve: the --slurm-* options need "
                        "--executor slurm\n");
        exit_code = HC_EXIT_USAGE;
        goto fail_db;
    }
    /* Freed pages returned to the file system: an older database switches
     * to incremental auto-vacuum once, before the workers open it. */
    bool vacuumed = false;
    if (hc_store_vacuum_setup(db, &vacuumed, &err) != HC_OK) {
        fprintf(stderr, "hertzchaind serve: %s: %s\n", db_path, err.message);
        goto fail_db;
    }
    if (vacuumed)
        printf("hertzchaind: %s switched to incremental auto-vacuum (one "
               "VACUUM)\n", db_path);
    hc_pool *pool = hc_pool_new(&pc, &err);
    if (!pool) {
        fprintf(stderr, "hertzchaind serve: cannot start the workers: %s\n",
                err.message);
        goto fail_db;
    }
    if (hc_pool_slurm_prefix(pool))
        printf("hertzchaind: Slurm executor: jobs named %s<id>, files in "
               "%s\n", hc_pool_slurm_prefix(pool), hc_pool_slurm_root(pool));

    char *cert_pem = NULL, *key_pem = NULL;
    if (a.tls_cert && (!(cert_pem = read_pem("--tls-cert", a.tls_cert)) ||
                       !(key_pem = read_pem("--tls-key", a.tls_key)))) {
        exit_code = HC_EXIT_USAGE;
        goto fail_pool;
    }
    hc_http_config hc = {
        .listen = a.listen,
        .db_path = db_path,
        .web_dir = is_dir(web) ? web : NULL,
        .pool = pool,
        .max_connections = fit_connections(
            a.max_connections ? a.max_connections : HC_HTTP_MAX_CONNECTIONS),
        .max_per_address = a.max_per_address,
        .header_timeout_s = a.header_timeout_s,
        .body_timeout_s = a.body_timeout_s,
        .tls_cert_pem = cert_pem,
        .tls_key_pem = key_pem,
        .metrics_public = a.metrics_public,
    };
    hc_http_server *srv = hc_http_server_new(&hc, &err);
    if (key_pem)
        memset(key_pem, 0, strlen(key_pem));   /* MHD has its own copy */
    free(key_pem);
    free(cert_pem);
    if (!srv) {
        /* Name the flag whose address could not be used ("--listen
         * 127.0.0.1:8080: ... Address already in use"). */
        bool listen_err = strcmp(err.field, "--listen") == 0;
        fprintf(stderr, "hertzchaind serve: %s%s%s\n",
                listen_err ? "--listen: " : "", err.message,
                listen_err ? " (another server there? give a free "
                             "--listen HOST:PORT)"
                           : "");
        exit_code = err.code == HC_EINVAL ? HC_EXIT_USAGE : HC_EXIT_IO;
        goto fail_pool;
    }
    /* Only now, with the address bound, may a first start create the admin
     * (a daemon that cannot listen leaves an empty database empty). */
    if (!bootstrap_admin(db, hc_http_server_url(srv)))
        goto fail_srv;
    hc_pool_stats st;
    hc_pool_stats_get(pool, &st);
    printf("hertzchaind %s: database %s, %d worker%s, web %s\n", HC_VERSION,
           db_path, st.workers, st.workers == 1 ? "" : "s",
           hc.web_dir ? hc.web_dir : "(none)");
    if (!is_loopback(a.listen) && !a.tls_cert)
        fprintf(stderr,
                "hertzchaind serve: WARNING: listening on %s beyond loopback "
                "without TLS: tokens, specs and results cross the network in "
                "clear text, and anyone on the path can read them and take "
                "over accounts with a token they saw. Serve HTTPS "
                "(--tls-cert/--tls-key) or put a TLS reverse proxy in front "
                "and listen on 127.0.0.1 (README, \"TLS\").\n",
                a.listen);
    printf("listening on %s\n", hc_http_server_url(srv));
    fflush(stdout);
    if (a.example)
        hc__serve_example(pool, db, hc_http_server_url(srv));

    int sig = 0;
    while (sigwait(&stop_signals, &sig) != 0)
        ;
    fprintf(stderr, "hertzchaind: %s received: stopping (running jobs are "
                    "checkpointed and resume at the next start)\n",
            sig == SIGINT ? "SIGINT" : "SIGTERM");
    exit_code = HC_EXIT_OK;

fail_srv:
    hc_http_server_free(srv);
fail_pool:
    hc_pool_free(pool);
fail_db:
    hc_store_close(db);
    if (exit_code != HC_EXIT_OK && !existed)
        remove_new_database(db_path);
fail_lock:
    hc_store_lock_free(lock);
fail:
    return exit_code;
}
