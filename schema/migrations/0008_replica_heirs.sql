-- hertzchain daemon schema, migration 8: the replicas of an ensemble move
-- to its oldest cache hit when the ensemble is deleted.
--
-- A cache hit reads its source's rows through cached_from (streams, chunks,
-- curves, and now the replicas of an ensemble: GET /v1/jobs/{id}/replicas).
-- Deleting the source hands those rows to the oldest hit (usage.c), so the
-- replicas' job_id may now change.  Migration 6's update trigger counted
-- an update for NEW.job_id only; this one takes the old bytes off the old
-- job and puts the new ones on the new, as migration 4's chunk and curve
-- triggers do, so stored_bytes stays exact across the move.

DROP TRIGGER job_replicas_bytes_update;
CREATE TRIGGER job_replicas_bytes_update
    AFTER UPDATE OF job_id, checkpoint, results_json ON job_replicas BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
        - coalesce(length(OLD.checkpoint), 0)
        - coalesce(length(OLD.results_json), 0)
     WHERE id = OLD.job_id;
    UPDATE jobs SET stored_bytes = stored_bytes
        + coalesce(length(NEW.checkpoint), 0)
        + coalesce(length(NEW.results_json), 0)
     WHERE id = NEW.job_id;
END;
