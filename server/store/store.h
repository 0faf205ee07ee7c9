/* hertzchain — the daemon's SQLite store: users and tokens, jobs, recorded
 * streams (chunked BLOBs), curves and results.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Threading: an hc_store is ONE SQLite connection and must be used by one
 * thread at a time.  Every worker and every HTTP handler thread opens its
 * own (hc_store_open) or borrows one from an hc_store_pool.  The database
 * runs in WAL mode with busy_timeout = 10 s and synchronous = FULL (every
 * committed write, job-state changes included, is on disk when the call
 * returns); every write is one BEGIN IMMEDIATE transaction, so a call
 * either applies completely or leaves the database unchanged.
 *
 * Schema: the numbered files schema/migrations/NNNN_*.sql are embedded in
 * the binary at build time (server/common/embed_files.c generates a C table
 * from them), so a binary can never run against SQL it was not built with.
 * hc_store_open applies the missing ones, each in its own transaction, and
 * records them in the table schema_migrations(version, name, applied_us).
 * A database whose schema is newer than the binary is refused.
 *
 * Single daemon: hc_store_lock_new takes an exclusive flock on the
 * database file itself, so the lock follows the file's identity (device and
 * inode) whatever path, link or mount reaches it; a second daemon on the
 * same database gets HC_STORE_ELOCKED with a message naming the pid that
 * holds it.  The
 * command-line user tools do not take the lock: WAL lets them write while
 * the daemon runs.
 *
 * Errors: every fallible call returns HC_OK or a status (hc_status from
 * hertzchain/error.h or one of the HC_STORE_E* codes below) and fills err.
 *
 * Times are int64 microseconds since the Unix epoch (UTC), 0 meaning
 * "not yet" (SQL NULL); hc_store_time_iso formats them for the API.
 */
#ifndef HC_STORE_H
#define HC_STORE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "common/status.h"
#include "hertzchain/error.h"
#include "hertzchain/spec.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes of the store beyond hc_status: HC_STORE_ENOTFOUND (no such
 * user, job, stream or curve), HC_STORE_ECONFLICT (name taken, or wrong
 * state for this), HC_STORE_EUNAUTHORIZED (unknown, malformed or revoked
 * token), HC_STORE_ELOCKED (another daemon holds the database),
 * HC_STORE_EBUSY (SQLITE_BUSY past busy_timeout), HC_STORE_ESCHEMA (schema
 * newer than this binary, or a recorded migration differs).  They are rows
 * of the one status table (common/status.h), which also says what HTTP
 * reply each becomes; hc_server_status_name names any of them. */

/* ------------------------------------------------------------------ */
/* Time                                                                */

/* Now, in µs since the epoch (CLOCK_REALTIME). */
int64_t hc_store_now_us(void);

/* Format t_us as "2026-12-13T11:02:03Z" (whole seconds, UTC) into buf,
 * which must hold at least HC_STORE_TIME_ISO_LEN bytes.  Returns buf. */
#define HC_STORE_TIME_ISO_LEN 32
char *hc_store_time_iso(int64_t t_us, char *buf);

/* ------------------------------------------------------------------ */
/* The single-daemon lock                                               */

typedef struct hc_store_lock hc_store_lock;

/* Take an exclusive flock on the database file itself (created 0600,
 * empty, when missing; callers check first whether it may be created).
 * Returns NULL with HC_STORE_ELOCKED and a message like "database
 * ./hertzchain.db (device 8:1, inode 1234) is in use by another hertzchaind
 * (pid 1234), under this or another path; stop it first" when another open
 * file holds it (another process, or another call in this one), or HC_EIO.
 * The lock lasts until hc_store_lock_free or the process ends (kill -9
 * included: the kernel drops it with the descriptor). */
hc_store_lock *hc_store_lock_new(const char *db_path, hc_error *err);

/* Release the lock.  Accepts NULL. */
void hc_store_lock_free(hc_store_lock *lock);

/* What may be at a database path before a daemon serves it. */
typedef enum hc_store_file_mode {
    HC_STORE_FILE_EXISTING,   /* only an existing hertzchain database */
    HC_STORE_FILE_OR_NEW,     /* that, or nothing yet (created) */
    HC_STORE_FILE_INIT        /* --init: nothing yet or a 0-byte file,
                                 never an existing database */
} hc_store_file_mode;

