/* hertzchain — Bearer tokens: parse the header, ask the store who it is.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A missing, malformed, unknown or revoked token all get the same 401 with
 * the same message: a caller without a valid token learns nothing, not even
 * whether the token once existed.
 */
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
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

/* ---- failed attempts per address ------------------------------------ */

/* A fixed table, so an attacker with many addresses costs bounded memory:
 * an address that finds no slot in its probe window takes the least
 * recently used one (forgetting an address only ever lets it try again
 * sooner, never blocks an innocent one). */
#define AUTH_SLOTS 4096
#define AUTH_PROBE 8

typedef struct auth_slot {
    unsigned char addr[16];
    unsigned char len;        /* 0: free */
    double tokens;            /* failures still allowed */
    double updated;           /* monotonic seconds */
} auth_slot;

struct hc__auth_limiter {
    pthread_mutex_t mu;
    auth_slot slots[AUTH_SLOTS];
};

struct hc__auth_limiter *hc__auth_limiter_new(void)
{
    struct hc__auth_limiter *l = calloc(1, sizeof *l);
    if (l && pthread_mutex_init(&l->mu, NULL) != 0) {
        free(l);
        l = NULL;
    }
    return l;
}

void hc__auth_limiter_free(struct hc__auth_limiter *l)
{
    if (!l)
        return;
    pthread_mutex_destroy(&l->mu);
    free(l);
}

/* The client's address bytes (4 or 16); 0 when unknown. */
static size_t client_addr(struct MHD_Connection *conn, unsigned char *out)
{
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CLIENT_ADDRESS);
    if (!ci || !ci->client_addr)
        return 0;
    const struct sockaddr *sa = ci->client_addr;
    if (sa->sa_family == AF_INET) {
        memcpy(out, &((const struct sockaddr_in *)(const void *)sa)->sin_addr,
               4);
        return 4;
    }
    if (sa->sa_family == AF_INET6) {
        memcpy(out,
               &((const struct sockaddr_in6 *)(const void *)sa)->sin6_addr, 16);
        return 16;
    }
    return 0;
}

/* The slot of addr, refilled to now; under l->mu. */
static auth_slot *slot_of(struct hc__auth_limiter *l, const unsigned char *a,
                          size_t n, double now)
{
    uint32_t h = 2166136261u;   /* FNV-1a */
    for (size_t i = 0; i < n; i++)
        h = (h ^ a[i]) * 16777619u;
    auth_slot *oldest = NULL;
    for (int k = 0; k < AUTH_PROBE; k++) {
        auth_slot *s = &l->slots[(h + (uint32_t)k) % AUTH_SLOTS];
        if (s->len == n && memcmp(s->addr, a, n) == 0) {
            s->tokens += (now - s->updated) * HC_AUTH_PER_MINUTE / 60.0;
            if (s->tokens > HC_AUTH_BURST)
                s->tokens = HC_AUTH_BURST;
            s->updated = now;
            return s;
        }
        /* A free slot, else the least recently used one. */
        if (!oldest || (oldest->len != 0 &&
                        (s->len == 0 || s->updated < oldest->updated)))
            oldest = s;
    }
    memcpy(oldest->addr, a, n);
    oldest->len = (unsigned char)n;
    oldest->tokens = HC_AUTH_BURST;
    oldest->updated = now;
    return oldest;
}

/* Seconds until the address may try again, 0 when it may now. */
static unsigned auth_wait(struct hc__auth_limiter *l,
                          struct MHD_Connection *conn)
{
    unsigned char a[16];
    size_t n = client_addr(conn, a);
    if (!l || !n)
        return 0;
    pthread_mutex_lock(&l->mu);
    auth_slot *s = slot_of(l, a, n, hc__now_monotonic());
    double need = 1.0 - s->tokens;
    pthread_mutex_unlock(&l->mu);
    if (need <= 0)
        return 0;
    unsigned w = (unsigned)(need * 60.0 / HC_AUTH_PER_MINUTE) + 1;
    return w;
}

static void auth_failed(struct hc__auth_limiter *l,
                        struct MHD_Connection *conn)
{
    unsigned char a[16];
    size_t n = client_addr(conn, a);
    if (!l || !n)
        return;
    pthread_mutex_lock(&l->mu);
    auth_slot *s = slot_of(l, a, n, hc__now_monotonic());
    s->tokens -= 1.0;
    pthread_mutex_unlock(&l->mu);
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
    /* Guessing is limited per address: past the burst, the token is not
     * even looked at, so a blocked guesser learns nothing. */
    unsigned wait = auth_wait(rq->srv->auth_limit, rq->conn);
    if (wait) {
        struct MHD_Response *resp = hc__error_response(
            "too_many_requests", NULL,
            "too many failed authentications from this address; try again "
            "later (see Retry-After)");
        if (!resp) {
            *ret = MHD_NO;
            return false;
        }
        char ra[16];
        snprintf(ra, sizeof ra, "%u", wait);
        MHD_add_response_header(resp, MHD_HTTP_HEADER_RETRY_AFTER, ra);
        *ret = hc__reply(rq, 429, resp);
        return false;
    }
    char token[HC_TOKEN_TEXT_MAX];
    const char *h = MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND,
                                                MHD_HTTP_HEADER_AUTHORIZATION);
    if (!hc__bearer_token(h, token, sizeof token)) {
        /* No token at all is a client that has not signed in yet (the web
         * UI's first load), not a guess: not counted. */
        if (h)
            auth_failed(rq->srv->auth_limit, rq->conn);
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
        auth_failed(rq->srv->auth_limit, rq->conn);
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
