/* hertzchain — GET /v1/jobs/{id}/events: server-sent events of a job.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The stream opens with a `state` event (the job object), then sends a
 * `progress` event (progress object plus state) whenever the pool's live
 * view of the job changes and a `state` event whenever its state changes,
 * and ends after the `state` event of a final state.  A comment line every
 * 15 s keeps proxies from closing an idle stream.
 *
 * Threading: the content callback runs on the connection's own thread
 * (MHD_USE_THREAD_PER_CONNECTION), so waiting in hc_pool_wait holds up no
 * other client.  It wakes at least every 500 ms to notice a shutdown.  Each
 * database read borrows a connection from the server's pool and returns it
 * before the callback returns, so an open stream holds none.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "http/handlers.h"
#include "http/job_json.h"

#define SSE_WAIT_MS 500
#define SSE_KEEPALIVE_S 15.0
#define SSE_EVENT_MAX ((size_t)4 << 20)

typedef struct sse_stream {
    hc_http_server *srv;
    int64_t job_id;
    bool started;           /* the opening state event was queued */
    bool done;              /* the final state event was queued */
    bool have_live;
    uint64_t seen_version;
    int last_state;
    double last_write;      /* monotonic seconds */
    hc__textbuf out;        /* pending text */
    size_t off;             /* bytes of out already sent */
} sse_stream;

/* Queue "event: NAME\ndata: JSON\n\n"; steals doc. */
static void queue_event(sse_stream *st, const char *name, json_t *doc)
{
    char *text = doc ? json_dumps(doc, JSON_COMPACT) : NULL;
    json_decref(doc);
    if (!text) {
        hc__textbuf_printf(&st->out, "event: error\ndata: {\"error\":{\"code\":"
                                     "\"internal\",\"message\":\"out of "
                                     "memory\"}}\n\n");
        st->done = true;
        return;
    }
    hc__textbuf_printf(&st->out, "event: %s\ndata: %s\n\n", name, text);
    free(text);
}

/* Queue a state event with the job as the database has it (live progress
 * overlaid); marks the stream done when the state is final or the job is
 * gone. */
static void queue_state_from_db(sse_stream *st)
{
    hc_error err;
    hc_error_clear(&err);
    hc_store *db = hc_store_pool_get(st->srv->dbs, &err);
    if (!db) {
        queue_event(st, "error",
                    json_pack("{s:{s:s, s:s}}", "error", "code", "unavailable",
                              "message", "the database is unavailable"));
        st->done = true;
        return;
    }
    hc_job job;
    memset(&job, 0, sizeof job);
    int rc = hc_store_job_get(db, st->job_id, true, &job, &err);
    hc_store_pool_put(st->srv->dbs, db);
    if (rc != HC_OK) {
        queue_event(st, "error",
                    json_pack("{s:{s:s, s:s}}", "error", "code",
                              rc == HC_STORE_ENOTFOUND ? "not_found"
                                                       : "internal",
                              "message", err.message));
        st->done = true;
        return;
    }
    hc__job_overlay_live(st->srv, &job);
    st->last_state = (int)job.state;
    if (hc_job_state_final(job.state))
        st->done = true;
    queue_event(st, "state", hc__job_to_json(&job, true));
    hc_job_clear(&job);
}

/* Fill st->out with the next event(s), waiting for the job to change;
 * false when the stream should end now (shutdown). */
static bool next_events(sse_stream *st)
{
    if (!st->started) {
        st->started = true;
        queue_state_from_db(st);
        return true;
    }
    while (st->out.len == 0) {
        if (hc__server_stopping(st->srv))
            return false;
        hc_job_live live;
        if (!hc_pool_wait(st->srv->pool, st->job_id, st->seen_version,
                          SSE_WAIT_MS, &live)) {
            /* The pool let go of the job: it finished (or the pool is
             * stopping and the database still says running). */
            queue_state_from_db(st);
            if (st->done)
                return true;
            /* Not final yet (a stopping pool): drop the repeat, look again
             * after a pause. */
            hc__textbuf_finish(&st->out);
            struct timespec ts = {0, SSE_WAIT_MS * 1000000L};
            nanosleep(&ts, NULL);
            if (hc__now_monotonic() - st->last_write > SSE_KEEPALIVE_S)
                hc__textbuf_printf(&st->out, ": keep-alive\n\n");
            continue;
        }
        if (!st->have_live || live.version != st->seen_version) {
            st->have_live = true;
            st->seen_version = live.version;
            if ((int)live.state != st->last_state) {
                queue_state_from_db(st);
                if (st->done)
                    return true;
            }
            json_t *p = hc__progress_to_json(&live.progress);
            json_object_set_new(p, "state",
                                json_string(hc_job_state_name(live.state)));
            queue_event(st, "progress", p);
        } else if (hc__now_monotonic() - st->last_write > SSE_KEEPALIVE_S) {
            hc__textbuf_printf(&st->out, ": keep-alive\n\n");
        }
    }
    return true;
}

/* MHD content callback: hand out pending text, producing more when it
 * runs out. */
static ssize_t sse_read(void *cls, uint64_t pos, char *buf, size_t max)
{
    (void)pos;
    sse_stream *st = cls;
    if (st->off >= st->out.len) {
        hc__textbuf_finish(&st->out);
        hc__textbuf_init(&st->out, SSE_EVENT_MAX);
        st->off = 0;
        if (st->done || !next_events(st) || st->out.len == 0)
            return MHD_CONTENT_READER_END_OF_STREAM;
        st->last_write = hc__now_monotonic();
    }
    size_t n = st->out.len - st->off;
    if (n > max)
        n = max;
    memcpy(buf, st->out.data + st->off, n);
    st->off += n;
    return (ssize_t)n;
}

/* MHD free callback of the response. */
static void sse_free(void *cls)
{
    sse_stream *st = cls;
    hc__textbuf_finish(&st->out);
    free(st);
}

enum MHD_Result hc__handle_job_events(hc__request *rq)
{
    enum MHD_Result ret;
    static const char *const none[] = {NULL};
    if (!hc__query_only(rq, none, &ret))
        return ret;
    hc_job job;
    if (!hc__job_load_visible(rq, false, &job, &ret))
        return ret;
    hc_job_clear(&job);

    sse_stream *st = calloc(1, sizeof *st);
    if (!st)
        return hc__reply_error(rq, 500, "internal", NULL, "out of memory");
    st->srv = rq->srv;
    st->job_id = rq->id;
    st->last_state = -1;
    st->last_write = hc__now_monotonic();
    hc__textbuf_init(&st->out, SSE_EVENT_MAX);
    struct MHD_Response *resp = MHD_create_response_from_callback(
        MHD_SIZE_UNKNOWN, 4096, sse_read, st, sse_free);
    if (!resp) {
        sse_free(st);
        return MHD_NO;
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE,
                            "text/event-stream");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-cache");
    MHD_add_response_header(resp, "X-Accel-Buffering", "no");
    return hc__reply(rq, 200, resp);
}
