/* Unit tests of the HTTP routing table, the Bearer header parser and the
 * static files' content types (server/http).  The whole request path is
 * covered end to end by e2e_api.py; these pin the rules themselves:
 * 404 vs 405 told apart, placeholders checked, RFC 6750 tokens only.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>

#include <cmocka.h>

#include "http/http_internal.h"

/* Route a path; return the match and fill the route's label. */
static hc__route_match find(const char *method, const char *path,
                            const char **label, int64_t *id, char *name,
                            char *allow)
{
    const hc__route *r = NULL;
    char n[HC_HTTP_NAME_MAX] = "";
    char a[64] = "";
    int64_t i = -1;
    hc__route_match m = hc__route_find(method, path, &r, &i, n, a, sizeof a);
    if (label)
        *label = m == HC_ROUTE_FOUND ? r->label : NULL;
    if (id)
        *id = i;
    if (name)
        strcpy(name, n);
    if (allow)
        strcpy(allow, a);
    return m;
}

static void known_paths_route_to_their_handler(void **state)
{
    (void)state;
    const char *label;
    int64_t id;
    char name[HC_HTTP_NAME_MAX];
    assert_int_equal(find("GET", "/v1/jobs/17/series", &label, &id, NULL,
                          NULL),
                     HC_ROUTE_FOUND);
    assert_string_equal(label, "job_series");
    assert_int_equal(id, 17);
    assert_int_equal(find("POST", "/v1/jobs", &label, NULL, NULL, NULL),
                     HC_ROUTE_FOUND);
    assert_string_equal(label, "job_submit");
    assert_int_equal(find("POST", "/v1/users/bob.k-2/revoke", &label, NULL,
                          name, NULL),
                     HC_ROUTE_FOUND);
    assert_string_equal(name, "bob.k-2");
    /* HEAD is GET without a body. */
    assert_int_equal(find("HEAD", "/v1/health", &label, NULL, NULL, NULL),
                     HC_ROUTE_FOUND);
    assert_string_equal(label, "health");
}

static void wrong_method_is_405_with_the_allowed_ones(void **state)
{
    (void)state;
    char allow[64];
    assert_int_equal(find("PUT", "/v1/jobs/3", NULL, NULL, NULL, allow),
                     HC_ROUTE_WRONG_METHOD);
    assert_string_equal(allow, "GET, DELETE");
    assert_int_equal(find("PUT", "/v1/jobs", NULL, NULL, NULL, allow),
                     HC_ROUTE_WRONG_METHOD);
    assert_string_equal(allow, "GET, POST");
    assert_int_equal(find("GET", "/v1/jobs/3/cancel", NULL, NULL, NULL,
                          allow),
                     HC_ROUTE_WRONG_METHOD);
    assert_string_equal(allow, "POST");
}

static void malformed_ids_and_unknown_paths_are_404(void **state)
{
    (void)state;
    static const char *const paths[] = {
        "/v1/jobs/0", "/v1/jobs/007", "/v1/jobs/-1", "/v1/jobs/1e3",
        "/v1/jobs/abc", "/v1/jobs/1234567890123456789", "/v1/jobs/",
        "/v1/jobs//series", "/v1/jobs/3/series/", "/v1/nothing", "/v2/jobs",
        "/v1/users/.hidden/revoke", "/v1/users/a b/revoke", "",
        "/v1/jobs/3/curves/a/b"};
    for (size_t i = 0; i < sizeof paths / sizeof paths[0]; i++)
        assert_int_equal(find("GET", paths[i], NULL, NULL, NULL, NULL) ==
                                 HC_ROUTE_FOUND,
                         0);
    /* With any method: no path above exists at all. */
    assert_int_equal(find("POST", "/v1/jobs/abc/cancel", NULL, NULL, NULL,
                          NULL),
                     HC_ROUTE_NOT_FOUND);
}

/* Every row of the table routes back to itself and declares consistently
 * what dispatch enforces (hc__route_run): a JSON body only where a body
 * rule unpacks or parses it, field lists where the rule needs them, query
 * parameter names that are non-empty and distinct.  e2e_routes.py checks
 * the same rows through the real daemon. */
static void every_row_declares_its_query_and_body(void **state)
{
    (void)state;
    size_t n;
    const hc__route *routes = hc__routes(&n);
    for (size_t i = 0; i < n; i++) {
        const hc__route *r = &routes[i];
        char path[128] = "";
        for (const char *p = r->pattern; *p;) {
            if (strncmp(p, "{id}", 4) == 0) {
                strcat(path, "7");
                p += 4;
            } else if (strncmp(p, "{name}", 6) == 0) {
                strcat(path, "bob");
                p += 6;
            } else {
                strncat(path, p++, 1);
            }
        }
        const char *label = NULL;
        assert_int_equal(find(r->method, path, &label, NULL, NULL, NULL),
                         HC_ROUTE_FOUND);
        assert_string_equal(label, r->label);
        assert_int_equal(r->json_body, r->body != HC_BODY_NONE);
        if (r->body == HC_BODY_FIELDS || r->body == HC_BODY_SWEEP)
            assert_non_null(r->body_fields);
        else
            assert_null(r->body_fields);
        for (size_t a = 0; r->query && r->query[a]; a++) {
            assert_true(r->query[a][0] != '\0');
            for (size_t b = 0; b < a; b++)
                assert_string_not_equal(r->query[a], r->query[b]);
        }
    }
}

static void bearer_tokens_follow_rfc6750(void **state)
{
    (void)state;
    char t[128];
    assert_true(hc__bearer_token("Bearer abc123", t, sizeof t));
    assert_string_equal(t, "abc123");
    assert_true(hc__bearer_token("bearer  a-b._~+/=  ", t, sizeof t));
    assert_string_equal(t, "a-b._~+/=");
    static const char *const bad[] = {NULL, "", "Bearer", "Bearer ",
                                      "Basic YWxhZGRpbjpvcGVu", "Bearerabc",
                                      "Bearer a b", "Bearer a\"b",
                                      "Bearer a;b"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        assert_false(hc__bearer_token(bad[i], t, sizeof t));
    /* Too long for the buffer: refused, never truncated into another
     * token. */
    char longtok[200] = "Bearer ";
    memset(longtok + 7, 'a', 150);
    longtok[157] = '\0';
    assert_false(hc__bearer_token(longtok, t, sizeof t));
}

static void static_files_get_their_content_types(void **state)
{
    (void)state;
    assert_string_equal(hc__content_type_for("/index.html"),
                        "text/html; charset=utf-8");
    assert_string_equal(hc__content_type_for("/js/app.mjs"),
                        "text/javascript; charset=utf-8");
    assert_string_equal(hc__content_type_for("/a.CSS"),
                        "text/css; charset=utf-8");
    assert_string_equal(hc__content_type_for("/i.svg"), "image/svg+xml");
    assert_string_equal(hc__content_type_for("/v.d/noext"),
                        "application/octet-stream");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(known_paths_route_to_their_handler),
        cmocka_unit_test(wrong_method_is_405_with_the_allowed_ones),
        cmocka_unit_test(malformed_ids_and_unknown_paths_are_404),
        cmocka_unit_test(every_row_declares_its_query_and_body),
        cmocka_unit_test(bearer_tokens_follow_rfc6750),
        cmocka_unit_test(static_files_get_their_content_types),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
