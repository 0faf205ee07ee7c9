/* Unit tests of the one status table (server/common/status.h): stored
 * values do not move, every code of every layer has its own name and a
 * reply, and the replies are the ones schema/api-v1.md documents.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "common/status.h"

/* The API document, read once by main (argv[1]). */
static char *api_doc;

/* Stored in jobs.error_code and sweep_runs.error_code: a value that moved
 * would rename every stored failure.  These are the values the store and
 * the pool have always written. */
static void stored_values_are_stable(void **state)
{
    (void)state;
    static const struct {
        int code;
        const char *name;
    } pinned[] = {
        {0, "HC_OK"},
        {1, "HC_EINVAL"},
        {3, "HC_EUNSTABLE"},
        {10, "HC_EINTERNAL"},
        {100, "HC_STORE_ENOTFOUND"},
        {101, "HC_STORE_ECONFLICT"},
        {102, "HC_STORE_EUNAUTHORIZED"},
        {103, "HC_STORE_ELOCKED"},
        {104, "HC_STORE_EBUSY"},
        {105, "HC_STORE_ESCHEMA"},
        {200, "HC_JOBS_ETOO_MANY"},
        {201, "HC_JOBS_ETOO_LARGE"},
        {202, "HC_JOBS_ESTOPPING"},
        {203, "HC_JOBS_ESTORAGE"},
        {204, "HC_JOBS_EQUOTA"},
        {205, "HC_JOBS_EDISK"},
    };
    for (size_t i = 0; i < sizeof pinned / sizeof pinned[0]; i++)
        assert_string_equal(hc_server_status_name(pinned[i].code),
                            pinned[i].name);
    assert_int_equal(HC_STORE_ESCHEMA, 105);
    assert_int_equal(HC_JOBS_ESTOPPING, 202);
}

/* Engine codes keep the engine's own name and message, so a log line reads
 * the same from either lookup. */
static void engine_rows_agree_with_the_engine(void **state)
{
    (void)state;
#define CHECK_ENGINE(name, value, msg)                                        \
    assert_string_equal(hc_server_status_name(value), #name);                 \
    assert_string_equal(hc_server_status_message(value), msg);
    HC_ERROR_TABLE(CHECK_ENGINE)
#undef CHECK_ENGINE
}

/* Unknown codes are named as such and answer 500, never a 4xx that would
 * blame the client. */
static void unknown_codes_are_internal(void **state)
{
    (void)state;
    static const int unknown[] = {-1, 11, 99, 106, 199, 206, 399, 100000};
    for (size_t i = 0; i < sizeof unknown / sizeof unknown[0]; i++) {
        const hc_status_row *r = hc_status_row_of(unknown[i]);
        assert_string_equal(r->name, "HC_EUNKNOWN");
        assert_int_equal(r->http, 500);
        assert_int_equal(r->reply, HC_STATUS_REPLY_INTERNAL);
    }
}

/* Whether api-v1.md's "Codes:" list pairs `api` with status http. */
static int documented(const char *api, unsigned http)
{
    char want[96];
    snprintf(want, sizeof want, "`%s` %u", api, http);
    return strstr(api_doc, want) != NULL;
}

/* Every row replies with a pair (API code, HTTP status) that the API
 * document lists, 5xx rows never show the caller's detail unless the row
 * says what is sent, and 4xx rows never hide it as "internal". */
static void every_reply_is_a_documented_one(void **state)
{
    (void)state;
    assert_non_null(api_doc);
#define CHECK_ROW(code)                                                       \
    do {                                                                      \
        const hc_status_row *r = hc_status_row_of(code);                      \
        assert_string_not_equal(r->name, "HC_EUNKNOWN");                      \
        assert_non_null(r->message);                                          \
        assert_true(r->message[0] != '\0');                                   \
        if (!documented(r->api, r->http))                                     \
            fail_msg("%s: `%s` %u is not in api-v1.md's code list", r->name,  \
                     r->api, r->http);                                        \
        if (r->http == 500)                                                   \
            assert_int_equal(r->reply, HC_STATUS_REPLY_INTERNAL);             \
        else                                                                  \
            assert_int_not_equal(r->reply, HC_STATUS_REPLY_INTERNAL);         \
    } while (0);
#define ROW_E(name, http, api, reply) CHECK_ROW(name)
#define ROW_X(name, value, msg, http, api, reply) CHECK_ROW(value)
    HC_STATUS_TABLE(ROW_E, ROW_X)
#undef ROW_E
#undef ROW_X
#undef CHECK_ROW
}

/* The HTTP layer's replies by status alone: every documented status has
 * one row, whose code is the generic one of api-v1.md. */
static void each_http_status_names_its_code(void **state)
{
    (void)state;
    static const struct {
        unsigned http;
        const char *api;
    } want[] = {{400, "bad_request"},     {401, "unauthorized"},
                {403, "forbidden"},       {404, "not_found"},
                {405, "method_not_allowed"}, {406, "not_acceptable"},
                {409, "conflict"},        {413, "too_large"},
                {415, "unsupported_media_type"}, {429, "too_many_jobs"},
                {500, "internal"},        {503, "unavailable"}};
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        const hc_status_row *r = hc_status_row_for_http(want[i].http);
        assert_non_null(r);
        assert_int_equal(r->http, want[i].http);
        assert_string_equal(r->api, want[i].api);
        assert_true(r->code >= 300 && r->code < 400);
    }
    assert_null(hc_status_row_for_http(418));
    assert_null(hc_status_row_for_http(200));
}

/* The pool's refusals are client errors with their limits in the message,
 * and name themselves in the log when they are not. */
static void jobs_codes_reply_their_limits(void **state)
{
    (void)state;
    assert_int_equal(hc_status_row_of(HC_JOBS_ETOO_MANY)->http, 429);
    assert_int_equal(hc_status_row_of(HC_JOBS_ETOO_LARGE)->http, 413);
    assert_int_equal(hc_status_row_of(HC_JOBS_ESTOPPING)->http, 503);
    /* Storage refusals are the client's to fix: 4xx naming the field. */
    assert_int_equal(hc_status_row_of(HC_JOBS_ESTORAGE)->http, 413);
    assert_int_equal(hc_status_row_of(HC_JOBS_EQUOTA)->http, 413);
    assert_int_equal(hc_status_row_of(HC_JOBS_EDISK)->http, 413);
    assert_int_equal(hc_status_row_of(HC_JOBS_EQUOTA)->reply,
                     HC_STATUS_REPLY_FIELD);
    assert_int_equal(hc_status_row_of(HC_JOBS_ETOO_MANY)->reply,
                     HC_STATUS_REPLY_MESSAGE);
    assert_int_equal(hc_status_row_of(HC_STORE_EUNAUTHORIZED)->reply,
                     HC_STATUS_REPLY_FIXED);
    assert_string_equal(hc_server_status_name(HC_JOBS_ESTOPPING),
                        "HC_JOBS_ESTOPPING");
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    if (s)
        s[n] = '\0';
    fclose(f);
    return s;
}

int main(int argc, char **argv)
{
    if (argc < 2 || !(api_doc = slurp(argv[1]))) {
        fprintf(stderr, "usage: test_status_table schema/api-v1.md\n");
        return 1;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(stored_values_are_stable),
        cmocka_unit_test(engine_rows_agree_with_the_engine),
        cmocka_unit_test(unknown_codes_are_internal),
        cmocka_unit_test(every_reply_is_a_documented_one),
        cmocka_unit_test(each_http_status_names_its_code),
        cmocka_unit_test(jobs_codes_reply_their_limits),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    free(api_doc);
    return rc;
}
