/* Prints the daemon's routing table (server/http/router.c) as one JSON
 * array, for e2e_routes.py: the test then covers every row the daemon has,
 * not a copy of the list that could fall behind it.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <stdio.h>

#include "http/http_internal.h"

/* Print a NULL-terminated list of names (plain identifiers) as a JSON
 * array. */
static void print_list(const char *const *names)
{
    printf("[");
    for (size_t i = 0; names && names[i]; i++)
        printf("%s\"%s\"", i ? ", " : "", names[i]);
    printf("]");
}

int main(void)
{
    size_t n;
    const hc__route *r = hc__routes(&n);
    printf("[\n");
    for (size_t i = 0; i < n; i++) {
        printf("  {\"method\": \"%s\", \"pattern\": \"%s\", \"label\": \"%s\", "
               "\"auth\": %s, \"json_body\": %s, \"query\": ",
               r[i].method, r[i].pattern, r[i].label,
               r[i].auth ? "true" : "false", r[i].json_body ? "true" : "false");
        print_list(r[i].query);
        printf(", \"body_fields\": ");
        print_list(r[i].body_fields);
        printf("}%s\n", i + 1 < n ? "," : "");
    }
    printf("]\n");
    return 0;
}