/* Check, before anything opens or writes it, that path holds what mode
 * allows: a regular file starting with SQLite's header and, when it has
 * tables, hertzchain's schema_migrations among them.  *is_new (may be
 * NULL) tells whether a new database will be made there.  Refusals are
 * HC_EINVAL (a usage matter: nothing there, --init on a database) or
 * HC_EIO (a 0-byte, non-SQLite or foreign file), each with a message that
 * says what was found and what to do; nothing is written. */
int hc_store_check_file(const char *path, hc_store_file_mode mode,
                        bool *is_new, hc_error *err);

/* PRAGMA quick_check (max_seconds > 0: stopped after that long) or, with
 * max_seconds == 0, the full PRAGMA integrity_check, on a connection of its
 * own opened read-only.  HC_OK with *finished false when the time ran out;
 * HC_EIO when the database is damaged, the message quoting the first
 * problems and naming the repair. */
int hc_store_check_integrity(const char *path, double max_seconds,
                             bool *finished, hc_error *err);

/* An online backup (`hertzchaind backup`, store/backup.c): the database
 * as it was at one commit, copied with SQLite's backup API in a single
 * read transaction while a daemon goes on serving it (WAL: the reader
 * neither blocks its writers nor sees their later commits).  Takes no
 * single-daemon lock.  Writes out_path.partial (created exclusively,
 * 0600), checks it with PRAGMA quick_check, fsyncs it and renames it to
 * out_path, which must not exist (never replaced); on failure nothing is
 * left at out_path.  HC_EINVAL (out_path exists, a path problem, db_path
 * not a hertzchain database) or HC_EIO, err naming the path. */
typedef struct hc_store_backup_stats {
    int pages;              /* pages copied */
    int page_size;          /* bytes per page */
    int64_t jobs;           /* rows of jobs in the copy */
    int64_t running;        /* of them queued or running at the snapshot */
    double seconds;         /* wall time of the whole backup */
} hc_store_backup_stats;

int hc_store_backup(const char *db_path, const char *out_path,
                    hc_store_backup_stats *stats, hc_error *err);

/* ------------------------------------------------------------------ */
/* Connections                                                          */

typedef struct hc_store hc_store;

/* Open a connection to the database at path (created when missing), set
 * WAL, busy_timeout, synchronous = FULL and foreign_keys, and apply the
 * embedded migrations that are missing (concurrent opens are safe: the
 * migration check runs under BEGIN IMMEDIATE).  Returns NULL with err
 * filled (HC_EIO, HC_STORE_ESCHEMA, HC_ENOMEM).  The caller owns the
 * connection; free it with hc_store_close in the thread that used it. */
hc_store *hc_store_open(const char *path, hc_error *err);

/* Close a connection.  Accepts NULL. */
void hc_store_close(hc_store *db);

/* The path the connection was opened with; valid until hc_store_close. */
const char *hc_store_path(const hc_store *db);

/* Schema version of the database (highest applied migration), and the
 * highest one embedded in this binary. */
int hc_store_schema_version(hc_store *db, hc_error *err);
int hc_store_schema_latest(void);

/* A small pool of connections for the HTTP handler threads: get returns
 * an idle connection or opens a new one (never blocks on other threads);
 * put returns it (at most max_idle are kept open, the rest closed). */
typedef struct hc_store_pool hc_store_pool;

/* Returns NULL with err filled when the first connection cannot be
 * opened (that open also applies the migrations). */
hc_store_pool *hc_store_pool_new(const char *path, size_t max_idle,
                                 hc_error *err);
/* Closes every idle connection.  All borrowed ones must have been put
 * back.  Accepts NULL. */
void hc_store_pool_free(hc_store_pool *pool);
/* Borrow a connection; NULL with err filled on failure.  Thread-safe. */
hc_store *hc_store_pool_get(hc_store_pool *pool, hc_error *err);
/* Give it back (NULL is ignored).  Thread-safe. */
void hc_store_pool_put(hc_store_pool *pool, hc_store *db);

/* ------------------------------------------------------------------ */
/* Users and tokens                                                     */

/* Names: 1–63 characters of [A-Za-z0-9_.-], not starting with '.' or '-'. */
#define HC_USER_NAME_MAX 64
/* Tokens are 32 random bytes (/dev/urandom) shown as 64 lowercase hex
 * characters; only their SHA-256 is stored (tokens.hash, hex). */
#define HC_TOKEN_HEX_LEN 64

typedef struct hc_user {
    int64_t id;
    char name[HC_USER_NAME_MAX];
    bool admin;
    bool revoked;
    int64_t created_us;
} hc_user;

