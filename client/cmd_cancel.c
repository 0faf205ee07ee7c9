/* hertzchain — `hertzchain cancel ID...` and `hertzchain delete ID...`.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The server stops a running job within a second and keeps what it
 * recorded; a finished job is returned unchanged, so cancelling twice is
 * harmless and exits 0.  The reply to the cancel request still says
 * "running" (the worker notices the flag at its next check), so the client
 * polls until the state is final and prints that: "cancelled", or
 * "succeeded" when the job finished first.
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <jansson.h>

#include "client.h"
#include "http.h"
#include "table.h"

const char hc__usage_cancel[] =
    "usage: hertzchain cancel ID... [--json]\n"
    "\n"
    "Cancel jobs: a queued job never starts, a running one stops within a\n"
    "second and keeps what it recorded, a finished one is left as it is.\n"
    "Prints each job's final state once the cancel took effect (cancelled,\n"
    "or succeeded/failed when it finished first; --json: {\"jobs\": [job…]}\n"
    "with the final job objects).  A job that has not stopped after 30 s is\n"
    "printed with its state then and \"(cancel requested)\".\n"
    "Exit status 0 when every request was accepted.\n";

/* How long cancel waits for a running job to reach a final state: the
 * server promises about a second; the margin is for a loaded machine. */
#define HC__CANCEL_WAIT_MS 30000
#define HC__CANCEL_POLL_MS 100

/* Poll job id until its state is final or the deadline passed; *job (the
 * cancel reply on entry) is replaced by the newest object.  0 or an exit
 * code with cli->fail set. */
static int await_final(hc__cli *cli, long id, json_t **job)
{
    for (int waited = 0; waited < HC__CANCEL_WAIT_MS;
         waited += HC__CANCEL_POLL_MS) {
        if (hc__job_state_final(
                json_string_value(json_object_get(*job, "state"))))
            return 0;
        struct timespec ts = {0, HC__CANCEL_POLL_MS * 1000000L};
        nanosleep(&ts, NULL);
        json_t *now;
        int rc = hc__job_get(cli, id, &now);
        if (rc)
            return rc;
        json_decref(*job);
        *job = now;
    }
    return 0;
}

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
    /* Every cancel is sent first, so that the jobs stop together. */
    for (int i = 0; i < a.npos && !rc; i++) {
        char path[64];
        json_t *job;
        snprintf(path, sizeof path, "/v1/jobs/%ld/cancel", ids[i]);
        if ((rc = hc__http_post_json(h, path, NULL, 0, &job, &cli->fail)))
            break;
        json_array_append_new(jobs, job);
    }
    for (int i = 0; i < a.npos && !rc; i++) {
        json_t *job = json_incref(json_array_get(jobs, (size_t)i));
        rc = await_final(cli, ids[i], &job);
        if (!rc && !cli->json) {
            const char *state = json_string_value(json_object_get(job, "state"));
            char st[64];
            printf("%ld %s%s\n", ids[i], hc__safe(st, sizeof st, state, "?"),
                   hc__job_state_final(state) ? "" : " (cancel requested)");
        }
        json_array_set_new(jobs, (size_t)i, job);
    }
    if (!rc && cli->json)
        rc = hc__print_jobs_json(cli, jobs);
    json_decref(jobs);
    free(ids);
    hc__args_free(&a);
    return rc;
}

const char hc__usage_delete[] =
    "usage: hertzchain delete ID... [--json]\n"
    "\n"
    "Delete jobs with everything they stored (a running job is cancelled\n"
    "first); the space returns to your storage quota at once.  Jobs served\n"
    "from the cache of a deleted job keep their results.  Prints \"ID\n"
    "deleted\" per job (--json: {\"deleted\": [ID…]}).  Stops at the first\n"
    "refusal (an unknown job: exit 2).\n";

int hc__cmd_delete(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "delete", NULL, 0, argc, argv, &a);
    if (rc)
        return rc;
    long *ids = NULL;
    json_t *jobs = NULL;
    rc = hc__job_ids_parse(cli, "delete", &a, &ids, &jobs);
    hc__http *h = rc ? NULL : hc__cli_http(cli);
    if (!rc && !h)
        rc = cli->fail.exit_code;
    json_t *done = json_array();
    for (int i = 0; i < a.npos && !rc; i++) {
        char path[64];
        json_t *reply;
        snprintf(path, sizeof path, "/v1/jobs/%ld", ids[i]);
        if ((rc = hc__http_delete_json(h, path, &reply, &cli->fail)))
            break;
        json_decref(reply);
        if (!cli->json)
            printf("%ld deleted\n", ids[i]);
        json_array_append_new(done, json_integer(ids[i]));
    }
    if (!rc && cli->json) {
        json_t *doc = json_pack("{s:O}", "deleted", done);
        if (hc__print_json(doc) != 0)
            rc = hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
        json_decref(doc);
    }
    json_decref(done);
    json_decref(jobs);
    free(ids);
    hc__args_free(&a);
    return rc;
}
