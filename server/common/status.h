/* hertzchain — every status code of every layer, in one table.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * libuv's UV_ERRNO_MAP, extended: one X-macro list generates the store's
 * and the pool's codes (an enum), the names and messages of every code,
 * and the HTTP reply each one becomes.  No layer keeps a switch of its own,
 * so a new code is one row here and cannot reach a client as a different
 * status than the one written next to it, nor reach the log under a wrong
 * name.
 *
 * The engine's codes (hertzchain/error.h, HC_ERROR_TABLE) keep their own
 * table so that the public header stays free of HTTP notions; their rows
 * here (E) carry only the HTTP columns and take value and message from the
 * engine.  status.c asserts at compile time that every engine code has
 * exactly one row.  The other layers' rows (X) carry everything.
 *
 * Columns:
 *   name, value       the C name and its value (stable: values are stored
 *                     in jobs.error_code and sweep_runs.error_code)
 *   message           the default message (X rows; E rows use the engine's)
 *   http              the HTTP status of a reply to this code
 *   api               the "code" string of the API's error document
 *                     (schema/api-v1.md, "Errors"); an input error that
 *                     names no field is "bad_request" whatever the row says
 *   reply             what of the caller's hc_error the client sees:
 *                       FIELD    the message and the field at fault
 *                       MESSAGE  the message only
 *                       FIXED    this table's message only (a 401 never says
 *                                why a token failed; a busy database has no
 *                                detail worth sending)
 *                       INTERNAL nothing: the code's name and the message go
 *                                to the daemon's log, the reply names the
 *                                code and points there
 * Value ranges: engine 0–99, store 100–199, jobs 200–299, http 300–399
 * (the http rows are the replies the HTTP layer makes itself — a forbidden
 * route, a wrong method — and are never stored).
 */
#ifndef HC_COMMON_STATUS_H
#define HC_COMMON_STATUS_H

#include "hertzchain/error.h"

