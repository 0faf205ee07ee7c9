/* hertzchain — `hertzchain list`: the caller's jobs (an admin's: everyone's),
 * newest first.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "client.h"
#include "http.h"
#include "table.h"

/* A hard maximum on --all so a runaway cursor loop cannot fill memory:
 * 500 pages of 200 jobs. */
#define HC__LIST_MAX_PAGES 500

const char hc__usage_list[] =
    "usage: hertzchain list [--state S] [--limit N] [--all] [--json]\n"
    "\n"
    "List jobs, newest first, as a table: id, name, owner, state, progress,\n"
    "created.  You see your own jobs; an admin sees everyone's.\n"
    "\n"
    "  --state S   only jobs in state S (queued, running, succeeded, failed,\n"
    "              cancelled)\n"
    "  --limit N   at most N jobs (default 50; at most 200, the server's\n"
    "              largest page)\n"
    "  --all       every job, following the server's pages (of --limit jobs\n"
    "              each, default 200)\n"
    "\n"
    "--json prints {\"jobs\": [job…], \"next_cursor\": …} as the API does.\n";

static const hc__optspec list_opts[] = {
    {"state", 0, true, false},
    {"limit", 0, true, false},
    {"all", 0, false, false},
};

/* Percent done of a job for the table: "100%" for succeeded, "-" when the
 * job has no progress yet. */
static void progress_cell(const json_t *job, char *buf, size_t cap)
{
    const char *state = json_string_value(json_object_get(job, "state"));
    const json_t *pr = json_object_get(job, "progress");
    const json_t *frac = json_is_object(pr) ? json_object_get(pr, "fraction")
                                            : NULL;
    if (state && strcmp(state, "succeeded") == 0)
        snprintf(buf, cap, "100%%");
    else if (json_is_number(frac))
        snprintf(buf, cap, "%.0f%%", 100.0 * json_number_value(frac));
    else
        snprintf(buf, cap, "-");
}

/* Print jobs as the human table. */
static int print_table(hc__cli *cli, const json_t *jobs)
{
    static const char *const head[] = {"ID", "NAME", "OWNER", "STATE",
                                       "PROGRESS", "CREATED"};
    hc__table *t = hc__table_new(6, head);
    if (!t)
        return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
    size_t i;
    json_t *job;
    json_array_foreach(jobs, i, job) {
        char id[32], name[160], owner[96], state[32], prog[16], created[40];
        hc__fmt_scalar(json_object_get(job, "id"), id, sizeof id);
        const char *nm = json_string_value(json_object_get(job, "name"));
        /* An unnamed job is "job N", as the web calls it. */
        if (nm && *nm)
            hc__safe(name, sizeof name, nm, "-");
        else
            snprintf(name, sizeof name, "job %lld",
                     (long long)json_integer_value(json_object_get(job, "id")));
        hc__fmt_scalar(json_object_get(job, "owner"), owner, sizeof owner);
        hc__fmt_scalar(json_object_get(job, "state"), state, sizeof state);
        if (json_is_true(json_object_get(job, "cached")))
            strncat(state, " (cached)", sizeof state - strlen(state) - 1);
        progress_cell(job, prog, sizeof prog);
        hc__fmt_scalar(json_object_get(job, "created_at"), created,
                       sizeof created);
        const char *row[] = {id, name, owner, state, prog, created};
        if (hc__table_add(t, row) != 0) {
            hc__table_free(t);
            return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
        }
    }
    hc__table_print(t, stdout);
    hc__table_free(t);
    return 0;
}

int hc__cmd_list(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "list", list_opts,
                            sizeof list_opts / sizeof *list_opts, argc, argv, &a);
    if (rc)
        return rc;
    json_t *all = NULL, *page = NULL;
    char *state = NULL, *cursor = NULL;
    long limit = 0;
    bool every = hc__args_has(&a, "all");
    const char *v;
    if (a.npos) {
        rc = hc__usage(cli, "list: unexpected argument '%s'", a.pos[0]);
        goto done;
    }
    if ((v = hc__args_get(&a, "limit"))) {
        if ((rc = hc__parse_long(cli, "--limit", v, &limit)))
            goto done;
        if (limit < 1 || limit > 200) {
            rc = hc__usage(cli, "--limit: %ld is outside 1…200", limit);
            goto done;
        }
    }
    hc__http *h = hc__cli_http(cli);
    if (!h) {
        rc = cli->fail.exit_code;
        goto done;
    }
    if ((v = hc__args_get(&a, "state")) && !(state = hc__http_escape(h, v))) {
        rc = hc__failf(cli, HC__EXIT_SERVER, "out of memory");
        goto done;
    }
    if (!(all = json_array())) {
        rc = hc__failf(cli, HC__EXIT_SERVER, "out of memory");
        goto done;
    }
    json_t *next = NULL;
    for (int pages = 0; pages < HC__LIST_MAX_PAGES; pages++) {
        char path[512];
        snprintf(path, sizeof path, "/v1/jobs?limit=%ld%s%s%s%s",
                 limit ? limit : (every ? 200 : 50), state ? "&state=" : "",
                 state ? state : "", cursor ? "&cursor=" : "",
                 cursor ? cursor : "");
        if ((rc = hc__http_get_json(h, path, &page, &cli->fail)))
            goto done;
        json_t *jobs = json_object_get(page, "jobs");
        if (!json_is_array(jobs)) {
            rc = hc__failf(cli, HC__EXIT_SERVER,
                           "GET /v1/jobs: the reply has no \"jobs\" list");
            goto done;
        }
        json_array_extend(all, jobs);
        next = json_object_get(page, "next_cursor");
        free(cursor);
        cursor = NULL;
        if (!every || !json_is_string(next))
            break;
        if (!(cursor = hc__http_escape(h, json_string_value(next)))) {
            rc = hc__failf(cli, HC__EXIT_SERVER, "out of memory");
            goto done;
        }
        json_decref(page);
        page = NULL;
    }
    if (cli->json) {
        json_t *out = json_pack("{sOsO}", "jobs", all, "next_cursor",
                                (!every && next) ? next : json_null());
        if (!out || hc__print_json(out) != 0)
            rc = hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
        json_decref(out);
    } else {
        rc = print_table(cli, all);
    }
done:
    json_decref(page);
    json_decref(all);
    free(cursor);
    free(state);
    hc__args_free(&a);
    return rc;
}
