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
 * Threading: the server's connection threads are a small shared pool, so
 * the content callback never waits.  When it has nothing to send it
 * suspends its connection (MHD_suspend_connection, allowed from a content
 * callback) and returns 0; the pump thread looks at every suspended stream
 * every SSE_PUMP_MS and resumes the ones whose job changed (the pool's live
 * version moved, or the pool let go of the job), whose keep-alive is due,
 * or all of them when the server stops.  The server's lock guards the
 * list of streams, their suspended flags and the stopping flag, so a
 * stream can never suspend after the pump's last "resume all".  Each
 * database read borrows a connection from the server's pool and returns it
 * at once: an open stream holds none.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "http/handlers.h"
#include "http/job_json.h"

#define SSE_PUMP_MS 100
#define SSE_KEEPALIVE_S 15.0
#define SSE_EVENT_MAX ((size_t)4 << 20)
/* How long a stopping server waits for its streams to end. */
#define SSE_STOP_WAIT_S 5

typedef struct hc__sse_stream sse_stream;
struct hc__sse_stream {
    sse_stream *next;       /* the server's list, under srv->lock */
    bool suspended;         /* under srv->lock */
    struct MHD_Connection *conn;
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
};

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
    if (rc == HC_OK)
        hc__job_hide_foreign_source(db, &job);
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
    size_t len;
    char *text = hc__job_to_text(&job, true, &len);
    hc_job_clear(&job);
    if (!text) {
        queue_event(st, "error", NULL);
        return;
    }
    hc__textbuf_printf(&st->out, "event: state\ndata: %s\n\n", text);
    free(text);
}

/* Fill st->out with what changed since the last call, without waiting;
 * leaves it empty when nothing did. */
static void next_events(sse_stream *st)
{
    if (!st->started) {
        st->started = true;
        queue_state_from_db(st);
        return;
    }
    hc_job_live live;
    if (!hc_pool_live(st->srv->pool, st->job_id, &live)) {
        /* The pool let go of the job: it finished (or the pool is stopping
         * and the database still says running; then nothing is sent). */
        queue_state_from_db(st);
        if (!st->done)
            hc__textbuf_finish(&st->out);
        else
            return;
    } else if (!st->have_live || live.version != st->seen_version) {
        st->have_live = true;
        st->seen_version = live.version;
        if ((int)live.state != st->last_state) {
            queue_state_from_db(st);
            if (st->done)
                return;
        }
        json_t *p = hc__progress_to_json(&live.progress);
        json_object_set_new(p, "state",
                            json_string(hc_job_state_name(live.state)));
        queue_event(st, "progress", p);
        return;
    }
    if (st->out.len == 0 &&
        hc__now_monotonic() - st->last_write > SSE_KEEPALIVE_S)
        hc__textbuf_printf(&st->out, ": keep-alive\n\n");
}

/* Whether the pump should resume a suspended stream (under srv->lock). */
static bool should_wake(const sse_stream *st)
{
    if (st->srv->stopping)
        return true;
    if (hc__now_monotonic() - st->last_write > SSE_KEEPALIVE_S)
        return true;
    hc_job_live live;
    if (!hc_pool_live(st->srv->pool, st->job_id, &live))
        return true;
    return !st->have_live || live.version != st->seen_version;
}

/* The pump thread: resume the streams that have something to send. */
static void *pump_main(void *arg)
{
    hc_http_server *srv = arg;
    pthread_mutex_lock(&srv->lock);
    for (;;) {
        for (sse_stream *st = srv->streams; st; st = st->next)
            if (st->suspended && should_wake(st)) {
                st->suspended = false;
                MHD_resume_connection(st->conn);
            }
        if (srv->stopping)
            break;
        struct timespec until;
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += SSE_PUMP_MS * 1000000L;
        if (until.tv_nsec >= 1000000000L) {
            until.tv_sec++;
            until.tv_nsec -= 1000000000L;
        }
        pthread_cond_timedwait(&srv->changed, &srv->lock, &until);
    }
    pthread_mutex_unlock(&srv->lock);
    return NULL;
}

int hc__sse_pump_start(hc_http_server *srv)
{
    if (pthread_create(&srv->pump, NULL, pump_main, srv) != 0)
        return -1;
    srv->pump_running = true;
    return 0;
}

void hc__sse_pump_stop(hc_http_server *srv)
{
    pthread_mutex_lock(&srv->lock);
    srv->stopping = 1;
    pthread_cond_broadcast(&srv->changed);
    pthread_mutex_unlock(&srv->lock);
    if (srv->pump_running) {
        pthread_join(srv->pump, NULL);
        srv->pump_running = false;
    }
    /* The pump resumed every suspended stream on its way out and none can
     * suspend again (stopping is set); wait for them to end so that MHD
     * closes no connection it still counts as suspended. */
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until);
    until.tv_sec += SSE_STOP_WAIT_S;
    pthread_mutex_lock(&srv->lock);
    while (srv->streams) {
        for (sse_stream *st = srv->streams; st; st = st->next)
            if (st->suspended) {
                st->suspended = false;
                MHD_resume_connection(st->conn);
            }
        if (pthread_cond_timedwait(&srv->changed, &srv->lock, &until) != 0)
            break;
    }
    pthread_mutex_unlock(&srv->lock);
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
        if (st->done || hc__server_stopping(st->srv))
            return MHD_CONTENT_READER_END_OF_STREAM;
        next_events(st);
        if (st->out.len == 0) {
            /* Nothing to send: park the connection until the pump sees a
             * change.  Decided under the lock the pump and the shutdown
             * take, so it cannot slip past a "resume all". */
            hc_http_server *srv = st->srv;
            pthread_mutex_lock(&srv->lock);
            bool stopping = srv->stopping != 0;
            if (!stopping) {
                st->suspended = true;
                MHD_suspend_connection(st->conn);
            }
            pthread_mutex_unlock(&srv->lock);
            return stopping ? MHD_CONTENT_READER_END_OF_STREAM : 0;
        }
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
    hc_http_server *srv = st->srv;
    pthread_mutex_lock(&srv->lock);
    for (sse_stream **p = &srv->streams; *p; p = &(*p)->next)
        if (*p == st) {
            *p = st->next;
            break;
        }
    pthread_cond_broadcast(&srv->changed);
    pthread_mutex_unlock(&srv->lock);
    hc__textbuf_finish(&st->out);
    free(st);
}

enum MHD_Result hc__handle_job_events(hc__request *rq)
{
    enum MHD_Result ret;
    if (!hc__job_require_visible(rq, &ret))
        return ret;

    sse_stream *st = calloc(1, sizeof *st);
    if (!st)
        return hc__reply_error(rq, 500, "internal", NULL, "out of memory");
    st->srv = rq->srv;
    st->conn = rq->conn;
    st->job_id = rq->id;
    st->last_state = -1;
    st->last_write = hc__now_monotonic();
    hc__textbuf_init(&st->out, SSE_EVENT_MAX);
    struct MHD_Response *resp = MHD_create_response_from_callback(
        MHD_SIZE_UNKNOWN, 4096, sse_read, st, sse_free);
    if (!resp) {
        hc__textbuf_finish(&st->out);
        free(st);
        return MHD_NO;
    }
    /* On the list from here on; sse_free takes it off. */
    pthread_mutex_lock(&rq->srv->lock);
    st->next = rq->srv->streams;
    rq->srv->streams = st;
    pthread_mutex_unlock(&rq->srv->lock);
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE,
                            "text/event-stream");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-cache");
    MHD_add_response_header(resp, "X-Accel-Buffering", "no");
    return hc__reply(rq, 200, resp);
}
