/* hertzchain — every cached statement of the store, by name.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * One X-macro list, X(NAME, SQL), from which the statement ids
 * (HC__STMT_NAME) and the size of each connection's statement cache
 * (HC__STMT_COUNT) are generated: a statement that is not listed cannot be
 * run through the cache, and the cache cannot overflow.  Parameters are
 * named (:name) and bound by name through hc__q_* (store_internal.h),
 * which fails loudly — an internal error naming the statement and the
 * parameter — on a name the statement does not have, on a failed bind,
 * and on a parameter left unbound.  A parameter means one thing in one
 * statement; the same value keeps the same name across statements
 * (:id, :job_id, :owner_id, :now_us, :state, …).
 *
 * Adding a statement: a row here (in the section of its source file), then
 * hc__q_open(&q, db, HC__STMT_NAME, err) where it runs.
 */
#ifndef HC_STORE_STATEMENTS_H
#define HC_STORE_STATEMENTS_H

/* The columns read_job (jobs_table.c) reads, in its order. */
#define HC__JOB_COLUMNS                                                       \
    "j.id, j.owner_id, u.name, j.name, j.state, j.created_us, j.started_us, " \
    "j.finished_us, j.spec_hash, j.cache, j.size, j.cached_from, "            \
    "j.error_code, j.error, j.steps, j.steps_total, j.fraction, j.t_us, "     \
    "j.steps_per_s, j.eta_s, j.energy_rel_error, "                            \
    "coalesce((SELECT c.step FROM checkpoints c WHERE c.job_id = j.id), -1), " \
    "j.executor, j.slurm_job_id, "                                            \
    "j.canonical_key, j.derived_from, j.derived_scales"
#define HC__JOB_FROM " FROM jobs j JOIN users u ON u.id = j.owner_id "
#define HC__USER_COLUMNS "id, name, admin, revoked, created_us"

/* The seven job-progress columns and their parameters (hc__q_progress). */
#define HC__PROGRESS_SET                                                      \
    "steps = :steps, steps_total = :steps_total, fraction = :fraction,"      \
    " t_us = :t_us, steps_per_s = :steps_per_s, eta_s = :eta_s,"             \
    " energy_rel_error = :energy_rel_error"

/* db.c: transactions and the schema version. */
#define HC__DB_STATEMENTS(X)                                                  \
    X(BEGIN, "BEGIN IMMEDIATE")                                               \
    X(COMMIT, "COMMIT")                                                       \
    X(SCHEMA_VERSION,                                                         \
      "SELECT coalesce(max(version), 0) FROM schema_migrations")            \
    X(MIGRATION_RECORD,                                                       \
      "INSERT INTO schema_migrations(version, name, applied_us)"              \
      " VALUES (:version, :name, :now_us)")

/* users.c: users and tokens. */
#define HC__USERS_STATEMENTS(X)                                               \
    X(USER_BY_NAME,                                                           \
      "SELECT " HC__USER_COLUMNS " FROM users WHERE name = :name")            \
    X(USER_BY_ID, "SELECT " HC__USER_COLUMNS " FROM users WHERE id = :id")    \
    X(USER_INSERT,                                                            \
      "INSERT INTO users(name, admin, revoked, created_us)"                   \
      " VALUES (:name, :admin, 0, :now_us)")                                  \
    X(USER_LIST, "SELECT " HC__USER_COLUMNS " FROM users ORDER BY name")      \
    X(USER_COUNT, "SELECT count(*) FROM users")                               \
    X(USER_REVOKE, "UPDATE users SET revoked = 1 WHERE id = :id")             \
    X(TOKEN_INSERT,                                                           \
      "INSERT INTO tokens(user_id, hash, created_us)"                         \
      " VALUES (:user_id, :hash, :now_us)")                                   \
    X(TOKENS_DELETE, "DELETE FROM tokens WHERE user_id = :user_id")           \
    X(USER_JOBS_CANCEL_QUEUED,                                                \
      "UPDATE jobs SET state = 'cancelled', finished_us = :now_us"            \
      " WHERE owner_id = :owner_id AND state = 'queued'")                     \
    X(JOB_OWNER_REVOKED,                                                      \
      "SELECT u.revoked FROM jobs j JOIN users u ON u.id = j.owner_id"        \
      " WHERE j.id = :id")                                                    \
    X(TOKEN_AUTHENTICATE,                                                     \
      "SELECT u.id, u.name, u.admin, u.revoked, u.created_us"                 \
      " FROM tokens t JOIN users u ON u.id = t.user_id"                       \
      " WHERE t.hash = :hash AND u.revoked = 0")

