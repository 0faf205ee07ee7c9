/* hertzchain — the libmicrohttpd daemon: listening socket, the request
 * life cycle (body cap, auth, routing, handler, metrics) and shutdown.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Threading: a pool of HC_HTTP_THREADS epoll threads (MHD's thread pool).
 * Measured against one thread per connection with wrk at 64 connections on
 * this 2-core machine while both workers integrate: alike on a quiet
 * machine (14.6k req/s each), while with other processes competing (load
 * average ~10) the pool answered about 40 % more (64 threads fewer to
 * switch between).  With epoll an idle connection costs one descriptor
 * and MHD's per-connection memory pool (32 KiB at most), no thread, so
 * thousands can be held; conn_guard.c caps them (globally, and per client
 * address through MHD) and ends requests whose headers or body do not
 * arrive within their deadlines, however slowly the bytes trickle in.  An
 * event stream with nothing to send suspends its
 * connection and is resumed by the pump thread when its job changes, so no
 * handler ever blocks a pool thread waiting.  Each request borrows a SQLite
 * connection of its own from the server's hc_store_pool for the handler's
 * duration: no connection is used by two threads at once, nothing is
 * global.
 */
#include <arpa/inet.h>
#include <errno.h>
#include <netdb.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "common/unconst.h"
#include "http/handlers.h"

/* A body that keeps coming after it passed the cap (chunked, no
 * Content-Length) is read and dropped up to this much, then the connection
 * is closed: enough for any honest client to see its 413. */
#define HC_HTTP_DISCARD_MAX ((size_t)64 << 20)

/* Threads serving connections.  More than the cores, so that one slow
 * request (a whole long series) holds up only the connections its thread
 * shares, not a whole core's. */
#define HC_HTTP_THREADS 4

/* listen(2)'s backlog (the kernel caps it at net.core.somaxconn). */
#define HC_HTTP_BACKLOG 1024

bool hc__server_stopping(hc_http_server *srv)
{
    pthread_mutex_lock(&srv->lock);
    bool s = srv->stopping != 0;
    pthread_mutex_unlock(&srv->lock);
    return s;
}

/* Parse "HOST:PORT" or "[V6HOST]:PORT" (HOST a name or a numeric address)
 * into a bound, listening socket; returns the fd or -1 with err naming the
 * address. */
