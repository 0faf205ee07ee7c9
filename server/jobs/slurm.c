/* hertzchain — the Slurm executor: the dispatcher thread that hands the
 * pool's jobs to Slurm, watches them and imports what they produced.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * One thread, one database connection.  Its loop:
 *   1. hand over: while fewer than max_in_flight jobs are in flight, take
 *      jobs from the pool's fair queue (the same round-robin over users as
 *      local workers), once the queue has been still for a moment (so a
 *      sweep's runs, queued one after another, are taken together); jobs
 *      of one sweep become one job array (--array=0-N%K), others one batch
 *      job each.  For each job: its directory SPOOL/<server>/job-<id> with
 *      spec.json (the canonical spec, a file: nothing of a spec reaches a
 *      command line), its Slurm name recorded in the database, then
 *      sbatch --parsable, then Slurm's id recorded.
 *   2. poll: ONE squeue call for every job in flight (this user's jobs,
 *      every state, array tasks one a line, filtered by the name prefix
 *      hc-<server>-), at least poll_s and at least 5x the last call's
 *      duration after the previous one, as Slurm's documentation asks of
 *      programs that poll it; the calls per minute do not grow with the
 *      jobs in flight.  For each job in flight: running → its progress.json
 *      into the live view (GET /v1/jobs/{id}, SSE, the CLI's bar);
 *      COMPLETED or gone from the queue with results.json → import
 *      (hc__import_job: the local pool's store path, byte-identical rows);
 *      failed, timed out, cancelled behind our back, or gone without
 *      results (there is no accounting to ask: sacct is not used) → failed
 *      with Slurm's state, reason and the last line of the job's output.
 *   3. cancel: a cancelled job in flight gets one scancel and ends
 *      cancelled.
 * A restart re-attaches: the pool re-queues jobs a crash left running; a
 * picked job that carries a Slurm name is looked up in the next squeue
 * listing (by id, or by name when the crash came between sbatch and
 * recording the id) instead of being submitted again; one that Slurm does
 * not know and that left no results was never accepted: it is handed over
 * afresh (its run resumes from its checkpoint, if it has one).
 */
/* realpath, symlink */
#define _XOPEN_SOURCE 700
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pwd.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <time.h>
#include <unistd.h>

#include "common/clock.h"
#include "common/grow.h"
#include "common/sha256.h"
#include "jobs/jobs_internal.h"
#include "jobs/run_files.h"
#include "jobs/slurm.h"
#include "store/replicas.h"

/* Paths are built in PATH_LEN buffers from the spool root, whose length
 * hc__slurm_new bounds (ROOT_MAX) so that every path built from it fits;
 * messages quoting paths may be cut short, which is harmless.  GCC cannot
 * see the bound, hence: */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wformat-truncation"
#endif
#define PATH_LEN 4096
#define ROOT_MAX 3000
/* Seconds a Slurm command may take before it is killed. */
#define CMD_TIMEOUT_S 120.0
/* squeue output cap: ~100 bytes a line, 100 000 lines. */
#define SQUEUE_MAX_OUT (16u << 20)
/* The queue must have been still this long before a hand-over (a sweep
 * queues its runs one by one), but a hand-over waits at most SETTLE_MAX_S. */
#define SETTLE_S 0.3
#define SETTLE_MAX_S 2.0
/* Polls a job with a known id may be missing from squeue before it is
 * judged gone (squeue can miss a job for a moment around its end). */
#define MISSING_POLLS 3
/* sbatch: tries on a transient failure, the first pause (doubled after
 * each): 4 tries within 0.5 + 1 + 2 = 3.5 s of pauses. */
#define SBATCH_TRIES 4
#define SBATCH_BACKOFF_S 0.5

/* A job in flight, or one replica of an ensemble job in flight (each
 * replica is one task of the job's array, its index the replica). */
typedef struct flight {
    int64_t id;
    int64_t owner_id;
    char name[96];          /* Slurm job name */
    int task;               /* array index, -1 for a single job */
    bool ensemble;          /* a replica (task) of an ensemble job */
    char job_id[32];        /* "" until known */
    char dir[PATH_LEN];     /* the job's directory in the spool */
    int missing;            /* consecutive polls without it */
    int64_t progress_written_us;
    char state[24];         /* Slurm's state at the last poll */
} flight;

/* A line of squeue. */
typedef struct sq_line {
    char *job_id, *state, *reason, *name;
} sq_line;

struct hc__slurm {
    hc_pool *pool;
    hc_store *db;
    const hc_slurm_config *cfg;
    char server[64];
    char prefix[80];            /* "hc-<server>-" */
    char root[PATH_LEN];        /* SPOOL/<server> */
    char exe[PATH_LEN];
    char user[64];              /* squeue -u */
    flight *f;
    size_t n, cap;
    double last_call_s;         /* duration of the last squeue */
    /* An ensemble taken from the fair queue that does not fit in flight
     * yet (its K tasks > the room left): held, first in line, until it
     * fits or nothing else is in flight. */
    bool held;
    int64_t held_task, held_owner;
    int held_k;
    double next_poll_s;         /* monotonic time of the next poll */
    bool poll_now;              /* re-attached jobs: poll at once */
    bool sacct_off;             /* sacct said accounting is disabled */
};

/* ------------------------------------------------------------------ */
/* Set-up                                                                */

/* Characters a path may have to be quoted in the job script ('...'): any
 * but the quote itself and control characters. */
static bool quotable(const char *s)
{
    for (; *s; s++)
        if (*s == '\'' || (unsigned char)*s < 0x20)
            return false;
    return true;
}

/* <short host>-<8 hex of the database's real path>: stable across
 * restarts, different for two daemons on one host. */
static void default_server_name(const char *db_path, char out[64])
{
    char host[64] = "host";
    gethostname(host, sizeof host);
    host[sizeof host - 1] = '\0';
    char *dot = strchr(host, '.');
    if (dot)
        *dot = '\0';
    char clean[24];
    size_t n = 0;
    for (const char *p = host; *p && n + 1 < sizeof clean; p++) {
        char ch = *p;
        if (ch >= 'A' && ch <= 'Z')
            ch = (char)(ch - 'A' + 'a');
        clean[n++] = (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9')
                         ? ch : 'x';
    }
    clean[n] = '\0';
    char real[PATH_LEN];
    const char *p = realpath(db_path, real) ? real : db_path;
    char hex[65];
    hc_sha256_hex_of(p, strlen(p), hex);
    snprintf(out, 64, "%s-%.8s", n ? clean : "host", hex);
}

/* mkdir if missing; 0 or -1 with errno. */
static int ensure_dir(const char *path)
{
    if (mkdir(path, 0755) == 0 || errno == EEXIST) {
        struct stat st;
        if (stat(path, &st) != 0)
            return -1;
        if (!S_ISDIR(st.st_mode)) {
            errno = ENOTDIR;
            return -1;
        }
        return 0;
    }
    return -1;
}

hc__slurm *hc__slurm_new(hc_pool *pool, hc_error *err)
{
    const hc_slurm_config *cfg = &pool->cfg.slurm;
    if (!cfg->spool_dir || !*cfg->spool_dir) {
        hc_error_set(err, HC_EINVAL, "--slurm-spool",
                     "--slurm-spool: the Slurm executor needs a spool "
                     "directory on a file system the compute nodes share");
        return NULL;
    }
    hc__slurm *s = calloc(1, sizeof *s);
    if (!s) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        return NULL;
    }
    s->pool = pool;
    s->cfg = cfg;
    struct stat st;
    if (stat(cfg->spool_dir, &st) != 0 || !S_ISDIR(st.st_mode) ||
        access(cfg->spool_dir, W_OK | X_OK) != 0) {
        hc_error_set(err, HC_EINVAL, "--slurm-spool",
                     "--slurm-spool %s: %s", cfg->spool_dir,
                     errno ? strerror(errno) : "not a writable directory");
        goto fail;
    }
    char spool[PATH_LEN];
    if (!realpath(cfg->spool_dir, spool) || !quotable(spool)) {
        hc_error_set(err, HC_EINVAL, "--slurm-spool",
                     "--slurm-spool %s: cannot be resolved, or holds a quote "
                     "or a control character", cfg->spool_dir);
        goto fail;
    }
    if (cfg->server_name) {
        if (!*cfg->server_name || strlen(cfg->server_name) > 40 ||
            strspn(cfg->server_name, "abcdefghijklmnopqrstuvwxyz0123456789-")
                != strlen(cfg->server_name)) {
            hc_error_set(err, HC_EINVAL, "server_name",
                         "server name '%s': 1-40 of [a-z0-9-]",
                         cfg->server_name);
            goto fail;
        }
        snprintf(s->server, sizeof s->server, "%s", cfg->server_name);
    } else {
        default_server_name(pool->cfg.db_path, s->server);
    }
    snprintf(s->prefix, sizeof s->prefix, "hc-%s-", s->server);
    if (strlen(spool) + strlen(s->server) + 1 > ROOT_MAX) {
        hc_error_set(err, HC_EINVAL, "--slurm-spool",
                     "--slurm-spool %s: longer than %d characters",
                     cfg->spool_dir, ROOT_MAX - 64);
        goto fail;
    }
    if (snprintf(s->root, sizeof s->root, "%s/%s", spool, s->server)
            >= (int)sizeof s->root ||
        ensure_dir(s->root) != 0) {
        hc_error_set(err, HC_EIO, "--slurm-spool", "--slurm-spool: cannot "
                     "make %s/%s: %s", spool, s->server, strerror(errno));
        goto fail;
    }
    const char *bin = cfg->run_binary ? cfg->run_binary : "/proc/self/exe";
    if (!realpath(bin, s->exe) || !quotable(s->exe)) {
        hc_error_set(err, HC_EINVAL, "run_binary", "cannot resolve the "
                     "hertzchaind binary %s for job scripts", bin);
        goto fail;
    }
    struct passwd *pw = getpwuid(geteuid());
    snprintf(s->user, sizeof s->user, "%s",
             pw && pw->pw_name ? pw->pw_name : "root");
    if (!pw)
        snprintf(s->user, sizeof s->user, "%u", (unsigned)geteuid());
    if (!(s->db = hc_store_open(pool->cfg.db_path, err)))
        goto fail;
    return s;
fail:
    free(s);
    return NULL;
}

