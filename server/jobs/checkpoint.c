/* hertzchain — the checkpoint of a job's run (checkpoint.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "jobs/checkpoint.h"

/* The blob: this header, the integrator's checkpoint
 * (hc_sim_checkpoint_save) and the collector's state
 * (hc_collector_state_save), back to back. */
#define CKPT_MAGIC 0x4b524348u /* "HCRK" */
#define CKPT_VERSION 1u
typedef struct ckpt_header {
    uint32_t magic, version;
    uint64_t sim_bytes, collector_bytes;
    double env_vmax_mm_us;
    int64_t env_vmax_grain;
} ckpt_header;

int hc_job_checkpoint_build(hc_job_ckpt *ck, const hc_sim *sim,
                            const hc_collector *col,
                            const hc_series_envelope *env, hc_error *err)
{
    size_t ssize = hc_sim_checkpoint_size(sim);
    size_t csize = hc_collector_state_size(col);
    size_t size = sizeof(ckpt_header) + ssize + csize;
    if (size > ck->cap) {
        void *grown = realloc(ck->data, size);
        if (!grown)
            return hc_error_set(err, HC_ENOMEM, NULL,
                                "out of memory for a checkpoint of %zu bytes",
                                size);
        ck->data = grown;
        ck->cap = size;
    }
    ckpt_header h;
    memset(&h, 0, sizeof h);
    h.magic = CKPT_MAGIC;
    h.version = CKPT_VERSION;
    h.sim_bytes = ssize;
    h.collector_bytes = csize;
    h.env_vmax_mm_us = env->vmax_mm_us;
    h.env_vmax_grain = env->vmax_grain;
    unsigned char *p = ck->data;
    memcpy(p, &h, sizeof h);
    int rc = hc_sim_checkpoint_save(sim, p + sizeof h, ssize);
    if (rc == HC_OK)
        rc = hc_collector_state_save(col, p + sizeof h + ssize, csize);
    if (rc != HC_OK)
        return hc_error_set(err, rc, NULL, "cannot save a checkpoint");
    ck->used = size;
    return HC_OK;
}

int hc_job_checkpoint_load(hc_sim *sim, hc_collector *col,
                           hc_series_envelope *env, const void *data,
                           size_t size, hc_error *err)
{
    ckpt_header h;
    if (size < sizeof h)
        return hc_error_set(err, HC_ECHECKPOINT, NULL,
                            "checkpoint of %zu bytes is too short", size);
    memcpy(&h, data, sizeof h);
    if (h.magic != CKPT_MAGIC || h.version != CKPT_VERSION ||
        h.sim_bytes > size - sizeof h ||
        h.collector_bytes != size - sizeof h - h.sim_bytes)
        return hc_error_set(err, HC_ECHECKPOINT, NULL,
                            "not a job checkpoint of version %u",
                            CKPT_VERSION);
    const unsigned char *p = (const unsigned char *)data + sizeof h;
    int rc = hc_sim_checkpoint_load(sim, p, (size_t)h.sim_bytes, err);
    if (rc == HC_OK)
        rc = hc_collector_state_load(col, p + h.sim_bytes,
                                     (size_t)h.collector_bytes, err);
    if (rc != HC_OK)
        return rc;
    env->vmax_mm_us = h.env_vmax_mm_us;
    env->vmax_grain = (int)h.env_vmax_grain;
    return HC_OK;
}

void hc_job_checkpoint_free(hc_job_ckpt *ck)
{
    free(ck->data);
    memset(ck, 0, sizeof *ck);
}
