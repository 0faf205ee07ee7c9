/* hertzchain — request counters and latency histograms by route, in
 * Prometheus text format.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * One mutex guards the counters: an observation is a handful of additions,
 * far below the cost of the request it counts.  Route labels are the
 * routing table's plus "static" and "unmatched", so the label set is fixed
 * and a scanner cannot blow up the series count with random paths.
 */
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "http/http_internal.h"

/* Upper bounds of the latency buckets, seconds (+Inf implied). */
static const double buckets[] = {0.0005, 0.001, 0.002, 0.005, 0.01, 0.02,
                                 0.05,   0.1,   0.25,  0.5,   1.0,  5.0};
#define NBUCKETS (sizeof buckets / sizeof buckets[0])

/* The statuses the daemon sends; anything else is counted as "other". */
static const unsigned statuses[] = {200, 201, 204, 304, 400, 401, 403, 404,
                                    405, 406, 409, 413, 415, 429, 500, 503};
#define NSTATUSES (sizeof statuses / sizeof statuses[0])

typedef struct route_metrics {
    const char *label;
    uint64_t by_status[NSTATUSES + 1];
    uint64_t bucket[NBUCKETS];   /* non-cumulative; summed when written */
    uint64_t count;
    double sum_seconds;
} route_metrics;

struct hc__metrics {
    pthread_mutex_t lock;
    size_t nroutes;              /* table rows + 2 */
    route_metrics *routes;
};

hc__metrics *hc__metrics_new(const hc__route *table, size_t ntable)
{
    hc__metrics *m = calloc(1, sizeof *m);
    if (!m)
        goto fail;
    m->nroutes = ntable + 2;
    m->routes = calloc(m->nroutes, sizeof *m->routes);
    if (!m->routes)
        goto fail_m;
    if (pthread_mutex_init(&m->lock, NULL) != 0)
        goto fail_routes;
    for (size_t i = 0; i < ntable; i++)
        m->routes[i].label = table[i].label;
    m->routes[HC_METRIC_STATIC(ntable)].label = "static";
    m->routes[HC_METRIC_UNMATCHED(ntable)].label = "unmatched";
    return m;
fail_routes:
    free(m->routes);
fail_m:
    free(m);
fail:
    return NULL;
}

void hc__metrics_free(hc__metrics *m)
{
    if (!m)
        return;
    pthread_mutex_destroy(&m->lock);
    free(m->routes);
    free(m);
}

void hc__metrics_observe(hc__metrics *m, int route, unsigned status,
                         double seconds)
{
    if (route < 0 || (size_t)route >= m->nroutes)
        route = (int)m->nroutes - 1;
    size_t si = NSTATUSES;
    for (size_t i = 0; i < NSTATUSES; i++)
        if (statuses[i] == status) {
            si = i;
            break;
        }
    size_t bi = NBUCKETS;
    for (size_t i = 0; i < NBUCKETS; i++)
        if (seconds <= buckets[i]) {
            bi = i;
            break;
        }
    pthread_mutex_lock(&m->lock);
    route_metrics *r = &m->routes[route];
    r->by_status[si]++;
    if (bi < NBUCKETS)
        r->bucket[bi]++;
    r->count++;
    r->sum_seconds += seconds;
    pthread_mutex_unlock(&m->lock);
}

bool hc__metrics_write(hc__metrics *m, hc__textbuf *out)
{
    /* Copy under the lock, format outside it. */
    route_metrics *snap = malloc(m->nroutes * sizeof *snap);
    if (!snap)
        return false;
    pthread_mutex_lock(&m->lock);
    memcpy(snap, m->routes, m->nroutes * sizeof *snap);
    pthread_mutex_unlock(&m->lock);

    hc__textbuf_printf(out, "# HELP hertzchain_http_requests_total HTTP "
                            "requests answered, by route and status.\n"
                            "# TYPE hertzchain_http_requests_total counter\n");
    for (size_t r = 0; r < m->nroutes; r++)
        for (size_t s = 0; s <= NSTATUSES; s++) {
            if (!snap[r].by_status[s])
                continue;
            if (s < NSTATUSES)
                hc__textbuf_printf(out,
                                   "hertzchain_http_requests_total{route=\"%s\","
                                   "code=\"%u\"} %llu\n",
                                   snap[r].label, statuses[s],
                                   (unsigned long long)snap[r].by_status[s]);
            else
                hc__textbuf_printf(out,
                                   "hertzchain_http_requests_total{route=\"%s\","
                                   "code=\"other\"} %llu\n",
                                   snap[r].label,
                                   (unsigned long long)snap[r].by_status[s]);
        }

    hc__textbuf_printf(out,
                       "# HELP hertzchain_http_request_duration_seconds Time "
                       "from a request's first byte to its last reply byte, "
                       "by route.\n"
                       "# TYPE hertzchain_http_request_duration_seconds "
                       "histogram\n");
    for (size_t r = 0; r < m->nroutes; r++) {
        uint64_t cum = 0;
        for (size_t b = 0; b < NBUCKETS; b++) {
            cum += snap[r].bucket[b];
            hc__textbuf_printf(out,
                               "hertzchain_http_request_duration_seconds_bucket"
                               "{route=\"%s\",le=\"%g\"} %llu\n",
                               snap[r].label, buckets[b],
                               (unsigned long long)cum);
        }
        hc__textbuf_printf(out,
                           "hertzchain_http_request_duration_seconds_bucket"
                           "{route=\"%s\",le=\"+Inf\"} %llu\n"
                           "hertzchain_http_request_duration_seconds_sum"
                           "{route=\"%s\"} %.9g\n"
                           "hertzchain_http_request_duration_seconds_count"
                           "{route=\"%s\"} %llu\n",
                           snap[r].label, (unsigned long long)snap[r].count,
                           snap[r].label, snap[r].sum_seconds, snap[r].label,
                           (unsigned long long)snap[r].count);
    }
    free(snap);
    return !out->failed;
}