const char *hc_pool_slurm_prefix(const hc_pool *pool)
{
    return pool->slurm ? pool->slurm->prefix : NULL;
}

const char *hc_pool_slurm_root(const hc_pool *pool)
{
    return pool->slurm ? pool->slurm->root : NULL;
}

void hc__slurm_free(hc__slurm *s)
{
    if (!s)
        return;
    hc_store_close(s->db);
    free(s->f);
    free(s);
}

/* ------------------------------------------------------------------ */
/* Bookkeeping                                                           */

static void count_call(hc__slurm *s, int64_t *counter)
{
    pthread_mutex_lock(&s->pool->mu);
    (*counter)++;
    pthread_mutex_unlock(&s->pool->mu);
}

static flight *flight_add(hc__slurm *s)
{
    if (s->n == s->cap) {
        flight *g = hc__grow(s->f, &s->cap, sizeof *g, 64);
        if (!g)
            return NULL;
        s->f = g;
    }
    flight *fl = &s->f[s->n++];
    memset(fl, 0, sizeof *fl);
    fl->task = -1;
    return fl;
}

/* The job left flight (final in the database): out of the live view.  A
 * replica's job leaves it when its last replica ends
 * (hc__ensemble_maybe_finish). */
static void flight_drop(hc__slurm *s, size_t i)
{
    int64_t id = s->f[i].id;
    bool ensemble = s->f[i].ensemble;
    s->f[i] = s->f[--s->n];
    hc_pool *pool = s->pool;
    pthread_mutex_lock(&pool->mu);
    if (!ensemble)
        hc__live_remove(pool, id);
    pool->running--;
    pool->counters.slurm_in_flight = (int64_t)s->n;
    pthread_mutex_unlock(&pool->mu);
}

/* End a job in flight (or being handed over) with a final state, counted
 * as a local job's would be. */
static void end_job(hc__slurm *s, int64_t id, hc_job_state state, int code,
                    const char *message)
{
    hc_error e;
    hc_job job;
    hc_job_progress *pp = NULL;
    if (hc_store_job_get(s->db, id, false, &job, &e) == HC_OK)
        pp = &job.progress;
    if (hc_store_job_finish(s->db, id, state, NULL, code, message, pp, &e)
        != HC_OK)
        fprintf(stderr, "hertzchaind: job %lld: cannot record state %s: "
                "%s\n", (long long)id, hc_job_state_name(state), e.message);
    if (pp)
        hc_job_clear(&job);
    pthread_mutex_lock(&s->pool->mu);
    if (state == HC_JOB_FAILED)
        s->pool->counters.jobs_failed++;
    else if (state == HC_JOB_CANCELLED)
        s->pool->counters.jobs_cancelled++;
    pthread_mutex_unlock(&s->pool->mu);
}

/* The job's directory in the spool. */
static bool job_dir(const hc__slurm *s, int64_t id, char out[PATH_LEN])
{
    return snprintf(out, PATH_LEN, "%s/job-%lld", s->root, (long long)id)
           < PATH_LEN;
}

/* The last non-empty line of DIR/slurm.out (the run's own error message
 * when it failed), at most 300 bytes, into out ("" when none). */
static void last_output_line(const char *dir, char *out, size_t len)
{
    out[0] = '\0';
    char path[PATH_LEN + 16];
    snprintf(path, sizeof path, "%s/slurm.out", dir);
    FILE *f = fopen(path, "rb");
    if (!f)
        return;
    char tail[1024];
    size_t got = 0;
    if (fseeko(f, 0, SEEK_END) == 0) {
        off_t size = ftello(f);
        off_t from = size > (off_t)sizeof tail - 1 ? size - (off_t)sizeof tail + 1
                                                   : 0;
        if (fseeko(f, from, SEEK_SET) == 0)
            got = fread(tail, 1, sizeof tail - 1, f);
    }
    fclose(f);
    tail[got] = '\0';
    /* The progress line of a terminal uses \r; either ends a line. */
    while (got > 0 && (tail[got - 1] == '\n' || tail[got - 1] == '\r' ||
                       tail[got - 1] == ' '))
        tail[--got] = '\0';
    char *start = tail;
    for (char *p = tail; *p; p++)
        if (*p == '\n' || *p == '\r')
            start = p + 1;
    snprintf(out, len, "%.300s", start);
}

/* ------------------------------------------------------------------ */
/* Hand-over                                                             */

/* Write text to path through path.tmp, fsync'ed, renamed.  0 or -1. */
static int write_file(const char *path, const char *text, mode_t mode)
{
    char tmp[PATH_LEN + 8];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) {
        errno = ENAMETOOLONG;
        return -1;
    }
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
    if (fd < 0)
        return -1;
    size_t left = strlen(text);
    const char *p = text;
    while (left > 0) {
        ssize_t w = write(fd, p, left);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            int e = w < 0 ? errno : ENOSPC;
            close(fd);
            unlink(tmp);
            errno = e;
            return -1;
        }
        p += w;
        left -= (size_t)w;
    }
    if (fsync(fd) != 0 || close(fd) != 0 || rename(tmp, path) != 0) {
        int e = errno;
        unlink(tmp);
        errno = e;
        return -1;
    }
    return 0;
}

/* The job's directory and spec.json; a failure fills why (naming the
 * spool and the error: a spool gone or full). */
static int prepare_dir(hc__slurm *s, int64_t id, const char *spec_json,
                       char dir[PATH_LEN], char *why, size_t len)
{
    char path[PATH_LEN + 16];
    if (!job_dir(s, id, dir)) {
        snprintf(why, len, "the spool path is too long");
        return -1;
    }
    if (ensure_dir(s->root) != 0 || ensure_dir(dir) != 0) {
        snprintf(why, len, "cannot make %s in the spool directory (%s): %s",
                 dir, s->cfg->spool_dir, strerror(errno));
        return -1;
    }
    snprintf(path, sizeof path, "%s/spec.json", dir);
    if (write_file(path, spec_json, 0644) != 0) {
        snprintf(why, len, "cannot write %s in the spool directory (%s): %s",
                 path, s->cfg->spool_dir, strerror(errno));
        return -1;
    }
    return 0;
}

/* What a job script runs: one job, a sweep's jobs as an array (task i a
 * link to job i's directory), or an ensemble's replicas as an array (task r
 * runs replica r into the job's replica-<r>). */
typedef enum script_kind {
    SCRIPT_JOB, SCRIPT_SWEEP_ARRAY, SCRIPT_ENSEMBLE
} script_kind;

/* The batch script: fixed text and the daemon's own paths; `d` is the job
 * directory (for a sweep's array, ARRAY/task-$SLURM_ARRAY_TASK_ID, a link
 * to it).  SLURM_ARRAY_TASK_ID is Slurm's, a number.
 */
static int write_script(hc__slurm *s, const char *path, const char *dir,
                        script_kind kind, const char *what)
{
    char text[3 * PATH_LEN];
    int n = snprintf(text, sizeof text,
                     "#!/bin/sh\n"
                     "# %s of hertzchaind server %s, written by the daemon.\n"
                     "# Nothing here comes from a job's spec: the spec is "
                     "the file spec.json.\n"
                     "d='%s'%s\n"
                     "exec '%s' run \"$d/spec.json\" %s --quiet "
                     "--import-files --checkpoint-every %.17g\n",
                     what, s->server, dir,
                     kind == SCRIPT_SWEEP_ARRAY
                         ? "/task-\"$SLURM_ARRAY_TASK_ID\""
                         : kind == SCRIPT_ENSEMBLE
                               ? "\nr=\"$SLURM_ARRAY_TASK_ID\"" : "",
                     s->exe,
                     kind == SCRIPT_ENSEMBLE
                         ? "--out \"$d/replica-$r\" --replica \"$r\""
                         : "--out \"$d\"",
                     s->cfg->run_checkpoint_s);
    if (n < 0 || n >= (int)sizeof text) {
        errno = ENAMETOOLONG;
        return -1;
    }
    return write_file(path, text, 0755);
}

