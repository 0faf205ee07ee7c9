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
#include "serve_options.h"
#include "store/store.h"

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

/* The state directory systemd made for this service ($STATE_DIRECTORY:
 * StateDirectory= in hertzchaind.service; the first of a colon-separated
 * list) into buf, or false when not run that way. */
static bool state_directory(char *buf, size_t len)
{
    const char *s = getenv("STATE_DIRECTORY");
    if (!s || s[0] != '/')
        return false;
    size_t n = strcspn(s, ":");
    if (n + 1 > len)
        return false;
    memcpy(buf, s, n);
    buf[n] = '\0';
    return true;
}

/* Write the token to path (never over a file); true when written, with
 * the line that names the file. */
static bool token_to(const char *path, const char *token)
{
    int w = hc__write_token_file(path, token);
    if (w > 0)
        printf("token written to %s (mode 0600)\n", path);
    else if (w == 0)
        printf("%s exists (another database served here before?) and is "
               "left as it is\n",
               path);
    return w > 0;
}

/* Whether this process is the installed daemon (its executable is the
 * file at HC_INSTALL_DAEMON_PATH: same device and inode, whatever links
 * lead there): it then serves the installed web files, which belong to
 * its version, even where the source tree it was built from still exists;
 * a binary run from the build tree serves the source tree's web/ (edited
 * files show at once).  Without /proc the answer is "installed", the safe
 * side. */
static bool running_installed(void)
{
    struct stat self, inst;
    if (stat("/proc/self/exe", &self) != 0)
        return true;
    return stat(HC_INSTALL_DAEMON_PATH, &inst) == 0 &&
           self.st_dev == inst.st_dev && self.st_ino == inst.st_ino;
}

/* First start: create the admin user and hand its token over once.  On a
 * terminal it is printed; otherwise (a service's journal, a log file) it
 * is only written, mode 0600, and the file named.  Under systemd
 * (state_dir) the one file is STATE_DIRECTORY/admin-token: the service's
 * dynamic user has no home for the client's files.  Otherwise the client's
 * files (tokens/HOST_PORT, token), and when neither could be written and
 * nothing was printed, DB.admin-token beside the database, so that the
 * token is never lost.  False on a database error. */
static bool bootstrap_admin(hc_store *db, const char *url,
                            const char *db_path, const char *state_dir)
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
    bool tty = isatty(STDOUT_FILENO) == 1;
    printf("created user \"admin\" (administrator) on this new database\n");
    if (tty)
        printf("admin token: %s\n", token);
    char path[4200];
    bool written = false;
    if (state_dir) {
        snprintf(path, sizeof path, "%s/admin-token", state_dir);
        written = token_to(path, token);
    } else {
        /* One file for this server's address, where the client looks
         * first for the URL it talks to, and the single file of earlier
         * versions when there is none yet (the first server of this
         * account).  Neither is ever overwritten: another server's token
         * stays valid. */
        if (hc__server_token_file_path(url, path, sizeof path))
            written = token_to(path, token);
        if (hc__token_file_path(path, sizeof path) &&
            hc__write_token_file(path, token) > 0) {
            printf("token written to %s (mode 0600)\n", path);
            written = true;
        }
    }
    if (!written && !tty) {
        snprintf(path, sizeof path, "%s.admin-token", db_path);
        written = token_to(path, token);
    }
    if (!written)
        printf(tty ? "the token was NOT written to a file: keep the line "
                     "above\n"
                   : "the token was NOT written to a file: make another "
                     "with hertzchaind token new admin --db DB\n");
    else if (!tty)
        printf("the token is not printed (stdout is not a terminal): read "
               "it from the file above\n");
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

