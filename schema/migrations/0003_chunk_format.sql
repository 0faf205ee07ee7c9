-- hertzchain daemon schema, migration 3: compressed chunks and their
-- min/max summaries (server/store/chunk_codec.h describes the formats).
--
-- A chunk without a chunk_meta row is format 0, as migration 1 wrote it
-- (raw little-endian steps and row-major doubles), so a database written
-- before this migration reads unchanged; new chunks are written in format 1
-- (per-column XOR + byte shuffle + zstd) with a summary.  The summary lives
-- in its own table, apart from the chunk's large blobs: a decimated read
-- walks only summaries, never the pages of the data.
CREATE TABLE chunk_meta (
    chunk_id  INTEGER PRIMARY KEY REFERENCES chunks(id) ON DELETE CASCADE,
    format    INTEGER NOT NULL CHECK (format >= 0),
    summary   BLOB
);
