/* hertzchain — what the files of server/http share: the per-request state,
 * the routing table, replies, query parsing, auth, metrics.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A request goes through one path (http_server.c): accumulate the body
 * (capped before parsing), authenticate /v1 routes, route, run the handler,
 * record metrics.  A handler reads like a sentence: parse, authorize, act,
 * reply.  Every reply goes through reply.c so that the status is recorded and
 * errors all have the {"error":{"code","message","field"}} shape.
 */
#ifndef HC_HTTP_INTERNAL_H
#define HC_HTTP_INTERNAL_H

#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stddef.h>
#include <stdint.h>
#include <pthread.h>

#include <jansson.h>
#include <microhttpd.h>

#include "common/clock.h"
#include "common/textbuf.h"
#include "http/http_server.h"
#include "jobs/jobs.h"
#include "store/store.h"

/* Request bodies above this are refused with 413 before any parsing. */
#define HC_HTTP_BODY_MAX ((size_t)1 << 20)

/* Longest {name} path segment accepted (user names). */
#define HC_HTTP_NAME_MAX 64

typedef struct hc__request hc__request;
typedef struct hc__metrics hc__metrics;

/* ---- rate-limited logging (log_limit.c) ------------------------------ */

typedef struct hc__log_limiter hc__log_limiter;

/* A limiter writing to out; NULL on allocation failure. */
hc__log_limiter *hc__log_limiter_new(FILE *out);
/* Print the pending summaries and free.  Accepts NULL. */
void hc__log_limiter_free(hc__log_limiter *l);
/* Log one line ("hertzchaind: " + text): at most a few lines of one kind
 * (one format string) per 10 s, the rest counted and summarised. */
