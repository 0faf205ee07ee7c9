/* hertzchain — the files of a run kept for the daemon (run_files.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <jansson.h>

#include "common/clock.h"
#include "jobs/run_files.h"

const char *const hc_run_tracked_files[HC_RUN_TRACKED_FILES] = {
    HC_RUN_ROWS_FILE, "series.csv", "ke_density.csv", "grain_velocities.csv"};

bool hc_run_path(char *out, size_t len, const char *dir, const char *name)
{
    size_t n = strlen(dir);
    while (n > 1 && dir[n - 1] == '/')
        n--;
    int w = snprintf(out, len, "%.*s/%s", (int)n, dir, name);
    return w > 0 && (size_t)w < len;
}

int hc_run_rows_begin(FILE *f)
{
    uint32_t bom = HC_RUN_BOM;
    if (fwrite(HC_RUN_ROWS_MAGIC, 1, 8, f) != 8 ||
        fwrite(&bom, sizeof bom, 1, f) != 1)
        return -1;
    return 0;
}

int hc_run_rows_put(FILE *f, int stream, int64_t step, const double *row,
                    size_t ncols)
{
    hc_run_row_header h = {(int32_t)stream, (uint32_t)ncols, step};
    if (fwrite(&h, sizeof h, 1, f) != 1 ||
        fwrite(row, sizeof *row, ncols, f) != ncols)
        return -1;
    return 0;
}

/* Write len bytes to dir/name through dir/name.tmp and a rename; fsync
 * both the file and (for durability of the rename) nothing more: callers
 * that need it fsync first (sync true). */
static int write_atomic(const char *dir, const char *name, const void *data,
                        size_t len, const void *data2, size_t len2, bool sync)
{
    char path[4096], tmp[4200];
    if (!hc_run_path(path, sizeof path, dir, name)) {
        errno = ENAMETOOLONG;
        return -1;
    }
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
        return -1;
    const void *parts[2] = {data, data2};
    size_t lens[2] = {len, len2};
    for (int k = 0; k < 2; k++) {
        const char *p = parts[k];
        size_t left = lens[k];
        while (left > 0) {
            ssize_t w = write(fd, p, left);
            if (w < 0 && errno == EINTR)
                continue;
            if (w <= 0) {
                int e = w < 0 ? errno : ENOSPC;
                close(fd);
                unlink(tmp);
                errno = e;
                return -1;
            }
            p += w;
            left -= (size_t)w;
        }
    }
    if ((sync && fsync(fd) != 0) || close(fd) != 0) {
        int e = errno;
        unlink(tmp);
        errno = e;
        return -1;
    }
    if (rename(tmp, path) != 0) {
        int e = errno;
        unlink(tmp);
        errno = e;
        return -1;
    }
    return 0;
}

/* Non-finite figures (no ETA yet) are not JSON: written as 0. */
static double fin(double x)
{
    return isfinite(x) ? x : 0.0;
}

int hc_run_progress_write(const char *dir, const hc_run_progress *p)
{
    char text[768];
    int n = snprintf(text, sizeof text,
                     "{\"steps\":%lld,\"steps_total\":%lld,\"fraction\":%.17g,"
                     "\"t_us\":%.17g,\"steps_per_s\":%.17g,\"eta_s\":%.17g,"
                     "\"energy_rel_error\":%.17g,\"cpu_s\":%.17g,"
                     "\"written_us\":%lld}\n",
                     (long long)p->p.steps, (long long)p->p.steps_total,
                     fin(p->p.fraction), fin(p->p.t_us),
                     fin(p->p.steps_per_s), fin(p->p.eta_s),
                     fin(p->p.energy_rel_error), fin(p->cpu_s),
                     (long long)p->written_us);
    if (n < 0 || (size_t)n >= sizeof text) {
        errno = EOVERFLOW;
        return -1;
    }
    return write_atomic(dir, HC_RUN_PROGRESS_FILE, text, (size_t)n, NULL, 0,
                        false);
}

/* A number field of a progress file, 0 when missing. */
static double num(const json_t *o, const char *k)
{
    const json_t *v = json_object_get(o, k);
    return json_is_number(v) ? json_number_value(v) : 0.0;
}

