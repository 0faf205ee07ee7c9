/* hertzchain — the job object of the API, built from the database row and
 * the pool's live progress, and the "may this caller see it" check.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "http/job_json.h"
#include "json/json_build.h"

/* An ISO-8601 time, or null for "not yet". */
static json_t *time_or_null(int64_t t_us)
{
    char buf[HC_STORE_TIME_ISO_LEN];
    return t_us ? json_string(hc_store_time_iso(t_us, buf)) : json_null();
}

/* json_real refuses non-finite values (an ETA before the first estimate);
 * those become null. */
static json_t *real_or_null(double x)
{
    json_t *r = json_real(x);
    return r ? r : json_null();
}

json_t *hc__progress_to_json(const hc_job_progress *p)
{
    json_t *o = json_object();
    json_object_set_new(o, "fraction", real_or_null(p->fraction));
    json_object_set_new(o, "t_us", real_or_null(p->t_us));
    json_object_set_new(o, "steps", json_integer(p->steps));
    json_object_set_new(o, "steps_total", json_integer(p->steps_total));
    json_object_set_new(o, "steps_per_s", real_or_null(p->steps_per_s));
    json_object_set_new(o, "eta_s", real_or_null(p->eta_s));
    json_object_set_new(o, "energy_rel_error",
                        real_or_null(p->energy_rel_error));
    return o;
}

void hc__job_overlay_live(hc_http_server *srv, hc_job *job)
{
    hc_job_live live;
    if (hc_job_state_final(job->state) || !srv->pool ||
        !hc_pool_live(srv->pool, job->id, &live))
        return;
    /* The pool's view is fresher for queued and running jobs; the database
     * is the truth for final states (checked above). */
    if (!hc_job_state_final(live.state))
        job->state = live.state;
    if (live.state == HC_JOB_RUNNING)
        job->progress = live.progress;
}

json_t *hc__job_to_json(const hc_job *job, bool with_spec)
{
    char path[64];
    snprintf(path, sizeof path, "/v1/jobs/%lld", (long long)job->id);
    json_t *links = json_object();
    static const char *const rels[] = {"results", "series", "events",
                                       "cancel"};
    json_object_set_new(links, "self", json_string(path));
    for (size_t i = 0; i < sizeof rels / sizeof rels[0]; i++) {
        char l[96];
        snprintf(l, sizeof l, "%s/%s", path, rels[i]);
        json_object_set_new(links, rels[i], json_string(l));
    }

    json_t *doc = json_object();
    json_object_set_new(doc, "id", json_integer(job->id));
    json_object_set_new(doc, "name", json_string(job->name));
    json_object_set_new(doc, "owner", json_string(job->owner));
    json_object_set_new(doc, "state",
                        json_string(hc_job_state_name(job->state)));
    json_object_set_new(doc, "created_at", time_or_null(job->created_us));
    json_object_set_new(doc, "started_at", time_or_null(job->started_us));
    json_object_set_new(doc, "finished_at", time_or_null(job->finished_us));
    json_object_set_new(doc, "cached", json_boolean(job->cached_from != 0));
    /* Where it runs (migration 5): the Slurm id once sbatch answered. */
    json_t *ex = json_object();
    json_object_set_new(ex, "kind", json_string(job->executor ==
                                                        HC_EXECUTOR_SLURM
                                                    ? "slurm" : "local"));
    if (job->executor == HC_EXECUTOR_SLURM)
        json_object_set_new(ex, "slurm_job_id",
                            job->slurm_job_id[0]
                                ? json_string(job->slurm_job_id)
                                : json_null());
    json_object_set_new(doc, "executor", ex);
    if (job->cached_from > 0)
        json_object_set_new(doc, "cached_from",
                            json_integer(job->cached_from));
    /* Served from a run of the same dimensionless system (issue 15):
     * "derived": true, the factors, and the source only for its owner. */
    json_object_set_new(doc, "derived", json_boolean(job->derived_from != 0));
    if (job->derived_from > 0)
        json_object_set_new(doc, "derived_from",
                            json_integer(job->derived_from));
    if (job->derived_from != 0 && job->derived_scales[0]) {
        json_t *sc = json_loads(job->derived_scales, 0, NULL);
        json_object_set_new(doc, "scales", sc ? sc : json_null());
    }
    json_object_set_new(doc, "error",
                        job->error ? json_string(job->error) : json_null());
    if (with_spec && job->spec_json) {
        json_t *spec = json_loads(job->spec_json, 0, NULL);
        json_object_set_new(doc, "spec", spec ? spec : json_null());
    }
    json_object_set_new(doc, "progress", hc__progress_to_json(&job->progress));
    json_object_set_new(doc, "links", links);
    return doc;
}

