/* hertzchain — the connection guard: a global cap on connections and
 * deadlines on a request's headers and body that bytes do not extend.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * libmicrohttpd's connection timeout restarts with every byte received, so
 * a client that sends one header line every few seconds (slowloris) would
 * hold its connection forever.  The guard keeps its own record of every
 * connection (MHD_OPTION_NOTIFY_CONNECTION) with a phase and a deadline:
 *
 *   HEADERS  from accept, or from the end of the previous request on a
 *            keep-alive connection, until the headers are complete:
 *            header_timeout_s;
 *   BODY     from the complete headers until the whole body is read:
 *            body_timeout_s;
 *   HANDLER  a handler runs or a response is being sent: no deadline here
 *            (MHD's idle timeout still applies; event streams suspend).
 *
 * A sweeper thread looks at every connection every HC_GUARD_TICK_MS and
 * ends the ones past their deadline with shutdown(2): MHD then reads EOF
 * and closes the connection itself.  The descriptor is touched only under
 * the guard's lock, and MHD's CLOSED notification (which takes the same
 * lock) comes before MHD closes the descriptor, so the guard never acts on
 * a descriptor that was closed and reused.
 *
 * The global cap is checked when a connection starts: one over it gets a
 * 503 (plain HTTP) and is shut at once, so that a full server refuses fast
 * instead of leaving new clients in the kernel's accept queue.  The
 * per-address cap is libmicrohttpd's own (MHD_OPTION_PER_IP_CONNECTION_LIMIT),
 * checked before anything is allocated.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>

#include "http/http_internal.h"

#define HC_GUARD_TICK_MS 100

enum { PHASE_HEADERS, PHASE_BODY, PHASE_HANDLER };

typedef struct guard_conn guard_conn;
struct guard_conn {
    guard_conn *prev, *next;     /* the guard's list, under g->mu */
    int fd;
    int phase;
    double deadline;             /* monotonic seconds, for HEADERS/BODY */
    bool refused;                /* over the global cap: not counted */
    bool cut;                    /* shut by the sweeper */
};

struct hc__conn_guard {
    pthread_mutex_t mu;
    pthread_cond_t wake;
    hc__conn_limits limits;
    hc__log_limiter *log;
    guard_conn *head;
    hc__conn_stats stats;
    pthread_t sweeper;
    bool running, stopping;
};

#define BODY_503                                                          \
    "{\"error\":{\"code\":\"unavailable\",\"message\":\"the server is at " \
    "its connection limit; try again\"}}"
#define BODY_408                                                          \
    "{\"error\":{\"code\":\"request_timeout\",\"message\":\"the request "  \
    "was not received within its deadline\"}}"

/* Canned replies written straight to the socket (plain HTTP only): the
 * connection has no request MHD could answer. */
static const char reply_503[] =
    "HTTP/1.1 503 Service Unavailable\r\n"
    "Connection: close\r\n"
    "Retry-After: 1\r\n"
    "Content-Type: application/json\r\n"
    "Content-Length: 93\r\n"
    "\r\n" BODY_503;
static const char reply_408[] =
    "HTTP/1.1 408 Request Timeout\r\n"
    "Connection: close\r\n"
    "Content-Type: application/json\r\n"
    "Content-Length: 97\r\n"
    "\r\n" BODY_408;
_Static_assert(sizeof BODY_503 - 1 == 93, "Content-Length of the 503");
_Static_assert(sizeof BODY_408 - 1 == 97, "Content-Length of the 408");

/* Best effort: a canned reply is a courtesy, the shutdown is the point. */
static void send_canned(int fd, const char *text, size_t len)
{
    ssize_t w = send(fd, text, len, MSG_DONTWAIT | MSG_NOSIGNAL);
    (void)w;
}

static void *sweeper_main(void *arg)
{
    hc__conn_guard *g = arg;
    pthread_mutex_lock(&g->mu);
    while (!g->stopping) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_nsec += HC_GUARD_TICK_MS * 1000000L;
        if (ts.tv_nsec >= 1000000000L) {
            ts.tv_sec++;
            ts.tv_nsec -= 1000000000L;
        }
        pthread_cond_timedwait(&g->wake, &g->mu, &ts);
        if (g->stopping)
            break;
        double now = hc__now_monotonic();
        unsigned long cut_headers = 0, cut_body = 0;
        for (guard_conn *c = g->head; c; c = c->next) {
            if (c->cut || c->refused || c->phase == PHASE_HANDLER ||
                now < c->deadline)
                continue;
            c->cut = true;
            if (c->phase == PHASE_HEADERS) {
                if (!g->limits.tls)
                    send_canned(c->fd, reply_408, sizeof reply_408 - 1);
                cut_headers++;
            } else {
                cut_body++;
            }
            shutdown(c->fd, SHUT_RDWR);
        }
        g->stats.cut_headers += cut_headers;
        g->stats.cut_body += cut_body;
        pthread_mutex_unlock(&g->mu);
        if (cut_headers)
            hc__log_limited(g->log, "closed %lu connection(s) whose request "
                                    "headers took over %g s",
                            cut_headers, g->limits.header_timeout_s);
        if (cut_body)
            hc__log_limited(g->log, "closed %lu connection(s) whose request "
                                    "body took over %g s",
                            cut_body, g->limits.body_timeout_s);
        hc__log_limiter_tick(g->log);
        pthread_mutex_lock(&g->mu);
    }
    pthread_mutex_unlock(&g->mu);
    return NULL;
}

