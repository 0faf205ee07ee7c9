-- hertzchain daemon schema, migration 2: sweeps.  A sweep is a batch of
-- ordinary jobs (one per point and replica, submitted through the pool so
-- that fair scheduling and the per-user limits apply); these tables only
-- remember which jobs belong to which sweep and what the request was.
-- The sweep's state and table are computed from its jobs when read.

CREATE TABLE sweeps (
    id              INTEGER PRIMARY KEY AUTOINCREMENT,
    owner_id        INTEGER NOT NULL REFERENCES users(id),
    name            TEXT    NOT NULL,
    created_us      INTEGER NOT NULL,
    cancelled_us    INTEGER,
    n_points        INTEGER NOT NULL CHECK (n_points >= 1),
    n_runs          INTEGER NOT NULL CHECK (n_runs >= n_points),
    -- The request as sent, and its expansion (hc_sweep_expansion_to_json):
    -- axes, points with their values, runs with their full specs.
    request_json    TEXT    NOT NULL,
    expansion_json  TEXT    NOT NULL
);
CREATE INDEX sweeps_owner ON sweeps(owner_id, id);

-- One row per run (point x replica).  job_id is NULL when the submission
-- of that run was refused (error_code / error say why: a queue limit, a
-- size limit); such a run counts as failed and the others go on.
CREATE TABLE sweep_runs (
    sweep_id    INTEGER NOT NULL REFERENCES sweeps(id),
    run         INTEGER NOT NULL CHECK (run >= 0),
    point       INTEGER NOT NULL CHECK (point >= 0),
    replica     INTEGER NOT NULL CHECK (replica >= 0),
    job_id      INTEGER REFERENCES jobs(id),
    error_code  INTEGER NOT NULL DEFAULT 0,
    error       TEXT,
    PRIMARY KEY (sweep_id, run)
);
CREATE INDEX sweep_runs_job ON sweep_runs(job_id);
