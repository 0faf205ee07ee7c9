/* hertzchain — the files `hertzchaind run --out DIR` keeps for the daemon
 * when it runs as a Slurm job: what it has done so far (progress.json), a
 * checkpoint to resume from (checkpoint.bin) and the rows the daemon
 * imports into its store (rows.bin, curves.json beside results.json).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The writer is one process (the run), the reader the daemon polling a
 * shared file system: every file a reader may see half-written is written
 * whole under a temporary name and renamed (rename is atomic on POSIX and
 * NFS), except rows.bin, which only grows, whose complete prefix the
 * checkpoint records, and which is imported only after results.json (the
 * last file written) exists.
 *
 * rows.bin: "HCROWS01", a uint32 byte-order mark 0x01020304, then records
 * { int32 stream, uint32 ncols, int64 step, double row[ncols] } in the
 * order the engine produced them: exactly the rows the local pool stores
 * (stream numbers of store.h; the series with its vmax envelope), native
 * byte order (the mark refuses a file from a machine of the other order).
 */
#ifndef HC_JOBS_RUN_FILES_H
#define HC_JOBS_RUN_FILES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "hertzchain/error.h"
#include "store/store.h"

#define HC_RUN_ROWS_FILE "rows.bin"
#define HC_RUN_CURVES_FILE "curves.json"
#define HC_RUN_PROGRESS_FILE "progress.json"
#define HC_RUN_CHECKPOINT_FILE "checkpoint.bin"
#define HC_RUN_RESULTS_FILE "results.json"
#define HC_RUN_ROWS_MAGIC "HCROWS01"
#define HC_RUN_BOM 0x01020304u

/* Files whose length a checkpoint records (truncated back to it on a
 * resume): rows.bin and the CSV streams. */
enum { HC_RUN_TRACKED_FILES = 4 };
extern const char *const hc_run_tracked_files[HC_RUN_TRACKED_FILES];

/* One rows.bin record header. */
typedef struct hc_run_row_header {
    int32_t stream;
    uint32_t ncols;
    int64_t step;
} hc_run_row_header;

/* Write the rows.bin file header to f; 0 or -1 (errno). */
int hc_run_rows_begin(FILE *f);
/* Append one record; 0 or -1 (errno). */
int hc_run_rows_put(FILE *f, int stream, int64_t step, const double *row,
                    size_t ncols);

/* A run's progress as the daemon shows it, plus the run's CPU seconds so
 * far (this attempt) and when it was written. */
typedef struct hc_run_progress {
    hc_job_progress p;
    double cpu_s;
    int64_t written_us;
} hc_run_progress;

/* Write DIR/progress.json atomically (temporary file + rename; no fsync:
 * a lost update is replaced a second later).  0 or -1 (errno). */
int hc_run_progress_write(const char *dir, const hc_run_progress *p);
/* Read it; HC_STORE_ENOTFOUND when there is none yet, HC_EIO when it is
 * not a progress file. */
int hc_run_progress_read(const char *dir, hc_run_progress *out,
                         hc_error *err);

/* checkpoint.bin: the job checkpoint blob (jobs/checkpoint.h) with the step
 * it was taken at, the spec's canonical hash (a checkpoint of another spec
 * is never loaded) and the lengths of the tracked files at that step.
 * Written atomically and fsync'ed (after the tracked files were flushed
 * and fsync'ed), so that it never claims rows that are not on disk. */
typedef struct hc_run_checkpoint {
    char spec_hash[65];
    int64_t step;
    int64_t lengths[HC_RUN_TRACKED_FILES];   /* -1: the file is not used */
    hc_job_progress progress;
    const void *blob;         /* write: the caller's; read: blob_owned */
    void *blob_owned;         /* read: malloc'ed, the caller frees it */
    size_t blob_size;
} hc_run_checkpoint;

int hc_run_checkpoint_write(const char *dir, const hc_run_checkpoint *ck);
/* HC_STORE_ENOTFOUND when there is none; HC_ECHECKPOINT when it is not one
 * (damaged, other byte order); free ck->blob_owned. */
int hc_run_checkpoint_read(const char *dir, hc_run_checkpoint *ck,
                           hc_error *err);

/* dir/name into out (size len); false when it does not fit. */
bool hc_run_path(char *out, size_t len, const char *dir, const char *name);

#endif