/* sbatch's failures worth another try: the controller busy, restarting
 * or unreachable for a moment (Slurm's own messages for those; sbatch
 * already retries some itself).  Anything else (an invalid partition,
 * account or option) is the configuration's: a retry cannot help. */
static bool sbatch_transient(const char *msg)
{
    static const char *const words[] = {
        "timed out", "temporarily", "Unable to contact", "not responding",
        "Connection refused", "connect failure", "Zero Bytes",
        "Communication connection failure", "try again", "Transaction blocked",
        "Slurmctld is busy", "Socket"};
    for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
        if (strstr(msg, words[i]))
            return true;
    return false;
}

/* Whether a Slurm job named name is known to Slurm (a failed sbatch that
 * went through after all); its id (an array's id) into job_id.  One squeue
 * call, only on sbatch's retry path. */
static bool submitted_as(hc__slurm *s, const char *name, char job_id[32])
{
    char nflag[128], uflag[96];
    snprintf(nflag, sizeof nflag, "--name=%s", name);
    snprintf(uflag, sizeof uflag, "--user=%s", s->user);
    const char *argv[] = {"squeue", "--noheader", "--states=all", uflag, nflag,
                          "--format=%F", NULL};
    hc__slurm_out o;
    hc_error e;
    int rc = hc__slurm_run(argv, CMD_TIMEOUT_S, 1u << 20, &o, &e);
    count_call(s, &s->pool->counters.slurm_squeue_calls);
    bool found = false;
    if (rc == HC_OK && o.exit_status == 0) {
        const char *p = o.out.data + strspn(o.out.data, " \n");
        size_t digits = strspn(p, "0123456789");
        if (digits > 0 && digits < 24) {
            memcpy(job_id, p, digits);
            job_id[digits] = '\0';
            found = true;
        }
    }
    hc__slurm_out_clear(&o);
    return found;
}

/* sbatch's argument vector for a job (array NULL) or a job array (array
 * the index list, "0-19" or "0,2-4", which gets the throttle). */
static int sbatch(hc__slurm *s, const char *name, const char *script,
                  const char *out_pattern, const char *chdir_to,
                  const char *array, const char *account, char job_id[32],
                  char *why, size_t len)
{
    const hc_slurm_config *cfg = s->cfg;
    size_t max = 16 + cfg->n_sbatch_args;
    const char **argv = calloc(max, sizeof *argv);
    if (!argv) {
        snprintf(why, len, "out of memory");
        return -1;
    }
    char a_name[128], a_out[PATH_LEN + 16], a_dir[PATH_LEN + 16],
        a_part[160], a_acct[96], a_array[512];
    size_t k = 0;
    argv[k++] = "sbatch";
    argv[k++] = "--parsable";
    snprintf(a_name, sizeof a_name, "--job-name=%s", name);
    argv[k++] = a_name;
    snprintf(a_out, sizeof a_out, "--output=%s", out_pattern);
    argv[k++] = a_out;
    argv[k++] = "--open-mode=append";
    /* Requeued (preempted, a node failure) rather than lost: the run
     * resumes from its checkpoint. */
    argv[k++] = "--requeue";
    snprintf(a_dir, sizeof a_dir, "--chdir=%s", chdir_to);
    argv[k++] = a_dir;
    if (cfg->partition && *cfg->partition) {
        snprintf(a_part, sizeof a_part, "--partition=%s", cfg->partition);
        argv[k++] = a_part;
    }
    if (account) {
        snprintf(a_acct, sizeof a_acct, "--account=%s", account);
        argv[k++] = a_acct;
    }
    if (array) {
        snprintf(a_array, sizeof a_array, "--array=%s%%%d", array,
                 cfg->max_in_flight);
        argv[k++] = a_array;
    }
    for (size_t i = 0; i < cfg->n_sbatch_args; i++)
        argv[k++] = cfg->sbatch_args[i];
    argv[k++] = script;
    argv[k] = NULL;
    int status = -1;
    char last[600] = "";
    double waited = 0;
    int tries = 0;
    for (;;) {
        hc__slurm_out o;
        hc_error err;
        int rc = hc__slurm_run(argv, CMD_TIMEOUT_S, 4096, &o, &err);
        count_call(s, &s->pool->counters.slurm_sbatch_calls);
        tries++;
        bool transient = false;
        if (rc != HC_OK) {
            /* Could not start, or no answer in time: the controller may
             * have accepted it all the same (looked up below). */
            snprintf(last, sizeof last, "%.500s", err.message);
            transient = true;
        } else if (o.exit_status != 0) {
            char *e = o.err.data;
            size_t el = strlen(e);
            while (el > 0 && (e[el - 1] == '\n' || e[el - 1] == ' '))
                e[--el] = '\0';
            snprintf(last, sizeof last, "exit %d: %.500s", o.exit_status, e);
            transient = sbatch_transient(e);
        } else {
            /* "1234" or "1234;cluster". */
            char *p = o.out.data;
            size_t digits = strspn(p, "0123456789");
            if (digits == 0 || digits >= 24) {
                snprintf(why, len, "sbatch printed no job id: %.200s", p);
            } else {
                memcpy(job_id, p, digits);
                job_id[digits] = '\0';
                status = 0;
            }
            hc__slurm_out_clear(&o);
            break;
        }
        hc__slurm_out_clear(&o);
        if (!transient || tries >= SBATCH_TRIES) {
            if (!transient)
                snprintf(why, len, "sbatch refused the job (%s)", last);
            else
                snprintf(why, len, "sbatch failed %d times over %.1f s, "
                         "giving up (the last: %s)", tries, waited, last);
            break;
        }
        /* Back off, then make sure the failed call did not submit it
         * after all (a timeout after the controller accepted the job):
         * the name is ours alone, so squeue by name tells. */
        double pause = SBATCH_BACKOFF_S * (double)(1 << (tries - 1));
        struct timespec ts = {(time_t)pause,
                              (long)((pause - (double)(time_t)pause) * 1e9)};
        nanosleep(&ts, NULL);
        waited += pause;
        if (submitted_as(s, name, job_id)) {
            status = 0;
            break;
        }
        fprintf(stderr, "hertzchaind: sbatch of %s failed (%s); trying again "
                "(%d of %d)\n", name, last, tries + 1, SBATCH_TRIES);
    }
    free(argv);
    return status;
}

/* Hand one group over: a single job (n == 1) or one sweep's n runs as a
 * job array.  Jobs whose directory cannot be made fail alone. */