/* Check a user name; HC_EINVAL naming field (e.g. "/name") when bad. */
int hc_store_user_name_check(const char *name, const char *field,
                             hc_error *err);

/* Create a user and its first token.  token_out receives the token (NUL-
 * terminated), the only time it exists outside the caller; user_out (may
 * be NULL) the new row.  HC_EINVAL for a bad name (field "/name"),
 * HC_STORE_ECONFLICT when the name exists. */
int hc_store_user_add(hc_store *db, const char *name, bool admin,
                      char token_out[HC_TOKEN_HEX_LEN + 1], hc_user *user_out,
                      hc_error *err);

/* Look a user up by name; HC_STORE_ENOTFOUND when missing. */
int hc_store_user_get(hc_store *db, const char *name, hc_user *out,
                      hc_error *err);

/* Look a user up by id; HC_STORE_ENOTFOUND when missing. */
int hc_store_user_get_by_id(hc_store *db, int64_t id, hc_user *out,
                            hc_error *err);

/* Every user, ordered by name.  *out is a malloc'ed array of *count users
 * owned by the caller (free()); NULL when there are none. */
int hc_store_user_list(hc_store *db, hc_user **out, size_t *count,
                       hc_error *err);

/* Revoke a user, in one transaction: the user is marked revoked, every
 * token of it is deleted (so they stop working at once) and every queued
 * job of it is cancelled (*queued_cancelled, may be NULL, counts them).
 * Jobs already running are the caller's to stop: a daemon's pool through
 * hc_pool_user_revoke, and every runner checks hc_store_job_owner_revoked
 * at its checkpoints, so a revoke made by another process (`hertzchaind
 * user revoke`) stops them too.  Stored jobs and rows stay.  out (may be
 * NULL) receives the updated row.  HC_STORE_ENOTFOUND when missing;
 * revoking a revoked user is not an error. */
int hc_store_user_revoke(hc_store *db, const char *name, hc_user *out,
                         int64_t *queued_cancelled,
                         hc_error *err);

/* *revoked: whether job id's owner is revoked (HC_STORE_ENOTFOUND when the
 * job is gone).  A read, cheap enough for every checkpoint. */
int hc_store_job_owner_revoked(hc_store *db, int64_t id, bool *revoked,
                               hc_error *err);

/* Issue another token for a user (the old ones keep working).
 * HC_STORE_ENOTFOUND when missing, HC_STORE_ECONFLICT when revoked. */
int hc_store_token_new(hc_store *db, const char *name,
                       char token_out[HC_TOKEN_HEX_LEN + 1], hc_error *err);

/* Who a bearer token belongs to.  HC_STORE_EUNAUTHORIZED (message "invalid
 * token", nothing more revealed) for a malformed, unknown or revoked token.
 * Compares hashes only; never stores or logs the token. */
int hc_store_authenticate(hc_store *db, const char *token, hc_user *out,
                          hc_error *err);

/* First start: when the users table is empty, create user admin_name with
 * the admin flag and a token, atomically (two daemons racing cannot both
 * create one).  *created tells whether it happened; token_out then holds
 * the token (the serve command prints it and writes the token file).
 * When users exist nothing changes and *created is false. */
int hc_store_bootstrap(hc_store *db, const char *admin_name, bool *created,
                       char token_out[HC_TOKEN_HEX_LEN + 1], hc_user *user_out,
                       hc_error *err);

/* ------------------------------------------------------------------ */
/* Jobs                                                                 */

typedef enum hc_job_state {
    HC_JOB_QUEUED = 0,
    HC_JOB_RUNNING = 1,
    HC_JOB_SUCCEEDED = 2,
    HC_JOB_FAILED = 3,
    HC_JOB_CANCELLED = 4
} hc_job_state;
#define HC_JOB_STATE_COUNT 5
_Static_assert(HC_JOB_CANCELLED + 1 == HC_JOB_STATE_COUNT,
               "HC_JOB_STATE_COUNT counts every hc_job_state (state names)");

/* "queued", "running", … ; "unknown" out of range. */
const char *hc_job_state_name(int state);
/* Inverse of hc_job_state_name; -1 when unknown. */
int hc_job_state_from_name(const char *name);
/* True for succeeded, failed and cancelled. */
bool hc_job_state_final(int state);

/* Progress as last stored (at every checkpoint and at the end).  While a
 * job runs the pool has fresher figures in memory (hc_pool_live). */