static int listen_on(const char *listen_addr, char *host_out, size_t host_len,
                     hc_error *err)
{
    char host[256];
    const char *port;
    if (listen_addr[0] == '[') {
        const char *close = strchr(listen_addr, ']');
        if (!close || close[1] != ':' ||
            (size_t)(close - listen_addr - 1) >= sizeof host) {
            hc_error_set(err, HC_EINVAL, "--listen",
                         "--listen %s: expected [IPv6]:PORT", listen_addr);
            return -1;
        }
        memcpy(host, listen_addr + 1, (size_t)(close - listen_addr - 1));
        host[close - listen_addr - 1] = '\0';
        port = close + 2;
    } else {
        const char *colon = strrchr(listen_addr, ':');
        if (!colon || (size_t)(colon - listen_addr) >= sizeof host ||
            colon == listen_addr) {
            hc_error_set(err, HC_EINVAL, "--listen",
                         "--listen %s: expected HOST:PORT, e.g. "
                         "127.0.0.1:8080",
                         listen_addr);
            return -1;
        }
        memcpy(host, listen_addr, (size_t)(colon - listen_addr));
        host[colon - listen_addr] = '\0';
        port = colon + 1;
    }
    char *end = NULL;
    long p = strtol(port, &end, 10);
    if (port[0] == '\0' || *end != '\0' || p < 0 || p > 65535) {
        hc_error_set(err, HC_EINVAL, "--listen",
                     "--listen %s: port '%s' is not a number in 0..65535",
                     listen_addr, port);
        return -1;
    }

    /* A host name is resolved here (getaddrinfo: /etc/hosts, DNS); the
     * first of its addresses that binds is the one served, so
     * "localhost:8080" serves one loopback address, not all of them. */
    struct addrinfo hints = {0}, *ai = NULL;
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_NUMERICSERV | AI_PASSIVE | AI_ADDRCONFIG;
    int gai = getaddrinfo(host, port, &hints, &ai);
    if (gai != 0) {
        /* AI_ADDRCONFIG hides ::1 on a host whose only IPv6 address is
         * the loopback one: ask again without it. */
        hints.ai_flags &= ~AI_ADDRCONFIG;
        gai = getaddrinfo(host, port, &hints, &ai);
    }
    if (gai != 0) {
        hc_error_set(err, HC_EINVAL, "--listen",
                     "--listen %s: cannot resolve '%s' (%s)", listen_addr,
                     host, gai_strerror(gai));
        return -1;
    }
    int fd = -1, bind_errno = 0;
    const struct addrinfo *used = NULL;
    for (const struct addrinfo *r = ai; r; r = r->ai_next) {
        fd = socket(r->ai_family, r->ai_socktype | SOCK_CLOEXEC,
                    r->ai_protocol);
        if (fd < 0) {
            bind_errno = errno;
            continue;
        }
        int one = 1;
        setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        if (bind(fd, r->ai_addr, r->ai_addrlen) == 0) {
            used = r;
            break;
        }
        bind_errno = errno;
        close(fd);
        fd = -1;
    }
    if (!used) {
        hc_error_set(err, HC_EIO, "--listen", "cannot listen on %s: %s",
                     listen_addr, strerror(bind_errno));
        goto fail_ai;
    }
    /* A deep accept queue: 600 clients connecting at once must not have
     * SYNs dropped (a dropped SYN costs the client a 1 s retransmit). */
    if (listen(fd, HC_HTTP_BACKLOG) != 0) {
        hc_error_set(err, HC_EIO, "--listen", "listen on %s: %s", listen_addr,
                     strerror(errno));
        goto fail_fd;
    }
    /* The URL names the host as given (a name stays a name: a TLS
     * certificate is for it); a literal IPv6 address goes in brackets. */
    if (used->ai_family == AF_INET6 && strchr(host, ':'))
        snprintf(host_out, host_len, "[%s]", host);
    else
        snprintf(host_out, host_len, "%s", host);
    freeaddrinfo(ai);
    return fd;
fail_fd:
    close(fd);
fail_ai:
    freeaddrinfo(ai);
    return -1;
}

/* The port a bound socket listens on. */
static unsigned bound_port(int fd)
{
    struct sockaddr_storage ss;
    socklen_t len = sizeof ss;
    if (getsockname(fd, (struct sockaddr *)&ss, &len) != 0)
        return 0;
    if (ss.ss_family == AF_INET)
        return ntohs(((struct sockaddr_in *)&ss)->sin_port);
    if (ss.ss_family == AF_INET6)
        return ntohs(((struct sockaddr_in6 *)&ss)->sin6_port);
    return 0;
}

/* Whether path is under /v1 (where every route but health needs a token). */
static bool is_api_path(const char *path)
{
    return strncmp(path, "/v1", 3) == 0 && (path[3] == '\0' || path[3] == '/');
}

/* Route, authenticate and run the handler of a complete request. */
static enum MHD_Result dispatch(hc__request *rq)
{
    hc_http_server *srv = rq->srv;
    const hc__route *route = NULL;
    char allow[64];
    hc__route_match m = hc__route_find(rq->method, rq->path, &route, &rq->id,
                                       rq->name, allow, sizeof allow);
    size_t nroutes;
    const hc__route *table = hc__routes(&nroutes);
    rq->metric_route = m == HC_ROUTE_FOUND ? (int)(route - table)
                                           : HC_METRIC_UNMATCHED(nroutes);

