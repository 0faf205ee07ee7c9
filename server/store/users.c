/* hertzchain — users and bearer tokens in the store.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A token is 32 bytes from /dev/urandom written as 64 lowercase hex
 * characters; the database holds only SHA-256(token text) in hex, so a
 * copy of the database does not let anyone in.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/sha256.h"
#include "common/grow.h"
#include "store/store_internal.h"

int hc_store_user_name_check(const char *name, const char *field,
                             hc_error *err)
{
    if (!field)
        field = "/name";
    if (!name || !*name)
        return hc_error_set(err, HC_EINVAL, field, "%s: must not be empty",
                            field);
    size_t len = strlen(name);
    if (len >= HC_USER_NAME_MAX)
        return hc_error_set(err, HC_EINVAL, field,
                            "%s: longer than %d characters", field,
                            HC_USER_NAME_MAX - 1);
    if (name[0] == '.' || name[0] == '-')
        return hc_error_set(err, HC_EINVAL, field,
                            "%s: must not start with '%c'", field, name[0]);
    for (size_t i = 0; i < len; i++) {
        char c = name[i];
        int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z')
                 || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
        if (!ok)
            return hc_error_set(err, HC_EINVAL, field,
                                "%s: only letters, digits, '_', '.' and '-' "
                                "are allowed", field);
    }
    return HC_OK;
}

/* 32 random bytes as hex into token (65 bytes). */
static int random_token(char token[HC_TOKEN_HEX_LEN + 1], hc_error *err)
{
    unsigned char raw[32];
    int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return hc_error_set(err, HC_EIO, NULL,
                            "cannot open /dev/urandom: %s", strerror(errno));
    size_t got = 0;
    while (got < sizeof raw) {
        ssize_t n = read(fd, raw + got, sizeof raw - got);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            close(fd);
            return hc_error_set(err, HC_EIO, NULL,
                                "cannot read /dev/urandom: %s",
                                n < 0 ? strerror(errno) : "end of file");
        }
        got += (size_t)n;
    }
    close(fd);
    static const char hex[] = "0123456789abcdef";
    for (size_t i = 0; i < sizeof raw; i++) {
        token[2 * i] = hex[raw[i] >> 4];
        token[2 * i + 1] = hex[raw[i] & 15];
    }
    token[HC_TOKEN_HEX_LEN] = '\0';
    return HC_OK;
}

/* Fill a user from the columns id, name, admin, revoked, created_us. */
static void read_user(sqlite3_stmt *st, hc_user *out)
{
    memset(out, 0, sizeof *out);
    out->id = sqlite3_column_int64(st, 0);
    const char *name = (const char *)sqlite3_column_text(st, 1);
    snprintf(out->name, sizeof out->name, "%s", name ? name : "");
    out->admin = sqlite3_column_int(st, 2) != 0;
    out->revoked = sqlite3_column_int(st, 3) != 0;
    out->created_us = sqlite3_column_int64(st, 4);
}


/* Step st (a query of read_user's columns, bound) for its one row: HC_OK
 * with *out filled (when out != NULL); HC_STORE_ENOTFOUND, err untouched,
 * when there is none (the caller says what was not found); else the SQL
 * error under context.  Resets st. */
static int step_user(hc_store *db, sqlite3_stmt *st, const char *context,
                     hc_user *out, hc_error *err)
{
    int rc = sqlite3_step(st);
    int status = HC_OK;
    if (rc == SQLITE_ROW) {
        hc_user tmp;
        read_user(st, &tmp);
        if (out)
            *out = tmp;
    } else if (rc == SQLITE_DONE) {
        status = HC_STORE_ENOTFOUND;
    } else {
        status = hc__sql_error(db, context, err);
    }
    sqlite3_reset(st);
    return status;
}

/* Look a user up by name (when name is not NULL) or by id. */
static int user_lookup(hc_store *db, const char *name, int64_t id,
                       hc_user *out, hc_error *err)
{
    hc__query q;
    int rc = hc__q_open(&q, db, name ? HC__STMT_USER_BY_NAME
                                     : HC__STMT_USER_BY_ID, err);
    if (name)
        hc__q_text(&q, ":name", name, "/name");
    else
        hc__q_i64(&q, ":id", id);
    if (rc == HC_OK)
        rc = hc__q_ready(&q);
    if (rc == HC_OK)
        rc = step_user(db, q.st, "read user", out, err);
    if (rc == HC_STORE_ENOTFOUND && name)
        return hc_error_set(err, HC_STORE_ENOTFOUND, "/name",
                            "no user named '%s'", name);
    if (rc == HC_STORE_ENOTFOUND)
        return hc_error_set(err, HC_STORE_ENOTFOUND, NULL,
                            "no user with id %lld", (long long)id);
    return rc;
}

int hc_store_user_get(hc_store *db, const char *name, hc_user *out,
                      hc_error *err)
{
    if (!name)
        return hc_error_set(err, HC_EINVAL, "/name", "/name: missing");
    return user_lookup(db, name, 0, out, err);
}

