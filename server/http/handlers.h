/* hertzchain — the request handlers of the routing table (one per route).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Each is called with rq->user authenticated (when the route needs it),
 * rq->id / rq->name filled from the path, rq->db a connection of its own,
 * and the whole body in rq->body.  Each queues exactly one response.
 */
#ifndef HC_HTTP_HANDLERS_H
#define HC_HTTP_HANDLERS_H

#include "http/http_internal.h"

/* handlers_misc.c */
enum MHD_Result hc__handle_health(hc__request *rq);
enum MHD_Result hc__handle_materials(hc__request *rq);
enum MHD_Result hc__handle_spec_defaults(hc__request *rq);
enum MHD_Result hc__handle_analyses(hc__request *rq);
enum MHD_Result hc__handle_metrics(hc__request *rq);

/* handlers_jobs.c */
enum MHD_Result hc__handle_job_submit(hc__request *rq);
enum MHD_Result hc__handle_job_list(hc__request *rq);
enum MHD_Result hc__handle_job_get(hc__request *rq);
enum MHD_Result hc__handle_job_cancel(hc__request *rq);
enum MHD_Result hc__handle_job_delete(hc__request *rq);
enum MHD_Result hc__handle_job_results(hc__request *rq);
enum MHD_Result hc__handle_job_replicas(hc__request *rq);

/* handlers_streams.c */
enum MHD_Result hc__handle_job_series(hc__request *rq);
enum MHD_Result hc__handle_job_ke_density(hc__request *rq);
enum MHD_Result hc__handle_job_grain_velocities(hc__request *rq);
enum MHD_Result hc__handle_job_curves(hc__request *rq);
enum MHD_Result hc__handle_job_curve(hc__request *rq);

/* sse.c */
enum MHD_Result hc__handle_job_events(hc__request *rq);

/* handlers_sweeps.c */
enum MHD_Result hc__handle_sweep_submit(hc__request *rq);
enum MHD_Result hc__handle_sweep_list(hc__request *rq);
enum MHD_Result hc__handle_sweep_get(hc__request *rq);
enum MHD_Result hc__handle_sweep_cancel(hc__request *rq);
enum MHD_Result hc__handle_sweep_delete(hc__request *rq);
enum MHD_Result hc__handle_scene_list(hc__request *rq);
enum MHD_Result hc__handle_scene_get(hc__request *rq);

/* handlers_users.c */
enum MHD_Result hc__handle_me(hc__request *rq);
enum MHD_Result hc__handle_user_list(hc__request *rq);
enum MHD_Result hc__handle_user_add(hc__request *rq);
enum MHD_Result hc__handle_user_revoke(hc__request *rq);
enum MHD_Result hc__handle_user_token(hc__request *rq);
enum MHD_Result hc__handle_user_quota(hc__request *rq);

#endif