/* jobs_table.c: jobs, their results and curves. */
#define HC__JOBS_STATEMENTS(X)                                                \
    /* :predicted_bytes, the storage reserved against the owner's quota   \
     * (0: set later, JOB_SET_PREDICTED). */                                  \
    X(JOB_INSERT,                                                             \
      "INSERT INTO jobs(owner_id, name, state, created_us, spec_hash, cache," \
      " size, spec_json, predicted_bytes) VALUES (:owner_id, :name, 'queued'," \
      " :now_us, :spec_hash, :cache, :size, :spec_json, :predicted_bytes)")   \
    /* The results and the final progress are copied (small); the rows    \
     * and curves are read through cached_from. */                            \
    X(JOB_INSERT_CACHED,                                                      \
      "INSERT INTO jobs(owner_id, name, state, created_us, started_us,"       \
      " finished_us, spec_hash, cache, size, cached_from, steps, steps_total," \
      " fraction, t_us, steps_per_s, eta_s, energy_rel_error, spec_json,"     \
      " results_json) "                                                       \
      "SELECT :owner_id, :name, 'succeeded', :now_us, :now_us, :now_us,"      \
      " :spec_hash, 1, :size, id, steps, steps_total, fraction, t_us, 0, 0,"  \
      " energy_rel_error, :spec_json, results_json"                           \
      " FROM jobs WHERE id = :from_id AND state = 'succeeded'")               \
    X(JOB_FIND_CACHED,                                                        \
      "SELECT id FROM jobs WHERE spec_hash = :spec_hash"                      \
      " AND state = 'succeeded' AND cached_from IS NULL"                      \
      " ORDER BY id DESC LIMIT 1")                                            \
    X(JOB_GET, "SELECT " HC__JOB_COLUMNS HC__JOB_FROM "WHERE j.id = :id")     \
    X(JOB_GET_WITH_SPEC,                                                      \
      "SELECT " HC__JOB_COLUMNS ", j.spec_json" HC__JOB_FROM                  \
      "WHERE j.id = :id")                                                     \
    /* Walks the rowid downwards from the cursor and filters: pages are   \
     * small and the newest jobs come first.  :owner_id 0 is everyone's,  \
     * a NULL :state every state. */                                          \
    X(JOB_LIST,                                                               \
      "SELECT " HC__JOB_COLUMNS HC__JOB_FROM                                  \
      "WHERE j.id < :cursor AND (:owner_id = 0 OR j.owner_id = :owner_id)"    \
      " AND (:state IS NULL OR j.state = :state)"                             \
      " ORDER BY j.id DESC LIMIT :limit")                                     \
    X(JOB_COUNT_BY_STATE,                                                     \
      "SELECT state, count(*) FROM jobs"                                      \
      " WHERE (:owner_id = 0 OR owner_id = :owner_id) GROUP BY state")        \
    X(JOB_QUEUED_COUNT,                                                       \
      "SELECT count(*) FROM jobs WHERE owner_id = :owner_id"                  \
      " AND state = 'queued'")                                                \
    X(JOB_IDS_IN_STATE,                                                       \
      "SELECT id, owner_id FROM jobs WHERE state = :state ORDER BY id")       \
    X(JOB_START,                                                              \
      "UPDATE jobs SET state = 'running',"                                    \
      " started_us = coalesce(started_us, :now_us)"                           \
      " WHERE id = :id AND state = 'queued'")                                 \
    X(JOB_CANCEL_QUEUED,                                                      \
      "UPDATE jobs SET state = 'cancelled', finished_us = :now_us"            \
      " WHERE id = :id AND state = 'queued'")                                 \
    X(JOB_REQUEUE,                                                            \
      "UPDATE jobs SET state = 'queued', steps_per_s = 0"                     \
      " WHERE id = :id AND state = 'running'")                                \
    /* A NULL progress parameter keeps the stored value. */                   \
    X(JOB_FINISH,                                                             \
      "UPDATE jobs SET state = :state, finished_us = :now_us,"                \
      " results_json = :results_json, error_code = :error_code,"              \
      " error = :error,"                                                      \
      " steps = coalesce(:steps, steps),"                                     \
      " steps_total = coalesce(:steps_total, steps_total),"                   \
      " fraction = coalesce(:fraction, fraction),"                            \
      " t_us = coalesce(:t_us, t_us),"                                        \
      " steps_per_s = coalesce(:steps_per_s, steps_per_s),"                   \
      " eta_s = coalesce(:eta_s, eta_s),"                                     \
      " energy_rel_error = coalesce(:energy_rel_error, energy_rel_error)"     \
      " WHERE id = :id AND state = 'running'")                                \
    X(JOB_CHECKPOINT_DELETE,                                                  \
      "DELETE FROM checkpoints WHERE job_id = :job_id")                       \
    X(JOB_DATA_ID,                                                            \
      "SELECT coalesce(cached_from, id) FROM jobs WHERE id = :job_id")        \
    X(JOB_RESULTS_GET,                                                        \
      "SELECT state, results_json FROM jobs WHERE id = :job_id")              \
    X(CURVE_PUT,                                                              \
      "INSERT OR REPLACE INTO curves(job_id, name, json)"                     \
      " VALUES (:job_id, :name, :json)")                                      \
    X(CURVE_LIST,                                                             \
      "SELECT name FROM curves WHERE job_id = :job_id ORDER BY name")         \
    X(CURVE_GET,                                                              \
      "SELECT json FROM curves WHERE job_id = :job_id AND name = :name")      \
    /* The storage a queued job may take, reserved against its owner's    \
     * quota (usage.c sums it). */                                            \
    X(JOB_SET_PREDICTED,                                                      \
      "UPDATE jobs SET predicted_bytes = :predicted_bytes WHERE id = :id")