void hc__log_limited(hc__log_limiter *l, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void hc__log_vlimited(hc__log_limiter *l, const char *fmt, va_list ap);
/* Print the summaries of windows that have closed (called every tick). */
void hc__log_limiter_tick(hc__log_limiter *l);
/* libmicrohttpd's MHD_OPTION_EXTERNAL_LOGGER; cls is the limiter. */
void hc__log_mhd(void *cls, const char *fmt, va_list ap);

/* ---- the connection guard (conn_guard.c) ----------------------------- */

typedef struct hc__conn_limits {
    unsigned max_connections;   /* open at once; more get 503 and close */
    double header_timeout_s;    /* accept (or end of the previous request)
                                   to complete headers */
    double body_timeout_s;      /* complete headers to complete body */
    bool tls;                   /* no canned plain-text replies */
} hc__conn_limits;

typedef struct hc__conn_stats {
    unsigned open;              /* counted connections now */
    unsigned long refused;      /* over max_connections */
    unsigned long cut_headers;  /* closed past the header deadline */
    unsigned long cut_body;     /* closed past the body deadline */
} hc__conn_stats;

typedef struct hc__conn_guard hc__conn_guard;

/* Start the guard and its sweeper thread; NULL on failure.  log must
 * outlive it. */
hc__conn_guard *hc__conn_guard_new(const hc__conn_limits *limits,
                                   hc__log_limiter *log);
/* Stop the sweeper and free (after MHD_stop_daemon).  Accepts NULL. */
void hc__conn_guard_free(hc__conn_guard *g);
/* MHD_OPTION_NOTIFY_CONNECTION; cls is the guard. */
void hc__conn_guard_notify(void *cls, struct MHD_Connection *conn,
                           void **socket_context,
                           enum MHD_ConnectionNotificationCode code);
/* The request's headers are complete: its body deadline starts.  False
 * when the connection was refused or already cut (drop it). */
bool hc__conn_guard_headers_done(hc__conn_guard *g,
                                 struct MHD_Connection *conn);
/* The body is complete: no deadline while the handler and reply run. */
void hc__conn_guard_body_done(hc__conn_guard *g, struct MHD_Connection *conn);
/* The reply was sent: the next request's header deadline starts. */
void hc__conn_guard_request_done(hc__conn_guard *g,
                                 struct MHD_Connection *conn);
void hc__conn_guard_stats(hc__conn_guard *g, hc__conn_stats *out);

/* The server context: everything a handler may reach, none of it global. */
struct hc_http_server {
    struct MHD_Daemon *daemon;
    int listen_fd;
    unsigned port;
    char url[384];
    char *web_dir;                 /* NULL: no static files */
    hc_store_pool *dbs;            /* connections for handler threads */
    hc_pool *pool;                 /* borrowed */
    hc__metrics *metrics;
    hc__log_limiter *log;          /* repeated lines summarised */
    hc__conn_guard *guard;         /* connection cap and deadlines */
    struct hc__auth_limiter *auth_limit;   /* failed tokens per address */
    bool metrics_public;           /* /metrics without a token */
    bool tls;                      /* serving HTTPS */
    size_t nroutes;
    /* Event streams (sse.c): every open one is on this list; the pump
     * thread resumes a suspended one when its job changed.  lock guards
     * the list, the streams' suspended flags and stopping. */
    pthread_mutex_t lock;
    pthread_cond_t changed;        /* a stream left the list, or stop */
    struct hc__sse_stream *streams;
    pthread_t pump;
    bool pump_running;
    int stopping;                  /* set when closing: streams end */
};

/* Whether the server is shutting down (event streams end). */
bool hc__server_stopping(hc_http_server *srv);

/* The event-stream pump (sse.c): started with the server, it wakes
 * suspended streams whose job changed, whose keep-alive is due, or all of
 * them once the server stops. */
int hc__sse_pump_start(hc_http_server *srv);
/* Set stopping, resume every stream, wait (up to a few seconds) for them
 * to end, and join the pump.  Must run before MHD_stop_daemon, which may
 * not see a suspended connection. */
void hc__sse_pump_stop(hc_http_server *srv);

/* What a handler returns: MHD_YES when a response was queued, MHD_NO to drop
 * the connection (only when MHD itself failed). */
typedef enum MHD_Result (*hc__handler)(hc__request *rq);

/* How a route's body is unpacked (hc__route_run). */
typedef enum hc__body_rule {
    HC_BODY_NONE = 0,   /* no body is read */
    HC_BODY_SPEC,       /* a v1 spec: the handler parses the text with the
                           spec parser, which rejects unknown fields */
    HC_BODY_SWEEP,      /* a sweep request (extra fields welcome) or, when
                           it has "scene", a sweep by scene whose fields
                           must all be in body_fields; parsed into rq->json */
    HC_BODY_FIELDS      /* an object of body_fields only; into rq->json */
} hc__body_rule;

/* One row of the static routing table.  Path patterns are literal segments
 * and the placeholders {id} (a positive decimal job id) and {name} (a user
 * name); a path that matches a pattern with another method answers 405.
 * Fields after label may be left out of an initializer: no query
 * parameters, no body. */
typedef struct hc__route {
    const char *method;
    const char *pattern;
    hc__handler handler;
    bool auth;          /* needs a valid Bearer token */
    bool json_body;     /* takes a JSON body: Content-Type must say so */
    const char *label;  /* the route's name in /metrics */
    const char *const *query;       /* the query parameters it takes,
                                       NULL-terminated; NULL: none */
    hc__body_rule body;
    const char *const *body_fields; /* HC_BODY_FIELDS / _SWEEP: the fields
                                       allowed, NULL-terminated */
} hc__route;

/* The routing table and its length (router.c); static and read-only. */
const hc__route *hc__routes(size_t *count);

/* Run rq->route's handler once the row's declarations hold: every query
 * parameter is one the row names (else 400 naming the first unknown one),
 * and a body the row unpacks is a JSON object (rq->json, freed after the
 * handler) without unknown fields (else 400 naming the field). */
enum MHD_Result hc__route_run(hc__request *rq);

typedef enum hc__route_match {
    HC_ROUTE_FOUND = 0,
    HC_ROUTE_NOT_FOUND = 1,
    HC_ROUTE_WRONG_METHOD = 2
} hc__route_match;

/* Match method and path against the table.  On HC_ROUTE_FOUND, *route is
 * the row and *id / name receive the placeholders' values.  On
 * HC_ROUTE_WRONG_METHOD, allow (of size allow_len) receives the methods the
 * path does accept ("GET, POST"). */
hc__route_match hc__route_find(const char *method, const char *path,
                               const hc__route **route, int64_t *id,
                               char name[HC_HTTP_NAME_MAX], char *allow,
                               size_t allow_len);

/* The authenticated caller. */
typedef struct hc__user {
    int64_t id;
    char name[HC_HTTP_NAME_MAX];
    bool admin;
} hc__user;

/* Everything one request carries from its first to its last callback. */
struct hc__request {
    hc_http_server *srv;
    struct MHD_Connection *conn;
    const char *method;
    const char *path;

    /* The body, kept up to HC_HTTP_BODY_MAX bytes (body.data is NULL for
     * an empty body); body_seen counts every byte received, kept or not. */
    hc__textbuf body;
    size_t body_seen;
    bool body_too_large;

    const hc__route *route;
    json_t *json;                     /* the parsed body of a route whose
                                         row unpacks it (hc__route_run) */
    int64_t id;                       /* {id} of the path, or 0 */
    char name[HC_HTTP_NAME_MAX];      /* {name} of the path, or "" */
    hc__user user;

    hc_store *db;                     /* borrowed from the server's pool for
                                         the handler's duration, or NULL */
    int metric_route;                 /* index into the metrics' routes */
    unsigned status;                  /* the status queued, for metrics */
    double t_start;                   /* monotonic seconds */
};

/* ---- replies (reply.c) ------------------------------------------------ */

/* Queue response with status; records the status on rq and destroys
 * response (MHD keeps its own reference). */
enum MHD_Result hc__reply(hc__request *rq, unsigned status,
                          struct MHD_Response *response);

/* A JSON response (Content-Type set) of doc, whose reference it steals;
 * a canned "out of memory" error when doc is NULL or cannot be dumped.
 * The caller queues it (hc__reply) after adding any headers. */
struct MHD_Response *hc__json_response(json_t *doc);

/* A document written piece by piece: append the next piece to out (at
 * least one byte, unless the document ends here), set *done after the
 * last.  HC_OK, or a failure that cuts the reply (the producer logs why;
 * the status line has gone out already).  A failed out (over its maximum,
 * out of memory) cuts it too. */
typedef int (*hc__produce_fn)(void *ctx, hc__textbuf *out, bool *done);

/* A chunked response of the pieces produce writes, each at most
 * piece_max - 1 bytes, so that a reply of any length holds one piece in
 * memory (beside what ctx holds).  release(ctx) runs when MHD is done
 * with it, and also when this returns NULL (allocation failure).
 * Content-Type content_type, Cache-Control no-store. */
struct MHD_Response *hc__piecewise_response(const char *content_type,
                                            size_t piece_max,
                                            hc__produce_fn produce,
                                            void (*release)(void *ctx),
                                            void *ctx);

/* An error response {"error":{"code","message","field"?}}. */
struct MHD_Response *hc__error_response(const char *code, const char *field,
                                        const char *message);

/* Reply with a JSON document; steals the reference to doc (NULL → 500). */
enum MHD_Result hc__reply_json(hc__request *rq, unsigned status, json_t *doc);

/* Reply 200 with one page of a list: doc (its reference stolen, as by
 * hc__reply_json) gets "next_cursor", next as a decimal string, or null when
 * next is 0 (the last page; schema/api-v1.md, "Lists"). */
enum MHD_Result hc__reply_page(hc__request *rq, json_t *doc, int64_t next);

/* The one error reply: {"error":{"code","message","field"?}}, with the code
 * string derived from status unless code is given.  field (NULL or "") is
 * the JSON pointer or query parameter at fault. */
enum MHD_Result hc__reply_error(hc__request *rq, unsigned status,
                                const char *code, const char *field,
                                const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

/* Reply with bytes of a given content type; the buffer is copied. */
enum MHD_Result hc__reply_bytes(hc__request *rq, unsigned status,
                                const char *content_type, const void *data,
                                size_t len);

/* Reply with a malloc'd buffer of a content type; takes ownership. */
enum MHD_Result hc__reply_owned(hc__request *rq, unsigned status,
                                const char *content_type, char *data,
                                size_t len);

/* Reply to a failed call of any layer with the status, API code and detail
 * its row of the status table says (common/status.h: e.g. HC_EINVAL → 400
 * naming err->field, HC_STORE_ENOTFOUND → 404, HC_JOBS_ETOO_MANY → 429 with
 * the message stating the limit); a code whose row says INTERNAL is a 500
 * whose name and detail go to stderr, not to the client. */
enum MHD_Result hc__reply_store_error(hc__request *rq, int rc,
                                      const hc_error *err);

/* The error code string of a status ("not_found" for 404): the API code of
 * the HTTP layer's row for it in the status table. */
const char *hc__error_code_for_status(unsigned status);

/* ---- query strings (query.c) --------------------------------------- */

/* The value checks behind hc__query_int / hc__query_double, without a
 * connection (so tests/fuzz can drive them): whether v is a whole decimal
 * integer (strtoll, nothing after it, no overflow), or a finite number
 * (strtod, nothing after it, no ERANGE).  *out only set on true. */
bool hc__query_text_int(const char *v, long long *out);
bool hc__query_text_double(const char *v, double *out);

/* Check that every query parameter is one of allowed (NULL-terminated);
 * else reply 400 naming the first unknown one and return false. */
bool hc__query_only(hc__request *rq, const char *const *allowed,
                    enum MHD_Result *ret);

/* Read an integer parameter into *out (def when absent), in [min, max];
 * replies 400 naming it and returns false when malformed or out of range. */
bool hc__query_int(hc__request *rq, const char *name, int64_t def,
                   int64_t min, int64_t max, int64_t *out,
                   enum MHD_Result *ret);

/* Read a finite double parameter; *present tells whether it was given. */
bool hc__query_double(hc__request *rq, const char *name, double *out,
                      bool *present, enum MHD_Result *ret);

/* Read a parameter that must be one of choices (NULL-terminated); *index
 * receives its position, or def when absent. */
bool hc__query_choice(hc__request *rq, const char *name,
                      const char *const *choices, int def, int *index,
                      enum MHD_Result *ret);

/* Whether rq's Accept header asks for CSV: text/csv named before any
 * application/json (the default of ?format= on the CSV-capable routes). */
bool hc__accepts_csv(const hc__request *rq);

/* ---- auth (auth.c) ------------------------------------------------ */

/* Extract the token of an "Authorization: Bearer TOKEN" header value into
 * token (of size len).  Returns false when the header is absent, uses
 * another scheme, or the token is empty, too long or has bytes outside the
 * base64url/hex alphabet. */
bool hc__bearer_token(const char *header, char *token, size_t len);

/* Authenticate rq (its Authorization header against the store); fills
 * rq->user.  Returns true, or replies 401 and returns false. */
bool hc__authenticate(hc__request *rq, enum MHD_Result *ret);

/* Failed authentications per client address (auth.c): a bucket of
 * HC_AUTH_BURST failures refilled at HC_AUTH_PER_MINUTE a minute; an
 * address with an empty bucket gets 429 with Retry-After, without its
 * token being looked at, until the bucket refills. */
#define HC_AUTH_BURST 30
#define HC_AUTH_PER_MINUTE 10
struct hc__auth_limiter *hc__auth_limiter_new(void);
void hc__auth_limiter_free(struct hc__auth_limiter *l);   /* accepts NULL */

/* Fill *u with the authenticated caller (rq->user) as the pool and the
 * store want it. */
void hc__caller_as_user(const hc__request *rq, hc_user *u);

/* Whether the authenticated caller may see a thing (a job, a sweep) owned
 * by user owner_id: its owner and admins may, nobody else. */
bool hc__caller_may_see(const hc__request *rq, int64_t owner_id);

/* ---- JSON bodies (body.c) -------------------------------------------- */

/* Whether the request's Content-Type is application/json (parameters such
 * as charset=utf-8 allowed). */
bool hc__content_type_is_json(struct MHD_Connection *conn);

/* Parse the body as a JSON object; replies 400 (with the position of a
 * syntax error) and returns NULL otherwise.  New reference. */
json_t *hc__body_object(hc__request *rq, enum MHD_Result *ret);

/* Check that every key of the object body is in allowed (NULL-terminated);
 * else reply 400 naming the first unknown one as a JSON pointer ("/nmae"),
 * with the allowed fields in the message (as the spec parser does), and
 * return false (router.c). */
bool hc__body_only(hc__request *rq, const json_t *body,
                   const char *const *allowed, enum MHD_Result *ret);

/* ---- numbers as text (num_text.c) ------------------------------------ */

/* Room for any double as %.17g text with its NUL. */
#define HC_NUM_TEXT_MAX 32

/* Write v into out exactly as snprintf("%.17g") would (the stream replies'
 * number format: it round-trips every double); returns the length. */
size_t hc__format_g17(double v, char out[HC_NUM_TEXT_MAX]);

/* ---- static files (static_files.c) ---------------------------------- */

/* The content type of a file name by extension, never NULL. */
const char *hc__content_type_for(const char *path);

/* Serve the file of web_dir that path names ("/" → index.html); 404 for
 * anything missing, hidden, outside the folder or not a regular file. */
enum MHD_Result hc__serve_static(hc__request *rq, const char *web_dir);

/* ---- metrics (metrics.c) --------------------------------------------- */

/* Route labels beyond the table's. */
#define HC_METRIC_STATIC(nroutes) ((int)(nroutes))
#define HC_METRIC_UNMATCHED(nroutes) ((int)(nroutes) + 1)

/* Counters and latency histograms by route, created for nroutes table
 * rows (+ static files + unmatched).  NULL on allocation failure. */
hc__metrics *hc__metrics_new(const hc__route *routes, size_t nroutes);
void hc__metrics_free(hc__metrics *m);   /* accepts NULL */

/* Count one finished request of route index route with status and
 * duration in seconds.  Thread-safe. */
void hc__metrics_observe(hc__metrics *m, int route, unsigned status,
                         double seconds);

/* Append the request metrics in Prometheus text format to a growable
 * buffer (common/textbuf.h).  Returns false on allocation failure. */
bool hc__metrics_write(hc__metrics *m, hc__textbuf *out);


#endif
