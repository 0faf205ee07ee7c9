/* hertzchain — `hertzchaind user add|list|revoke` and `token new`: user
 * management directly on the database.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * These commands do not take the single-daemon lock: they are meant to work
 * while the daemon serves.  SQLite's own locking makes that safe (WAL mode,
 * busy_timeout, each write one BEGIN IMMEDIATE transaction), and since the
 * daemon checks tokens against the database on every request, a revoked
 * user is locked out at once and a new token works at once.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd_paths.h"
#include "commands.h"
#include "store/store.h"

static void user_usage(FILE *out)
{
    fprintf(out,
            "usage: hertzchaind user add NAME [--admin] [--db PATH [--init]]\n"
            "       hertzchaind user list [--db PATH]\n"
            "       hertzchaind user revoke NAME [--db PATH]\n"
            "       hertzchaind user quota NAME --storage-gb GB|default "
            "[--db PATH]\n"
            "       hertzchaind token new NAME [--db PATH]\n"
            "\n"
            "Work directly on the database (default "
            "$XDG_DATA_HOME/hertzchain/hertzchain.db),\n"
            "also while the daemon runs.  add and token new print the new "
            "token once;\n"
            "only its hash is stored.  revoke deletes every token of the "
            "user at once.\n"
            "quota sets the user's storage quota (GB = 2^30 bytes; default: "
            "the daemon's\n"
            "--storage-quota-gb); list shows what each user stores.\n"
            "An explicit --db must name an existing database; user add "
            "--init makes a new\n"
            "one there (the default path is made when missing).\n");
}

typedef struct user_args {
    const char *name;   /* the NAME operand, or NULL */
    const char *db;
    bool admin;
    bool init;          /* add: --init, a new database at --db */
    const char *storage_gb; /* quota: the --storage-gb value */
} user_args;

/* Parse [NAME] [--admin] [--db PATH] after the sub-command; returns -1 to
 * go on, else an exit code.  allow_admin: whether --admin is accepted. */
static int parse(int argc, char **argv, int first, bool want_name,
                 bool allow_admin, user_args *a)
{
    for (int i = first; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            user_usage(stdout);
            return HC_EXIT_OK;
        } else if (strcmp(argv[i], "--admin") == 0 && allow_admin) {
            a->admin = true;
        } else if (strcmp(argv[i], "--init") == 0 && allow_admin) {
            a->init = true;   /* allow_admin: only `user add` */
        } else if (strcmp(argv[i], "--storage-gb") == 0 &&
                   strcmp(argv[first - 1], "quota") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "hertzchaind: --storage-gb needs a number of "
                                "GB or 'default'\n");
                return HC_EXIT_USAGE;
            }
            a->storage_gb = argv[++i];
        } else if (strcmp(argv[i], "--db") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "hertzchaind: --db needs a path\n");
                return HC_EXIT_USAGE;
            }
            a->db = argv[++i];
        } else if (strncmp(argv[i], "--db=", 5) == 0) {
            a->db = argv[i] + 5;
        } else if (argv[i][0] != '-' && want_name && !a->name) {
            a->name = argv[i];
        } else {
            fprintf(stderr, "hertzchaind: unexpected argument '%s' (see "
                            "hertzchaind user --help)\n",
                    argv[i]);
            return HC_EXIT_USAGE;
        }
    }
    if (want_name && !a->name) {
        fprintf(stderr, "hertzchaind: a user NAME is required\n");
        return HC_EXIT_USAGE;
    }
    return -1;
}

/* Exit code for a failed store call, with its message on stderr. */
static int report(const hc_error *err, int rc)
{
    fprintf(stderr, "hertzchaind: %s\n", err->message);
    return rc == HC_EINVAL || rc == HC_STORE_ENOTFOUND ||
                   rc == HC_STORE_ECONFLICT
               ? HC_EXIT_USAGE
               : HC_EXIT_IO;
}