/* The columns read_row (sweeps.c) reads, in its order. */
#define HC__SWEEP_COLUMNS                                                     \
    "s.id, s.owner_id, u.name, s.name, s.created_us, s.cancelled_us,"         \
    " s.n_points, s.n_runs"
#define HC__SWEEP_FROM " FROM sweeps s JOIN users u ON u.id = s.owner_id "

/* sweeps.c: sweeps and their runs. */
#define HC__SWEEPS_STATEMENTS(X)                                              \
    X(SWEEP_INSERT,                                                           \
      "INSERT INTO sweeps(owner_id, name, created_us, n_points, n_runs,"      \
      " request_json, expansion_json) VALUES (:owner_id, :name, :now_us,"     \
      " :n_points, :n_runs, :request_json, :expansion_json)")                 \
    /* A NULL :job_id is a run refused at submission (:error says why). */  \
    X(SWEEP_RUN_INSERT,                                                       \
      "INSERT INTO sweep_runs(sweep_id, run, point, replica, job_id,"         \
      " error_code, error) VALUES (:sweep_id, :run, :point, :replica,"        \
      " :job_id, :error_code, :error)")                                       \
    X(SWEEP_GET,                                                              \
      "SELECT " HC__SWEEP_COLUMNS HC__SWEEP_FROM "WHERE s.id = :id")          \
    X(SWEEP_GET_WITH_JSON,                                                    \
      "SELECT " HC__SWEEP_COLUMNS ", s.request_json, s.expansion_json"        \
      HC__SWEEP_FROM "WHERE s.id = :id")                                      \
    /* A run with a job shows the job's error (a failed run), one without \
     * its refusal. */                                                        \
    X(SWEEP_RUNS,                                                             \
      "SELECT r.run, r.point, r.replica, r.job_id,"                           \
      " CASE WHEN r.job_id IS NULL THEN r.error_code ELSE j.error_code END,"  \
      " CASE WHEN r.job_id IS NULL THEN r.error ELSE j.error END,"            \
      " j.state, j.fraction"                                                  \
      " FROM sweep_runs r LEFT JOIN jobs j ON j.id = r.job_id"                \
      " WHERE r.sweep_id = :sweep_id ORDER BY r.run")                         \
    /* :owner_id 0 is everyone's, :cursor 0 from the newest. */              \
    X(SWEEP_LIST,                                                             \
      "SELECT " HC__SWEEP_COLUMNS HC__SWEEP_FROM                              \
      "WHERE (:owner_id = 0 OR s.owner_id = :owner_id)"                       \
      " AND (:cursor = 0 OR s.id < :cursor)"                                  \
      " ORDER BY s.id DESC LIMIT :limit")                                     \
    /* The first cancel time is kept. */                                      \
    X(SWEEP_MARK_CANCELLED,                                                   \
      "UPDATE sweeps SET cancelled_us = coalesce(cancelled_us, :now_us)"      \
      " WHERE id = :id")