static void hand_over(hc__slurm *s, const int64_t *ids, size_t n)
{
    char why[1024];
    hc_error e;
    int64_t *ok = malloc(n * sizeof *ok);
    int64_t *owner = malloc(n * sizeof *owner);
    char (*owner_name)[HC_USER_NAME_MAX] = malloc(n * sizeof *owner_name);
    if (!ok || !owner || !owner_name) {
        for (size_t i = 0; i < n; i++)
            end_job(s, ids[i], HC_JOB_FAILED, HC_ENOMEM, "out of memory");
        goto out;
    }
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        hc_job job;
        char dir[PATH_LEN];
        if (hc_store_job_get(s->db, ids[i], true, &job, &e) != HC_OK) {
            fprintf(stderr, "hertzchaind: job %lld: %s\n", (long long)ids[i],
                    e.message);
            continue;
        }
        if (job.state != HC_JOB_QUEUED) {
            hc_job_clear(&job);
            continue;
        }
        if (prepare_dir(s, ids[i], job.spec_json, dir, why, sizeof why)
            != 0) {
            /* queued → running → failed: the final state a local job
             * failing at its start would have. */
            if (hc_store_job_start(s->db, ids[i], &e) == HC_OK)
                end_job(s, ids[i], HC_JOB_FAILED, HC_EIO, why);
            hc_job_clear(&job);
            continue;
        }
        owner[m] = job.owner_id;
        snprintf(owner_name[m], HC_USER_NAME_MAX, "%s", job.owner);
        ok[m++] = ids[i];
        hc_job_clear(&job);
    }
    if (m == 0)
        goto out;
    /* One array per group only when every run has the same owner (its
     * account): a sweep's runs always do. */
    char name[96], script[PATH_LEN + 32], outp[PATH_LEN + 32],
        base[PATH_LEN], what[64];
    if (m == 1) {
        snprintf(name, sizeof name, "%s%lld", s->prefix, (long long)ok[0]);
        job_dir(s, ok[0], base);
        snprintf(what, sizeof what, "job %lld", (long long)ok[0]);
        snprintf(outp, sizeof outp, "%s/slurm.out", base);
    } else {
        snprintf(name, sizeof name, "%sa%lld", s->prefix, (long long)ok[0]);
        snprintf(base, sizeof base, "%s/array-%lld", s->root,
                 (long long)ok[0]);
        snprintf(what, sizeof what, "jobs %lld.. (%zu runs)",
                 (long long)ok[0], m);
        snprintf(outp, sizeof outp, "%s/task-%%a/slurm.out", base);
    }
    snprintf(script, sizeof script, "%s/run.sh", base);
    int bad = 0;
    if (m > 1 && ensure_dir(base) != 0)
        bad = 1;
    for (size_t i = 0; !bad && m > 1 && i < m; i++) {
        char link[PATH_LEN + 32], target[64];
        snprintf(link, sizeof link, "%s/task-%zu", base, i);
        snprintf(target, sizeof target, "../job-%lld", (long long)ok[i]);
        unlink(link);
        if (symlink(target, link) != 0)
            bad = 1;
    }
    if (!bad && write_script(s, script, base,
                             m > 1 ? SCRIPT_SWEEP_ARRAY : SCRIPT_JOB,
                             what) != 0)
        bad = 1;
    if (bad)
        snprintf(why, sizeof why, "cannot write the job script in the spool "
                 "directory (%s) at %s: %s", s->cfg->spool_dir, base,
                 strerror(errno));
    /* The name goes to the database BEFORE sbatch: a crash after it finds
     * the Slurm job by name, never submits it twice. */
    size_t handed = 0;
    for (size_t i = 0; !bad && i < m; i++) {
        if (hc_store_job_slurm_handover(s->db, ok[i], name, m > 1 ? (int)i : -1,
                                        &e) != HC_OK) {
            fprintf(stderr, "hertzchaind: job %lld: %s\n", (long long)ok[i],
                    e.message);
            ok[i] = 0;   /* cancelled meanwhile: its task runs for nothing */
            continue;
        }
        handed++;
    }
    if (!bad && handed == 0)
        goto out;
    char jid[32] = "", range[32];
    snprintf(range, sizeof range, "0-%zu", m - 1);
    if (!bad && sbatch(s, name, script, outp, base, m > 1 ? range : NULL,
                       s->cfg->account_per_user ? owner_name[0] : NULL, jid,
                       why, sizeof why) != 0)
        bad = 1;
    for (size_t i = 0; i < m; i++) {
        if (!ok[i])
            continue;
        if (bad) {
            /* finish needs 'running': jobs the failure left queued (the
             * script could not be written) start first; for the others
             * this refuses harmlessly. */
            hc_error e2;
            hc_store_job_start(s->db, ok[i], &e2);
            end_job(s, ok[i], HC_JOB_FAILED, HC_EIO, why);
            continue;
        }
        flight *fl = flight_add(s);
        if (!fl) {
            end_job(s, ok[i], HC_JOB_FAILED, HC_ENOMEM, "out of memory");
            continue;
        }
        fl->id = ok[i];
        fl->owner_id = owner[i];
        snprintf(fl->name, sizeof fl->name, "%s", name);
        fl->task = m > 1 ? (int)i : -1;
        if (m > 1)
            snprintf(fl->job_id, sizeof fl->job_id, "%s_%zu", jid, i);
        else
            snprintf(fl->job_id, sizeof fl->job_id, "%s", jid);
        job_dir(s, ok[i], fl->dir);
        if (hc_store_job_slurm_set_id(s->db, ok[i], fl->job_id, &e) != HC_OK)
            fprintf(stderr, "hertzchaind: job %lld: cannot record Slurm id "
                    "%s: %s\n", (long long)ok[i], fl->job_id, e.message);
    }
out:
    /* Jobs that never got a flight left the pool's memory here. */
    pthread_mutex_lock(&s->pool->mu);
    for (size_t i = 0; i < n; i++) {
        bool in = false;
        for (size_t j = 0; j < s->n && !in; j++)
            in = s->f[j].id == ids[i];
        if (!in && hc__live_find(s->pool, ids[i])) {
            hc__live_remove(s->pool, ids[i]);
            s->pool->running--;
        }
    }
    s->pool->counters.slurm_in_flight = (int64_t)s->n;
    pthread_mutex_unlock(&s->pool->mu);
    free(ok);
    free(owner);
    free(owner_name);
}

/* ------------------------------------------------------------------ */
/* Ensembles: one job array per ensemble job, task r = replica r         */

/* A job that will get no flight leaves the pool's memory (it is final, or
 * was cancelled while it was being handed over). */
static void drop_live(hc__slurm *s, int64_t id)
{
    pthread_mutex_lock(&s->pool->mu);
    bool in = false;
    for (size_t j = 0; j < s->n && !in; j++)
        in = s->f[j].id == id;
    if (!in)
        hc__live_remove(s->pool, id);
    pthread_mutex_unlock(&s->pool->mu);
}

/* Job id back in the fair queue, handed over afresh at the next take (one
 * task stands for an ensemble, take_jobs); without memory to queue it, it
 * leaves the pool's memory, queued in the database for a restart.
 * pool->mu held. */
static void queue_again_locked(hc_pool *pool, int64_t id, int64_t owner)
{
    hc__live *le = hc__live_find(pool, id);
    if (le) {
        le->state = HC_JOB_QUEUED;
        hc__live_touch(pool, le);
    }
    if (hc__sched_push(&pool->sched, owner, hc__task(id, 0)) != HC_OK)
        hc__live_remove(pool, id);
}

/* Job id's directory of replica r. */
static void replica_dir(const hc__slurm *s, int64_t id, int r,
                        char out[PATH_LEN])
{
    snprintf(out, PATH_LEN, "%s/job-%lld/replica-%d", s->root, (long long)id,
             r);
}

/* The replica rows of a running ensemble job (made when missing, all
 * queued), and every replica that is not final started (queued →
 * running: a restart left them queued) into reps[], ascending.  -1 with
 * why on a database failure. */
static int start_replicas(hc__slurm *s, int64_t id, int k, int *reps,
                          size_t *nr, char *why, size_t len)
{
    hc_error e;
    bool created;
    hc_replica_row *rows = NULL;
    size_t n = 0;
    *nr = 0;
    if (hc_store_replicas_create(s->db, id, k, &created, &e) != HC_OK ||
        hc_store_replicas_get(s->db, id, false, &rows, &n, &e) != HC_OK) {
        snprintf(why, len, "cannot record the replicas: %s", e.message);
        return -1;
    }
    for (size_t i = 0; i < n; i++) {
        if (rows[i].replica >= k || hc_job_state_final(rows[i].state))
            continue;
        if (rows[i].state == HC_JOB_QUEUED &&
            hc_store_replica_start(s->db, id, rows[i].replica, &e) != HC_OK)
            continue;   /* cancelled meanwhile */
        reps[(*nr)++] = rows[i].replica;
    }
    hc_replica_rows_free(rows, n);
    return 0;
}

/* Slurm's index list of reps[0 … n-1] (ascending): "0-4", "1,3-5". */
static void index_list(const int *reps, size_t n, char *out, size_t len)
{
    size_t used = 0;
    out[0] = '\0';
    for (size_t i = 0; i < n && used + 16 < len;) {
        size_t j = i;
        while (j + 1 < n && reps[j + 1] == reps[j] + 1)
            j++;
        int w = j > i ? snprintf(out + used, len - used, "%s%d-%d",
                                 used ? "," : "", reps[i], reps[j])
                      : snprintf(out + used, len - used, "%s%d",
                                 used ? "," : "", reps[i]);
        used += (size_t)w;
        i = j + 1;
    }
}

/* In flight: the replicas reps[] of job id, tasks of Slurm job array
 * array_id ("" when not known yet: found by name and index). */
static void add_replica_flights(hc__slurm *s, int64_t id, int64_t owner,
                                const char *name, const char *array_id,
                                const int *reps, size_t nr)
{
    for (size_t i = 0; i < nr; i++) {
        flight *fl = flight_add(s);
        if (!fl) {
            hc_job_progress none;
            memset(&none, 0, sizeof none);
            hc__replica_end(s->pool, s->db, id, reps[i], HC_JOB_FAILED, NULL,
                            HC_ENOMEM, "out of memory", &none);
            continue;
        }
        fl->id = id;
        fl->owner_id = owner;
        fl->ensemble = true;
        fl->task = reps[i];
        snprintf(fl->name, sizeof fl->name, "%s", name);
        if (array_id[0])
            snprintf(fl->job_id, sizeof fl->job_id, "%s_%d", array_id,
                     reps[i]);
        replica_dir(s, id, reps[i], fl->dir);
        pthread_mutex_lock(&s->pool->mu);
        s->pool->running++;
        s->pool->counters.jobs_started++;
        pthread_mutex_unlock(&s->pool->mu);
    }
    pthread_mutex_lock(&s->pool->mu);
    s->pool->counters.slurm_in_flight = (int64_t)s->n;
    pthread_mutex_unlock(&s->pool->mu);
}

/* Hand one ensemble job of k replicas over: one job array named
 * hc-<server>-<id> whose task r runs replica r (`run --replica r`) into
 * job-<id>/replica-<r>, for every replica that is not final (all k the
 * first time).  The name is recorded before sbatch, the array's id after,
 * as for a single job. */
