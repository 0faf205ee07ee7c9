-- hertzchain daemon schema, migration 4: storage accounting and quotas.
--
-- jobs.stored_bytes is what a job holds in the database: its chunks
-- (steps + data BLOBs as stored, and their summaries in chunk_meta),
-- curves, results and checkpoint.  Triggers
-- keep it exact in the transaction of every write, so no writer can forget
-- it (and whatever a chunk's encoding, its stored length counts).  A cache
-- hit holds only its results copy.  jobs.predicted_bytes is the upper
-- bound computed from the spec at submission (raw bytes of every stored
-- stream, the largest checkpoint, the curves); queued and running jobs
-- reserve it against their owner's quota.  jobs.cpu_seconds: the worker
-- thread's CPU time spent on the job, summed over its attempts.
-- users.storage_quota_bytes: NULL means the daemon's default quota.

ALTER TABLE users ADD COLUMN storage_quota_bytes INTEGER
    CHECK (storage_quota_bytes IS NULL OR storage_quota_bytes >= 0);
ALTER TABLE jobs ADD COLUMN predicted_bytes INTEGER NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN stored_bytes INTEGER NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN cpu_seconds REAL NOT NULL DEFAULT 0;

-- Existing jobs: what they hold now.
UPDATE jobs SET stored_bytes =
      coalesce((SELECT sum(length(steps) + length(data)) FROM chunks
                WHERE chunks.job_id = jobs.id), 0)
    + coalesce((SELECT sum(coalesce(length(m.summary), 0)) FROM chunk_meta m
                JOIN chunks c ON c.id = m.chunk_id
                WHERE c.job_id = jobs.id), 0)
    + coalesce((SELECT sum(length(json)) FROM curves
                WHERE curves.job_id = jobs.id), 0)
    + coalesce((SELECT length(data) FROM checkpoints
                WHERE checkpoints.job_id = jobs.id), 0)
    + coalesce(length(results_json), 0);

CREATE TRIGGER chunks_bytes_insert AFTER INSERT ON chunks BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes + length(NEW.steps)
                                   + length(NEW.data)
     WHERE id = NEW.job_id;
END;
CREATE TRIGGER chunks_bytes_delete AFTER DELETE ON chunks BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes - length(OLD.steps)
                                   - length(OLD.data)
     WHERE id = OLD.job_id;
END;
CREATE TRIGGER chunks_bytes_update AFTER UPDATE OF job_id, steps, data
    ON chunks BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes - length(OLD.steps)
                                   - length(OLD.data)
        - coalesce((SELECT length(summary) FROM chunk_meta
                    WHERE chunk_id = OLD.id), 0)
     WHERE id = OLD.job_id;
    UPDATE jobs SET stored_bytes = stored_bytes + length(NEW.steps)
                                   + length(NEW.data)
        + coalesce((SELECT length(summary) FROM chunk_meta
                    WHERE chunk_id = NEW.id), 0)
     WHERE id = NEW.job_id;
END;

-- A chunk's summary (chunk_meta, migration 3) counts for the chunk's job.
-- Deleting a chunk deletes its summary first, while the chunk still names
-- its job (the foreign key's cascade would run after the chunk is gone).
CREATE TRIGGER chunks_meta_first BEFORE DELETE ON chunks BEGIN
    DELETE FROM chunk_meta WHERE chunk_id = OLD.id;
END;
CREATE TRIGGER chunk_meta_bytes_insert AFTER INSERT ON chunk_meta BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
                                   + coalesce(length(NEW.summary), 0)
     WHERE id = (SELECT job_id FROM chunks WHERE id = NEW.chunk_id);
END;
CREATE TRIGGER chunk_meta_bytes_delete AFTER DELETE ON chunk_meta BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
                                   - coalesce(length(OLD.summary), 0)
     WHERE id = (SELECT job_id FROM chunks WHERE id = OLD.chunk_id);
END;
CREATE TRIGGER chunk_meta_bytes_update AFTER UPDATE OF summary, chunk_id
    ON chunk_meta BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
                                   - coalesce(length(OLD.summary), 0)
     WHERE id = (SELECT job_id FROM chunks WHERE id = OLD.chunk_id);
    UPDATE jobs SET stored_bytes = stored_bytes
                                   + coalesce(length(NEW.summary), 0)
     WHERE id = (SELECT job_id FROM chunks WHERE id = NEW.chunk_id);
END;

-- Curves and checkpoints are written with INSERT OR REPLACE, whose
-- implicit delete fires no delete trigger (recursive_triggers stays off,
-- SQLite's default): the row about to be replaced is subtracted first.
CREATE TRIGGER curves_bytes_replace BEFORE INSERT ON curves BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
        - coalesce((SELECT length(json) FROM curves
                    WHERE job_id = NEW.job_id AND name = NEW.name), 0)
     WHERE id = NEW.job_id;
END;
CREATE TRIGGER curves_bytes_insert AFTER INSERT ON curves BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes + length(NEW.json)
     WHERE id = NEW.job_id;
END;
CREATE TRIGGER curves_bytes_delete AFTER DELETE ON curves BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes - length(OLD.json)
     WHERE id = OLD.job_id;
END;
CREATE TRIGGER curves_bytes_update AFTER UPDATE OF job_id, json
    ON curves BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes - length(OLD.json)
     WHERE id = OLD.job_id;
    UPDATE jobs SET stored_bytes = stored_bytes + length(NEW.json)
     WHERE id = NEW.job_id;
END;

CREATE TRIGGER checkpoints_bytes_replace BEFORE INSERT ON checkpoints BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
        - coalesce((SELECT length(data) FROM checkpoints
                    WHERE job_id = NEW.job_id), 0)
     WHERE id = NEW.job_id;
END;
CREATE TRIGGER checkpoints_bytes_insert AFTER INSERT ON checkpoints BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes + length(NEW.data)
     WHERE id = NEW.job_id;
END;
CREATE TRIGGER checkpoints_bytes_delete AFTER DELETE ON checkpoints BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes - length(OLD.data)
     WHERE id = OLD.job_id;
END;
CREATE TRIGGER checkpoints_bytes_update AFTER UPDATE OF job_id, data
    ON checkpoints BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes - length(OLD.data)
     WHERE id = OLD.job_id;
    UPDATE jobs SET stored_bytes = stored_bytes + length(NEW.data)
     WHERE id = NEW.job_id;
END;

-- results_json lives on the row itself: an AFTER UPDATE trigger that
-- updates the same row only touches stored_bytes, which is not in its
-- column list, so it does not fire itself.
CREATE TRIGGER jobs_results_bytes AFTER UPDATE OF results_json ON jobs BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
                                   - coalesce(length(OLD.results_json), 0)
                                   + coalesce(length(NEW.results_json), 0)
     WHERE id = NEW.id;
END;
CREATE TRIGGER jobs_results_bytes_insert AFTER INSERT ON jobs
    WHEN NEW.results_json IS NOT NULL BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes + length(NEW.results_json)
     WHERE id = NEW.id;
END;
