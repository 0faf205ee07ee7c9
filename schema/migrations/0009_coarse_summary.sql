-- hertzchain daemon schema, migration 9: a coarse summary per chunk.
--
-- chunk_meta.coarse holds a second, coarser min/max summary of the chunk:
-- the same layout as chunk_meta.summary (server/store/chunk_codec.h) with
-- one block of the whole chunk, i.e. for each value column the row of the
-- chunk's minimum and the row of its maximum, in full.  A decimated read of
-- a long window (10^6 rows to 2000 points) bins whole chunks and reads only
-- these, about 2 KiB per 4096-row chunk, instead of the fine summaries'
-- ~1/11 of the data.  NULL for chunks written before this migration and
-- for streams without value columns: such chunks are read from their fine
-- summaries, as before.
ALTER TABLE chunk_meta ADD COLUMN coarse BLOB;

-- jobs.stored_bytes (migration 4) counts the coarse summary with the fine
-- one: the triggers that count chunk_meta are replaced by ones that count
-- both.
DROP TRIGGER chunks_bytes_update;
DROP TRIGGER chunk_meta_bytes_insert;
DROP TRIGGER chunk_meta_bytes_delete;
DROP TRIGGER chunk_meta_bytes_update;

CREATE TRIGGER chunks_bytes_update AFTER UPDATE OF job_id, steps, data
    ON chunks BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes - length(OLD.steps)
                                   - length(OLD.data)
        - coalesce((SELECT coalesce(length(summary), 0)
                           + coalesce(length(coarse), 0) FROM chunk_meta
                    WHERE chunk_id = OLD.id), 0)
     WHERE id = OLD.job_id;
    UPDATE jobs SET stored_bytes = stored_bytes + length(NEW.steps)
                                   + length(NEW.data)
        + coalesce((SELECT coalesce(length(summary), 0)
                           + coalesce(length(coarse), 0) FROM chunk_meta
                    WHERE chunk_id = NEW.id), 0)
     WHERE id = NEW.job_id;
END;
CREATE TRIGGER chunk_meta_bytes_insert AFTER INSERT ON chunk_meta BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
                                   + coalesce(length(NEW.summary), 0)
                                   + coalesce(length(NEW.coarse), 0)
     WHERE id = (SELECT job_id FROM chunks WHERE id = NEW.chunk_id);
END;
CREATE TRIGGER chunk_meta_bytes_delete AFTER DELETE ON chunk_meta BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
                                   - coalesce(length(OLD.summary), 0)
                                   - coalesce(length(OLD.coarse), 0)
     WHERE id = (SELECT job_id FROM chunks WHERE id = OLD.chunk_id);
END;
CREATE TRIGGER chunk_meta_bytes_update AFTER UPDATE OF summary, coarse,
    chunk_id ON chunk_meta BEGIN
    UPDATE jobs SET stored_bytes = stored_bytes
                                   - coalesce(length(OLD.summary), 0)
                                   - coalesce(length(OLD.coarse), 0)
     WHERE id = (SELECT job_id FROM chunks WHERE id = OLD.chunk_id);
    UPDATE jobs SET stored_bytes = stored_bytes
                                   + coalesce(length(NEW.summary), 0)
                                   + coalesce(length(NEW.coarse), 0)
     WHERE id = (SELECT job_id FROM chunks WHERE id = NEW.chunk_id);
END;