static void hand_over_ensemble(hc__slurm *s, int64_t id, int k)
{
    char why[1024], dir[PATH_LEN], name[96], owner_name[HC_USER_NAME_MAX];
    hc_error e;
    hc_job job;
    if (hc_store_job_get(s->db, id, true, &job, &e) != HC_OK) {
        fprintf(stderr, "hertzchaind: job %lld: %s\n", (long long)id,
                e.message);
        drop_live(s, id);
        return;
    }
    if (job.state != HC_JOB_QUEUED) {
        hc_job_clear(&job);
        drop_live(s, id);
        return;
    }
    int64_t owner = job.owner_id;
    snprintf(owner_name, sizeof owner_name, "%s", job.owner);
    int rc = prepare_dir(s, id, job.spec_json, dir, why, sizeof why);
    hc_job_clear(&job);
    if (rc != 0) {
        if (hc_store_job_start(s->db, id, &e) == HC_OK)
            end_job(s, id, HC_JOB_FAILED, HC_EIO, why);
        drop_live(s, id);
        return;
    }
    snprintf(name, sizeof name, "%s%lld", s->prefix, (long long)id);
    if (hc_store_job_slurm_handover(s->db, id, name, -1, &e) != HC_OK) {
        drop_live(s, id);   /* cancelled meanwhile */
        return;
    }
    int reps[HC_ENSEMBLE_MAX_REPLICAS];
    size_t nr = 0;
    if (start_replicas(s, id, k, reps, &nr, why, sizeof why) != 0) {
        end_job(s, id, HC_JOB_FAILED, HC_EIO, why);
        drop_live(s, id);
        return;
    }
    if (nr == 0) {
        /* Every replica final (a cancel raced the hand-over, or a crash
         * came between the last replica's end and the job's). */
        hc__ensemble_maybe_finish(s->pool, s->db, id);
        return;
    }
    bool bad = false;
    for (size_t i = 0; i < nr && !bad; i++) {
        char rd[PATH_LEN];
        replica_dir(s, id, reps[i], rd);
        if (ensure_dir(rd) != 0) {
            snprintf(why, sizeof why, "cannot make %s in the spool directory "
                     "(%s): %s", rd, s->cfg->spool_dir, strerror(errno));
            bad = true;
        }
    }
    char script[PATH_LEN + 32], outp[PATH_LEN + 32], what[64], list[400];
    snprintf(script, sizeof script, "%s/run.sh", dir);
    snprintf(outp, sizeof outp, "%s/replica-%%a/slurm.out", dir);
    snprintf(what, sizeof what, "ensemble job %lld (%d replicas)",
             (long long)id, k);
    if (!bad && write_script(s, script, dir, SCRIPT_ENSEMBLE, what) != 0) {
        snprintf(why, sizeof why, "cannot write the job script in the spool "
                 "directory (%s) at %s: %s", s->cfg->spool_dir, script,
                 strerror(errno));
        bad = true;
    }
    index_list(reps, nr, list, sizeof list);
    char jid[32] = "";
    if (!bad && sbatch(s, name, script, outp, dir, list,
                       s->cfg->account_per_user ? owner_name : NULL, jid, why,
                       sizeof why) != 0)
        bad = true;
    if (bad) {
        /* Each replica handed over fails with the reason; the last one
         * fails the job ("replica r of K failed: …"). */
        hc_job_progress none;
        memset(&none, 0, sizeof none);
        for (size_t i = 0; i < nr; i++)
            hc__replica_end(s->pool, s->db, id, reps[i], HC_JOB_FAILED, NULL,
                            HC_EIO, why, &none);
        return;
    }
    if (hc_store_job_slurm_set_id(s->db, id, jid, &e) != HC_OK)
        fprintf(stderr, "hertzchaind: job %lld: cannot record Slurm id %s: "
                "%s\n", (long long)id, jid, e.message);
    add_replica_flights(s, id, owner, name, jid, reps, nr);
}

/* An ensemble job handed over before a restart: its replicas that are not
 * final in flight again (tasks of its recorded array, or found by name and
 * index), without sbatch.  false when it was never handed over. */
static bool reattach_ensemble(hc__slurm *s, int64_t id, int k)
{
    hc_job_slurm js;
    hc_job job;
    hc_error e;
    if (hc_store_job_slurm_get(s->db, id, &js, &e) != HC_OK ||
        js.executor != HC_EXECUTOR_SLURM || !js.name[0])
        return false;
    if (hc_store_job_get(s->db, id, false, &job, &e) != HC_OK)
        return false;
    int64_t owner = job.owner_id;
    hc_job_clear(&job);
    if (hc_store_job_slurm_attach(s->db, id, &e) != HC_OK)
        return false;
    int reps[HC_ENSEMBLE_MAX_REPLICAS];
    size_t nr = 0;
    char why[512];
    if (start_replicas(s, id, k, reps, &nr, why, sizeof why) != 0) {
        end_job(s, id, HC_JOB_FAILED, HC_EIO, why);
        drop_live(s, id);
        return true;
    }
    if (nr == 0) {
        hc__ensemble_maybe_finish(s->pool, s->db, id);
        return true;
    }
    add_replica_flights(s, id, owner, js.name, js.job_id, reps, nr);
    s->poll_now = true;
    return true;
}

/* A picked job that was handed over before a restart: in flight again,
 * without sbatch.  false when it was not (hand it over). */
static bool reattach(hc__slurm *s, int64_t id)
{
    hc_job_slurm js;
    hc_error e;
    if (hc_store_job_slurm_get(s->db, id, &js, &e) != HC_OK ||
        js.executor != HC_EXECUTOR_SLURM || !js.name[0])
        return false;
    if (hc_store_job_slurm_attach(s->db, id, &e) != HC_OK)
        return false;
    flight *fl = flight_add(s);
    if (!fl) {
        end_job(s, id, HC_JOB_FAILED, HC_ENOMEM, "out of memory");
        return true;
    }
    fl->id = id;
    snprintf(fl->name, sizeof fl->name, "%s", js.name);
    fl->task = js.task;
    snprintf(fl->job_id, sizeof fl->job_id, "%s", js.job_id);
    job_dir(s, id, fl->dir);
    s->poll_now = true;
    return true;
}

/* Whether the ensemble held back fits in flight now: its K tasks within
 * the room left, or alone (nothing else in flight; its array's throttle
 * then bounds what runs at once). */
static bool held_fits(const hc__slurm *s)
{
    size_t max = (size_t)s->pool->cfg.slurm.max_in_flight;
    return s->n == 0 || (max > s->n && (size_t)s->held_k <= max - s->n);
}

/* Take what the fair queue offers (room for it in flight) and hand it
 * over: re-attached jobs first, then one array per sweep, single jobs, and
 * one array per ensemble.  Room counts tasks (one per job, one per
 * replica of an ensemble), so that at most --slurm-max-in-flight tasks are
 * in Slurm at a time; an ensemble goes whole or waits, first in line. */
static void take_jobs(hc__slurm *s)
{
    hc_pool *pool = s->pool;
    size_t max = (size_t)pool->cfg.slurm.max_in_flight;
    size_t room = max > s->n ? max - s->n : 0;
    if (room == 0 && !(s->held && s->n == 0))
        return;
    int64_t *ids = malloc((room + 1) * sizeof *ids);
    int64_t *eids = malloc((room + 1) * sizeof *eids);
    int *ek = malloc((room + 1) * sizeof *ek);
    if (!ids || !eids || !ek) {
        free(ids);
        free(eids);
        free(ek);
        return;
    }
    size_t n = 0, ne = 0, taken = 0;
    pthread_mutex_lock(&pool->mu);
    while ((taken < room || (s->held && s->n == 0 && taken == 0)) &&
           !pool->stopping && !pool->paused) {
        int64_t task, owner;
        if (s->held) {
            task = s->held_task;
            owner = s->held_owner;
            s->held = false;
        } else if (!hc__sched_pop(&pool->sched, &task, &owner)) {
            break;
        }
        /* The queue holds tasks (jobs_internal.h): a single job's replica
         * 0, or any replica of an ensemble, which stands for the whole
         * ensemble here (its other tasks leave the queue with it). */
        int64_t id = hc__task_job(task);
        hc__live *e = hc__live_find(pool, id);
        if (!e)
            continue;   /* cancelled while it was held */
        if (e->replicas > 1) {
            size_t k = (size_t)e->replicas;
            if (!(s->n == 0 && taken == 0) && k > room - taken) {
                s->held = true;
                s->held_task = task;
                s->held_owner = owner;
                s->held_k = e->replicas;
                break;
            }
            hc__sched_remove_range(&pool->sched, hc__task(id, 0),
                                   hc__task(id, HC__TASK_SLOTS - 1));
            e->state = HC_JOB_RUNNING;
            hc__live_touch(pool, e);
            eids[ne] = id;
            ek[ne++] = e->replicas;
            taken += k;
            continue;
        }
        e->state = HC_JOB_RUNNING;
        hc__live_touch(pool, e);
        pool->running++;
        pool->counters.jobs_started++;
        ids[n++] = id;
        taken++;
    }
    pthread_mutex_unlock(&pool->mu);
    for (size_t i = 0; i < ne; i++)
        if (!reattach_ensemble(s, eids[i], ek[i]))
            hand_over_ensemble(s, eids[i], ek[i]);
    free(eids);
    free(ek);
    if (n == 0) {
        free(ids);
        return;
    }
    /* Sweep of each fresh job (0: none); re-attached ones leave the list. */
    int64_t *sweep = calloc(n, sizeof *sweep);
    bool *done = calloc(n, sizeof *done);
    int64_t *group = malloc(n * sizeof *group);
    if (!sweep || !done || !group) {
        for (size_t i = 0; i < n; i++)
            hand_over(s, &ids[i], 1);
        goto out;
    }
    for (size_t i = 0; i < n; i++) {
        hc_error e;
        if (reattach(s, ids[i])) {
            done[i] = true;
            pthread_mutex_lock(&pool->mu);
            pool->counters.slurm_in_flight = (int64_t)s->n;
            pthread_mutex_unlock(&pool->mu);
            continue;
        }
        if (hc_store_job_sweep_of(s->db, ids[i], &sweep[i], &e) != HC_OK)
            sweep[i] = 0;
    }
    for (size_t i = 0; i < n; i++) {
        if (done[i])
            continue;
        size_t g = 0;
        group[g++] = ids[i];
        done[i] = true;
        for (size_t j = i + 1; sweep[i] && j < n; j++)
            if (!done[j] && sweep[j] == sweep[i]) {
                group[g++] = ids[j];
                done[j] = true;
            }
        hand_over(s, group, g);
    }
out:
    free(sweep);
    free(done);
    free(group);
    free(ids);
}

