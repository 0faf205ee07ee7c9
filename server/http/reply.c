/* hertzchain — every HTTP reply of the daemon goes through here.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * One error shape for the whole API, {"error":{"code","message","field"?}}
 * (schema/api-v1.md), and the status of each reply recorded on the request
 * for /metrics.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/unconst.h"
#include "http/http_internal.h"
#include "json/json_build.h"

const char *hc__error_code_for_status(unsigned status)
{
    const hc_status_row *r = hc_status_row_for_http(status);
    if (r)
        return r->api;
    return status >= 500 ? "internal" : "bad_request";
}

/* Headers every reply carries, the web UI's files and the API alike: the
 * UI runs only its own scripts (no inline script, no eval), loads nothing
 * from elsewhere, no page may frame it (clickjacking), no type sniffing,
 * no Referer with job ids leaving the page.  Styles may be inline and
 * images data:/blob: URLs because the UI and uPlot set style attributes
 * and draw PNG previews that way (the browser tests fail without); that
 * allows CSS, never script.  The API's replies are never cached. */
/* The web UI needs nothing but its own files: no inline script or style
 * (the pages set styles through the CSSOM, which CSP does not restrict),
 * no data: or blob: images, no plugins, no framing. */
#define HC_HTTP_CSP                                                         \
    "default-src 'self'; object-src 'none'; base-uri 'none'; "            \
    "frame-ancestors 'none'"

static void add_security_headers(hc__request *rq, struct MHD_Response *r)
{
    MHD_add_response_header(r, "Content-Security-Policy", HC_HTTP_CSP);
    MHD_add_response_header(r, "X-Content-Type-Options", "nosniff");
    MHD_add_response_header(r, "X-Frame-Options", "DENY");
    MHD_add_response_header(r, "Referrer-Policy", "no-referrer");
    bool static_file = rq->metric_route == HC_METRIC_STATIC(rq->srv->nroutes);
    if (!static_file &&
        !MHD_get_response_header(r, MHD_HTTP_HEADER_CACHE_CONTROL))
        MHD_add_response_header(r, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
}

enum MHD_Result hc__reply(hc__request *rq, unsigned status,
                          struct MHD_Response *response)
{
    if (!response)
        return MHD_NO;
    add_security_headers(rq, response);
    rq->status = status;
    enum MHD_Result r = MHD_queue_response(rq->conn, status, response);
    MHD_destroy_response(response);
    return r;
}

enum MHD_Result hc__reply_owned(hc__request *rq, unsigned status,
                                const char *content_type, char *data,
                                size_t len)
{
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(len, data, MHD_RESPMEM_MUST_FREE);
    if (!resp) {
        free(data);
        return MHD_NO;
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, content_type);
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
    return hc__reply(rq, status, resp);
}

enum MHD_Result hc__reply_bytes(hc__request *rq, unsigned status,
                                const char *content_type, const void *data,
                                size_t len)
{
    char *copy = malloc(len ? len : 1);
    if (!copy)
        return MHD_NO;
    memcpy(copy, data, len);
    return hc__reply_owned(rq, status, content_type, copy, len);
}

/* A last-resort body when even building the error document fails. */
static const char oom_body[] =
    "{\"error\":{\"code\":\"internal\",\"message\":\"out of memory\"}}";

struct MHD_Response *hc__json_response(json_t *doc)
{
    /* Shortest round-trip reals, as in the stored results (json_build.h). */
    char *text = doc ? hc__json_dumps_shortest(doc, JSON_COMPACT | JSON_ENSURE_ASCII)
                     : NULL;
    json_decref(doc);
    struct MHD_Response *resp;
    if (text) {
        resp = MHD_create_response_from_buffer(strlen(text), text,
                                               MHD_RESPMEM_MUST_FREE);
        if (!resp)
            free(text);
    } else {
        resp = MHD_create_response_from_buffer(sizeof oom_body - 1,
                                               hc__unconst(oom_body),
                                               MHD_RESPMEM_PERSISTENT);
    }
    if (resp) {
        MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE,
                                "application/json");
        MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL,
                                "no-store");
    }
    return resp;
}

enum MHD_Result hc__reply_json(hc__request *rq, unsigned status, json_t *doc)
{
    if (!doc)
        status = 500;
    return hc__reply(rq, status, hc__json_response(doc));
}