    bool api = is_api_path(rq->path);
    if (!api && m != HC_ROUTE_FOUND) {
        /* Everything outside /v1 and /metrics is the web UI's files. */
        if (strcmp(rq->method, "GET") != 0 && strcmp(rq->method, "HEAD") != 0) {
            struct MHD_Response *resp = hc__error_response(
                "method_not_allowed", NULL,
                "only GET and HEAD are allowed on static files");
            if (!resp)
                return MHD_NO;
            MHD_add_response_header(resp, MHD_HTTP_HEADER_ALLOW, "GET, HEAD");
            return hc__reply(rq, 405, resp);
        }
        rq->metric_route = HC_METRIC_STATIC(nroutes);
        return hc__serve_static(rq, srv->web_dir);
    }

    hc_error err;
    hc_error_clear(&err);
    rq->db = hc_store_pool_get(srv->dbs, &err);
    if (!rq->db) {
        fprintf(stderr, "hertzchaind: no database connection: %s\n",
                err.message);
        return hc__reply_error(rq, 503, "unavailable", NULL,
                               "the database is unavailable; try again");
    }

    enum MHD_Result ret = MHD_NO;
    /* Authenticate before telling found from not-found, so that without a
     * token nothing about /v1 is revealed. */
    bool needs_auth = api && strcmp(rq->path, "/v1/health") != 0;
    if (m == HC_ROUTE_FOUND && !route->auth)
        needs_auth = false;
    if (needs_auth && !hc__authenticate(rq, &ret))
        goto done;

    if (m == HC_ROUTE_NOT_FOUND) {
        ret = hc__reply_error(rq, 404, "not_found", NULL, "no route %s",
                              rq->path);
        goto done;
    }
    if (m == HC_ROUTE_WRONG_METHOD) {
        char message[160];
        snprintf(message, sizeof message,
                 "%.16s is not allowed on this path (allowed: %s)",
                 rq->method, allow);
        struct MHD_Response *resp =
            hc__error_response("method_not_allowed", NULL, message);
        if (!resp) {
            ret = MHD_NO;
            goto done;
        }
        MHD_add_response_header(resp, MHD_HTTP_HEADER_ALLOW, allow);
        ret = hc__reply(rq, 405, resp);
        goto done;
    }
    rq->route = route;
    if (route->json_body && !hc__content_type_is_json(rq->conn)) {
        const char *ct = MHD_lookup_connection_value(
            rq->conn, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_TYPE);
        ret = hc__reply_error(rq, 415, "unsupported_media_type", NULL,
                              "the body must be Content-Type: "
                              "application/json (got %.100s)",
                              ct ? ct : "none");
        goto done;
    }
    ret = hc__route_run(rq);
done:
    hc_store_pool_put(srv->dbs, rq->db);
    rq->db = NULL;
    return ret;
}

/* Parse a Content-Length header value; false when absent or malformed. */
static bool content_length(struct MHD_Connection *conn, unsigned long long *n)
{
    const char *cl = MHD_lookup_connection_value(conn, MHD_HEADER_KIND,
                                                 MHD_HTTP_HEADER_CONTENT_LENGTH);
    if (!cl)
        return false;
    char *end = NULL;
    errno = 0;
    *n = strtoull(cl, &end, 10);
    return cl[0] != '\0' && *end == '\0' && errno == 0;
}

/* MHD_get_connection_values' iterator: count the Content-Length headers
 * and whether their values differ (req smuggling: two parsers of the same
 * bytes must never disagree on where the body ends). */
typedef struct cl_count {
    unsigned n;
    bool differ;
    bool chunked;
    const char *first;
} cl_count;

static enum MHD_Result count_cl(void *cls, enum MHD_ValueKind kind,
                                const char *key, const char *value)
{
    (void)kind;
    cl_count *c = cls;
    if (strcasecmp(key, MHD_HTTP_HEADER_CONTENT_LENGTH) == 0) {
        if (c->n++ == 0)
            c->first = value;
        else if (strcmp(c->first ? c->first : "", value ? value : "") != 0)
            c->differ = true;
    } else if (strcasecmp(key, MHD_HTTP_HEADER_TRANSFER_ENCODING) == 0) {
        c->chunked = true;
    }
    return MHD_YES;
}