int hc_store_user_get_by_id(hc_store *db, int64_t id, hc_user *out,
                            hc_error *err)
{
    return user_lookup(db, NULL, id, out, err);
}

/* Inside a transaction: store the hash of a fresh token for user_id and
 * return the token text in token_out. */
static int insert_token(hc_store *db, int64_t user_id,
                        char token_out[HC_TOKEN_HEX_LEN + 1], hc_error *err)
{
    char token[HC_TOKEN_HEX_LEN + 1];
    int rc = random_token(token, err);
    if (rc != HC_OK)
        return rc;
    char hash[HC_SHA256_HEX_SIZE];
    hc_sha256_hex_of(token, HC_TOKEN_HEX_LEN, hash);
    hc__query q;
    rc = hc__q_open(&q, db, HC__STMT_TOKEN_INSERT, err);
    hc__q_i64(&q, ":user_id", user_id);
    hc__q_text(&q, ":hash", hash, "token hash");
    hc__q_i64(&q, ":now_us", hc_store_now_us());
    if (rc == HC_OK)
        rc = hc__q_exec(&q, "insert token");
    if (rc == HC_OK)
        memcpy(token_out, token, sizeof token);
    return rc;
}

/* Inside a transaction: insert the user row and its first token. */
static int insert_user(hc_store *db, const char *name, bool admin,
                       char token_out[HC_TOKEN_HEX_LEN + 1], hc_user *user_out,
                       hc_error *err)
{
    int rc = user_lookup(db, name, 0, NULL, NULL);
    if (rc == HC_OK)
        return hc_error_set(err, HC_STORE_ECONFLICT, "/name",
                            "/name: a user named '%s' exists already", name);
    int64_t now = hc_store_now_us();
    hc__query q;
    rc = hc__q_open(&q, db, HC__STMT_USER_INSERT, err);
    hc__q_text(&q, ":name", name, "/name");
    hc__q_i64(&q, ":admin", admin ? 1 : 0);
    hc__q_i64(&q, ":now_us", now);
    if (rc == HC_OK)
        rc = hc__q_exec(&q, "insert user");
    if (rc != HC_OK)
        return rc;
    int64_t id = sqlite3_last_insert_rowid(db->db);
    rc = insert_token(db, id, token_out, err);
    if (rc != HC_OK)
        return rc;
    if (user_out) {
        memset(user_out, 0, sizeof *user_out);
        user_out->id = id;
        snprintf(user_out->name, sizeof user_out->name, "%s", name);
        user_out->admin = admin;
        user_out->created_us = now;
    }
    return HC_OK;
}

int hc_store_user_add(hc_store *db, const char *name, bool admin,
                      char token_out[HC_TOKEN_HEX_LEN + 1], hc_user *user_out,
                      hc_error *err)
{
    int rc = hc_store_user_name_check(name, "/name", err);
    if (rc != HC_OK)
        return rc;
    if (!token_out)
        return hc_error_set(err, HC_EINVAL, "token_out", "token_out: missing");
    rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    rc = insert_user(db, name, admin, token_out, user_out, err);
    if (rc != HC_OK) {
        hc__rollback(db);
        return rc;
    }
    return hc__commit(db, err);
}

int hc_store_user_list(hc_store *db, hc_user **out, size_t *count,
                       hc_error *err)
{
    *out = NULL;
    *count = 0;
    hc__query q;
    int rc = hc__q_open(&q, db, HC__STMT_USER_LIST, err);
    if (rc == HC_OK)
        rc = hc__q_ready(&q);
    if (rc != HC_OK)
        return rc;
    hc_user *users = NULL;
    size_t n = 0, cap = 0;
    int step, oom = 0;
    while ((step = sqlite3_step(q.st)) == SQLITE_ROW) {
        if (n == cap) {
            hc_user *grown = hc__grow(users, &cap, sizeof *users, 16);
            if (!grown) {
                oom = 1;
                break;
            }
            users = grown;
        }
        read_user(q.st, &users[n++]);
    }
    if ((rc = hc__q_rows_end(&q, step, oom, "list users")) != HC_OK) {
        free(users);
        return rc;
    }
    *out = users;
    *count = n;
    return HC_OK;
}

