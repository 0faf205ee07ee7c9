/* Users and tokens: 256-bit tokens stored only as SHA-256, authentication,
 * revocation, bootstrap, and bad input that leaves the database unchanged. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/sha256.h"
#include "store/store.h"
#include "test_store_common.h"

typedef tsc_fixture fixture;

static int is_hex64(const char *s)
{
    if (strlen(s) != 64)
        return 0;
    for (int i = 0; i < 64; i++)
        if (!((s[i] >= '0' && s[i] <= '9') || (s[i] >= 'a' && s[i] <= 'f')))
            return 0;
    return 1;
}

static void test_token_stored_as_hash_only(void **state)
{
    fixture *f = *state;
    hc_error err;
    char token[HC_TOKEN_HEX_LEN + 1];
    hc_user u;
    assert_int_equal(hc_store_user_add(f->db, "alice", false, token, &u, &err), HC_OK);
    assert_true(is_hex64(token));
    assert_string_equal(u.name, "alice");
    assert_false(u.admin);
    assert_true(u.id > 0);

    char *hash = tsc_sql_text(f->d.db, "SELECT hash FROM tokens");
    char want[HC_SHA256_HEX_SIZE];
    hc_sha256_hex_of(token, strlen(token), want);
    assert_string_equal(hash, want);
    assert_string_not_equal(hash, token);
    free(hash);
    /* The token text is nowhere in the database files. */
    char wal[320];
    snprintf(wal, sizeof wal, "%s-wal", f->d.db);
    assert_false(tsc_file_contains(f->d.db, token));
    assert_false(tsc_file_contains(wal, token));

    /* Two tokens are never the same (32 random bytes each). */
    char token2[HC_TOKEN_HEX_LEN + 1];
    assert_int_equal(hc_store_token_new(f->db, "alice", token2, &err), HC_OK);
    assert_string_not_equal(token, token2);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM tokens"), 2);
}

static void test_authenticate_and_revoke(void **state)
{
    fixture *f = *state;
    hc_error err;
    char ta[HC_TOKEN_HEX_LEN + 1], tb[HC_TOKEN_HEX_LEN + 1];
    assert_int_equal(hc_store_user_add(f->db, "alice", false, ta, NULL, &err), HC_OK);
    assert_int_equal(hc_store_user_add(f->db, "root", true, tb, NULL, &err), HC_OK);
    hc_user u;
    assert_int_equal(hc_store_authenticate(f->db, ta, &u, &err), HC_OK);
    assert_string_equal(u.name, "alice");
    assert_false(u.admin);
    assert_int_equal(hc_store_authenticate(f->db, tb, &u, &err), HC_OK);
    assert_string_equal(u.name, "root");
    assert_true(u.admin);

    /* Wrong, malformed, empty or NULL: one answer, nothing revealed. */
    char wrong[HC_TOKEN_HEX_LEN + 1];
    strcpy(wrong, ta);
    wrong[10] = wrong[10] == 'a' ? 'b' : 'a';
    const char *bad[] = {wrong, "", "abc", "ZZZZ", NULL};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(hc_store_authenticate(f->db, bad[i], &u, &err),
                         HC_STORE_EUNAUTHORIZED);
        assert_string_equal(err.message, "invalid token");
    }
    char upper[HC_TOKEN_HEX_LEN + 1];
    for (int i = 0; i <= HC_TOKEN_HEX_LEN; i++)
        upper[i] = (ta[i] >= 'a' && ta[i] <= 'f') ? (char)(ta[i] - 32) : ta[i];
    if (strcmp(upper, ta) != 0)
        assert_int_equal(hc_store_authenticate(f->db, upper, &u, &err),
                         HC_STORE_EUNAUTHORIZED);

    /* Revoke: every token stops working at once; a new one is refused. */
    char ta2[HC_TOKEN_HEX_LEN + 1];
    assert_int_equal(hc_store_token_new(f->db, "alice", ta2, &err), HC_OK);
    assert_int_equal(hc_store_user_revoke(f->db, "alice", &u, NULL, &err), HC_OK);
    assert_true(u.revoked);
    assert_int_equal(hc_store_authenticate(f->db, ta, &u, &err), HC_STORE_EUNAUTHORIZED);
    assert_int_equal(hc_store_authenticate(f->db, ta2, &u, &err), HC_STORE_EUNAUTHORIZED);
    assert_int_equal(hc_store_token_new(f->db, "alice", ta2, &err), HC_STORE_ECONFLICT);
    assert_int_equal(tsc_sql_int(f->d.db,
                                 "SELECT count(*) FROM tokens t JOIN users u"
                                 " ON u.id = t.user_id WHERE u.name = 'alice'"), 0);
    /* The other user is untouched. */
    assert_int_equal(hc_store_authenticate(f->db, tb, &u, &err), HC_OK);
    assert_int_equal(hc_store_user_revoke(f->db, "nobody", &u, NULL, &err),
                     HC_STORE_ENOTFOUND);

    hc_user *list;
    size_t n;
    assert_int_equal(hc_store_user_list(f->db, &list, &n, &err), HC_OK);
    assert_int_equal(n, 2);
    assert_string_equal(list[0].name, "alice");
    assert_true(list[0].revoked);
    assert_string_equal(list[1].name, "root");
    assert_false(list[1].revoked);
    free(list);
}

