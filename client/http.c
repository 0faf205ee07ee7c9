/* hertzchain — the client's libcurl wrapper.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "http.h"

#include <stdlib.h>
#include <string.h>

#include <curl/curl.h>

#include "common/textbuf.h"
#include "hc_config.h"

/* Connecting to a loopback or LAN server should take milliseconds; ten
 * seconds means it is not there. */
#define HC__CONNECT_TIMEOUT_S 10L
/* A JSON request (submit, show, list…) that takes longer than this is a
 * stuck server. */
#define HC__JSON_TIMEOUT_S 120L
/* Streams have no total limit (a full series may be large) but must keep
 * moving: less than 1 byte/s for this long aborts. */
#define HC__STREAM_STALL_S 60L
/* The error body of a failed streaming request is kept up to this size. */
#define HC__MAX_ERROR_BODY (64u * 1024u)

struct hc__http {
    CURL *curl;
    char *base;
    char *auth_header;      /* "Authorization: Bearer …" or NULL */
    char *cacert;           /* CA file to trust (https), or NULL */
    char errbuf[CURL_ERROR_SIZE];
};

/* Where a streamed body goes: the file on 2xx, a capped buffer otherwise. */
typedef struct hc__sink {
    CURL *curl;
    FILE *file;
    hc__textbuf error_body;
    int decided;            /* 0 not yet, 1 file, 2 error buffer */
    bool write_failed;
} hc__sink;

/* libcurl write callback into an hc__textbuf; returning less than asked makes
 * libcurl abort the transfer (CURLE_WRITE_ERROR). */
static size_t write_to_buf(char *p, size_t size, size_t nmemb, void *ud)
{
    hc__textbuf *b = ud;
    size_t n = size * nmemb;
    return hc__textbuf_append(b, p, n) ? n : 0;
}

/* libcurl write callback of a stream: decides on the first chunk, from the
 * status already received, whether the body is data (to the file) or an
 * error document (to memory). */
static size_t write_to_sink(char *p, size_t size, size_t nmemb, void *ud)
{
    hc__sink *s = ud;
    size_t n = size * nmemb;
    if (!s->decided) {
        long status = 0;
        curl_easy_getinfo(s->curl, CURLINFO_RESPONSE_CODE, &status);
        s->decided = (status >= 200 && status < 300) ? 1 : 2;
    }
    if (s->decided == 2)
        return hc__textbuf_append(&s->error_body, p, n) ? n : 0;
    if (n && fwrite(p, 1, n, s->file) != n) {
        s->write_failed = true;
        return 0;
    }
    return n;
}

hc__http *hc__http_new(const char *base_url, const char *token)
{
    hc__http *h = calloc(1, sizeof *h);
    if (!h)
        goto fail;
    if (!(h->curl = curl_easy_init()))
        goto fail_h;
    if (!(h->base = strdup(base_url)))
        goto fail_curl;
    if (token && *token) {
        size_t n = strlen("Authorization: Bearer ") + strlen(token) + 1;
        if (!(h->auth_header = malloc(n)))
            goto fail_base;
        snprintf(h->auth_header, n, "Authorization: Bearer %s", token);
    }
    return h;
fail_base:
    free(h->base);
fail_curl:
    curl_easy_cleanup(h->curl);
fail_h:
    free(h);
fail:
    return NULL;
}

bool hc__http_set_cacert(hc__http *h, const char *path)
{
    free(h->cacert);
    h->cacert = path ? strdup(path) : NULL;
    return !path || h->cacert;
}

void hc__http_free(hc__http *h)
{
    if (!h)
        return;
    free(h->cacert);
    free(h->auth_header);
    free(h->base);
    curl_easy_cleanup(h->curl);
    free(h);
}

int hc__http_exit_for_status(long status)
{
    if (status == 401 || status == 403)
        return HC__EXIT_AUTH;
    if (status == 400 || status == 404 || status == 413 || status == 415)
        return HC__EXIT_USAGE;
    return HC__EXIT_SERVER;
}

char *hc__http_escape(hc__http *h, const char *s)
{
    char *e = curl_easy_escape(h->curl, s, 0);
    if (!e)
        return NULL;
    char *copy = strdup(e);
    curl_free(e);
    return copy;
}

/* Copy at most cap-1 bytes of src into dst, always terminated. */
static void copy_str(char *dst, size_t cap, const char *src)
{
    snprintf(dst, cap, "%s", src ? src : "");
}

/* Fill fail from an error reply: the API's {"error":{code,message,field}}
 * when the body is one, otherwise the status line and the first bytes. */