#define HC_STATUS_TABLE(E, X)                                                 \
    /* engine (hertzchain/error.h) */                                         \
    E(HC_OK, 500, "internal", INTERNAL)                                       \
    E(HC_EINVAL, 400, "invalid_spec", FIELD)                                  \
    E(HC_ENOMEM, 500, "internal", INTERNAL)                                   \
    E(HC_EUNSTABLE, 500, "internal", INTERNAL)                                \
    E(HC_ECANCELLED, 500, "internal", INTERNAL)                               \
    E(HC_ESINK, 500, "internal", INTERNAL)                                    \
    E(HC_ENOCONVERGE, 500, "internal", INTERNAL)                              \
    E(HC_EIO, 500, "internal", INTERNAL)                                      \
    E(HC_ENODATA, 500, "internal", INTERNAL)                                  \
    E(HC_ECHECKPOINT, 500, "internal", INTERNAL)                              \
    E(HC_EINTERNAL, 500, "internal", INTERNAL)                                \
    /* store (server/store) */                                                \
    X(HC_STORE_ENOTFOUND, 100, "not found", 404, "not_found", MESSAGE)        \
    X(HC_STORE_ECONFLICT, 101, "conflict", 409, "conflict", FIELD)            \
    X(HC_STORE_EUNAUTHORIZED, 102, "a valid token is required", 401,          \
      "unauthorized", FIXED)                                                  \
    X(HC_STORE_ELOCKED, 103, "another daemon holds the database", 500,        \
      "internal", INTERNAL)                                                   \
    X(HC_STORE_EBUSY, 104, "the database is busy; try again", 503,            \
      "unavailable", FIXED)                                                   \
    X(HC_STORE_ESCHEMA, 105,                                                  \
      "the database schema is newer than this binary or differs from it",     \
      500, "internal", INTERNAL)                                              \
    /* jobs (server/jobs): the messages the pool sets state the limit */      \
    X(HC_JOBS_ETOO_MANY, 200, "too many queued jobs", 429, "too_many_jobs",   \
      MESSAGE)                                                                \
    X(HC_JOBS_ETOO_LARGE, 201, "the job is too large", 413, "too_large",      \
      FIELD)                                                                  \
    X(HC_JOBS_ESTOPPING, 202, "the server is shutting down", 503,             \
      "unavailable", MESSAGE)                                                 \
    X(HC_JOBS_ESTORAGE, 203, "the job would store more than the per-job "     \
      "limit", 413, "storage_limit", FIELD)                                   \
    X(HC_JOBS_EQUOTA, 204, "the owner's storage quota would be exceeded",     \
      413, "quota_exceeded", FIELD)                                           \
    X(HC_JOBS_EDISK, 205, "too little free disk for the job", 413,            \
      "insufficient_storage", FIELD)                                          \
    /* http (server/http): replies the HTTP layer makes itself; one row per  \
     * status, so that a status alone names its API code */                  \
    X(HC_HTTP_EBADREQUEST, 300, "bad request", 400, "bad_request", FIELD)     \
    X(HC_HTTP_EUNAUTHORIZED, 301, "a valid token is required", 401,           \
      "unauthorized", FIXED)                                                  \
    X(HC_HTTP_EFORBIDDEN, 302, "forbidden", 403, "forbidden", MESSAGE)        \
    X(HC_HTTP_ENOTFOUND, 303, "not found", 404, "not_found", MESSAGE)         \
    X(HC_HTTP_EMETHOD, 304, "method not allowed", 405, "method_not_allowed",  \
      MESSAGE)                                                                \
    X(HC_HTTP_ENOTACCEPTABLE, 305, "not acceptable", 406, "not_acceptable",   \
      MESSAGE)                                                                \
    X(HC_HTTP_ECONFLICT, 306, "conflict", 409, "conflict", FIELD)             \
    X(HC_HTTP_ETOOLARGE, 307, "too large", 413, "too_large", FIELD)           \
    X(HC_HTTP_EMEDIATYPE, 308, "unsupported media type", 415,                 \
      "unsupported_media_type", MESSAGE)                                      \
    X(HC_HTTP_ETOOMANY, 309, "too many requests", 429, "too_many_jobs",       \
      MESSAGE)                                                                \
    X(HC_HTTP_EINTERNAL, 310, "internal error", 500, "internal", INTERNAL)    \
    X(HC_HTTP_EUNAVAILABLE, 311, "unavailable", 503, "unavailable", MESSAGE)

/* The codes of the layers above the engine. */
typedef enum hc_server_status {
#define HC__SERVER_E(name, http, api, reply)
#define HC__SERVER_X(name, value, msg, http, api, reply) name = value,
    HC_STATUS_TABLE(HC__SERVER_E, HC__SERVER_X)
#undef HC__SERVER_E
#undef HC__SERVER_X
} hc_server_status;

/* What the client of a reply sees of the caller's error (column "reply"). */
typedef enum hc_status_reply {
    HC_STATUS_REPLY_FIELD,
    HC_STATUS_REPLY_MESSAGE,
    HC_STATUS_REPLY_FIXED,
    HC_STATUS_REPLY_INTERNAL
} hc_status_reply;

/* One row of the table. */
typedef struct hc_status_row {
    int code;
    const char *name;        /* "HC_STORE_ENOTFOUND" */
    const char *message;     /* the default message */
    unsigned http;           /* 404 */
    const char *api;         /* "not_found" */
    hc_status_reply reply;
} hc_status_row;

/* The row of code; an unknown code gets a row named "HC_EUNKNOWN" that
 * replies 500 internal.  Never NULL; static storage. */
const hc_status_row *hc_status_row_of(int code);

/* Name and default message of any code of any layer; never NULL. */
const char *hc_server_status_name(int code);
const char *hc_server_status_message(int code);

/* The HTTP layer's own row for an HTTP status (the http rows above, one
 * per status), or NULL for a status no row names. */
const hc_status_row *hc_status_row_for_http(unsigned http);

#endif
