-- hertzchain daemon schema, migration 6: the replicas of ensemble jobs.
--
-- A job whose spec has "ensemble": {"replicas": K > 1} runs K nudged
-- replicas of its spec (hc_spec_replica), in parallel on the workers.  One
-- row per replica holds its own state, progress, results and — for
-- replicas r >= 1 — its checkpoint.  Replica 0 records the job's streams
-- and curves, so its checkpoint stays the job's (the checkpoints table,
-- written in the transaction of its rows); replicas r >= 1 store no rows,
-- only this checkpoint and their results.  The job itself is 'running'
-- from its first replica's start until every replica is final; then the
-- job's results_json is replica 0's results with the "ensemble" section
-- over all of them.  Rows are made when the job's first replica starts,
-- and go with the job when it is deleted (ON DELETE CASCADE).

CREATE TABLE job_replicas (
    job_id           INTEGER NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
    replica          INTEGER NOT NULL CHECK (replica >= 0),
    state            TEXT    NOT NULL CHECK (state IN
                         ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    error_code       INTEGER NOT NULL DEFAULT 0,
    error            TEXT,
    steps            INTEGER NOT NULL DEFAULT 0,
    steps_total      INTEGER NOT NULL DEFAULT 0,
    fraction         REAL    NOT NULL DEFAULT 0,
    t_us             REAL    NOT NULL DEFAULT 0,
    steps_per_s      REAL    NOT NULL DEFAULT 0,
    eta_s            REAL    NOT NULL DEFAULT 0,
    energy_rel_error REAL    NOT NULL DEFAULT 0,
    checkpoint_step  INTEGER,
    checkpoint       BLOB,
    results_json     TEXT,
    PRIMARY KEY (job_id, replica)
);

-- Storage accounting (migration 4): a replica's checkpoint and results
-- count for its job.
CREATE TRIGGER job_replicas_bytes_insert AFTER INSERT ON job_replicas BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
        + coalesce(length(NEW.checkpoint), 0)
        + coalesce(length(NEW.results_json), 0)
     WHERE id = NEW.job_id;
END;
CREATE TRIGGER job_replicas_bytes_delete AFTER DELETE ON job_replicas BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
        - coalesce(length(OLD.checkpoint), 0)
        - coalesce(length(OLD.results_json), 0)
     WHERE id = OLD.job_id;
END;
CREATE TRIGGER job_replicas_bytes_update AFTER UPDATE OF checkpoint, results_json
    ON job_replicas BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
        - coalesce(length(OLD.checkpoint), 0)
        - coalesce(length(OLD.results_json), 0)
        + coalesce(length(NEW.checkpoint), 0)
        + coalesce(length(NEW.results_json), 0)
     WHERE id = NEW.job_id;
END;