static int fail_from_reply(const char *base, long status, const char *data,
                           size_t len, const char *method, const char *path,
                           hc__failure *fail)
{
    fail->http_status = status;
    fail->exit_code = hc__http_exit_for_status(status);
    fail->code[0] = fail->field[0] = fail->hint[0] = '\0';
    if (!data)
        len = 0;
    json_t *root = len ? json_loadb(data, len, 0, NULL) : NULL;
    json_t *err = root ? json_object_get(root, "error") : NULL;
    const char *msg = err ? json_string_value(json_object_get(err, "message"))
                          : NULL;
    if (msg) {
        copy_str(fail->message, sizeof fail->message, msg);
        copy_str(fail->code, sizeof fail->code,
                 json_string_value(json_object_get(err, "code")));
        copy_str(fail->field, sizeof fail->field,
                 json_string_value(json_object_get(err, "field")));
    } else {
        /* Not the API's error document (a proxy, an old server): say what
         * came back without dumping an arbitrary body. */
        snprintf(fail->message, sizeof fail->message,
                 "%s %s%s answered HTTP %ld%s%.*s", method, base, path,
                 status, len ? ": " : "", (int)(len < 200 ? len : 200),
                 len ? data : "");
    }
    if (status == 401)
        copy_str(fail->hint, sizeof fail->hint,
                 "pass --token, set HERTZCHAIN_TOKEN, or put the token in "
                 "~/.config/hertzchain/token");
    json_decref(root);
    return fail->exit_code;
}

/* Fill fail for a transport error (no HTTP reply). */
static int fail_from_curl(hc__http *h, CURLcode rc, const char *path,
                          hc__failure *fail)
{
    fail->exit_code = HC__EXIT_SERVER;
    fail->http_status = 0;
    fail->code[0] = fail->field[0] = fail->hint[0] = '\0';
    snprintf(fail->message, sizeof fail->message, "cannot reach %s%s: %s",
             h->base, path, h->errbuf[0] ? h->errbuf : curl_easy_strerror(rc));
    if (rc == CURLE_COULDNT_CONNECT || rc == CURLE_COULDNT_RESOLVE_HOST)
        copy_str(fail->hint, sizeof fail->hint,
                 "is hertzchaind running? (--server URL or HERTZCHAIN_URL "
                 "choose the server)");
    return HC__EXIT_SERVER;
}

/* Set the options every request shares; headers receives the list the
 * caller frees after the transfer. */
