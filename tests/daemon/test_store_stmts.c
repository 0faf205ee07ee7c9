/* The store's statement idiom (statements.h, store_internal.h): every
 * listed statement prepares against the real schema, every parameter is
 * named, and a typo in a name, a parameter left unbound or a bind SQLite
 * refuses fails loudly — an internal error naming the statement and the
 * parameter — and leaves the database as it was.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <string.h>

#include "store/store_internal.h"
#include "test_store_common.h"

static const char *const k_names[HC__STMT_COUNT] = {
#define NAME(name, sql) #name,
    HC__STORE_STATEMENTS(NAME)
#undef NAME
};

/* Every statement of the list prepares on a migrated database, and its
 * parameters are all named (:name), never positional (? or ?7), so that
 * no number can mean two things. */
static void every_listed_statement_prepares_with_named_parameters(void **st)
{
    tsc_fixture *f = *st;
    hc_error err;
    for (int id = 0; id < HC__STMT_COUNT; id++) {
        hc__query q;
        if (hc__q_open(&q, f->db, (hc__stmt_id)id, &err) != HC_OK)
            fail_msg("%s does not prepare: %s", k_names[id], err.message);
        int n = sqlite3_bind_parameter_count(q.st);
        for (int i = 1; i <= n; i++) {
            const char *p = sqlite3_bind_parameter_name(q.st, i);
            if (!p || p[0] != ':')
                fail_msg("%s: parameter %d is not named (%s)", k_names[id],
                         i, p ? p : "?");
        }
    }
    /* Opened twice, a statement is the same prepared one, reset. */
    hc__query a, b;
    assert_int_equal(hc__q_open(&a, f->db, HC__STMT_JOB_GET, &err), HC_OK);
    assert_int_equal(hc__q_open(&b, f->db, HC__STMT_JOB_GET, &err), HC_OK);
    assert_ptr_equal(a.st, b.st);
}

static void a_misspelt_parameter_fails_naming_statement_and_name(void **st)
{
    tsc_fixture *f = *st;
    hc_error err;
    hc__query q;
    assert_int_equal(hc__q_open(&q, f->db, HC__STMT_USER_BY_ID, &err), HC_OK);
    hc__q_i64(&q, ":idd", 1);
    hc__q_i64(&q, ":id", 1);        /* sticky: the first failure stays */
    assert_int_equal(hc__q_ready(&q), HC_EINTERNAL);
    assert_int_equal(err.code, HC_EINTERNAL);
    assert_non_null(strstr(err.message, "USER_BY_ID"));
    assert_non_null(strstr(err.message, ":idd"));
}

static void an_unbound_parameter_fails_naming_it(void **st)
{
    tsc_fixture *f = *st;
    hc_error err;
    hc__query q;
    assert_int_equal(hc__q_open(&q, f->db, HC__STMT_CURVE_GET, &err), HC_OK);
    hc__q_i64(&q, ":job_id", 1);
    assert_int_equal(hc__q_ready(&q), HC_EINTERNAL);
    assert_non_null(strstr(err.message, "CURVE_GET"));
    assert_non_null(strstr(err.message, ":name"));
}

/* A write that fails in its binds leaves the database as it was: the
 * insert never steps and the transaction is rolled back. */
static void a_failed_bind_writes_nothing(void **st)
{
    tsc_fixture *f = *st;
    hc_error err;
    int64_t before = tsc_sql_int(f->d.db, "SELECT count(*) FROM users");
    hc__query q;
    assert_int_equal(hc__q_begin(&q, f->db, HC__STMT_USER_INSERT, &err),
                     HC_OK);
    hc__q_text(&q, ":name", "carol", "/name");
    hc__q_i64(&q, ":admin", 0);
    hc__q_i64(&q, ":now", 0);       /* the statement's name is :now_us */
    assert_int_equal(hc__q_exec(&q, "insert user"), HC_EINTERNAL);
    assert_non_null(strstr(err.message, ":now"));
    hc__rollback(f->db);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM users"),
                     before);
    /* and the connection is usable afterwards */
    hc_user u;
    assert_int_equal(hc_store_user_get(f->db, "alice", &u, &err), HC_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(
            every_listed_statement_prepares_with_named_parameters,
            tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(
            a_misspelt_parameter_fails_naming_statement_and_name,
            tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(an_unbound_parameter_fails_naming_it,
                                        tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(a_failed_bind_writes_nothing,
                                        tsc_setup_users, tsc_teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