int hc_run_progress_read(const char *dir, hc_run_progress *out,
                         hc_error *err)
{
    memset(out, 0, sizeof *out);
    char path[4096];
    if (!hc_run_path(path, sizeof path, dir, HC_RUN_PROGRESS_FILE))
        return hc_error_set(err, HC_EIO, NULL, "%s: path too long", dir);
    json_error_t je;
    json_t *doc = json_load_file(path, 0, &je);
    if (!doc) {
        if (access(path, F_OK) != 0)
            return hc_error_set(err, HC_STORE_ENOTFOUND, NULL,
                                "%s: no progress yet", path);
        return hc_error_set(err, HC_EIO, NULL, "%s: %s", path, je.text);
    }
    if (!json_is_object(doc)) {
        json_decref(doc);
        return hc_error_set(err, HC_EIO, NULL, "%s: not an object", path);
    }
    out->p.steps = (int64_t)num(doc, "steps");
    out->p.steps_total = (int64_t)num(doc, "steps_total");
    out->p.fraction = num(doc, "fraction");
    out->p.t_us = num(doc, "t_us");
    out->p.steps_per_s = num(doc, "steps_per_s");
    out->p.eta_s = num(doc, "eta_s");
    out->p.energy_rel_error = num(doc, "energy_rel_error");
    out->cpu_s = num(doc, "cpu_s");
    out->written_us = (int64_t)num(doc, "written_us");
    json_decref(doc);
    return HC_OK;
}

/* checkpoint.bin's fixed part. */
#define RUN_CKPT_MAGIC "HCRUNCK1"
typedef struct run_ckpt_header {
    char magic[8];
    uint32_t bom, nfiles;
    char spec_hash[72];
    int64_t step;
    int64_t lengths[HC_RUN_TRACKED_FILES];
    int64_t p_steps, p_steps_total;
    double p_fraction, p_t_us, p_energy_rel_error;
    uint64_t blob_size;
} run_ckpt_header;

int hc_run_checkpoint_write(const char *dir, const hc_run_checkpoint *ck)
{
    run_ckpt_header h;
    memset(&h, 0, sizeof h);
    memcpy(h.magic, RUN_CKPT_MAGIC, 8);
    h.bom = HC_RUN_BOM;
    h.nfiles = HC_RUN_TRACKED_FILES;
    snprintf(h.spec_hash, sizeof h.spec_hash, "%s", ck->spec_hash);
    h.step = ck->step;
    memcpy(h.lengths, ck->lengths, sizeof h.lengths);
    h.p_steps = ck->progress.steps;
    h.p_steps_total = ck->progress.steps_total;
    h.p_fraction = ck->progress.fraction;
    h.p_t_us = ck->progress.t_us;
    h.p_energy_rel_error = ck->progress.energy_rel_error;
    h.blob_size = ck->blob_size;
    return write_atomic(dir, HC_RUN_CHECKPOINT_FILE, &h, sizeof h, ck->blob,
                        ck->blob_size, true);
}

int hc_run_checkpoint_read(const char *dir, hc_run_checkpoint *ck,
                           hc_error *err)
{
    memset(ck, 0, sizeof *ck);
    char path[4096];
    if (!hc_run_path(path, sizeof path, dir, HC_RUN_CHECKPOINT_FILE))
        return hc_error_set(err, HC_EIO, NULL, "%s: path too long", dir);
    FILE *f = fopen(path, "rb");
    if (!f) {
        if (errno == ENOENT)
            return hc_error_set(err, HC_STORE_ENOTFOUND, NULL,
                                "%s: no checkpoint", path);
        return hc_error_set(err, HC_EIO, NULL, "%s: %s", path,
                            strerror(errno));
    }
    run_ckpt_header h;
    int rc = HC_OK;
    void *blob = NULL;
    if (fread(&h, sizeof h, 1, f) != 1 || memcmp(h.magic, RUN_CKPT_MAGIC, 8)
        || h.bom != HC_RUN_BOM || h.nfiles != HC_RUN_TRACKED_FILES
        || h.blob_size > ((uint64_t)1 << 40)) {
        rc = hc_error_set(err, HC_ECHECKPOINT, NULL,
                          "%s: not a run checkpoint of this format", path);
        goto out;
    }
    blob = malloc(h.blob_size ? (size_t)h.blob_size : 1);
    if (!blob) {
        rc = hc_error_set(err, HC_ENOMEM, NULL,
                          "out of memory for a checkpoint of %llu bytes",
                          (unsigned long long)h.blob_size);
        goto out;
    }
    if (fread(blob, 1, (size_t)h.blob_size, f) != (size_t)h.blob_size ||
        fgetc(f) != EOF) {
        rc = hc_error_set(err, HC_ECHECKPOINT, NULL,
                          "%s: truncated or overlong", path);
        goto out;
    }
    memcpy(ck->spec_hash, h.spec_hash, sizeof ck->spec_hash - 1);
    ck->spec_hash[sizeof ck->spec_hash - 1] = '\0';
    ck->step = h.step;
    memcpy(ck->lengths, h.lengths, sizeof h.lengths);
    ck->progress.steps = h.p_steps;
    ck->progress.steps_total = h.p_steps_total;
    ck->progress.fraction = h.p_fraction;
    ck->progress.t_us = h.p_t_us;
    ck->progress.energy_rel_error = h.p_energy_rel_error;
    ck->blob = blob;
    ck->blob_owned = blob;
    ck->blob_size = (size_t)h.blob_size;
    blob = NULL;
out:
    free(blob);
    fclose(f);
    return rc;
}