/* ------------------------------------------------------------------ */
/* Poll                                                                  */

/* Split squeue's output (lines "ID|STATE|REASON|NAME") into lines,
 * keeping ours (name prefix); *lines malloc'ed, pointing into text. */
static size_t parse_squeue(hc__slurm *s, char *text, sq_line **lines)
{
    size_t cap = 0, n = 0;
    *lines = NULL;
    for (char *line = text; line && *line;) {
        char *next = strchr(line, '\n');
        if (next)
            *next++ = '\0';
        char *f[4] = {line, NULL, NULL, NULL};
        for (int k = 1; k < 4 && f[k - 1]; k++) {
            char *bar = strchr(f[k - 1], '|');
            if (bar) {
                *bar = '\0';
                f[k] = bar + 1;
            }
        }
        if (f[3] && strncmp(f[3], s->prefix, strlen(s->prefix)) == 0) {
            if (n == cap) {
                sq_line *g = hc__grow(*lines, &cap, sizeof *g, 64);
                if (!g)
                    break;
                *lines = g;
            }
            (*lines)[n++] = (sq_line){f[0], f[1], f[2], f[3]};
        }
        line = next;
    }
    return n;
}

/* States in which the job is still Slurm's (pending, running, or on its
 * way back to pending). */
static bool slurm_active(const char *st)
{
    static const char *const active[] = {
        "PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED",
        "REQUEUED", "REQUEUE_HOLD", "REQUEUE_FED", "RESIZING", "SIGNALING",
        "STAGE_OUT", "STOPPED", "RESV_DEL_HOLD", "POWER_UP_NODE"};
    for (size_t i = 0; i < sizeof active / sizeof active[0]; i++)
        if (strcmp(st, active[i]) == 0)
            return true;
    return false;
}

/* A job's line in the listing: by id when known, else (a re-attach
 * after a crash between sbatch and recording the id) by name and task. */
static sq_line *find_line(flight *fl, sq_line *lines, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        if (fl->job_id[0]) {
            if (strcmp(lines[i].job_id, fl->job_id) == 0)
                return &lines[i];
            continue;
        }
        if (strcmp(lines[i].name, fl->name) != 0)
            continue;
        const char *us = strchr(lines[i].job_id, '_');
        if (fl->task < 0 ? !us
                         : us && strtol(us + 1, NULL, 10) == fl->task &&
                               us[1 + strspn(us + 1, "0123456789")] == '\0')
            return &lines[i];
    }
    return NULL;
}

/* results.json present in the job's directory. */
static bool has_results(const flight *fl)
{
    char path[PATH_LEN + 16];
    snprintf(path, sizeof path, "%s/%s", fl->dir, HC_RUN_RESULTS_FILE);
    return access(path, F_OK) == 0;
}

/* The run's progress file into the live view (when it is newer). */
static void read_progress(hc__slurm *s, flight *fl)
{
    hc_run_progress rp;
    hc_error e;
    if (hc_run_progress_read(fl->dir, &rp, &e) != HC_OK ||
        rp.written_us == fl->progress_written_us)
        return;
    fl->progress_written_us = rp.written_us;
    pthread_mutex_lock(&s->pool->mu);
    hc__live *le = hc__live_find(s->pool, fl->id);
    if (le && fl->ensemble && le->reps && fl->task >= 0 &&
        fl->task < le->replicas) {
        /* The job's progress is the sum over its replicas, as local. */
        le->reps[fl->task] = rp.p;
        hc__live_sum(le);
        hc__live_touch(s->pool, le);
    } else if (le && !fl->ensemble) {
        le->progress = rp.p;
        hc__live_touch(s->pool, le);
    }
    pthread_mutex_unlock(&s->pool->mu);
}

/* The spool is not a second store: once a job is final its outputs go
 * (imported, or of no use).  A failed job keeps its spec, progress and
 * slurm.out for the diagnosis; a succeeded one keeps nothing. */
static void clean_dir(const flight *fl, bool keep_diagnosis)
{
    static const char *const big[] = {
        HC_RUN_ROWS_FILE, HC_RUN_CURVES_FILE, HC_RUN_CHECKPOINT_FILE,
        HC_RUN_RESULTS_FILE, "series.csv", "ke_density.csv",
        "grain_velocities.csv"};
    static const char *const small[] = {"spec.json", HC_RUN_PROGRESS_FILE,
                                        "slurm.out", "run.sh"};
    char path[PATH_LEN + 64];
    for (size_t k = 0; k < sizeof big / sizeof big[0]; k++) {
        snprintf(path, sizeof path, "%s/%s", fl->dir, big[k]);
        unlink(path);
    }
    /* curves/<name>.csv: the CSV copies of the curves. */
    snprintf(path, sizeof path, "%s/curves", fl->dir);
    DIR *d = opendir(path);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d))) {
            if (e->d_name[0] == '.')
                continue;
            char f[PATH_LEN + 400];
            snprintf(f, sizeof f, "%s/%s", path, e->d_name);
            unlink(f);
        }
        closedir(d);
        rmdir(path);
    }
    if (keep_diagnosis)
        return;
    for (size_t k = 0; k < sizeof small / sizeof small[0]; k++) {
        snprintf(path, sizeof path, "%s/%s", fl->dir, small[k]);
        unlink(path);
    }
    rmdir(fl->dir);
}

/* An ensemble job with no replica in flight any more: its directory's
 * spec and script go, and the directory, once no replica kept a
 * diagnosis there (a failed or cancelled replica's directory stays). */
static void clean_job_dir(hc__slurm *s, int64_t id)
{
    for (size_t j = 0; j < s->n; j++)
        if (s->f[j].id == id)
            return;
    char dir[PATH_LEN], path[PATH_LEN + 64];
    if (!job_dir(s, id, dir))
        return;
    DIR *d = opendir(dir);
    if (!d)
        return;
    bool kept = false;
    struct dirent *e;
    while ((e = readdir(d)))
        kept |= strncmp(e->d_name, "replica-", 8) == 0;
    closedir(d);
    if (kept)
        return;
    static const char *const files[] = {"spec.json", "run.sh"};
    for (size_t k = 0; k < sizeof files / sizeof files[0]; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, files[k]);
        unlink(path);
    }
    rmdir(dir);
}

/* Import a finished job's (or replica's) outputs; the flight ends either
 * way. */
static void import(hc__slurm *s, size_t i)
{
    flight *fl = &s->f[i];
    int64_t id = fl->id;
    bool ensemble = fl->ensemble;
    hc_job_state st = hc__import_job(s->pool, s->db, id,
                                     ensemble ? fl->task : -1, fl->dir);
    clean_dir(fl, st != HC_JOB_SUCCEEDED);
    flight_drop(s, i);
    if (ensemble)
        clean_job_dir(s, id);
}

/* End a flight's job, or its replica (with the progress its run last
 * wrote), in a final state. */
static void end_flight(hc__slurm *s, const flight *fl, hc_job_state state,
                       int code, const char *message)
{
    if (!fl->ensemble) {
        end_job(s, fl->id, state, code, message);
        return;
    }
    hc_run_progress rp;
    hc_error e;
    if (hc_run_progress_read(fl->dir, &rp, &e) != HC_OK)
        memset(&rp, 0, sizeof rp);
    hc__replica_end(s->pool, s->db, fl->id, fl->task, state, NULL, code,
                    message, &rp.p);
}