typedef struct hc_job_progress {
    int64_t steps, steps_total;
    double fraction;            /* steps / steps_total, 0..1 */
    double t_us;                /* simulated time reached */
    double steps_per_s;
    double eta_s;
    double energy_rel_error;
} hc_job_progress;

/* Where a job runs (migration 5): the daemon's worker threads, or one
 * Slurm batch job (jobs/slurm.h). */
typedef enum hc_job_executor {
    HC_EXECUTOR_LOCAL = 0,
    HC_EXECUTOR_SLURM = 1
} hc_job_executor;

/* A row of the jobs table (with the owner's name joined in). */
typedef struct hc_job {
    int64_t id;
    int64_t owner_id;
    char owner[HC_USER_NAME_MAX];
    char name[HC_SPEC_NAME_MAX];
    hc_job_state state;
    int64_t created_us, started_us, finished_us;   /* 0 = not yet */
    char spec_hash[65];         /* hc_spec_canonical_hash */
    bool cache;                 /* the spec's "cache" flag */
    double size;                /* grains × steps, as checked at submit */
    int64_t cached_from;        /* 0, or the succeeded job reused */
    int error_code;             /* hc status of a failed job, else 0 */
    char *error;                /* malloc'ed message of a failed job, or
                                   NULL */
    char *spec_json;            /* malloc'ed canonical spec (hc_spec_to_json
                                   dumped compact), or NULL when the call
                                   was asked to leave it out */
    hc_job_progress progress;
    int64_t checkpoint_step;    /* step of the stored checkpoint, or -1 */
    hc_job_executor executor;   /* where it runs or ran */
    char slurm_job_id[32];      /* "1234" or "1234_5" (array task), or ""
                                   (local, or not yet accepted by sbatch) */
    char canonical_key[65];     /* hc_canonical_of's key, "" when none */
    int64_t derived_from;       /* 0, or the job whose results this job's
                                   rescale (-1 once hidden from a viewer
                                   who does not own that job) */
    char derived_scales[512];   /* JSON of the factors, "" unless derived */
} hc_job;

/* Free the strings of a job and zero it.  Accepts NULL. */
void hc_job_clear(hc_job *job);

/* Insert a queued job.  spec_json is the canonical spec text, spec_hash its
 * canonical hash, size grains × steps.  *id_out receives the new id.
 * HC_STORE_ENOTFOUND when the owner does not exist, HC_STORE_ECONFLICT when
 * it is revoked, HC_EINVAL on a NULL/empty argument (nothing inserted). */
int hc_store_job_insert(hc_store *db, int64_t owner_id, const char *name,
                        const char *spec_json, const char *spec_hash,
                        bool cache, double size, int64_t *id_out,
                        hc_error *err);

/* Insert a job that succeeds at once from the cache: state succeeded,
 * started = finished = now, cached_from = from_id, its results JSON copied
 * from from_id (streams and curves are read through cached_from, not
 * copied).  HC_STORE_ECONFLICT when from_id is not a succeeded job. */
int hc_store_job_insert_cached(hc_store *db, int64_t owner_id,
                               const char *name, const char *spec_json,
                               const char *spec_hash, double size,
                               int64_t from_id, int64_t *id_out,
                               hc_error *err);

/* The newest succeeded job with this canonical hash that is not itself a
 * cache hit, or 0 when there is none (then HC_OK too). */
int hc_store_job_find_cached(hc_store *db, const char *spec_hash,
                             int64_t *id_out, hc_error *err);

/* Read a job.  with_spec: fill spec_json.  HC_STORE_ENOTFOUND when
 * missing.  The caller clears *out with hc_job_clear. */
int hc_store_job_get(hc_store *db, int64_t id, bool with_spec, hc_job *out,
                     hc_error *err);

/* A page of the job list, newest first (id descending). */
typedef struct hc_job_filter {
    int64_t owner_id;   /* 0: every owner (admins) */
    int state;          /* an hc_job_state, or -1 for any */
    size_t limit;       /* 1..200; 0 means 50 */
    int64_t cursor;     /* 0: from the newest; else ids < cursor */
} hc_job_filter;

/* *out: malloc'ed array of *count jobs without spec_json (free each with
 * hc_job_clear, then free the array; hc_job_list_free does both).
 * *next_cursor: the cursor of the next page, 0 when this was the last. */
int hc_store_job_list(hc_store *db, const hc_job_filter *filter,
                      hc_job **out, size_t *count, int64_t *next_cursor,
                      hc_error *err);
void hc_job_list_free(hc_job *jobs, size_t count);

