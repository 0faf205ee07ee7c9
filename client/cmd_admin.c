/* hertzchain — admin commands over the API: `user add|list|revoke` and
 * `token new`.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The server decides who may do this (admins; others get 403 → exit 4).
 * A new token is shown exactly once, by the server's reply, so the human
 * output prints it on a line of its own for copying.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "client.h"
#include "http.h"
#include "table.h"

const char hc__usage_user[] =
    "usage: hertzchain user add NAME [--admin] [--json]\n"
    "       hertzchain user list [--json]\n"
    "       hertzchain user revoke NAME [--json]\n"
    "\n"
    "Manage the server's users (admins only).  `user add` creates a user and\n"
    "prints its first token (shown once: hand it to the user, who puts it in\n"
    "~/.config/hertzchain/token or HERTZCHAIN_TOKEN).  `user revoke` stops\n"
    "every token of a user.  See also `hertzchain token new NAME`.\n";

const char hc__usage_token[] =
    "usage: hertzchain token new NAME [--json]\n"
    "\n"
    "Create another token for user NAME (admins only) and print it (shown\n"
    "once).  Earlier tokens keep working until the user is revoked.\n";

static const hc__optspec user_opts[] = {
    {"admin", 0, false, false},
};

/* "/v1/users/NAME[suffix]" with NAME percent-encoded into buf. */
static int user_path(hc__cli *cli, hc__http *h, const char *name,
                     const char *suffix, char *buf, size_t cap)
{
    char *e = hc__http_escape(h, name);
    if (!e)
        return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
    snprintf(buf, cap, "/v1/users/%s%s", e, suffix);
    free(e);
    return 0;
}

/* Print reply as JSON or run the human printer. */
static int emit(hc__cli *cli, const json_t *reply)
{
    if (cli->json && hc__print_json(reply) != 0)
        return hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
    return 0;
}

/* Print the users list as a table, its columns in the order of
 * `hertzchaind user list` (server/cmd_user.c), so the two read alike. */
static int print_users(hc__cli *cli, const json_t *reply)
{
    static const char *const head[] = {"NAME", "ADMIN", "REVOKED", "CREATED"};
    hc__table *t = hc__table_new(4, head);
    if (!t)
        return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
    size_t i;
    json_t *u;
    json_array_foreach(json_object_get(reply, "users"), i, u) {
        char name[128], admin[8], created[40], revoked[40];
        hc__fmt_scalar(json_object_get(u, "name"), name, sizeof name);
        hc__fmt_scalar(json_object_get(u, "admin"), admin, sizeof admin);
        hc__fmt_scalar(json_object_get(u, "created_at"), created, sizeof created);
        hc__fmt_scalar(json_object_get(u, "revoked"), revoked, sizeof revoked);
        const char *row[] = {name, admin, revoked, created};
        if (hc__table_add(t, row) != 0) {
            hc__table_free(t);
            return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
        }
    }
    hc__table_print(t, stdout);
    hc__table_free(t);
    return 0;
}

int hc__cmd_user(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "user", user_opts,
                            sizeof user_opts / sizeof *user_opts, argc, argv, &a);
    if (rc)
        return rc;
    json_t *reply = NULL, *body = NULL;
    char *text = NULL;
    const char *sub = a.npos ? a.pos[0] : NULL;
    hc__http *h = NULL;
    if (!sub) {
        rc = hc__usage(cli, "user: missing subcommand (add, list or revoke)");
        goto done;
    }
    bool is_add = strcmp(sub, "add") == 0, is_list = strcmp(sub, "list") == 0,
         is_revoke = strcmp(sub, "revoke") == 0;
    if (!is_add && !is_list && !is_revoke) {
        rc = hc__usage(cli, "user: unknown subcommand '%s' (add, list or "
                            "revoke)", sub);
        goto done;
    }
    int want = is_list ? 1 : 2;
    if (a.npos != want) {
        rc = hc__usage(cli, "user %s: %s", sub,
                       a.npos < want ? "missing NAME" : "too many arguments");
        goto done;
    }
    if (hc__args_has(&a, "admin") && !is_add) {
        rc = hc__usage(cli, "user %s: --admin only goes with `user add`", sub);
        goto done;
    }
    if (!(h = hc__cli_http(cli))) {
        rc = cli->fail.exit_code;
        goto done;
    }
    char path[512];
    if (is_list) {
        if ((rc = hc__http_get_json(h, "/v1/users", &reply, &cli->fail)))
            goto done;
        rc = cli->json ? emit(cli, reply) : print_users(cli, reply);
    } else if (is_add) {
        body = json_pack("{sssb}", "name", a.pos[1], "admin",
                         hc__args_has(&a, "admin"));
        if (!body || !(text = json_dumps(body, JSON_COMPACT))) {
            rc = hc__failf(cli, HC__EXIT_SERVER, "out of memory");
            goto done;
        }
        if ((rc = hc__http_post_json(h, "/v1/users", text, strlen(text), &reply,
                                     &cli->fail)))
            goto done;
        const char *token = json_string_value(json_object_get(reply, "token"));
        if (cli->json)
            rc = emit(cli, reply);
        else if (!token)
            rc = hc__failf(cli, HC__EXIT_SERVER,
                           "POST /v1/users: the reply has no token");
        else {
            char safe[256];
            printf("user %s created%s; its token (shown once):\n%s\n",
                   a.pos[1], json_is_true(json_object_get(reply, "admin"))
                                 ? " (admin)" : "",
                   hc__safe(safe, sizeof safe, token, ""));
        }
    } else {
        if ((rc = user_path(cli, h, a.pos[1], "/revoke", path, sizeof path)) ||
            (rc = hc__http_post_json(h, path, NULL, 0, &reply, &cli->fail)))
            goto done;
        if (cli->json)
            rc = emit(cli, reply);
        else
            printf("user %s revoked: its tokens no longer work\n", a.pos[1]);
    }
done:
    free(text);
    json_decref(body);
    json_decref(reply);
    hc__args_free(&a);
    return rc;
}

int hc__cmd_token(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "token", NULL, 0, argc, argv, &a);
    if (rc)
        return rc;
    json_t *reply = NULL;
    hc__http *h;
    char path[512];
    if (a.npos == 0 || strcmp(a.pos[0], "new") != 0) {
        rc = hc__usage(cli, a.npos ? "token: unknown subcommand '%s' (new)"
                                   : "token: missing subcommand%s (new NAME)",
                       a.npos ? a.pos[0] : "");
        goto done;
    }
    if (a.npos != 2) {
        rc = hc__usage(cli, "token new: %s",
                       a.npos < 2 ? "missing NAME" : "too many arguments");
        goto done;
    }
    if (!(h = hc__cli_http(cli))) {
        rc = cli->fail.exit_code;
        goto done;
    }
    if ((rc = user_path(cli, h, a.pos[1], "/tokens", path, sizeof path)) ||
        (rc = hc__http_post_json(h, path, NULL, 0, &reply, &cli->fail)))
        goto done;
    const char *token = json_string_value(json_object_get(reply, "token"));
    if (cli->json)
        rc = emit(cli, reply);
    else if (!token)
        rc = hc__failf(cli, HC__EXIT_SERVER, "POST %s: the reply has no token",
                       path);
    else {
        char safe[256];
        printf("%s\n", hc__safe(safe, sizeof safe, token, ""));
    }
done:
    json_decref(reply);
    hc__args_free(&a);
    return rc;
}