/* Run one sub-command on an open database. */
static int run(const char *what, hc_store *db, const user_args *a)
{
    hc_error err;
    hc_error_clear(&err);
    char token[HC_TOKEN_HEX_LEN + 1];
    hc_user u;
    int rc;
    if (strcmp(what, "add") == 0) {
        rc = hc_store_user_add(db, a->name, a->admin, token, &u, &err);
        if (rc != HC_OK)
            return report(&err, rc);
        fprintf(stderr, "created user %s%s; its token (shown once):\n",
                u.name, u.admin ? " (administrator)" : "");
        printf("%s\n", token);
    } else if (strcmp(what, "token") == 0) {
        rc = hc_store_token_new(db, a->name, token, &err);
        if (rc != HC_OK)
            return report(&err, rc);
        fprintf(stderr, "new token for %s (shown once; older tokens keep "
                        "working):\n",
                a->name);
        printf("%s\n", token);
    } else if (strcmp(what, "quota") == 0) {
        int64_t bytes = -1;
        if (strcmp(a->storage_gb, "default") != 0) {
            char *end;
            double gb = strtod(a->storage_gb, &end);
            if (end == a->storage_gb || *end || !(gb >= 0) || gb > 1e9) {
                fprintf(stderr, "hertzchaind: --storage-gb: '%s' is not a "
                                "number of GB in 0 … 1e9 or 'default'\n",
                        a->storage_gb);
                return HC_EXIT_USAGE;
            }
            bytes = (int64_t)(gb * 1073741824.0);
        }
        rc = hc_store_user_set_quota(db, a->name, bytes, &err);
        if (rc != HC_OK)
            return report(&err, rc);
        if (bytes < 0)
            printf("%s: the daemon's default storage quota\n", a->name);
        else
            printf("%s: storage quota %s GB (%lld bytes)\n", a->name,
                   a->storage_gb, (long long)bytes);
    } else if (strcmp(what, "revoke") == 0) {
        int64_t cancelled = 0;
        rc = hc_store_user_revoke(db, a->name, &u, &cancelled, &err);
        if (rc != HC_OK)
            return report(&err, rc);
        printf("revoked %s: its tokens no longer work; %lld queued job%s "
               "cancelled, running ones stop at their next checkpoint\n",
               u.name, (long long)cancelled, cancelled == 1 ? "" : "s");
    } else {
        hc_user *users = NULL;
        size_t n = 0;
        rc = hc_store_user_list(db, &users, &n, &err);
        if (rc != HC_OK)
            return report(&err, rc);
        printf("%-24s %-6s %-8s %-20s %14s %10s %10s\n", "NAME", "ADMIN",
               "REVOKED", "CREATED", "STORED_BYTES", "QUOTA_GB", "CPU_S");
        for (size_t i = 0; i < n; i++) {
            char t[HC_STORE_TIME_ISO_LEN], q[32];
            hc_user_usage us;
            if (hc_store_user_usage(db, users[i].id, &us, &err) != HC_OK)
                memset(&us, 0, sizeof us);
            if (us.quota_bytes < 0)
                snprintf(q, sizeof q, "default");
            else
                snprintf(q, sizeof q, "%.4g", (double)us.quota_bytes / 1073741824.0);
            printf("%-24s %-6s %-8s %-20s %14lld %10s %10.1f\n", users[i].name,
                   users[i].admin ? "yes" : "no",
                   users[i].revoked ? "yes" : "no",
                   hc_store_time_iso(users[i].created_us, t),
                   (long long)us.stored_bytes, q, us.cpu_seconds);
        }
        free(users);
    }
    memset(token, 0, sizeof token);
    return HC_EXIT_OK;
}

/* Parse, open, run, close. */
static int user_command(const char *what, int argc, char **argv, int first,
                        bool want_name, bool allow_admin)
{
    user_args a = {0};
    int rc = parse(argc, argv, first, want_name, allow_admin, &a);
    if (rc >= 0)
        return rc;
    char path[4096];
    if (a.init && !a.db) {
        fprintf(stderr, "hertzchaind user add: --init needs --db PATH (the "
                        "default database is made when missing)\n");
        return HC_EXIT_USAGE;
    }
    hc_store *db = hc__open_command_db(strcmp(what, "token") == 0 ? "token"
                                                                  : "user",
                                       a.db, a.init, path, sizeof path, &rc);
    if (!db)
        return rc;
    rc = run(what, db, &a);
    hc_store_close(db);
    return rc;
}

int hc_cmd_user(int argc, char **argv)
{
    if (argc < 2 || strcmp(argv[1], "--help") == 0 ||
        strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        user_usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? HC_EXIT_USAGE : HC_EXIT_OK;
    }
    if (strcmp(argv[1], "add") == 0)
        return user_command("add", argc, argv, 2, true, true);
    if (strcmp(argv[1], "list") == 0)
        return user_command("list", argc, argv, 2, false, false);
    if (strcmp(argv[1], "revoke") == 0)
        return user_command("revoke", argc, argv, 2, true, false);
    if (strcmp(argv[1], "quota") == 0) {
        user_args a = {0};
        int rc = parse(argc, argv, 2, true, false, &a);
        if (rc >= 0)
            return rc;
        if (!a.storage_gb) {
            fprintf(stderr, "hertzchaind: user quota NAME --storage-gb "
                            "GB|default\n");
            return HC_EXIT_USAGE;
        }
        return user_command("quota", argc, argv, 2, true, false);
    }
    fprintf(stderr, "hertzchaind user: unknown sub-command '%s' (add, list, "
                    "revoke, quota)\n",
            argv[1]);
    return HC_EXIT_USAGE;
}

int hc_cmd_token(int argc, char **argv)
{
    if (argc < 2 || strcmp(argv[1], "new") != 0) {
        if (argc >= 2 && (strcmp(argv[1], "--help") == 0 ||
                          strcmp(argv[1], "-h") == 0)) {
            user_usage(stdout);
            return HC_EXIT_OK;
        }
        fprintf(stderr, "usage: hertzchaind token new NAME [--db PATH]\n");
        return HC_EXIT_USAGE;
    }
    return user_command("token", argc, argv, 2, true, false);
}