/* Number of jobs in each state (counts[state]); owner_id 0 = everyone. */
int hc_store_job_counts(hc_store *db, int64_t owner_id,
                        int64_t counts[HC_JOB_STATE_COUNT], hc_error *err);

/* Queued jobs of one owner (for the per-user queue limit). */
int hc_store_job_queued_count(hc_store *db, int64_t owner_id,
                              int64_t *count, hc_error *err);

/* Ids of the jobs in a state, oldest first; *ids malloc'ed (free()). */
int hc_store_job_ids_in_state(hc_store *db, hc_job_state state,
                              int64_t **ids, int64_t **owners, size_t *count,
                              hc_error *err);

/* State transitions; each is one durable transaction that only applies
 * from the state it names, else HC_STORE_ECONFLICT (nothing changed).
 *   queued → running      (start: started_us = now unless already set by
 *                          an earlier, interrupted attempt)
 *   queued → cancelled    (cancel before it ran)
 *   running → queued      (start-up recovery of a job a crash left running)
 *   running → succeeded / failed / cancelled (finish)
 * hc_store_job_finish stores results_json (succeeded only, may be NULL
 * otherwise), the error code and message (failed only) and the progress,
 * and deletes the checkpoint, all in one transaction. */
int hc_store_job_start(hc_store *db, int64_t id, hc_error *err);
int hc_store_job_cancel_queued(hc_store *db, int64_t id, hc_error *err);
int hc_store_job_requeue(hc_store *db, int64_t id, hc_error *err);
int hc_store_job_finish(hc_store *db, int64_t id, hc_job_state state,
                        const char *results_json, int error_code,
                        const char *error_message,
                        const hc_job_progress *progress, hc_error *err);

/* The Slurm side of a job (executor.c).  name: the Slurm job name it was
 * handed over under ("" when never); task: its index in that job array,
 * -1 for a single job; job_id: Slurm's id, "" until sbatch answered. */
typedef struct hc_job_slurm {
    hc_job_executor executor;
    char name[96];
    int task;
    char job_id[32];
} hc_job_slurm;

/* Read it; HC_STORE_ENOTFOUND when no such job. */
int hc_store_job_slurm_get(hc_store *db, int64_t id, hc_job_slurm *out,
                           hc_error *err);
/* queued → running, executor slurm, under Slurm job name (task -1: not an
 * array), slurm_job_id cleared: one transaction, done BEFORE sbatch, so
 * that a crash after sbatch finds the job by name (HC_STORE_ECONFLICT when
 * it is not queued). */
int hc_store_job_slurm_handover(hc_store *db, int64_t id, const char *name,
                                int task, hc_error *err);
/* queued → running for a job already handed over (a restart re-attaching
 * to it); HC_STORE_ECONFLICT when it is not queued or never was handed
 * over. */
int hc_store_job_slurm_attach(hc_store *db, int64_t id, hc_error *err);
/* Record Slurm's id ("1234", "1234_5"). */
int hc_store_job_slurm_set_id(hc_store *db, int64_t id, const char *job_id,
                              hc_error *err);
/* The job runs locally from now on: the Slurm fields are cleared. */
int hc_store_job_executor_local(hc_store *db, int64_t id, hc_error *err);
/* The sweep a job belongs to, 0 when none. */
int hc_store_job_sweep_of(hc_store *db, int64_t id, int64_t *sweep_id,
                          hc_error *err);
/* Jobs of one dimensionless system (derived.c; issue 15).
 * hc_store_job_canonical_set: record a job's canonical key (64 hex).
 * hc_store_job_canonical_source: the newest succeeded job with that key
 * that holds its own run (no cache hit, not derived), other than self_id,
 * into *source_id, and the oldest such job that is running now into
 * *running_id (0 when none of either).
 * hc_store_job_derived_set: a running job is being served from from_id
 * with these factors (JSON text); HC_STORE_ECONFLICT when not running. */
int hc_store_job_canonical_set(hc_store *db, int64_t id, const char *key,
                               hc_error *err);
int hc_store_job_canonical_source(hc_store *db, const char *key,
                                  int64_t self_id, int64_t *source_id,
                                  int64_t *running_id, hc_error *err);
int hc_store_job_derived_set(hc_store *db, int64_t id, int64_t from_id,
                             const char *scales_json, hc_error *err);
/* Several curves of a job (name → JSON text) in one transaction. */
int hc_store_curves_put(hc_store *db, int64_t job_id, char *const *names,
                        char *const *jsons, size_t n, hc_error *err);

