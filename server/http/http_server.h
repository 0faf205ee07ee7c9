/* hertzchain — the HTTP front of the daemon (libmicrohttpd).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * One libmicrohttpd daemon with a small pool of epoll threads; event
 * streams suspend their connection while they have nothing to send (a pump
 * thread resumes them), and each request borrows its own SQLite connection
 * from a small pool owned by the server.  schema/api-v1.md is the contract.
 */
#ifndef HC_HTTP_SERVER_H
#define HC_HTTP_SERVER_H

#include <stdbool.h>
#include <stdint.h>

#include "hertzchain/error.h"

#ifdef __cplusplus
extern "C" {
#endif

struct hc_pool;   /* jobs/jobs.h; limits and worker count live there */

typedef struct hc_http_config {
    const char *listen;          /* "127.0.0.1:8080", "[::1]:0"; port 0 picks
                                    an ephemeral port */
    const char *db_path;         /* the database every request connects to */
    const char *web_dir;         /* static files served at / (may be NULL) */
    struct hc_pool *pool;        /* the worker pool (borrowed) */
    unsigned max_connections;    /* open connections at once; 0: default
                                    HC_HTTP_MAX_CONNECTIONS */
    unsigned max_per_address;    /* of them from one client address; 0:
                                    HC_HTTP_MAX_PER_ADDRESS */
    double header_timeout_s;     /* headers complete within this of accept
                                    (or of the previous reply); 0: default */
    double body_timeout_s;       /* body complete within this of the
                                    headers; 0: default */
    const char *tls_cert_pem;    /* PEM text of the certificate (chain) and */
    const char *tls_key_pem;     /* its key: both, to serve HTTPS; NULL:
                                    plain HTTP */
    bool metrics_public;         /* /metrics without an admin token */
} hc_http_config;

/* Defaults of the connection limits (README, "Limits"). */
#define HC_HTTP_MAX_CONNECTIONS 2048u
#define HC_HTTP_MAX_PER_ADDRESS 128u
#define HC_HTTP_HEADER_TIMEOUT_S 10.0
#define HC_HTTP_BODY_TIMEOUT_S 60.0

typedef struct hc_http_server hc_http_server;

/* Bind the listening socket and start serving.  Returns NULL with err filled
 * (naming the address) when the address is invalid or taken, or on failure
 * to start.  cfg's strings are copied; cfg->pool must outlive the server. */
hc_http_server *hc_http_server_new(const hc_http_config *cfg, hc_error *err);

/* The port actually bound (useful after asking for port 0). */
unsigned hc_http_server_port(const hc_http_server *srv);

/* The URL of the server ("http://127.0.0.1:8080"); valid until free. */
const char *hc_http_server_url(const hc_http_server *srv);

/* Stop accepting, end open event streams, wait for the connection
 * threads and the event pump; then free.  Accepts NULL. */
void hc_http_server_free(hc_http_server *srv);

#ifdef __cplusplus
}
#endif
#endif