/* A job Slurm ended without results: failed with Slurm's word for it. */
static void slurm_failed(hc__slurm *s, size_t i, const char *state,
                         const char *reason)
{
    flight *fl = &s->f[i];
    char last[320], msg[1024];
    last_output_line(fl->dir, last, sizeof last);
    snprintf(msg, sizeof msg,
             "Slurm job %s %s%s%s%s%s%s", fl->job_id[0] ? fl->job_id : fl->name,
             state ? "ended " : "left the Slurm queue without results",
             state ? state : "", reason && *reason && strcmp(reason, "None")
                                     ? " (reason: " : "",
             reason && *reason && strcmp(reason, "None") ? reason : "",
             reason && *reason && strcmp(reason, "None") ? ")" : "",
             state ? "" : s->sacct_off
                              ? " (Slurm accounting is disabled: judged from "
                                "its output directory)"
                              : "");
    size_t len = strlen(msg);
    /* A full spool also swallows the run's own message (slurm.out is on
     * it): say so from here. */
    struct statvfs vs;
    if (statvfs(s->root, &vs) == 0) {
        double free_b = (double)vs.f_bavail * (double)vs.f_frsize;
        double total = (double)vs.f_blocks * (double)vs.f_frsize;
        char b1[64];
        if (free_b < 16.0 * 1048576 || free_b < 0.01 * total) {
            snprintf(msg + len, sizeof msg - len,
                     "; the spool directory (%s) is full: %s free",
                     s->cfg->spool_dir, hc__bytes_text(free_b, b1));
            len = strlen(msg);
        }
    }
    if (last[0])
        snprintf(msg + len, sizeof msg - len, "; its last output: %s", last);
    else if (!state)
        snprintf(msg + len, sizeof msg - len,
                 "; its output (%s/slurm.out) says nothing", fl->dir);
    int64_t id = fl->id;
    bool ensemble = fl->ensemble;
    /* A replica that failed stops its siblings (hc__replica_end: their
     * array is cancelled at the next turn) and fails the job. */
    end_flight(s, fl, HC_JOB_FAILED, HC_EIO, msg);
    clean_dir(fl, true);
    flight_drop(s, i);
    if (ensemble)
        clean_job_dir(s, id);
}

/* An ensemble none of whose tasks Slurm knows and none of which left
 * results (a crash between recording its name and sbatch): every replica
 * of it back to the queue, the job handed over afresh as one array. */
static void resubmit_ensemble(hc__slurm *s, int64_t id)
{
    hc_pool *pool = s->pool;
    pthread_mutex_lock(&pool->mu);
    for (size_t j = s->n; j-- > 0;)
        if (s->f[j].id == id) {
            s->f[j] = s->f[--s->n];
            pool->running--;
        }
    pool->counters.slurm_in_flight = (int64_t)s->n;
    pthread_mutex_unlock(&pool->mu);
    hc_error e;
    hc_job job;
    if (hc_store_job_executor_local(s->db, id, &e) != HC_OK ||
        hc_store_replicas_requeue(s->db, id, &e) != HC_OK ||
        hc_store_job_requeue(s->db, id, &e) != HC_OK ||
        hc_store_job_get(s->db, id, false, &job, &e) != HC_OK) {
        end_job(s, id, HC_JOB_FAILED, HC_EIO, e.message);
        drop_live(s, id);
        return;
    }
    pthread_mutex_lock(&pool->mu);
    queue_again_locked(pool, id, job.owner_id);
    pthread_mutex_unlock(&pool->mu);
    hc_job_clear(&job);
}

/* Not in Slurm's queue and no results: never accepted (a crash between
 * recording the name and sbatch): back to the queue, handed over afresh. */
static void resubmit(hc__slurm *s, size_t i)
{
    flight *fl = &s->f[i];
    hc_error e;
    int64_t id = fl->id;
    hc_job job;
    if (hc_store_job_executor_local(s->db, id, &e) != HC_OK ||
        hc_store_job_requeue(s->db, id, &e) != HC_OK ||
        hc_store_job_get(s->db, id, false, &job, &e) != HC_OK) {
        end_job(s, id, HC_JOB_FAILED, HC_EIO, e.message);
        flight_drop(s, i);
        return;
    }
    s->f[i] = s->f[--s->n];
    hc_pool *pool = s->pool;
    pthread_mutex_lock(&pool->mu);
    pool->running--;
    queue_again_locked(pool, id, job.owner_id);
    pool->counters.slurm_in_flight = (int64_t)s->n;
    pthread_mutex_unlock(&pool->mu);
    hc_job_clear(&job);
}

/* A job in flight that left Slurm's queue without results. */
typedef struct gone_job {
    int64_t id;
    int task;
    char state[32], exit_code[16];   /* sacct's, "" when unknown */
} gone_job;

/* The final states of gone jobs from sacct (one call for all of them),
 * unless accounting is known to be disabled (the one-node CI cluster:
 * AccountingStorageType=accounting_storage/none): then, and whenever sacct
 * fails, each is judged from its output directory alone.  A disabled
 * accounting is learnt from sacct's own answer, once. */
static void settle_gone(hc__slurm *s, gone_job *g, size_t n)
{
    if (!s->sacct_off) {
        hc__textbuf ids;
        hc__textbuf_init(&ids, 1u << 20);
        hc__textbuf_append(&ids, "--jobs=", 7);
        for (size_t k = 0; k < n; k++)
            for (size_t i = 0; i < s->n; i++)
                if (s->f[i].id == g[k].id && s->f[i].task == g[k].task)
                    hc__textbuf_printf(&ids, "%s%s", k ? "," : "",
                                       s->f[i].job_id);
        const char *argv[] = {"sacct", "--noheader", "--parsable2",
                              "--allocations", ids.data ? ids.data : "",
                              "--format=JobID,State,ExitCode", NULL};
        hc__slurm_out o;
        hc_error e;
        int rc = ids.failed ? HC_ENOMEM
                            : hc__slurm_run(argv, CMD_TIMEOUT_S, 1u << 20, &o,
                                            &e);
        if (rc != HC_ENOMEM)
            count_call(s, &s->pool->counters.slurm_sacct_calls);
        if (rc == HC_OK && o.exit_status == 0) {
            for (char *line = o.out.data; line && *line;) {
                char *next = strchr(line, '\n');
                if (next)
                    *next++ = '\0';
                char *f1 = strchr(line, '|'), *f2 = f1 ? strchr(f1 + 1, '|')
                                                       : NULL;
                if (f2) {
                    *f1++ = '\0';
                    *f2++ = '\0';
                    for (size_t k = 0; k < n; k++)
                        for (size_t i = 0; i < s->n; i++)
                            if (s->f[i].id == g[k].id &&
                                s->f[i].task == g[k].task &&
                                strcmp(s->f[i].job_id, line) == 0) {
                                /* "CANCELLED by 0": the first word. */
                                snprintf(g[k].state, sizeof g[k].state,
                                         "%.*s", (int)strcspn(f1, " "), f1);
                                snprintf(g[k].exit_code,
                                         sizeof g[k].exit_code, "%s", f2);
                            }
                }
                line = next;
            }
        } else if (rc == HC_OK && (strstr(o.err.data, "accounting storage "
                                          "is disabled") ||
                                   strstr(o.out.data, "accounting storage "
                                          "is disabled"))) {
            s->sacct_off = true;
            fprintf(stderr, "hertzchaind: Slurm accounting is disabled (sacct: "
                    "%s); jobs that leave the queue are judged from their "
                    "output directories\n", "accounting storage is disabled");
        } else if (rc != HC_ENOMEM) {
            fprintf(stderr, "hertzchaind: sacct failed (%s); judging from "
                    "the output directories\n",
                    rc != HC_OK ? e.message : o.err.data);
        }
        if (rc != HC_ENOMEM)
            hc__slurm_out_clear(&o);
        hc__textbuf_finish(&ids);
    }
    for (size_t k = 0; k < n; k++) {
        for (size_t i = 0; i < s->n; i++) {
            if (s->f[i].id != g[k].id || s->f[i].task != g[k].task)
                continue;
            if (has_results(&s->f[i])) {
                import(s, i);
            } else if (g[k].state[0]) {
                char why[64];
                snprintf(why, sizeof why, "exit code %s, from sacct",
                         g[k].exit_code);
                slurm_failed(s, i, g[k].state, why);
            } else {
                slurm_failed(s, i, NULL, NULL);
            }
            break;
        }
    }
}

