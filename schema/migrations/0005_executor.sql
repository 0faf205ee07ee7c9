-- hertzchain daemon schema, migration 5: where a job runs.
--
-- executor: 'local' (the daemon's worker threads) or 'slurm' (one batch job
-- on a cluster, issue 13).  For a Slurm job:
--   slurm_name    the Slurm job name it was handed over under
--                 (hc-<server>-<id>, or hc-<server>-a<first id> for a job
--                 array), recorded BEFORE sbatch runs, so that a daemon that
--                 dies between sbatch and recording the id finds the job again
--                 by name in squeue instead of submitting it twice;
--   slurm_task    its index in that job array, NULL for a single job;
--   slurm_job_id  Slurm's id once sbatch answered: "1234", or "1234_5" for
--                 task 5 of array job 1234.
-- A job the local pool starts (a daemon restarted with --executor local)
-- has them cleared: executor says where it actually ran.
ALTER TABLE jobs ADD COLUMN executor TEXT NOT NULL DEFAULT 'local'
    CHECK (executor IN ('local', 'slurm'));
ALTER TABLE jobs ADD COLUMN slurm_name TEXT;
ALTER TABLE jobs ADD COLUMN slurm_task INTEGER CHECK (slurm_task >= 0);
ALTER TABLE jobs ADD COLUMN slurm_job_id TEXT;
