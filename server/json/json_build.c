/* hertzchain — building JSON output without losing members (see
 * json_build.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "json/json_build.h"

#include <math.h>

/* See the header.  jansson releases v itself when it refuses an insert;
 * only a NULL container (the call is skipped) leaves v to release here. */
void hc__json_set(int *ok, json_t *obj, const char *key, json_t *v)
{
    if (!obj || !v || json_object_set_new(obj, key, v) != 0) {
        *ok = 0;
        if (!obj)
            json_decref(v);
    }
}

/* See the header. */
void hc__json_append(int *ok, json_t *arr, json_t *v)
{
    if (!arr || !v || json_array_append_new(arr, v) != 0) {
        *ok = 0;
        if (!arr)
            json_decref(v);
    }
}

/* See the header. */
json_t *hc__json_built(json_t *o, int ok)
{
    if (ok && o)
        return o;
    json_decref(o);
    return NULL;
}

/* See the header. */
json_t *hc__json_real_or_null(double x)
{
    return isfinite(x) ? json_real(x) : json_null();
}