enum MHD_Result hc__reply_page(hc__request *rq, json_t *doc, int64_t next)
{
    if (next) {
        char c[32];
        snprintf(c, sizeof c, "%lld", (long long)next);
        json_object_set_new(doc, "next_cursor", json_string(c));
    } else {
        json_object_set_new(doc, "next_cursor", json_null());
    }
    return hc__reply_json(rq, 200, doc);
}

struct MHD_Response *hc__error_response(const char *code, const char *field,
                                        const char *message)
{
    json_t *err = json_pack("{s:s, s:s}", "code", code, "message", message);
    if (err && field && field[0])
        json_object_set_new(err, "field", json_string(field));
    json_t *doc = err ? json_pack("{s:o}", "error", err) : NULL;
    return hc__json_response(doc);
}

enum MHD_Result hc__reply_error(hc__request *rq, unsigned status,
                                const char *code, const char *field,
                                const char *fmt, ...)
{
    char message[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(message, sizeof message, fmt, ap);
    va_end(ap);
    return hc__reply(rq, status,
                     hc__error_response(
                         code ? code : hc__error_code_for_status(status),
                         field, message));
}

enum MHD_Result hc__reply_store_error(hc__request *rq, int rc,
                                      const hc_error *err)
{
    /* Everything about the reply comes from the code's row of the one
     * status table (common/status.h). */
    const hc_status_row *row = hc_status_row_of(rc);
    const char *msg = err->message[0] ? err->message : row->message;
    const char *field = err->field[0] ? err->field : NULL;
    switch (row->reply) {
    case HC_STATUS_REPLY_FIELD:
        /* An input error that names no field is a malformed request. */
        return hc__reply_error(rq, row->http,
                               row->http == 400 && !field ? "bad_request"
                                                          : row->api,
                               field, "%s", msg);
    case HC_STATUS_REPLY_MESSAGE:
        return hc__reply_error(rq, row->http, row->api, NULL, "%s", msg);
    case HC_STATUS_REPLY_FIXED:
        return hc__reply_error(rq, row->http, row->api, NULL, "%s",
                               row->message);
    case HC_STATUS_REPLY_INTERNAL:
    default:
        fprintf(stderr, "hertzchaind: %s %s: %s: %s\n", rq->method, rq->path,
                row->name, msg);
        return hc__reply_error(rq, row->http, row->api, NULL,
                               "internal error (%s); see the daemon's log",
                               row->name);
    }
}

/* ---- replies written piece by piece ------------------------------------ */

typedef struct piecewise {
    hc__produce_fn produce;
    void (*release)(void *ctx);
    void *ctx;
    hc__textbuf text;           /* the piece being sent */
    size_t sent;                /* bytes of it already handed to MHD */
    bool done;                  /* produce said the document is complete */
} piecewise;

/* MHD's content reader: copy the current piece out, producing the next
 * one when it is all sent. */
static ssize_t piecewise_read(void *cls, uint64_t pos, char *buf, size_t max)
{
    (void)pos;
    piecewise *pw = cls;
    while (pw->sent == pw->text.len) {
        if (pw->done)
            return MHD_CONTENT_READER_END_OF_STREAM;
        hc__textbuf_reset(&pw->text);
        pw->sent = 0;
        if (pw->produce(pw->ctx, &pw->text, &pw->done) != HC_OK ||
            pw->text.failed)
            return MHD_CONTENT_READER_END_WITH_ERROR;
    }
    size_t n = pw->text.len - pw->sent;
    if (n > max)
        n = max;
    memcpy(buf, pw->text.data + pw->sent, n);
    pw->sent += n;
    return (ssize_t)n;
}

static void piecewise_free(void *cls)
{
    piecewise *pw = cls;
    if (pw->release)
        pw->release(pw->ctx);
    hc__textbuf_finish(&pw->text);
    free(pw);
}

struct MHD_Response *hc__piecewise_response(const char *content_type,
                                            size_t piece_max,
                                            hc__produce_fn produce,
                                            void (*release)(void *ctx),
                                            void *ctx)
{
    piecewise *pw = calloc(1, sizeof *pw);
    if (!pw) {
        if (release)
            release(ctx);
        return NULL;
    }
    pw->produce = produce;
    pw->release = release;
    pw->ctx = ctx;
    hc__textbuf_init(&pw->text, piece_max);
    struct MHD_Response *resp = MHD_create_response_from_callback(
        MHD_SIZE_UNKNOWN, 64 * 1024, piecewise_read, pw, piecewise_free);
    if (!resp) {
        piecewise_free(pw);
        return NULL;
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, content_type);
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
    return resp;
}