/* MHD's access handler: called once with the headers, once per body piece,
 * and once more at the end of the body. */
static enum MHD_Result on_request(void *cls, struct MHD_Connection *conn,
                                  const char *url, const char *method,
                                  const char *version, const char *upload_data,
                                  size_t *upload_data_size, void **con_cls)
{
    (void)version;
    hc_http_server *srv = cls;
    hc__request *rq = *con_cls;
    if (!rq) {
        /* Headers complete: from now on the body deadline runs. */
        if (!hc__conn_guard_headers_done(srv->guard, conn))
            return MHD_NO;
        rq = calloc(1, sizeof *rq);
        if (!rq)
            return MHD_NO;
        rq->srv = srv;
        rq->conn = conn;
        /* Up to HC_HTTP_BODY_MAX bytes of text, plus the NUL. */
        hc__textbuf_init(&rq->body, HC_HTTP_BODY_MAX + 1);
        rq->method = method;
        rq->path = url;
        rq->t_start = hc__now_monotonic();
        size_t nroutes;
        hc__routes(&nroutes);
        rq->metric_route = HC_METRIC_UNMATCHED(nroutes);
        *con_cls = rq;
        /* A body whose length two headers state differently (or a length
         * beside chunked encoding) is refused before any of it is read. */
        cl_count cl = {0};
        MHD_get_connection_values(conn, MHD_HEADER_KIND, count_cl, &cl);
        if (cl.differ || (cl.n && cl.chunked)) {
            struct MHD_Response *resp = hc__error_response(
                "bad_request", NULL,
                cl.differ ? "conflicting Content-Length headers"
                          : "Content-Length together with "
                            "Transfer-Encoding");
            if (!resp)
                return MHD_NO;
            MHD_add_response_header(resp, MHD_HTTP_HEADER_CONNECTION,
                                    "close");
            return hc__reply(rq, 400, resp);
        }
        /* The cap is checked before a single body byte is read. */
        unsigned long long declared;
        if (content_length(conn, &declared) && declared > HC_HTTP_BODY_MAX) {
            rq->body_too_large = true;
            return hc__reply_error(rq, 413, "too_large", NULL,
                                   "the body has %llu bytes; the limit is "
                                   "%zu bytes (1 MiB)",
                                   declared, HC_HTTP_BODY_MAX);
        }
        return MHD_YES;
    }

    if (*upload_data_size) {
        size_t n = *upload_data_size;
        *upload_data_size = 0;
        rq->body_seen += n;
        if (rq->body_too_large)  /* counted, not kept */
            return rq->body_seen > HC_HTTP_DISCARD_MAX ? MHD_NO : MHD_YES;
        if (!hc__textbuf_append(&rq->body, upload_data, n)) {
            if (!rq->body.over_max)
                return MHD_NO;   /* out of memory */
            rq->body_too_large = true;
            hc__textbuf_finish(&rq->body);
        }
        return MHD_YES;
    }

    hc__conn_guard_body_done(srv->guard, conn);
    if (rq->body_too_large)
        return hc__reply_error(rq, 413, "too_large", NULL,
                               "the body is over the limit of %zu bytes "
                               "(1 MiB)",
                               HC_HTTP_BODY_MAX);
    return dispatch(rq);
}