/* chunks.c: recorded streams, chunks, checkpoints.  The last four are
 * prepared per reader (hc__q_prepare): a cursor or a window keeps them
 * across the calls of a streamed reply. */
#define HC__CHUNKS_STATEMENTS(X)                                              \
    X(STREAM_INFO,                                                            \
      "SELECT ncols, columns FROM streams"                                    \
      " WHERE job_id = :job_id AND stream = :stream")                         \
    X(STREAM_DECLARE,                                                         \
      "INSERT INTO streams(job_id, stream, ncols, columns)"                   \
      " VALUES (:job_id, :stream, :ncols, :columns)")                         \
    /* The stream's width and the next chunk's seq. */                        \
    X(STREAM_NEXT_SEQ,                                                        \
      "SELECT ncols, (SELECT coalesce(max(seq), -1) + 1 FROM chunks"          \
      " WHERE job_id = :job_id AND stream = :stream)"                         \
      " FROM streams WHERE job_id = :job_id AND stream = :stream")            \
    X(CHUNK_INSERT,                                                           \
      "INSERT INTO chunks(job_id, stream, seq, step_from, step_to,"           \
      " t_from_us, t_to_us, nrows, steps, data) VALUES (:job_id, :stream,"    \
      " :seq, :step_from, :step_to, :t_from_us, :t_to_us, :nrows, :steps,"    \
      " :data)")                                                              \
    X(CHUNK_META_INSERT,                                                      \
      "INSERT INTO chunk_meta(chunk_id, format, summary, coarse)"             \
      " VALUES (:chunk_id, :format, :summary, :coarse)")                      \
    X(CHECKPOINT_PUT,                                                         \
      "INSERT OR REPLACE INTO checkpoints(job_id, step, saved_us, data)"      \
      " VALUES (:job_id, :step, :now_us, :data)")                             \
    X(JOB_PROGRESS_SET, "UPDATE jobs SET " HC__PROGRESS_SET " WHERE id = :id") \
    X(CHECKPOINT_GET,                                                         \
      "SELECT step, data FROM checkpoints WHERE job_id = :job_id")            \
    /* A resume keeps the chunks up to its checkpoint (:keep_step; -1:    \
     * none). */                                                              \
    X(CHUNKS_TRUNCATE,                                                        \
      "DELETE FROM chunks WHERE job_id = :job_id AND step_from > :keep_step") \
    X(CURVES_DELETE, "DELETE FROM curves WHERE job_id = :job_id")             \
    X(JOB_RESULTS_CLEAR, "UPDATE jobs SET results_json = NULL WHERE id = :id") \
    X(CHUNKS_OF_STREAM,                                                       \
      "SELECT c.nrows, c.steps, c.data, coalesce(m.format, 0) FROM chunks c"  \
      " LEFT JOIN chunk_meta m ON m.chunk_id = c.id"                          \
      " WHERE c.job_id = :job_id AND c.stream = :stream ORDER BY c.seq")      \
    /* Summaries are read only by decimation: the other passes must not   \
     * pull their pages through the cache. */                                 \
    /* Column 6: whether the chunk has a coarse summary (its length comes \
     * from the record header; the blob's pages are not read). */             \
    X(CHUNKS_IN_WINDOW,                                                       \
      "SELECT c.id, c.t_from_us, c.t_to_us, c.nrows, coalesce(m.format, 0),"  \
      " NULL, length(m.coarse) IS NOT NULL FROM chunks c"                     \
      " LEFT JOIN chunk_meta m ON m.chunk_id = c.id"                          \
      " WHERE c.job_id = :job_id AND c.stream = :stream"                      \
      " AND c.t_to_us >= :from_us AND c.t_from_us <= :to_us ORDER BY c.seq")  \
    X(CHUNKS_IN_WINDOW_SUMMARIES,                                             \
      "SELECT c.id, c.t_from_us, c.t_to_us, c.nrows, coalesce(m.format, 0),"  \
      " m.summary, length(m.coarse) IS NOT NULL FROM chunks c"                \
      " LEFT JOIN chunk_meta m ON m.chunk_id = c.id"                          \
      " WHERE c.job_id = :job_id AND c.stream = :stream"                      \
      " AND c.t_to_us >= :from_us AND c.t_from_us <= :to_us ORDER BY c.seq")  \
    /* The coarse summaries in column 5 (migration 9). */                     \
    X(CHUNKS_IN_WINDOW_COARSE,                                                \
      "SELECT c.id, c.t_from_us, c.t_to_us, c.nrows, coalesce(m.format, 0),"  \
      " m.coarse, length(m.coarse) IS NOT NULL FROM chunks c"                 \
      " LEFT JOIN chunk_meta m ON m.chunk_id = c.id"                          \
      " WHERE c.job_id = :job_id AND c.stream = :stream"                      \
      " AND c.t_to_us >= :from_us AND c.t_from_us <= :to_us ORDER BY c.seq")  \
    X(CHUNK_BLOBS, "SELECT steps, data FROM chunks WHERE id = :id")

