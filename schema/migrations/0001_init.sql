-- hertzchain daemon schema, migration 1: users, tokens, jobs and their
-- recorded data.  Applied once, inside a transaction, by hc_store_open and
-- recorded in schema_migrations.  Times are µs since the Unix epoch (UTC).

CREATE TABLE users (
    id          INTEGER PRIMARY KEY,
    name        TEXT    NOT NULL UNIQUE,
    admin       INTEGER NOT NULL DEFAULT 0 CHECK (admin IN (0, 1)),
    revoked     INTEGER NOT NULL DEFAULT 0 CHECK (revoked IN (0, 1)),
    created_us  INTEGER NOT NULL
);

-- Only the SHA-256 of a token is stored (64 hex characters).
CREATE TABLE tokens (
    id          INTEGER PRIMARY KEY,
    user_id     INTEGER NOT NULL REFERENCES users(id),
    hash        TEXT    NOT NULL UNIQUE CHECK (length(hash) = 64),
    created_us  INTEGER NOT NULL
);
CREATE INDEX tokens_user ON tokens(user_id);

-- AUTOINCREMENT: ids are never reused, so list cursors and cached_from
-- references stay meaningful.  Small columns first, the two JSON texts
-- last, so that listing does not walk their overflow pages.
CREATE TABLE jobs (
    id               INTEGER PRIMARY KEY AUTOINCREMENT,
    owner_id         INTEGER NOT NULL REFERENCES users(id),
    name             TEXT    NOT NULL,
    state            TEXT    NOT NULL CHECK (state IN
                         ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    created_us       INTEGER NOT NULL,
    started_us       INTEGER,
    finished_us      INTEGER,
    spec_hash        TEXT    NOT NULL CHECK (length(spec_hash) = 64),
    cache            INTEGER NOT NULL CHECK (cache IN (0, 1)),
    size             REAL    NOT NULL,
    cached_from      INTEGER REFERENCES jobs(id),
    error_code       INTEGER NOT NULL DEFAULT 0,
    error            TEXT,
    steps            INTEGER NOT NULL DEFAULT 0,
    steps_total      INTEGER NOT NULL DEFAULT 0,
    fraction         REAL    NOT NULL DEFAULT 0,
    t_us             REAL    NOT NULL DEFAULT 0,
    steps_per_s      REAL    NOT NULL DEFAULT 0,
    eta_s            REAL    NOT NULL DEFAULT 0,
    energy_rel_error REAL    NOT NULL DEFAULT 0,
    spec_json        TEXT    NOT NULL,
    results_json     TEXT
);
CREATE INDEX jobs_owner ON jobs(owner_id, id);
CREATE INDEX jobs_state ON jobs(state, id);
CREATE INDEX jobs_hash ON jobs(spec_hash, state, id);

-- The latest checkpoint of a running job (full integrator state).  Every
-- stored chunk of the job has step_to <= step.
CREATE TABLE checkpoints (
    job_id    INTEGER PRIMARY KEY REFERENCES jobs(id),
    step      INTEGER NOT NULL,
    saved_us  INTEGER NOT NULL,
    data      BLOB    NOT NULL
);

-- Streams a job records: 0 series, 1 ke_density, 2 grain_velocities,
-- 3 late_velocities, 4 grain_energies.  columns: names joined by '\n',
-- the first one "t_us".
CREATE TABLE streams (
    job_id   INTEGER NOT NULL REFERENCES jobs(id),
    stream   INTEGER NOT NULL CHECK (stream BETWEEN 0 AND 4),
    ncols    INTEGER NOT NULL CHECK (ncols >= 1),
    columns  TEXT    NOT NULL,
    PRIMARY KEY (job_id, stream)
);

-- Rows in chunks: steps is nrows little-endian int64, data nrows * ncols
-- little-endian IEEE doubles, row-major.  No chunk straddles a checkpoint.
CREATE TABLE chunks (
    id         INTEGER PRIMARY KEY,
    job_id     INTEGER NOT NULL,
    stream     INTEGER NOT NULL,
    seq        INTEGER NOT NULL,
    step_from  INTEGER NOT NULL,
    step_to    INTEGER NOT NULL,
    t_from_us  REAL    NOT NULL,
    t_to_us    REAL    NOT NULL,
    nrows      INTEGER NOT NULL CHECK (nrows >= 1),
    steps      BLOB    NOT NULL,
    data       BLOB    NOT NULL,
    UNIQUE (job_id, stream, seq),
    FOREIGN KEY (job_id, stream) REFERENCES streams(job_id, stream)
);

-- Curves of the analyses, one JSON document per job and name.
CREATE TABLE curves (
    job_id  INTEGER NOT NULL REFERENCES jobs(id),
    name    TEXT    NOT NULL,
    json    TEXT    NOT NULL,
    PRIMARY KEY (job_id, name)
);
