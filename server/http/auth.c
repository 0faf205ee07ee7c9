/* hertzchain — Bearer tokens: parse the header, ask the store who it is.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A missing, malformed, unknown or revoked token all get the same 401 with
 * the same message: a caller without a valid token learns nothing, not even
 * whether the token once existed.
 */
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "http/http_internal.h"

/* Longest token accepted before asking the store (ours are 64 hex). */
#define HC_TOKEN_TEXT_MAX 256

bool hc__bearer_token(const char *header, char *token, size_t len)
{
    if (!header)
        return false;
    while (*header == ' ' || *header == '\t')
        header++;
    if (strncasecmp(header, "Bearer", 6) != 0 ||
        (header[6] != ' ' && header[6] != '\t'))
        return false;
    const char *t = header + 6;
    while (*t == ' ' || *t == '\t')
        t++;
    size_t n = 0;
    /* RFC 6750's b64token alphabet. */
    while ((t[n] >= 'a' && t[n] <= 'z') || (t[n] >= 'A' && t[n] <= 'Z') ||
           (t[n] >= '0' && t[n] <= '9') || strchr("-._~+/=", t[n]) != NULL) {
        if (t[n] == '\0')
            break;
        n++;
    }
    /* Only trailing whitespace may follow the token. */
    for (const char *r = t + n; *r; r++)
        if (*r != ' ' && *r != '\t')
            return false;
    if (n == 0 || n >= len)
        return false;
    memcpy(token, t, n);
    token[n] = '\0';
    return true;
}

/* The one 401 reply, with the challenge header RFC 6750 asks for. */
static enum MHD_Result reply_unauthorized(hc__request *rq)
{
    struct MHD_Response *resp = hc__error_response(
        "unauthorized", NULL,
        "a valid token is required: Authorization: Bearer TOKEN");
    if (!resp)
        return MHD_NO;
    MHD_add_response_header(resp, MHD_HTTP_HEADER_WWW_AUTHENTICATE,
                            "Bearer realm=\"hertzchain\"");
    return hc__reply(rq, 401, resp);
}

bool hc__authenticate(hc__request *rq, enum MHD_Result *ret)
{
    char token[HC_TOKEN_TEXT_MAX];
    const char *h = MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND,
                                                MHD_HTTP_HEADER_AUTHORIZATION);
    if (!hc__bearer_token(h, token, sizeof token)) {
        *ret = reply_unauthorized(rq);
        return false;
    }
    hc_user u;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_authenticate(rq->db, token, &u, &err);
    /* The token is a secret: wipe our copy as soon as it was used. */
    memset(token, 0, sizeof token);
    if (rc == HC_STORE_EUNAUTHORIZED || rc == HC_STORE_ENOTFOUND) {
        *ret = reply_unauthorized(rq);
        return false;
    }
    if (rc != HC_OK) {
        *ret = hc__reply_store_error(rq, rc, &err);
        return false;
    }
    rq->user.id = u.id;
    memcpy(rq->user.name, u.name, sizeof rq->user.name);
    rq->user.name[sizeof rq->user.name - 1] = '\0';
    rq->user.admin = u.admin;
    return true;
}

void hc__caller_as_user(const hc__request *rq, hc_user *u)
{
    memset(u, 0, sizeof *u);
    u->id = rq->user.id;
    snprintf(u->name, sizeof u->name, "%s", rq->user.name);
    u->admin = rq->user.admin;
}

bool hc__caller_may_see(const hc__request *rq, int64_t owner_id)
{
    return rq->user.admin || owner_id == rq->user.id;
}