/* usage.c: storage accounting, quotas, deletion, pruning. */
#define HC__USAGE_STATEMENTS(X)                                               \
    /* Reserved: what queued and running jobs may still store. */             \
    X(USER_USAGE,                                                             \
      "SELECT coalesce(sum(stored_bytes), 0),"                                \
      " coalesce(sum(CASE WHEN state IN ('queued', 'running')"                \
      "   AND predicted_bytes > stored_bytes"                                 \
      "   THEN predicted_bytes - stored_bytes ELSE 0 END), 0),"               \
      " coalesce(sum(cpu_seconds), 0),"                                       \
      " coalesce(sum(state = 'queued'), 0),"                                  \
      " coalesce(sum(state = 'running'), 0), count(*),"                       \
      " (SELECT storage_quota_bytes FROM users WHERE id = :user_id),"         \
      " (SELECT count(*) FROM users WHERE id = :user_id)"                     \
      " FROM jobs WHERE owner_id = :user_id")                                 \
    X(TOTAL_BYTES, "SELECT coalesce(sum(stored_bytes), 0) FROM jobs")         \
    /* A NULL :quota_bytes is the daemon's default. */                        \
    X(USER_SET_QUOTA,                                                         \
      "UPDATE users SET storage_quota_bytes = :quota_bytes"                   \
      " WHERE name = :name")                                                  \
    X(JOB_ADD_CPU,                                                            \
      "UPDATE jobs SET cpu_seconds = cpu_seconds + :seconds WHERE id = :id")  \
    X(JOB_STATE, "SELECT state FROM jobs WHERE id = :id")                     \
    /* The oldest cache hit of :id inherits its rows (:heir_id). */          \
    X(JOB_HEIR, "SELECT min(id) FROM jobs WHERE cached_from = :id")           \
    X(STREAMS_COPY,                                                           \
      "INSERT INTO streams(job_id, stream, ncols, columns)"                   \
      " SELECT :heir_id, stream, ncols, columns FROM streams"                 \
      " WHERE job_id = :id")                                                  \
    X(CHUNKS_MOVE, "UPDATE chunks SET job_id = :heir_id WHERE job_id = :id")  \
    X(CURVES_MOVE, "UPDATE curves SET job_id = :heir_id WHERE job_id = :id")  \
    X(REPLICAS_MOVE,                                                          \
      "UPDATE job_replicas SET job_id = :heir_id WHERE job_id = :id")         \
    X(JOB_HEIR_SOURCE,                                                        \
      "UPDATE jobs SET cached_from = NULL"                                    \
      " WHERE id = :heir_id AND cached_from = :id")                           \
    X(JOB_REPOINT,                                                            \
      "UPDATE jobs SET cached_from = :heir_id WHERE cached_from = :id")       \
    X(SWEEP_RUNS_UNLINK,                                                      \
      "UPDATE sweep_runs SET job_id = NULL, error_code = :error_code,"        \
      " error = 'the job was deleted' WHERE job_id = :id")                    \
    X(CHUNKS_DELETE, "DELETE FROM chunks WHERE job_id = :job_id")             \
    X(STREAMS_DELETE, "DELETE FROM streams WHERE job_id = :job_id")           \
    X(JOB_DELETE, "DELETE FROM jobs WHERE id = :id")                          \
    X(SWEEP_EXISTS, "SELECT count(*) FROM sweeps WHERE id = :id")             \
    X(SWEEP_JOB_IDS,                                                          \
      "SELECT job_id FROM sweep_runs WHERE sweep_id = :sweep_id"              \
      " AND job_id IS NOT NULL ORDER BY run")                                 \
    X(SWEEP_RUNS_DELETE, "DELETE FROM sweep_runs WHERE sweep_id = :sweep_id") \
    X(SWEEP_DELETE, "DELETE FROM sweeps WHERE id = :id")                      \
    X(JOBS_TO_PRUNE,                                                          \
      "SELECT id, state FROM jobs WHERE state IN ('succeeded', 'failed',"     \
      " 'cancelled') AND coalesce(finished_us, created_us) < :before_us"      \
      " ORDER BY id")

