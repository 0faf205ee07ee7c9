/* hertzchain — the store's side of derived jobs: the canonical key of a
 * job, the lookup of a run of the same dimensionless system, and the mark
 * of a job served from one (issue 15; include/hertzchain/canonical.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A derived job owns copies of its rows, curves and results (rescaled by
 * the jobs layer), so deleting its source takes nothing from it;
 * derived_from then names a job that no longer exists (the API says so).
 */
#include <string.h>

#include "store/store_internal.h"

int hc_store_job_canonical_set(hc_store *db, int64_t id, const char *key,
                               hc_error *err)
{
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    if ((rc = hc__job_canonical_set_tx(db, id, key, err)) != HC_OK) {
        hc__rollback(db);
        return rc;
    }
    return hc__commit(db, err);
}

int hc__job_canonical_set_tx(hc_store *db, int64_t id, const char *key,
                             hc_error *err)
{
    if (!key || strlen(key) != 64)
        return hc_error_set(err, HC_EINVAL, "canonical_key",
                            "canonical_key: must be 64 hex characters");
    hc__query q;
    hc__q_open(&q, db, HC__STMT_JOB_CANONICAL_SET, err);
    hc__q_text(&q, ":canonical_key", key, "canonical_key");
    hc__q_i64(&q, ":id", id);
    return hc__q_exec(&q, "set canonical key");
}

/* One id from a statement with :canonical_key and :id, 0 when no row. */
static int one_id(hc_store *db, hc__stmt_id sid, const char *key,
                  int64_t self_id, int64_t *out, hc_error *err)
{
    *out = 0;
    hc__query q;
    int rc = hc__q_open(&q, db, sid, err);
    hc__q_text(&q, ":canonical_key", key, "canonical_key");
    hc__q_i64(&q, ":id", self_id);
    if (rc == HC_OK)
        rc = hc__q_ready(&q);
    if (rc != HC_OK)
        return rc;
    return hc__q_scalar_i64(&q, "canonical lookup", out, NULL);
}

int hc_store_job_canonical_source(hc_store *db, const char *key,
                                  int64_t self_id, int64_t *source_id,
                                  int64_t *running_id, hc_error *err)
{
    *source_id = *running_id = 0;
    if (!key || strlen(key) != 64)
        return HC_OK;
    int rc = one_id(db, HC__STMT_JOB_CANONICAL_SOURCE, key, self_id,
                    source_id, err);
    if (rc == HC_OK && *source_id == 0)
        rc = one_id(db, HC__STMT_JOB_CANONICAL_RUNNING, key, self_id,
                    running_id, err);
    return rc;
}

int hc_store_job_derived_set(hc_store *db, int64_t id, int64_t from_id,
                             const char *scales_json, hc_error *err)
{
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_JOB_DERIVED_SET, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":from_id", from_id);
    hc__q_text(&q, ":derived_scales", scales_json, "derived_scales");
    hc__q_i64(&q, ":id", id);
    rc = hc__q_exec(&q, "mark derived job");
    if (rc == HC_OK && sqlite3_changes(db->db) != 1)
        rc = hc_error_set(err, HC_STORE_ECONFLICT, NULL,
                          "job %lld is not running", (long long)id);
    if (rc != HC_OK) {
        hc__rollback(db);
        return rc;
    }
    return hc__commit(db, err);
}

int hc_store_curves_put(hc_store *db, int64_t job_id, char *const *names,
                        char *const *jsons, size_t n, hc_error *err)
{
    for (size_t i = 0; i < n; i++)
        if (!names[i] || !*names[i] || !jsons[i])
            return hc_error_set(err, HC_EINVAL, "curves",
                                "curves: curve %zu has no name or text", i);
    int rc = hc__begin(db, err);
    for (size_t i = 0; i < n && rc == HC_OK; i++) {
        hc__query q;
        rc = hc__q_open(&q, db, HC__STMT_CURVE_PUT, err);
        hc__q_i64(&q, ":job_id", job_id);
        hc__q_text(&q, ":name", names[i], "name");
        hc__q_text(&q, ":json", jsons[i], "json");
        if (rc == HC_OK)
            rc = hc__q_exec(&q, "store curve");
    }
    if (rc != HC_OK) {
        hc__rollback(db);
        return rc;
    }
    return hc__commit(db, err);
}
