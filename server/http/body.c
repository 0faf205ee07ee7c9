/* hertzchain — JSON request bodies: content type and strict parsing.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The size cap is enforced earlier, while the body is accumulated
 * (http_server.c), so nothing here ever sees more than 1 MiB.
 */
#include <string.h>
#include <strings.h>

#include "http/http_internal.h"

bool hc__content_type_is_json(struct MHD_Connection *conn)
{
    const char *ct = MHD_lookup_connection_value(conn, MHD_HEADER_KIND,
                                                 MHD_HTTP_HEADER_CONTENT_TYPE);
    if (!ct)
        return false;
    while (*ct == ' ' || *ct == '\t')
        ct++;
    static const char json[] = "application/json";
    size_t n = sizeof json - 1;
    if (strncasecmp(ct, json, n) != 0)
        return false;
    /* Nothing but optional whitespace and parameters may follow. */
    const char *rest = ct + n;
    while (*rest == ' ' || *rest == '\t')
        rest++;
    return *rest == '\0' || *rest == ';';
}

json_t *hc__body_object(hc__request *rq, enum MHD_Result *ret)
{
    json_error_t jerr;
    const char *text = rq->body.data ? rq->body.data : "";
    json_t *doc = json_loadb(text, rq->body.len, JSON_REJECT_DUPLICATES,
                             &jerr);
    if (!doc) {
        *ret = hc__reply_error(rq, 400, "bad_request", NULL,
                               "the body is not valid JSON: %s (line %d, "
                               "column %d)",
                               jerr.text, jerr.line, jerr.column);
        return NULL;
    }
    if (!json_is_object(doc)) {
        json_decref(doc);
        *ret = hc__reply_error(rq, 400, "bad_request", "",
                               "the body must be a JSON object");
        return NULL;
    }
    return doc;
}