/* replicas.c: the replicas of ensemble jobs (migration 6). */
#define HC__REPLICA_COLUMNS                                                   \
    "replica, state, error_code, error, steps, steps_total, fraction, t_us,"  \
    " steps_per_s, eta_s, energy_rel_error, checkpoint_step"
#define HC__REPLICAS_STATEMENTS(X)                                            \
    X(REPLICAS_COUNT,                                                         \
      "SELECT count(*) FROM job_replicas WHERE job_id = :job_id")            \
    X(REPLICA_INSERT,                                                         \
      "INSERT INTO job_replicas(job_id, replica, state)"                      \
      " VALUES (:job_id, :replica, 'queued')")                                \
    X(REPLICAS_GET,                                                           \
      "SELECT " HC__REPLICA_COLUMNS ", results_json FROM job_replicas"        \
      " WHERE job_id = :job_id ORDER BY replica")                             \
    X(REPLICAS_GET_LEAN,                                                      \
      "SELECT " HC__REPLICA_COLUMNS ", NULL FROM job_replicas"                \
      " WHERE job_id = :job_id ORDER BY replica")                             \
    X(REPLICA_START,                                                          \
      "UPDATE job_replicas SET state = 'running'"                             \
      " WHERE job_id = :job_id AND replica = :replica AND state = 'queued'")  \
    X(REPLICA_REQUEUE,                                                        \
      "UPDATE job_replicas SET state = 'queued', steps_per_s = 0"             \
      " WHERE job_id = :job_id AND replica = :replica AND state = 'running'") \
    X(REPLICAS_REQUEUE,                                                       \
      "UPDATE job_replicas SET state = 'queued', steps_per_s = 0"             \
      " WHERE job_id = :job_id AND state = 'running'")                        \
    X(REPLICAS_CANCEL_QUEUED,                                                 \
      "UPDATE job_replicas SET state = 'cancelled'"                           \
      " WHERE job_id = :job_id AND state = 'queued'")                         \
    X(REPLICA_CHECKPOINT_PUT,                                                 \
      "UPDATE job_replicas SET checkpoint_step = :step,"                      \
      " checkpoint = :data, " HC__PROGRESS_SET                                \
      " WHERE job_id = :job_id AND replica = :replica AND state = 'running'") \
    X(REPLICA_CHECKPOINT_GET,                                                 \
      "SELECT checkpoint_step, checkpoint FROM job_replicas"                  \
      " WHERE job_id = :job_id AND replica = :replica")                       \
    X(REPLICA_FINISH,                                                         \
      "UPDATE job_replicas SET state = :state, results_json = :results_json," \
      " error_code = :error_code, error = :error,"                            \
      " checkpoint = NULL, checkpoint_step = NULL, " HC__PROGRESS_SET         \
      " WHERE job_id = :job_id AND replica = :replica AND state = 'running'")