/* Store the curves of a finished analysis: name → JSON text
 * (hc_curve_to_json dumped).  Replaces curves of the same name. */
int hc_store_curve_put(hc_store *db, int64_t job_id, const char *name,
                       const char *json, hc_error *err);

/* ------------------------------------------------------------------ */
/* Recorded streams                                                     */

/* Stream ids: 0 is the series; the others are hc_stream values. */
#define HC_STORE_STREAM_SERIES 0
#define HC_STORE_STREAM_KE_DENSITY 1
#define HC_STORE_STREAM_GRAIN_VELOCITIES 2
#define HC_STORE_STREAM_LATE_VELOCITIES 3
#define HC_STORE_STREAM_GRAIN_ENERGIES 4
#define HC_STORE_STREAM_COUNT 5

/* "series", "ke_density", "grain_velocities", "late_velocities",
 * "grain_energies"; NULL out of range. */
const char *hc_store_stream_name(int stream);
/* Inverse; -1 when unknown. */
int hc_store_stream_from_name(const char *name);

/* A chunk as the pool writes it: nrows rows of ncols doubles, row-major,
 * the first column t_us (series: t_us and the other 11 columns of
 * hc_sample_columns, vmax_grain and the contact counts as doubles; vector
 * streams: t_us then the values).  steps[] holds the step of each row.
 * Stored as little-endian IEEE doubles / int64s: bit-exact. */
typedef struct hc_store_chunk {
    int stream;
    size_t ncols;
    size_t nrows;
    const int64_t *steps;   /* [nrows] */
    const double *data;     /* [nrows * ncols] */
} hc_store_chunk;

/* Declare a stream of a job with its column names (first "t_us"): done
 * once before its first chunk; again with the same columns is a no-op.
 * HC_STORE_ECONFLICT when the columns differ. */
int hc_store_stream_declare(hc_store *db, int64_t job_id, int stream,
                            const char *const *columns, size_t ncols,
                            hc_error *err);

/* Append chunks and, when checkpoint != NULL, replace the job's
 * checkpoint (step, bytes) and its stored progress — in ONE transaction,
 * so the checkpoint is never ahead of or behind the stored rows.  Chunks
 * with nrows == 0 are skipped.  Chunk sequence numbers are assigned here. */
typedef struct hc_store_checkpoint {
    int64_t step;           /* every stored row has step <= this */
    const void *data;
    size_t size;
    const hc_job_progress *progress;    /* may be NULL */
} hc_store_checkpoint;
int hc_store_append(hc_store *db, int64_t job_id,
                    const hc_store_chunk *chunks, size_t nchunks,
                    const hc_store_checkpoint *checkpoint, hc_error *err);

/* The job's checkpoint: *data malloc'ed (free()), NULL and *step = -1 when
 * there is none. */
int hc_store_checkpoint_get(hc_store *db, int64_t job_id, void **data,
                            size_t *size, int64_t *step, hc_error *err);

/* Resume preparation, one transaction: delete the rows stored after
 * keep_step (every chunk whose first step is > keep_step; the store keeps
 * the invariant that no chunk straddles a checkpoint step) and any curves
 * and results.  keep_step = -1 deletes every row and the checkpoint (a run
 * from scratch). */
int hc_store_truncate(hc_store *db, int64_t job_id, int64_t keep_step,
                      hc_error *err);

/* Iterate over every stored row of one stream in step order, for replay
 * into a fresh hc_collector.  The callback returns 0 to go on; a non-zero
 * value stops the iteration and is returned.  Memory: one chunk at a time. */
typedef int (*hc_store_row_fn)(void *ctx, int stream, int64_t step,
                               const double *row, size_t ncols);
int hc_store_stream_foreach(hc_store *db, int64_t job_id, int stream,
                            hc_store_row_fn fn, void *ctx, hc_error *err);

/* The same, pull-style, so that several streams can be merged by step
 * (the pool replays all of a job's streams in the engine's own order).
 * Several cursors may be open on one connection at once; free them before
 * closing it.  hc_store_cursor_new: NULL with err filled (HC_STORE_ENOTFOUND
 * when the stream was never declared).  hc_store_cursor_next: HC_OK with
 * *row pointing at the next row (valid until the next call) or *row = NULL
 * at the end; *step and *ncols filled with it. */
typedef struct hc_store_cursor hc_store_cursor;
hc_store_cursor *hc_store_cursor_new(hc_store *db, int64_t job_id, int stream,
                                     hc_error *err);