char *hc__job_to_text(const hc_job *job, bool with_spec, size_t *len)
{
    json_t *doc = hc__job_to_json(job, false);
    char *head = doc ? hc__json_dumps_shortest(doc, JSON_COMPACT) : NULL;
    json_decref(doc);
    if (!head)
        return NULL;
    size_t hl = strlen(head);
    if (!with_spec || !job->spec_json || hl < 2) {
        *len = hl;
        return head;
    }
    /* The stored spec is the canonical text the daemon itself wrote
     * (hc_spec_to_json, compact): splice it in as the last member instead
     * of parsing and re-printing every number on every GET. */
    static const char key[] = ",\"spec\":";
    size_t sl = strlen(job->spec_json);
    char *text = malloc(hl + sizeof key - 1 + sl + 1);
    if (!text) {
        free(head);
        return NULL;
    }
    memcpy(text, head, hl - 1);   /* all but the closing brace */
    memcpy(text + hl - 1, key, sizeof key - 1);
    memcpy(text + hl - 1 + sizeof key - 1, job->spec_json, sl);
    text[hl - 1 + sizeof key - 1 + sl] = '}';
    *len = hl + sizeof key - 1 + sl;
    text[*len] = '\0';
    free(head);
    return text;
}

bool hc__job_load_visible(hc__request *rq, bool with_spec, hc_job *job,
                          enum MHD_Result *ret)
{
    hc_error err;
    hc_error_clear(&err);
    memset(job, 0, sizeof *job);
    int rc = hc_store_job_get(rq->db, rq->id, with_spec, job, &err);
    /* Another user's job answers exactly like a missing one. */
    if (rc == HC_STORE_ENOTFOUND ||
        (rc == HC_OK && !hc__caller_may_see(rq, job->owner_id))) {
        hc_job_clear(job);
        *ret = hc__reply_error(rq, 404, "not_found", NULL, "no job %lld",
                               (long long)rq->id);
        return false;
    }
    if (rc != HC_OK) {
        hc_job_clear(job);
        *ret = hc__reply_store_error(rq, rc, &err);
        return false;
    }
    hc__job_overlay_live(rq->srv, job);
    return true;
}

bool hc__job_require_visible(hc__request *rq, enum MHD_Result *ret)
{
    hc_job job;
    if (!hc__job_load_visible(rq, false, &job, ret))
        return false;
    hc_job_clear(&job);
    return true;
}

/* -1 unless job *from (> 0) exists and has job's owner. */
static void hide_unless_same_owner(hc_store *db, const hc_job *job,
                                   int64_t *from)
{
    if (*from <= 0)
        return;
    hc_job src;
    memset(&src, 0, sizeof src);
    hc_error err;
    hc_error_clear(&err);
    /* Unreadable counts as foreign: reveal nothing when unsure. */
    if (hc_store_job_get(db, *from, false, &src, &err) != HC_OK ||
        src.owner_id != job->owner_id)
        *from = -1;
    hc_job_clear(&src);
}

void hc__job_hide_foreign_source(hc_store *db, hc_job *job)
{
    hide_unless_same_owner(db, job, &job->derived_from);
    if (job->cached_from <= 0)
        return;
    hc_job src;
    memset(&src, 0, sizeof src);
    hc_error err;
    hc_error_clear(&err);
    /* Unreadable counts as foreign: reveal nothing when unsure. */
    if (hc_store_job_get(db, job->cached_from, false, &src, &err) != HC_OK ||
        src.owner_id != job->owner_id)
        job->cached_from = -1;
    hc_job_clear(&src);
}