/* executor.c: where a job runs (migration 5). */
#define HC__EXECUTOR_STATEMENTS(X)                                            \
    X(JOB_SLURM_GET,                                                          \
      "SELECT executor, slurm_name, slurm_task, slurm_job_id FROM jobs"       \
      " WHERE id = :id")                                                      \
    /* Handed over: the name is recorded before sbatch runs. */               \
    X(JOB_SLURM_HANDOVER,                                                     \
      "UPDATE jobs SET state = 'running',"                                    \
      " started_us = coalesce(started_us, :now_us), executor = 'slurm',"      \
      " slurm_name = :slurm_name, slurm_task = :slurm_task,"                  \
      " slurm_job_id = NULL WHERE id = :id AND state = 'queued'")             \
    /* A restart found it in flight: running again, same Slurm job. */        \
    X(JOB_SLURM_ATTACH,                                                       \
      "UPDATE jobs SET state = 'running' WHERE id = :id"                      \
      " AND state = 'queued' AND executor = 'slurm'"                          \
      " AND slurm_name IS NOT NULL")                                          \
    X(JOB_SLURM_SET_ID,                                                       \
      "UPDATE jobs SET slurm_job_id = :slurm_job_id WHERE id = :id"           \
      " AND executor = 'slurm'")                                              \
    X(JOB_EXECUTOR_LOCAL,                                                     \
      "UPDATE jobs SET executor = 'local', slurm_name = NULL,"                \
      " slurm_task = NULL, slurm_job_id = NULL"                               \
      " WHERE id = :id AND executor <> 'local'")                              \
    X(JOB_SWEEP_OF,                                                           \
      "SELECT sweep_id FROM sweep_runs WHERE job_id = :job_id"                \
      " ORDER BY sweep_id LIMIT 1")

/* derived.c: jobs of one dimensionless system (issue 15). */
#define HC__DERIVED_STATEMENTS(X)                                             \
    X(JOB_CANONICAL_SET,                                                      \
      "UPDATE jobs SET canonical_key = :canonical_key WHERE id = :id")        \
    /* A source holds its own run: neither a cache hit nor derived. */        \
    X(JOB_CANONICAL_SOURCE,                                                   \
      "SELECT id FROM jobs WHERE canonical_key = :canonical_key"              \
      " AND state = 'succeeded' AND cached_from IS NULL"                      \
      " AND derived_from IS NULL AND id <> :id ORDER BY id DESC LIMIT 1")     \
    X(JOB_CANONICAL_RUNNING,                                                  \
      "SELECT id FROM jobs WHERE canonical_key = :canonical_key"              \
      " AND state = 'running' AND derived_from IS NULL AND id <> :id"         \
      " ORDER BY id LIMIT 1")                                                 \
    X(JOB_DERIVED_SET,                                                        \
      "UPDATE jobs SET derived_from = :from_id,"                              \
      " derived_scales = :derived_scales WHERE id = :id AND state = 'running'")

/* Every listed statement: the store runs no other SQL but PRAGMAs and
 * the read transactions of its snapshot readers. */
#define HC__STORE_STATEMENTS(X)                                               \
    HC__DB_STATEMENTS(X)                                                      \
    HC__USERS_STATEMENTS(X)                                                   \
    HC__JOBS_STATEMENTS(X)                                                    \
    HC__SWEEPS_STATEMENTS(X)                                                  \
    HC__CHUNKS_STATEMENTS(X)                                                  \
    HC__USAGE_STATEMENTS(X)                                                   \
    HC__REPLICAS_STATEMENTS(X)                                                \
    HC__EXECUTOR_STATEMENTS(X)                                                \
    HC__DERIVED_STATEMENTS(X)

typedef enum hc__stmt_id {
#define HC__STMT_ENUM(name, sql) HC__STMT_##name,
    HC__STORE_STATEMENTS(HC__STMT_ENUM)
#undef HC__STMT_ENUM
    HC__STMT_COUNT
} hc__stmt_id;

#endif