/* One squeue for every job in flight, then each job resolved. */
static void poll_jobs(hc__slurm *s)
{
    char uflag[96];
    snprintf(uflag, sizeof uflag, "--user=%s", s->user);
    const char *argv[] = {"squeue", "--noheader", "--array", "--states=all",
                          uflag, "--format=%i|%T|%r|%j", NULL};
    hc__slurm_out o;
    hc_error e;
    int rc = hc__slurm_run(argv, CMD_TIMEOUT_S, SQUEUE_MAX_OUT, &o, &e);
    count_call(s, &s->pool->counters.slurm_squeue_calls);
    s->last_call_s = o.duration_s;
    if (rc != HC_OK || o.exit_status != 0) {
        /* The controller is away: nothing is concluded; the next poll
         * tries again (5x this call's duration later at least). */
        fprintf(stderr, "hertzchaind: squeue failed: %s\n",
                rc != HC_OK ? e.message : o.err.data);
        hc__slurm_out_clear(&o);
        return;
    }
    sq_line *lines = NULL;
    size_t nl = parse_squeue(s, o.out.data, &lines);
    /* Found by name after a restart: ids recorded now.  An ensemble's
     * array is one sbatch: one task found names its siblings' ids too (a
     * sibling then missing from the listing has left Slurm). */
    for (size_t i = 0; i < s->n; i++) {
        flight *fl = &s->f[i];
        sq_line *l = fl->job_id[0] ? NULL : find_line(fl, lines, nl);
        if (!l)
            continue;
        snprintf(fl->job_id, sizeof fl->job_id, "%s", l->job_id);
        char base[32];
        snprintf(base, sizeof base, "%.*s", (int)strcspn(l->job_id, "_"),
                 l->job_id);
        if (hc_store_job_slurm_set_id(s->db, fl->id,
                                      fl->ensemble ? base : fl->job_id, &e)
            != HC_OK)
            fprintf(stderr, "hertzchaind: job %lld: %s\n",
                    (long long)fl->id, e.message);
        for (size_t j = 0; fl->ensemble && j < s->n; j++)
            if (s->f[j].id == fl->id && !s->f[j].job_id[0])
                snprintf(s->f[j].job_id, sizeof s->f[j].job_id, "%s_%d",
                         base, s->f[j].task);
    }
    int64_t again[16];
    size_t nagain = 0;
    gone_job gone[256];
    size_t ngone = 0;
    for (size_t i = s->n; i-- > 0;) {
        flight *fl = &s->f[i];
        sq_line *l = find_line(fl, lines, nl);
        if (l) {
            fl->missing = 0;
            snprintf(fl->state, sizeof fl->state, "%s", l->state);
            if (slurm_active(l->state)) {
                if (strcmp(l->state, "RUNNING") == 0 ||
                    strcmp(l->state, "COMPLETING") == 0)
                    read_progress(s, fl);
            } else if (strcmp(l->state, "COMPLETED") == 0 && has_results(fl)) {
                import(s, i);
            } else {
                slurm_failed(s, i, l->state, l->reason);
            }
            continue;
        }
        if (has_results(fl)) {
            import(s, i);
        } else if (!fl->job_id[0] && !fl->ensemble) {
            resubmit(s, i);
        } else if (!fl->job_id[0]) {
            /* Handed over afresh as a whole, after this loop. */
            bool listed = false;
            for (size_t k = 0; k < nagain && !listed; k++)
                listed = again[k] == fl->id;
            if (!listed && nagain < sizeof again / sizeof again[0])
                again[nagain++] = fl->id;
        } else if (++fl->missing >= MISSING_POLLS &&
                   ngone < sizeof gone / sizeof gone[0]) {
            /* Gone from the queue without results: settled below, by
             * sacct where accounting is enabled (one call for all). */
            memset(&gone[ngone], 0, sizeof gone[ngone]);
            gone[ngone].id = fl->id;
            gone[ngone++].task = fl->task;
        }
    }
    for (size_t k = 0; k < nagain; k++)
        resubmit_ensemble(s, again[k]);
    if (ngone > 0)
        settle_gone(s, gone, ngone);
    free(lines);
    hc__slurm_out_clear(&o);
}

/* Cancel requests on jobs in flight: one scancel each, then cancelled. */
static void cancel_jobs(hc__slurm *s)
{
    for (size_t i = s->n; i-- > 0;) {
        flight *fl = &s->f[i];
        pthread_mutex_lock(&s->pool->mu);
        hc__live *le = hc__live_find(s->pool, fl->id);
        bool cancel = le && le->cancel;
        pthread_mutex_unlock(&s->pool->mu);
        if (!cancel || !fl->job_id[0])
            continue;   /* an unknown id is learnt at the next poll */
        /* An ensemble: one scancel of its array ends every replica. */
        char target[32];
        snprintf(target, sizeof target, "%.*s",
                 fl->ensemble ? (int)strcspn(fl->job_id, "_")
                              : (int)strlen(fl->job_id), fl->job_id);
        bool all_known = true;
        for (size_t j = 0; fl->ensemble && j < s->n; j++)
            all_known &= s->f[j].id != fl->id || s->f[j].job_id[0] != '\0';
        if (!all_known)
            continue;
        const char *argv[] = {"scancel", target, NULL};
        hc__slurm_out o;
        hc_error e;
        int rc = hc__slurm_run(argv, CMD_TIMEOUT_S, 4096, &o, &e);
        count_call(s, &s->pool->counters.slurm_scancel_calls);
        if (rc != HC_OK || o.exit_status != 0) {
            /* Already gone from Slurm (it ended meanwhile): the next poll
             * settles it by its results. */
            fprintf(stderr, "hertzchaind: scancel %s: %s\n", fl->job_id,
                    rc != HC_OK ? e.message : o.err.data);
            hc__slurm_out_clear(&o);
            if (rc != HC_OK)
                continue;
        } else {
            hc__slurm_out_clear(&o);
        }
        /* The run may write for a moment after scancel: its small files
         * stay, the big ones are unlinked (their space freed when it
         * exits). */
        if (!fl->ensemble) {
            end_job(s, fl->id, HC_JOB_CANCELLED, 0, NULL);
            clean_dir(fl, true);
            flight_drop(s, i);
            continue;
        }
        int64_t id = fl->id;
        for (size_t j = s->n; j-- > 0;) {
            if (s->f[j].id != id)
                continue;
            end_flight(s, &s->f[j], HC_JOB_CANCELLED, 0, NULL);
            clean_dir(&s->f[j], true);
            flight_drop(s, j);
        }
        clean_job_dir(s, id);
        i = s->n;   /* flights moved: look at them all again */
    }
}

/* Any cancel request pending on a job in flight (under mu). */
static bool cancel_pending(hc__slurm *s)
{
    for (size_t i = 0; i < s->n; i++) {
        hc__live *le = hc__live_find(s->pool, s->f[i].id);
        if (le && le->cancel && s->f[i].job_id[0])
            return true;
    }
    return false;
}

void *hc__slurm_main(void *arg)
{
    hc__slurm *s = arg;
    hc_pool *pool = s->pool;
    int64_t seen_total = -1;
    double changed_s = 0, waiting_since = 0;
    s->next_poll_s = hc__now_monotonic() + pool->cfg.slurm.poll_s;
    for (;;) {
        double now = hc__now_monotonic();
        pthread_mutex_lock(&pool->mu);
        bool stopping = pool->stopping;
        bool paused = pool->paused;
        int64_t total = paused ? 0 : pool->sched.total;
        bool cancels = cancel_pending(s);
        pthread_mutex_unlock(&pool->mu);
        if (stopping)
            break;
        /* Hand over once the queue has been still for SETTLE_S (a sweep's
         * runs arrive one by one), or SETTLE_MAX_S after it first had
         * something. */
        bool hand = false;
        if (total > 0) {
            if (total != seen_total)
                changed_s = now;
            if (waiting_since == 0)
                waiting_since = now;
            hand = now - changed_s >= SETTLE_S ||
                   now - waiting_since >= SETTLE_MAX_S;
        } else {
            waiting_since = 0;
        }
        seen_total = total;
        /* An ensemble held back goes first, once it fits; until then
         * nothing behind it is handed over (it would never fit). */
        bool room = (size_t)pool->cfg.slurm.max_in_flight > s->n &&
                    (!s->held || held_fits(s));
        if (s->held && held_fits(s) && !paused)
            hand = true;
        if (hand && room) {
            take_jobs(s);
            waiting_since = 0;
            seen_total = -1;
            continue;
        }
        if (cancels)
            cancel_jobs(s);
        now = hc__now_monotonic();
        if (s->n > 0 && (s->poll_now || now >= s->next_poll_s)) {
            s->poll_now = false;
            poll_jobs(s);
            double interval = pool->cfg.slurm.poll_s;
            if (5 * s->last_call_s > interval)
                interval = 5 * s->last_call_s;
            s->next_poll_s = hc__now_monotonic() + interval;
            pthread_mutex_lock(&pool->mu);
            pool->counters.slurm_poll_interval_s = interval;
            pthread_mutex_unlock(&pool->mu);
            continue;
        }
        /* Sleep until the next poll, a settle deadline, or a change
         * (a submission, a cancel, the stop). */
        double until = s->n > 0 ? s->next_poll_s : now + 3600;
        if (total > 0) {
            double settle = changed_s + SETTLE_S;
            double cap = waiting_since + SETTLE_MAX_S;
            double t = settle < cap ? settle : cap;
            if (room && t < until)
                until = t;
        }
        if (until < now + 0.01)
            until = now + 0.01;
        struct timespec dl;
        clock_gettime(CLOCK_MONOTONIC, &dl);
        double wait = until - now;
        dl.tv_sec += (time_t)wait;
        dl.tv_nsec += (long)((wait - (double)(time_t)wait) * 1e9);
        if (dl.tv_nsec >= 1000000000L) {
            dl.tv_sec++;
            dl.tv_nsec -= 1000000000L;
        }
        pthread_mutex_lock(&pool->mu);
        if (!pool->stopping)
            pthread_cond_timedwait(&pool->change_cv, &pool->mu, &dl);
        pthread_mutex_unlock(&pool->mu);
    }
    return NULL;
}