/* Serve with the parsed options until SIGTERM or SIGINT; the exit code. */
static int serve(const hc__serve_args *a)
{
    if (!a->tls_cert != !a->tls_key) {
        fprintf(stderr, "hertzchaind serve: --tls-cert and --tls-key go "
                        "together\n");
        return HC_EXIT_USAGE;
    }
    /* Every file and folder this daemon creates (the database, its -wal
     * and -shm, token files) is for this account only. */
    umask(077);
    char db_path[4096], state_buf[4000];
    const char *state_dir =
        state_directory(state_buf, sizeof state_buf) ? state_buf : NULL;
    if (a->db) {
        snprintf(db_path, sizeof db_path, "%s", a->db);
    } else if (state_dir) {
        /* A service: its database lives in the state directory systemd
         * made for it (created on first use, like the default path). */
        int k = snprintf(db_path, sizeof db_path, "%s/hertzchain.db",
                         state_dir);
        if (k < 0 || (size_t)k >= sizeof db_path) {
            fprintf(stderr, "hertzchaind serve: $STATE_DIRECTORY is too "
                            "long\n");
            return HC_EXIT_USAGE;
        }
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
                            a->init ? HC_STORE_FILE_INIT
                                   : a->db ? HC_STORE_FILE_EXISTING
                                          : HC_STORE_FILE_OR_NEW,
                            &is_new, &err) != HC_OK) {
        fprintf(stderr, "hertzchaind serve: %s\n", err.message);
        return err.code == HC_EINVAL ? HC_EXIT_USAGE : HC_EXIT_IO;
    }
    if (is_new && !hc__make_parent_dirs(db_path))
        return HC_EXIT_IO;
    const char *web = a->web;
    if (!web)
        web = !running_installed() && is_dir(HC_SOURCE_WEB_DIR)
                  ? HC_SOURCE_WEB_DIR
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
    if (a->workers > 0)
        pc.workers = (int)a->workers;
    if (a->max_queued > 0)
        pc.max_queued_per_user = (int64_t)a->max_queued;
    if (a->max_job_size > 0)
        pc.max_job_size = a->max_job_size;
    if (a->checkpoint_every_s > 0)
        pc.checkpoint_every_s = a->checkpoint_every_s;
    if (a->max_job_storage_mb > 0)
        pc.max_job_storage_bytes = a->max_job_storage_mb * 1048576.0;
    if (a->storage_quota_gb > 0)
        pc.storage_quota_bytes = a->storage_quota_gb * 1073741824.0;
    if (a->min_free_disk_mb > 0)
        pc.min_free_disk_bytes = a->min_free_disk_mb * 1048576.0;
    if (a->slurm) {
        pc.executor = HC_EXECUTOR_SLURM;
        pc.slurm.spool_dir = a->slurm_spool;
        pc.slurm.partition = a->slurm_partition;
        if (a->slurm_max_in_flight > 0)
            pc.slurm.max_in_flight = (int)a->slurm_max_in_flight;
        if (a->slurm_poll_s > 0)
            pc.slurm.poll_s = a->slurm_poll_s;
        pc.slurm.sbatch_args = a->slurm_sbatch_args.items;
        pc.slurm.n_sbatch_args = a->slurm_sbatch_args.n;
        pc.slurm.account_per_user = a->slurm_account_per_user;
        pc.slurm.run_checkpoint_s = pc.checkpoint_every_s;
    } else if (a->slurm_spool || a->slurm_partition ||
               a->slurm_max_in_flight > 0 ||
               a->slurm_poll_s > 0 || a->slurm_sbatch_args.n ||
               a->slurm_account_per_user) {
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
    if (a->tls_cert && (!(cert_pem = read_pem("--tls-cert", a->tls_cert)) ||
                       !(key_pem = read_pem("--tls-key", a->tls_key)))) {
        exit_code = HC_EXIT_USAGE;
        goto fail_pool;
    }
    hc_http_config hc = {
        .listen = a->listen,
        .db_path = db_path,
        .web_dir = is_dir(web) ? web : NULL,
        .pool = pool,
        .max_connections = fit_connections(
            a->max_connections > 0 ? (unsigned)a->max_connections
                                   : HC_HTTP_MAX_CONNECTIONS),
        .max_per_address = (unsigned)a->max_per_address,
        .header_timeout_s = a->header_timeout_s,
        .body_timeout_s = a->body_timeout_s,
        .tls_cert_pem = cert_pem,
        .tls_key_pem = key_pem,
        .metrics_public = a->metrics_public,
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
    if (!bootstrap_admin(db, hc_http_server_url(srv), db_path, state_dir))
        goto fail_srv;
    hc_pool_stats st;
    hc_pool_stats_get(pool, &st);
    printf("hertzchaind %s: database %s, %d worker%s, web %s\n", HC_VERSION,
           db_path, st.workers, st.workers == 1 ? "" : "s",
           hc.web_dir ? hc.web_dir : "(none)");
    if (!is_loopback(a->listen) && !a->tls_cert)
        fprintf(stderr,
                "hertzchaind serve: WARNING: listening on %s beyond loopback "
                "without TLS: tokens, specs and results cross the network in "
                "clear text, and anyone on the path can read them and take "
                "over accounts with a token they saw. Serve HTTPS "
                "(--tls-cert/--tls-key) or put a TLS reverse proxy in front "
                "and listen on 127.0.0.1 (README, \"TLS\").\n",
                a->listen);
    printf("listening on %s\n", hc_http_server_url(srv));
    fflush(stdout);
    if (a->example)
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

int hc_cmd_serve(int argc, char **argv)
{
    hc__serve_args a;
    int rc = hc__serve_parse(argc, argv, &a);
    if (rc >= 0) {
        hc__serve_args_finish(&a);
        return rc;
    }
    rc = serve(&a);
    hc__serve_args_finish(&a);
    return rc;
}
