/* libFuzzer target: the v1 job-spec parser (server/json/spec_json.c) on
 * arbitrary bytes.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Besides "no crash, no leak, no undefined behaviour" (ASan + UBSan), it
 * checks what the parser promises: a refusal names a reason; an accepted
 * spec, written back by hc_spec_to_json and parsed again, is accepted and
 * has the same canonical hash (the cache key), so what a user submits and
 * what the store keeps mean the same run.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "json/spec_json.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    hc_spec *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    if (!a || !b)
        abort();
    hc_error err;
    int rc = hc_spec_from_text((const char *)data, size, a, &err);
    if (rc != HC_OK) {
        if (err.message[0] == '\0')
            abort();            /* a refusal must say why */
    } else {
        json_t *j = hc_spec_to_json(a);
        if (!j)
            abort();
        char *text = json_dumps(j, JSON_COMPACT);
        if (!text || hc_spec_from_text(text, strlen(text), b, &err) != HC_OK)
            abort();            /* the stored form must parse again */
        char ha[65], hb[65];
        hc_spec_canonical_hash(a, ha);
        hc_spec_canonical_hash(b, hb);
        if (strlen(ha) != 64 || strcmp(ha, hb) != 0)
            abort();            /* and be the same run */
        free(text);
        json_decref(j);
    }
    free(a);
    free(b);
    return 0;
}