hc__conn_guard *hc__conn_guard_new(const hc__conn_limits *limits,
                                   hc__log_limiter *log)
{
    hc__conn_guard *g = calloc(1, sizeof *g);
    if (!g)
        return NULL;
    g->limits = *limits;
    g->log = log;
    if (pthread_mutex_init(&g->mu, NULL) != 0)
        goto fail;
    if (pthread_cond_init(&g->wake, NULL) != 0)
        goto fail_mu;
    if (pthread_create(&g->sweeper, NULL, sweeper_main, g) != 0)
        goto fail_cond;
    g->running = true;
    return g;
fail_cond:
    pthread_cond_destroy(&g->wake);
fail_mu:
    pthread_mutex_destroy(&g->mu);
fail:
    free(g);
    return NULL;
}

void hc__conn_guard_free(hc__conn_guard *g)
{
    if (!g)
        return;
    pthread_mutex_lock(&g->mu);
    g->stopping = true;
    pthread_cond_signal(&g->wake);
    pthread_mutex_unlock(&g->mu);
    if (g->running)
        pthread_join(g->sweeper, NULL);
    /* MHD_stop_daemon ran first and notified every CLOSED: nothing left,
     * but free whatever a failed start may have left behind. */
    while (g->head) {
        guard_conn *c = g->head;
        g->head = c->next;
        free(c);
    }
    pthread_cond_destroy(&g->wake);
    pthread_mutex_destroy(&g->mu);
    free(g);
}

void hc__conn_guard_notify(void *cls, struct MHD_Connection *conn,
                           void **socket_context,
                           enum MHD_ConnectionNotificationCode code)
{
    hc__conn_guard *g = cls;
    if (code == MHD_CONNECTION_NOTIFY_STARTED) {
        const union MHD_ConnectionInfo *ci =
            MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CONNECTION_FD);
        guard_conn *c = calloc(1, sizeof *c);
        if (!c || !ci) {
            /* Without a record there is no deadline: refuse rather than
             * serve unguarded. */
            free(c);
            if (ci)
                shutdown(ci->connect_fd, SHUT_RDWR);
            *socket_context = NULL;
            return;
        }
        c->fd = ci->connect_fd;
        c->phase = PHASE_HEADERS;
        c->deadline = hc__now_monotonic() + g->limits.header_timeout_s;
        bool refuse;
        pthread_mutex_lock(&g->mu);
        refuse = g->stats.open >= g->limits.max_connections;
        c->refused = refuse;
        if (refuse)
            g->stats.refused++;
        else
            g->stats.open++;
        c->next = g->head;
        if (g->head)
            g->head->prev = c;
        g->head = c;
        if (refuse) {
            if (!g->limits.tls)
                send_canned(c->fd, reply_503, sizeof reply_503 - 1);
            shutdown(c->fd, SHUT_RDWR);
        }
        pthread_mutex_unlock(&g->mu);
        *socket_context = c;
        if (refuse)
            hc__log_limited(g->log, "refused a connection: %u open, the "
                                    "limit (--max-connections)",
                            g->limits.max_connections);
        return;
    }
    guard_conn *c = *socket_context;
    if (!c)
        return;
    pthread_mutex_lock(&g->mu);
    if (c->prev)
        c->prev->next = c->next;
    else
        g->head = c->next;
    if (c->next)
        c->next->prev = c->prev;
    if (!c->refused)
        g->stats.open--;
    pthread_mutex_unlock(&g->mu);
    free(c);
    *socket_context = NULL;
}

/* The guard's record of conn, or NULL. */
static guard_conn *record_of(struct MHD_Connection *conn)
{
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(conn, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
    return ci ? ci->socket_context : NULL;
}

/* Move conn to phase, with a deadline timeout_s from now (HEADERS, BODY). */
static void set_phase(hc__conn_guard *g, struct MHD_Connection *conn,
                      int phase, double timeout_s)
{
    guard_conn *c = record_of(conn);
    if (!c)
        return;
    double deadline = hc__now_monotonic() + timeout_s;
    pthread_mutex_lock(&g->mu);
    c->phase = phase;
    c->deadline = deadline;
    pthread_mutex_unlock(&g->mu);
}

bool hc__conn_guard_headers_done(hc__conn_guard *g,
                                 struct MHD_Connection *conn)
{
    guard_conn *c = record_of(conn);
    if (!c)
        return false;
    double deadline = hc__now_monotonic() + g->limits.body_timeout_s;
    pthread_mutex_lock(&g->mu);
    bool ok = !c->refused && !c->cut;
    c->phase = PHASE_BODY;
    c->deadline = deadline;
    pthread_mutex_unlock(&g->mu);
    return ok;
}

void hc__conn_guard_body_done(hc__conn_guard *g, struct MHD_Connection *conn)
{
    set_phase(g, conn, PHASE_HANDLER, 0);
}

void hc__conn_guard_request_done(hc__conn_guard *g,
                                 struct MHD_Connection *conn)
{
    set_phase(g, conn, PHASE_HEADERS, g->limits.header_timeout_s);
}

void hc__conn_guard_stats(hc__conn_guard *g, hc__conn_stats *out)
{
    pthread_mutex_lock(&g->mu);
    *out = g->stats;
    pthread_mutex_unlock(&g->mu);
}