static void test_bad_input_leaves_db_unchanged(void **state)
{
    fixture *f = *state;
    hc_error err;
    char t[HC_TOKEN_HEX_LEN + 1];
    assert_int_equal(hc_store_user_add(f->db, "bob", false, t, NULL, &err), HC_OK);
    const char *bad_names[] = {"", "with space", "-dash", ".dot", "semi;colon",
                               "quote'", "ünï",
                               "a123456789012345678901234567890123456789012345678901234567890123"};
    for (size_t i = 0; i < sizeof bad_names / sizeof bad_names[0]; i++) {
        assert_int_equal(hc_store_user_add(f->db, bad_names[i], false, t, NULL, &err),
                         HC_EINVAL);
        assert_string_equal(err.field, "/name");
    }
    assert_int_equal(hc_store_user_add(f->db, NULL, false, t, NULL, &err), HC_EINVAL);
    /* Duplicate name: 409-style conflict, and no second token. */
    assert_int_equal(hc_store_user_add(f->db, "bob", true, t, NULL, &err),
                     HC_STORE_ECONFLICT);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM users"), 1);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM tokens"), 1);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT admin FROM users WHERE name='bob'"), 0);
    assert_int_equal(hc_store_token_new(f->db, "nobody", t, &err), HC_STORE_ENOTFOUND);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM tokens"), 1);
    hc_user u;
    assert_int_equal(hc_store_user_get(f->db, "nobody", &u, &err), HC_STORE_ENOTFOUND);
    assert_int_equal(hc_store_user_get(f->db, "bob", &u, &err), HC_OK);
    assert_int_equal(hc_store_user_get_by_id(f->db, u.id + 100, &u, &err),
                     HC_STORE_ENOTFOUND);
}

static void test_bootstrap_once(void **state)
{
    fixture *f = *state;
    hc_error err;
    bool created = false;
    char t[HC_TOKEN_HEX_LEN + 1];
    hc_user u;
    assert_int_equal(hc_store_bootstrap(f->db, "admin", &created, t, &u, &err), HC_OK);
    assert_true(created);
    assert_true(u.admin);
    hc_user who;
    assert_int_equal(hc_store_authenticate(f->db, t, &who, &err), HC_OK);
    assert_string_equal(who.name, "admin");
    assert_true(who.admin);
    /* A second start: nothing new, no new token. */
    char t2[HC_TOKEN_HEX_LEN + 1] = "";
    assert_int_equal(hc_store_bootstrap(f->db, "admin", &created, t2, &u, &err), HC_OK);
    assert_false(created);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM users"), 1);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM tokens"), 1);
    assert_int_equal(hc_store_bootstrap(f->db, "bad name", &created, t2, &u, &err),
                     HC_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_token_stored_as_hash_only, tsc_setup_store, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_authenticate_and_revoke, tsc_setup_store, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_bad_input_leaves_db_unchanged, tsc_setup_store, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_bootstrap_once, tsc_setup_store, tsc_teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