/* MHD's completion callback: count the request and free its state. */
static void on_completed(void *cls, struct MHD_Connection *conn,
                         void **con_cls, enum MHD_RequestTerminationCode toe)
{
    (void)toe;
    hc_http_server *srv = cls;
    /* On a keep-alive connection the next request's header deadline
     * starts now (idle time counts: an idle connection is closed). */
    hc__conn_guard_request_done(srv->guard, conn);
    hc__request *rq = *con_cls;
    if (!rq)
        return;
    /* A request that ended before any reply (the client went away) is not
     * counted: it has no status, and is not a server error. */
    if (rq->status)
        hc__metrics_observe(srv->metrics, rq->metric_route, rq->status,
                            hc__now_monotonic() - rq->t_start);
    hc__textbuf_finish(&rq->body);
    free(rq);
    *con_cls = NULL;
}

hc_http_server *hc_http_server_new(const hc_http_config *cfg, hc_error *err)
{
    hc_http_server *srv = calloc(1, sizeof *srv);
    if (!srv) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        goto fail;
    }
    srv->listen_fd = -1;
    srv->pool = cfg->pool;
    if (pthread_mutex_init(&srv->lock, NULL) != 0) {
        hc_error_set(err, HC_ENOMEM, NULL, "pthread_mutex_init failed");
        goto fail_srv;
    }
    if (pthread_cond_init(&srv->changed, NULL) != 0) {
        hc_error_set(err, HC_ENOMEM, NULL, "pthread_cond_init failed");
        goto fail_mutex;
    }
    if (cfg->web_dir && !(srv->web_dir = strdup(cfg->web_dir))) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        goto fail_lock;
    }
    const hc__route *table = hc__routes(&srv->nroutes);
    if (!(srv->metrics = hc__metrics_new(table, srv->nroutes))) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        goto fail_web;
    }
    hc__conn_limits limits = {
        .max_connections = cfg->max_connections ? cfg->max_connections
                                                : HC_HTTP_MAX_CONNECTIONS,
        .header_timeout_s = cfg->header_timeout_s > 0
                                ? cfg->header_timeout_s
                                : HC_HTTP_HEADER_TIMEOUT_S,
        .body_timeout_s = cfg->body_timeout_s > 0 ? cfg->body_timeout_s
                                                  : HC_HTTP_BODY_TIMEOUT_S,
    };
    srv->tls = cfg->tls_cert_pem && cfg->tls_key_pem;
    srv->metrics_public = cfg->metrics_public;
    limits.tls = srv->tls;
    unsigned per_address =
        cfg->max_per_address ? cfg->max_per_address : HC_HTTP_MAX_PER_ADDRESS;
    if (!(srv->log = hc__log_limiter_new(stderr)) ||
        !(srv->auth_limit = hc__auth_limiter_new()) ||
        !(srv->guard = hc__conn_guard_new(&limits, srv->log))) {
        hc_error_set(err, HC_ENOMEM, NULL, "cannot start the connection "
                                           "guard");
        goto fail_guard;
    }
    /* A connection is borrowed only while a handler (or an event stream's
     * read) runs, so at most about one per serving thread is out at once;
     * a few spare ones cover bursts, more are opened on demand and closed
     * when given back. */
    if (!(srv->dbs = hc_store_pool_new(cfg->db_path, 2 * HC_HTTP_THREADS,
                                       err)))
        goto fail_guard;

    char host[300];
    srv->listen_fd = listen_on(cfg->listen, host, sizeof host, err);
    if (srv->listen_fd < 0)
        goto fail_dbs;
    srv->port = bound_port(srv->listen_fd);
    snprintf(srv->url, sizeof srv->url, "%s://%s:%u",
             srv->tls ? "https" : "http", host, srv->port);
    /* TLS (GnuTLS inside libmicrohttpd): the key and certificate are
     * given as PEM text; MHD copies what it needs at start. */
    struct MHD_OptionItem tls_opts[] = {
        {MHD_OPTION_HTTPS_MEM_KEY, 0, hc__unconst(cfg->tls_key_pem)},
        {MHD_OPTION_HTTPS_MEM_CERT, 0, hc__unconst(cfg->tls_cert_pem)},
        {MHD_OPTION_END, 0, NULL},
    };
    if (!srv->tls)
        tls_opts[0].option = MHD_OPTION_END;

    /* A small pool of epoll threads serves every connection; an event
     * stream with nothing to send suspends its connection instead of
     * holding a thread (sse.c). */
    /* MHD's own limit sits above the guard's: the guard refuses with a
     * 503 at once, while MHD at its limit would stop accepting and leave
     * clients waiting in the accept queue.  MHD splits its limit between
     * the pool's threads. */
    unsigned mhd_limit = limits.max_connections +
                         limits.max_connections / 4 + 64 * HC_HTTP_THREADS;
    srv->daemon = MHD_start_daemon(
        MHD_USE_EPOLL_INTERNAL_THREAD | MHD_ALLOW_SUSPEND_RESUME |
            MHD_USE_ERROR_LOG | (srv->tls ? MHD_USE_TLS : 0),
        0, NULL, NULL, on_request, srv,
        /* First, so that every message of MHD goes through it. */
        MHD_OPTION_EXTERNAL_LOGGER, hc__log_mhd, srv->log,
        MHD_OPTION_LISTEN_SOCKET, srv->listen_fd, MHD_OPTION_THREAD_POOL_SIZE,
        (unsigned)HC_HTTP_THREADS, MHD_OPTION_NOTIFY_COMPLETED, on_completed,
        srv, MHD_OPTION_NOTIFY_CONNECTION, hc__conn_guard_notify, srv->guard,
        MHD_OPTION_CONNECTION_LIMIT, mhd_limit,
        MHD_OPTION_PER_IP_CONNECTION_LIMIT, per_address,
        MHD_OPTION_CONNECTION_TIMEOUT, (unsigned)120, MHD_OPTION_ARRAY,
        tls_opts, MHD_OPTION_END);
    if (!srv->daemon) {
        hc_error_set(err, HC_EIO, "--listen",
                     "libmicrohttpd could not start on %s%s", cfg->listen,
                     srv->tls ? " (is the key the certificate's, are both "
                                "PEM?)"
                              : "");
        goto fail_fd;
    }
    if (hc__sse_pump_start(srv) != 0) {
        hc_error_set(err, HC_ENOMEM, NULL, "cannot start the event pump");
        goto fail_daemon;
    }
    return srv;
