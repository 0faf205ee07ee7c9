/* hertzchain — the API's job object (schema/api-v1.md, "A job object").
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_HTTP_JOB_JSON_H
#define HC_HTTP_JOB_JSON_H

#include "http/http_internal.h"

/* The progress object {fraction, t_us, steps, …}.  New reference. */
json_t *hc__progress_to_json(const hc_job_progress *p);

/* Replace job's state and progress by the pool's live view when the pool
 * holds the job and the database does not already say it finished. */
void hc__job_overlay_live(hc_http_server *srv, hc_job *job);

/* The job object; with_spec adds the stored canonical spec.  New
 * reference (NULL only on allocation failure). */
json_t *hc__job_to_json(const hc_job *job, bool with_spec);

/* A cache hit names the job it reused (cached_from) only when that job has
 * the same owner: another user's job id (and through it their spec and
 * owner name) is never revealed.  Otherwise job->cached_from becomes -1:
 * still "cached": true, without "cached_from".  The same for a derived
 * job's derived_from (a source deleted since counts as foreign: no id to
 * show).  One read of db each. */
void hc__job_hide_foreign_source(hc_store *db, hc_job *job);

/* The job object as JSON text (malloc'ed, the caller frees; *len its
 * length); with_spec adds the stored spec verbatim as the last member.
 * NULL on allocation failure. */
char *hc__job_to_text(const hc_job *job, bool with_spec, size_t *len);

/* Read job rq->id into *job (live progress overlaid) when the caller may
 * see it (its owner, or an admin); else reply 404 exactly as for a missing
 * job and return false.  The caller clears *job with hc_job_clear. */
bool hc__job_load_visible(hc__request *rq, bool with_spec, hc_job *job,
                          enum MHD_Result *ret);

/* For handlers that act on job rq->id but need none of its fields: true
 * when it exists and the caller may see it; else the same 404 (or store
 * error) reply as hc__job_load_visible, stored in *ret, and false. */
bool hc__job_require_visible(hc__request *rq, enum MHD_Result *ret);

#endif
