/* libFuzzer target: the Authorization header parser hc__bearer_token
 * (server/http/auth.c).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The input is the header's value (up to its first NUL).  Checked beyond
 * the sanitizers, against RFC 6750: when a token is returned, the header
 * is blanks, "Bearer" in any case, at least one blank, the token, blanks;
 * the token is 1..cap-1 characters of the b64token alphabet and exactly
 * the header's text; a header that is not of that form gives no token.
 * Tried with a small and the daemon's buffer size, so the length limit is
 * exercised too.
 */
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "http/http_internal.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static const char k_b64token[] =
    "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-._~+/=";

/* The RFC's grammar, written independently of auth.c: returns whether h
 * holds a token, and where (*t, *n). */
static bool reference(const char *h, const char **t, size_t *n)
{
    h += strspn(h, " \t");
    if (strncasecmp(h, "Bearer", 6) != 0)
        return false;
    h += 6;
    size_t blanks = strspn(h, " \t");
    if (blanks == 0)
        return false;
    h += blanks;
    *t = h;
    *n = strspn(h, k_b64token);
    if (*n == 0)
        return false;
    return h[*n + strspn(h + *n, " \t")] == '\0';
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *h = malloc(size + 1);
    if (!h)
        abort();
    memcpy(h, data, size);
    h[size] = '\0';
    static const size_t caps[] = {16, 256};
    for (size_t k = 0; k < 2; k++) {
        char token[256];
        memset(token, 'Z', sizeof token);
        bool got = hc__bearer_token(h, token, caps[k]);
        const char *t = NULL;
        size_t n = 0;
        bool want = reference(h, &t, &n) && n < caps[k];
        if (got != want)
            abort();
        if (got && (strlen(token) != n || memcmp(token, t, n) != 0))
            abort();
        if (hc__bearer_token(NULL, token, caps[k]))
            abort();
    }
    free(h);
    return 0;
}