int hc_store_user_revoke(hc_store *db, const char *name, hc_user *out,
                         int64_t *queued_cancelled, hc_error *err)
{
    if (queued_cancelled)
        *queued_cancelled = 0;
    if (!name)
        return hc_error_set(err, HC_EINVAL, "/name", "/name: missing");
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    hc_user user;
    rc = user_lookup(db, name, 0, &user, err);
    if (rc != HC_OK)
        goto fail;
    hc__query q;
    hc__q_open(&q, db, HC__STMT_USER_REVOKE, err);
    hc__q_i64(&q, ":id", user.id);
    if ((rc = hc__q_exec(&q, "revoke user")) != HC_OK)
        goto fail;
    hc__q_open(&q, db, HC__STMT_TOKENS_DELETE, err);
    hc__q_i64(&q, ":user_id", user.id);
    if ((rc = hc__q_exec(&q, "delete tokens")) != HC_OK)
        goto fail;
    hc__q_open(&q, db, HC__STMT_USER_JOBS_CANCEL_QUEUED, err);
    hc__q_i64(&q, ":owner_id", user.id);
    hc__q_i64(&q, ":now_us", hc_store_now_us());
    if ((rc = hc__q_exec(&q, "cancel the revoked user's queued jobs")) != HC_OK)
        goto fail;
    int64_t cancelled = sqlite3_changes(db->db);
    rc = hc__commit(db, err);
    if (rc == HC_OK && queued_cancelled)
        *queued_cancelled = cancelled;
    if (rc == HC_OK && out) {
        user.revoked = true;
        *out = user;
    }
    return rc;

fail:
    hc__rollback(db);
    return rc;
}

int hc_store_token_new(hc_store *db, const char *name,
                       char token_out[HC_TOKEN_HEX_LEN + 1], hc_error *err)
{
    if (!name)
        return hc_error_set(err, HC_EINVAL, "/name", "/name: missing");
    if (!token_out)
        return hc_error_set(err, HC_EINVAL, "token_out", "token_out: missing");
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    hc_user user;
    rc = user_lookup(db, name, 0, &user, err);
    if (rc == HC_OK && user.revoked)
        rc = hc_error_set(err, HC_STORE_ECONFLICT, "/name",
                          "user '%s' is revoked", name);
    if (rc == HC_OK)
        rc = insert_token(db, user.id, token_out, err);
    if (rc != HC_OK) {
        hc__rollback(db);
        return rc;
    }
    return hc__commit(db, err);
}

int hc_store_authenticate(hc_store *db, const char *token, hc_user *out,
                          hc_error *err)
{
    /* The format check keeps junk away from the hash and the query; the
     * message is the same whatever was wrong. */
    int well_formed = token && strlen(token) == HC_TOKEN_HEX_LEN;
    for (size_t i = 0; well_formed && i < HC_TOKEN_HEX_LEN; i++)
        well_formed = (token[i] >= '0' && token[i] <= '9')
                      || (token[i] >= 'a' && token[i] <= 'f');
    if (!well_formed)
        return hc_error_set(err, HC_STORE_EUNAUTHORIZED, NULL, "invalid token");
    char hash[HC_SHA256_HEX_SIZE];
    hc_sha256_hex_of(token, HC_TOKEN_HEX_LEN, hash);
    hc__query q;
    int rc = hc__q_open(&q, db, HC__STMT_TOKEN_AUTHENTICATE, err);
    hc__q_text(&q, ":hash", hash, "token hash");
    if (rc == HC_OK)
        rc = hc__q_ready(&q);
    if (rc == HC_OK)
        rc = step_user(db, q.st, "authenticate", out, err);
    if (rc == HC_STORE_ENOTFOUND)
        return hc_error_set(err, HC_STORE_EUNAUTHORIZED, NULL, "invalid token");
    return rc;
}

int hc_store_bootstrap(hc_store *db, const char *admin_name, bool *created,
                       char token_out[HC_TOKEN_HEX_LEN + 1], hc_user *user_out,
                       hc_error *err)
{
    *created = false;
    int rc = hc_store_user_name_check(admin_name, "admin_name", err);
    if (rc != HC_OK)
        return rc;
    hc__query q;
    if ((rc = hc__q_begin(&q, db, HC__STMT_USER_COUNT, err)) != HC_OK)
        return rc;
    if ((rc = hc__q_ready(&q)) != HC_OK)
        goto fail;
    sqlite3_stmt *st = q.st;
    int64_t users = -1;
    if (sqlite3_step(st) == SQLITE_ROW)
        users = sqlite3_column_int64(st, 0);
    sqlite3_reset(st);
    if (users < 0) {
        rc = hc__sql_error(db, "count users", err);
        goto fail;
    }
    if (users > 0) {
        hc__rollback(db);
        return HC_OK;
    }
    rc = insert_user(db, admin_name, true, token_out, user_out, err);
    if (rc != HC_OK)
        goto fail;
    rc = hc__commit(db, err);
    if (rc == HC_OK)
        *created = true;
    return rc;

fail:
    hc__rollback(db);
    return rc;
}

int hc_store_job_owner_revoked(hc_store *db, int64_t id, bool *revoked,
                               hc_error *err)
{
    *revoked = false;
    hc__query q;
    int rc = hc__q_open_id(&q, db, HC__STMT_JOB_OWNER_REVOKED, ":id", id, err);
    if (rc != HC_OK)
        return rc;
    int64_t v = 0;
    bool found;
    if ((rc = hc__q_scalar_i64(&q, "read the job's owner", &v, &found))
        != HC_OK)
        return rc;
    if (!found)
        return hc_error_set(err, HC_STORE_ENOTFOUND, NULL,
                            "job %lld not found", (long long)id);
    *revoked = v != 0;
    return HC_OK;
}
