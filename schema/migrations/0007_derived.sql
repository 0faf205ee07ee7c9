-- Issue 15: jobs served from a run of the same dimensionless system.
-- canonical_key: SHA-256 (hex) of the spec's canonical form
--   (include/hertzchain/canonical.h), NULL when the spec has none or says
--   "cache": false.
-- derived_from: the succeeded job whose rows, curves and results this job's
--   are an exact rescaling of (no REFERENCES: the source may be deleted
--   later; the derived job owns copies of everything it serves).
-- derived_scales: the factors (time, velocity, mass, length, energy, force,
--   impulse, frequency) as a JSON object, value here = value there × factor.
ALTER TABLE jobs ADD COLUMN canonical_key TEXT
    CHECK (canonical_key IS NULL OR length(canonical_key) = 64);
ALTER TABLE jobs ADD COLUMN derived_from INTEGER;
ALTER TABLE jobs ADD COLUMN derived_scales TEXT;
CREATE INDEX jobs_canonical ON jobs(canonical_key, state, id);