int hc_store_cursor_next(hc_store_cursor *c, int64_t *step,
                         const double **row, size_t *ncols, hc_error *err);
void hc_store_cursor_free(hc_store_cursor *c);   /* accepts NULL */

/* Rows of a stream in a time window, decimated. */
typedef struct hc_store_rows {
    int64_t job_id;         /* the job whose rows these are (cached_from
                               followed) */
    int stream;
    size_t ncols;
    char **columns;         /* [ncols] malloc'ed names */
    size_t nrows;
    double *data;           /* [nrows * ncols] row-major, malloc'ed */
    size_t total_rows;      /* rows in the window before decimation */
    bool decimated;
    bool wide;              /* decimated with one key: any column */
    bool coarse;            /* decimated from the chunks' coarse summaries
                               (whole chunks as the smallest bins) */
    size_t nbins;           /* decimated: the bins, each given by the */
    uint64_t *bin_first;    /* number of its first row in the window
                               (rows counted from 0), malloc'ed */
} hc_store_rows;

/* Read the rows of a job's stream with from_us <= t_us <= to_us (pass
 * -INFINITY/INFINITY or any wider bounds for the whole run; from > to is
 * HC_EINVAL naming "from_us").  A cached job's rows are those of the job it
 * was served from.
 * Decimation (max_points = K > 0 and more than K rows in the window; K = 1
 * is HC_EINVAL naming "max_points", the minimum being 2): between ceil(K/2)
 * and K rows, in time order, each once.  The window's rows are split into
 * bins of consecutive rows (bin_first); each bin keeps, for every column
 * but t_us, the row holding its minimum and the row holding its maximum
 * (finite values; the earliest row wins ties; a bin with no finite value
 * keeps its first row).  Bins are refined by halving until at least
 * ceil(K/2) rows are kept (store/decimate.h says why the count then lands
 * in [ceil(K/2), K]).  When the columns are too many for K (2 * (ncols - 1)
 * > K, e.g. ke_density of a long chain with a small K), or per-column
 * extremes cannot reach ceil(K/2) rows, each bin keeps instead the row of
 * its smallest and the row of its largest value of any column ("wide").
 * K * ncols above 4194304 is refused (HC_EINVAL naming "max_points": the
 * kept rows are held in memory).  Chunks inside the window are decimated
 * from their stored min/max summaries without decoding their data, so the
 * cost grows with the number of chunks, not of rows, once a bin spans at
 * least a summary block (256 rows for the series).
 * max_points = 0 returns every row.  The read runs in one read transaction
 * (a consistent snapshot while the job goes on writing).
 * Memory: one chunk plus the output.  HC_STORE_ENOTFOUND when the job or
 * the stream does not exist (a job that recorded no rows of a declared
 * stream yields nrows = 0).  The caller frees *out with
 * hc_store_rows_clear. */
int hc_store_rows_read(hc_store *db, int64_t job_id, int stream,
                       double from_us, double to_us, size_t max_points,
                       hc_store_rows *out, hc_error *err);
void hc_store_rows_clear(hc_store_rows *rows);   /* accepts NULL */

/* The same read, for a streamed reply: a snapshot of one window that is
 * handed out chunk by chunk, so that memory stays one chunk (plus the kept
 * rows of a decimated read) whatever the window's size.
 * hc_store_reader_open begins a read transaction on db that lasts until
 * hc_store_reader_close: db must be used by nothing else meanwhile (a
 * streamed reply holds its own connection from the pool, on the one thread
 * at a time that libmicrohttpd calls it from).  Inside that snapshot every
 * pass sees the same rows, even if the job appends, resumes or is deleted
 * meanwhile.  keep_rows: load every row into the info's data (what
 * hc_store_rows_read does); otherwise only decimated rows are loaded.
 * NULL with err filled on the errors of hc_store_rows_read. */
typedef struct hc_store_reader hc_store_reader;
hc_store_reader *hc_store_reader_open(hc_store *db, int64_t job_id, int stream,
                                      double from_us, double to_us,
                                      size_t max_points, bool keep_rows,
                                      hc_error *err);
/* Columns, total_rows, nrows (the points the reply will hold), decimated;
 * valid until close. */
const hc_store_rows *hc_store_reader_info(const hc_store_reader *r);
/* The next rows, row-major (*n of them, valid until the next call); *n = 0
 * at the end. */
int hc_store_reader_rows(hc_store_reader *r, const double **rows, size_t *n,
                         hc_error *err);
/* The next values of column col; asking for another column than the last
 * call's starts again from the window's first row. *n = 0 at the end. */