static int prepare(hc__http *h, const char *method, const char *path,
                   const char *accept, const char *content_type,
                   struct curl_slist **headers, hc__failure *fail)
{
    size_t n = strlen(h->base) + strlen(path) + 1;
    char *url = malloc(n);
    if (!url)
        return hc__failf_raw(fail, HC__EXIT_SERVER, "out of memory");
    snprintf(url, n, "%s%s", h->base, path);
    curl_easy_reset(h->curl);
    h->errbuf[0] = '\0';
    curl_easy_setopt(h->curl, CURLOPT_URL, url);
    free(url); /* libcurl copies string options */
    curl_easy_setopt(h->curl, CURLOPT_ERRORBUFFER, h->errbuf);
    curl_easy_setopt(h->curl, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(h->curl, CURLOPT_CONNECTTIMEOUT, HC__CONNECT_TIMEOUT_S);
    curl_easy_setopt(h->curl, CURLOPT_USERAGENT, "hertzchain/" HC_VERSION);
    curl_easy_setopt(h->curl, CURLOPT_PROTOCOLS_STR, "http,https");
    curl_easy_setopt(h->curl, CURLOPT_FOLLOWLOCATION, 0L);
    /* https: the peer and its name are always verified; --cacert only
     * says which CA to trust (never "trust anything"). */
    if (h->cacert)
        curl_easy_setopt(h->curl, CURLOPT_CAINFO, h->cacert);
    curl_easy_setopt(h->curl, CURLOPT_ACCEPT_ENCODING, "");
    struct curl_slist *list = NULL, *next;
    if (h->auth_header) {
        if (!(next = curl_slist_append(list, h->auth_header)))
            goto oom;
        list = next;
    }
    char line[128];
    snprintf(line, sizeof line, "Accept: %s", accept ? accept : "application/json");
    if (!(next = curl_slist_append(list, line)))
        goto oom;
    list = next;
    if (content_type) {
        snprintf(line, sizeof line, "Content-Type: %s", content_type);
        if (!(next = curl_slist_append(list, line)))
            goto oom;
        list = next;
    }
    /* No "Expect: 100-continue" round trip for small bodies. */
    if (!(next = curl_slist_append(list, "Expect:")))
        goto oom;
    list = next;
    curl_easy_setopt(h->curl, CURLOPT_HTTPHEADER, list);
    if (strcmp(method, "POST") == 0)
        curl_easy_setopt(h->curl, CURLOPT_POST, 1L);
    else if (strcmp(method, "DELETE") == 0)
        curl_easy_setopt(h->curl, CURLOPT_CUSTOMREQUEST, "DELETE");
    *headers = list;
    return 0;
oom:
    curl_slist_free_all(list);
    return hc__failf_raw(fail, HC__EXIT_SERVER, "out of memory");
}

int hc__http_reply_parse(const char *base, const char *method,
                         const char *path, long status, const char *data,
                         size_t len, json_t **out, hc__failure *fail)
{
    *out = NULL;
    if (status < 200 || status >= 300) {
        return fail_from_reply(base, status, data, len, method, path, fail);
    }
    json_error_t jerr;
    *out = json_loadb(data ? data : "", data ? len : 0, JSON_DECODE_ANY, &jerr);
    if (!*out)
        return hc__failf_raw(fail, HC__EXIT_SERVER,
                             "%s %s: the server's reply is not JSON (%s)",
                             method, path, jerr.text);
    return 0;
}

/* Perform a request whose reply is JSON held in memory. */
static int request_json(hc__http *h, const char *method, const char *path,
                        const char *body, size_t len, json_t **out,
                        hc__failure *fail)
{
    struct curl_slist *headers = NULL;
    hc__textbuf reply = {.max = HC__HTTP_MAX_JSON};
    *out = NULL;
    int rc = prepare(h, method, path, NULL, body ? "application/json" : NULL,
                     &headers, fail);
    if (rc)
        return rc;
    if (strcmp(method, "POST") == 0) {
        curl_easy_setopt(h->curl, CURLOPT_POSTFIELDS, body ? body : "");
        curl_easy_setopt(h->curl, CURLOPT_POSTFIELDSIZE_LARGE,
                         (curl_off_t)(body ? len : 0));
    }
    curl_easy_setopt(h->curl, CURLOPT_TIMEOUT, HC__JSON_TIMEOUT_S);
    curl_easy_setopt(h->curl, CURLOPT_WRITEFUNCTION, write_to_buf);
    curl_easy_setopt(h->curl, CURLOPT_WRITEDATA, &reply);
    CURLcode cc = curl_easy_perform(h->curl);
    long status = 0;
    curl_easy_getinfo(h->curl, CURLINFO_RESPONSE_CODE, &status);
    if (cc != CURLE_OK) {
        if (reply.over_max)
            rc = hc__failf_raw(fail, HC__EXIT_SERVER,
                               "%s %s: reply larger than %u MiB", method, path,
                               HC__HTTP_MAX_JSON >> 20);
        else
            rc = fail_from_curl(h, cc, path, fail);
        goto done;
    }
    rc = hc__http_reply_parse(h->base, method, path, status, reply.data,
                              reply.len, out, fail);
done:
    curl_slist_free_all(headers);
    hc__textbuf_finish(&reply);
    return rc;
}

int hc__http_get_json(hc__http *h, const char *path, json_t **out,
                      hc__failure *fail)
{
    return request_json(h, "GET", path, NULL, 0, out, fail);
}

int hc__http_post_json(hc__http *h, const char *path, const char *body,
                       size_t len, json_t **out, hc__failure *fail)
{
    return request_json(h, "POST", path, body, len, out, fail);
}

int hc__http_delete_json(hc__http *h, const char *path, json_t **out,
                         hc__failure *fail)
{
    return request_json(h, "DELETE", path, NULL, 0, out, fail);
}

int hc__http_get_to_file(hc__http *h, const char *path, const char *accept,
                         FILE *f, hc__failure *fail)
{
    struct curl_slist *headers = NULL;
    hc__sink sink = {.curl = h->curl, .file = f,
                     .error_body = {.max = HC__MAX_ERROR_BODY}};
    int rc = prepare(h, "GET", path, accept, NULL, &headers, fail);
    if (rc)
        return rc;
    curl_easy_setopt(h->curl, CURLOPT_LOW_SPEED_LIMIT, 1L);
    curl_easy_setopt(h->curl, CURLOPT_LOW_SPEED_TIME, HC__STREAM_STALL_S);
    curl_easy_setopt(h->curl, CURLOPT_WRITEFUNCTION, write_to_sink);
    curl_easy_setopt(h->curl, CURLOPT_WRITEDATA, &sink);
    CURLcode cc = curl_easy_perform(h->curl);
    long status = 0;
    curl_easy_getinfo(h->curl, CURLINFO_RESPONSE_CODE, &status);
    if (sink.write_failed) {
        rc = hc__failf_raw(fail, HC__EXIT_SERVER,
                           "GET %s: writing the output failed", path);
        goto done;
    }
    if (status >= 300 || (cc == CURLE_OK && status < 200)) {
        rc = fail_from_reply(h->base, status, sink.error_body.data,
                             sink.error_body.len, "GET", path, fail);
        goto done;
    }
    if (cc != CURLE_OK) {
        rc = fail_from_curl(h, cc, path, fail);
        goto done;
    }
    if (fflush(f) != 0)
        rc = hc__failf_raw(fail, HC__EXIT_SERVER,
                           "GET %s: writing the output failed", path);
done:
    curl_slist_free_all(headers);
    hc__textbuf_finish(&sink.error_body);
    return rc;
}
