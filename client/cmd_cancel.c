/* hertzchain — `hertzchain cancel ID...`.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The server stops a running job within a second and keeps what it
 * recorded; a finished job is returned unchanged, so cancelling twice is
 * harmless and exits 0.
 */
#include <stdio.h>
#include <stdlib.h>

#include <jansson.h>

#include "client.h"
#include "http.h"
#include "table.h"

const char hc__usage_cancel[] =
    "usage: hertzchain cancel ID... [--json]\n"
    "\n"
    "Cancel jobs: a queued job never starts, a running one stops within a\n"
    "second and keeps what it recorded, a finished one is left as it is.\n"
    "Prints each job's state afterwards (--json: {\"jobs\": [job…]}).\n"
    "Exit status 0 when every request was accepted.\n";

int hc__cmd_cancel(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "cancel", NULL, 0, argc, argv, &a);
    if (rc)
        return rc;
    long *ids = NULL;
    json_t *jobs = NULL;
    rc = hc__job_ids_parse(cli, "cancel", &a, &ids, &jobs);
    hc__http *h = rc ? NULL : hc__cli_http(cli);
    if (!rc && !h)
        rc = cli->fail.exit_code;
    for (int i = 0; i < a.npos && !rc; i++) {
        char path[64];
        json_t *job;
        snprintf(path, sizeof path, "/v1/jobs/%ld/cancel", ids[i]);
        if ((rc = hc__http_post_json(h, path, NULL, 0, &job, &cli->fail)))
            break;
        if (!cli->json) {
            const char *state = json_string_value(json_object_get(job, "state"));
            char st[64];
            printf("%ld %s\n", ids[i], hc__safe(st, sizeof st, state, "?"));
        }
        json_array_append_new(jobs, job);
    }
    if (!rc && cli->json)
        rc = hc__print_jobs_json(cli, jobs);
    json_decref(jobs);
    free(ids);
    hc__args_free(&a);
    return rc;
}
