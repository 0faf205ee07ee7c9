/* hertzchain — the client's libcurl wrapper (internal to client/).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * One handle per process (keep-alive between requests).  Every call maps
 * the outcome to an exit code: 0 on a 2xx reply, otherwise the code of
 * hc__http_exit_for_status() or HC__EXIT_SERVER for transport errors, with
 * the server's {"error":{code,message,field}} copied into the failure.
 */
#ifndef HC_CLIENT_HTTP_H
#define HC_CLIENT_HTTP_H

#include <stdio.h>

#include <jansson.h>

#include "client.h"

/* A JSON reply body larger than this is refused: every growable buffer has
 * a hard maximum.  Bulk data (series) is streamed instead. */
#define HC__HTTP_MAX_JSON (256u * 1024u * 1024u)

/* Create a handle for base_url (no trailing '/') with an optional bearer
 * token (copied).  Returns NULL on allocation failure.  Free with
 * hc__http_free. */
hc__http *hc__http_new(const char *base_url, const char *token);

/* Trust the CA certificates of the PEM file path (for a server with a
 * self-signed certificate) instead of the system's; copied.  False on
 * allocation failure. */
bool hc__http_set_cacert(hc__http *h, const char *path);

/* Free a handle; accepts NULL. */
void hc__http_free(hc__http *h);

/* Map an HTTP error status to an exit code: 401/403 → 4; 400, 404, 413,
 * 415 (the request's content is at fault) → 2; anything else → 3. */
int hc__http_exit_for_status(long status);

/* GET path (which starts with '/', query included) and parse the JSON
 * reply into *out (a new reference the caller decrefs).  Returns 0 or an
 * exit code with fail filled. */
int hc__http_get_json(hc__http *h, const char *path, json_t **out,
                      hc__failure *fail);

/* POST body (len bytes of JSON, or NULL for an empty body) to path and
 * parse the JSON reply into *out.  Same return convention. */
int hc__http_post_json(hc__http *h, const char *path, const char *body,
                       size_t len, json_t **out, hc__failure *fail);

/* DELETE path and parse the JSON reply into *out.  Same convention. */
int hc__http_delete_json(hc__http *h, const char *path, json_t **out,
                         hc__failure *fail);

/* What a reply of status with len bytes of body (data, not necessarily
 * NUL-terminated) means: a 2xx body parsed as JSON into *out (a new
 * reference), returning 0; otherwise fail filled from the API's error
 * document (or the status and the first bytes when the body is not one)
 * and its exit code returned.  base, method and path only name the request
 * in messages.  The seam the fuzz target tests/fuzz/fuzz_client_reply.c
 * drives with arbitrary bytes. */
int hc__http_reply_parse(const char *base, const char *method,
                         const char *path, long status, const char *data,
                         size_t len, json_t **out, hc__failure *fail);

/* GET path and stream a 2xx reply body into f as it arrives (nothing of
 * the body is held in memory).  accept is the Accept header or NULL.
 * An error reply is read into memory (capped) and reported instead; f is
 * then left untouched.  Returns 0 or an exit code with fail filled. */
int hc__http_get_to_file(hc__http *h, const char *path, const char *accept,
                         FILE *f, hc__failure *fail);

/* Percent-encode s for use in a path segment or query value.  Returns a
 * malloc'ed string the caller frees, or NULL on allocation failure. */
char *hc__http_escape(hc__http *h, const char *s);

#endif