int hc_store_reader_column(hc_store_reader *r, size_t col,
                           const double **values, size_t *n, hc_error *err);
/* End the snapshot and free.  Accepts NULL. */
void hc_store_reader_close(hc_store_reader *r);

/* ------------------------------------------------------------------ */
/* Results and curves (reads follow cached_from)                       */

/* The job's results.json text, malloc'ed (free()).  HC_STORE_ENOTFOUND
 * when the job is missing, HC_STORE_ECONFLICT when it has no results
 * (not succeeded). */
int hc_store_results_get(hc_store *db, int64_t job_id, char **json,
                         hc_error *err);

/* Names of the job's curves, sorted; *names is a malloc'ed array of
 * malloc'ed strings (hc_store_names_free). */
int hc_store_curve_list(hc_store *db, int64_t job_id, char ***names,
                        size_t *count, hc_error *err);
void hc_store_names_free(char **names, size_t count);

/* One curve's JSON text, malloc'ed (free()); HC_STORE_ENOTFOUND when the
 * job or the curve is missing. */
int hc_store_curve_get(hc_store *db, int64_t job_id, const char *name,
                       char **json, hc_error *err);

/* ------------------------------------------------------------------ */
/* Storage accounting, quotas, deletion (usage.c)                       */

/* What a user holds and uses.  stored_bytes: the bytes their jobs hold in
 * the database now (streams as stored, curves, results, checkpoints: kept
 * exact by triggers); reserved_bytes: what their queued and running jobs
 * may still write (predicted minus stored); quota_bytes: the user's own
 * storage quota, or -1 for the daemon's default; cpu_seconds: worker CPU
 * time of every attempt of every job. */
typedef struct hc_user_usage {
    int64_t stored_bytes;
    int64_t reserved_bytes;
    int64_t quota_bytes;
    double cpu_seconds;
    int64_t queued, running, jobs;
} hc_user_usage;

/* HC_STORE_ENOTFOUND when no such user. */
int hc_store_user_usage(hc_store *db, int64_t user_id, hc_user_usage *out,
                        hc_error *err);
/* Bytes every job holds, summed. */
int hc_store_total_bytes(hc_store *db, int64_t *bytes, hc_error *err);
/* Set a user's storage quota (bytes >= 0, or -1: the daemon's default).
 * HC_STORE_ENOTFOUND naming "/name", HC_EINVAL for a negative quota. */
int hc_store_user_set_quota(hc_store *db, const char *name,
                            int64_t quota_bytes, hc_error *err);
/* The predicted storage of a job (bytes, from its spec at submission). */
int hc_store_job_set_predicted(hc_store *db, int64_t id, int64_t bytes,
                               hc_error *err);
/* Add worker CPU seconds to a job. */
int hc_store_job_add_cpu(hc_store *db, int64_t id, double seconds,
                         hc_error *err);

/* Delete a job in a final state with everything it stored, in one
 * transaction.  Its cache hits keep their results: the oldest inherits
 * the data and becomes the source of the others.  A sweep run whose job
 * is deleted shows as failed ("the job was deleted").
 * HC_STORE_ENOTFOUND; HC_STORE_ECONFLICT when queued or running (the pool
 * cancels first: hc_pool_delete). */
int hc_store_job_delete(hc_store *db, int64_t id, hc_error *err);
/* Delete a sweep and every job of it (all final), in one transaction. */
int hc_store_sweep_delete(hc_store *db, int64_t sweep_id, hc_error *err);
/* Ids of final jobs finished before finished_before_us whose state is in
 * state_mask (bits 1 << hc_job_state); *ids malloc'ed (free()). */
int hc_store_job_ids_to_prune(hc_store *db, int64_t finished_before_us,
                              unsigned state_mask, int64_t **ids,
                              size_t *count, hc_error *err);

/* Freed pages: databases use auto_vacuum = INCREMENTAL (new ones from
 * their first open).  hc_store_vacuum_setup switches an older database
 * once, with a VACUUM (*vacuumed tells whether it ran; call it before
 * other connections are busy).  hc_store_reclaim returns the free pages
 * to the file system (PRAGMA incremental_vacuum); *freed_pages may be
 * NULL.  Pages freed and not reclaimed are reused by later writes. */
int hc_store_vacuum_setup(hc_store *db, bool *vacuumed, hc_error *err);
int hc_store_reclaim(hc_store *db, int64_t *freed_pages, hc_error *err);

#ifdef __cplusplus
}
#endif
#endif