fail_daemon:
    MHD_stop_daemon(srv->daemon);
fail_fd:
    close(srv->listen_fd);
fail_dbs:
    hc_store_pool_free(srv->dbs);
fail_guard:
    hc__auth_limiter_free(srv->auth_limit);
    hc__conn_guard_free(srv->guard);
    hc__log_limiter_free(srv->log);
    hc__metrics_free(srv->metrics);
fail_web:
    free(srv->web_dir);
fail_lock:
    pthread_cond_destroy(&srv->changed);
fail_mutex:
    pthread_mutex_destroy(&srv->lock);
fail_srv:
    free(srv);
fail:
    return NULL;
}

unsigned hc_http_server_port(const hc_http_server *srv)
{
    return srv->port;
}

const char *hc_http_server_url(const hc_http_server *srv)
{
    return srv->url;
}

void hc_http_server_free(hc_http_server *srv)
{
    if (!srv)
        return;
    /* Stop accepting first; then end the event streams (none may stay
     * suspended when MHD_stop_daemon runs), then close the rest. */
    MHD_socket s = MHD_quiesce_daemon(srv->daemon);
    hc__sse_pump_stop(srv);
    MHD_stop_daemon(srv->daemon);
    if (s != MHD_INVALID_SOCKET)
        close(s);
    hc_store_pool_free(srv->dbs);
    hc__auth_limiter_free(srv->auth_limit);
    hc__conn_guard_free(srv->guard);
    hc__log_limiter_free(srv->log);
    hc__metrics_free(srv->metrics);
    free(srv->web_dir);
    pthread_cond_destroy(&srv->changed);
    pthread_mutex_destroy(&srv->lock);
    free(srv);
}
