/* hertzchain — `hertzchain wait ID...` and the job helpers it shares with
 * submit --wait and show.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Waiting polls GET /v1/jobs/{id} every HC__POLL_MS: simpler to keep robust
 * than the SSE stream (a dropped connection is just the next poll), and the
 * progress object it returns is the same one the stream carries.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <jansson.h>

#include "client.h"
#include "http.h"
#include "progress.h"
#include "table.h"

#define HC__POLL_MS 200
/* Transient transport errors (a daemon restart) tolerated in a row while
 * waiting before giving up: ~10 s at the poll interval. */
#define HC__WAIT_RETRIES 50

const char hc__usage_wait[] =
    "usage: hertzchain wait ID... [-q] [--json]\n"
    "\n"
    "Wait until every listed job has finished.  While waiting, a progress bar\n"
    "(percent, simulated time, steps/s, ETA) is drawn on stderr when stderr is\n"
    "a terminal and -q is not given.  Prints one line per job (or, with\n"
    "--json, {\"jobs\": [job…]} with the final job objects).\n"
    "\n"
    "Exit status: 0 when every job succeeded, 1 when any failed or was\n"
    "cancelled, 2 for an unknown id, 3 when the server cannot be reached.\n";

int hc__job_get(hc__cli *cli, long id, json_t **job)
{
    *job = NULL;
    hc__http *h = hc__cli_http(cli);
    if (!h)
        return cli->fail.exit_code;
    char path[64];
    snprintf(path, sizeof path, "/v1/jobs/%ld", id);
    return hc__http_get_json(h, path, job, &cli->fail);
}

int hc__job_results(hc__cli *cli, long id, json_t **results)
{
    *results = NULL;
    hc__http *h = hc__cli_http(cli);
    if (!h)
        return cli->fail.exit_code;
    char path[64];
    snprintf(path, sizeof path, "/v1/jobs/%ld/results", id);
    int rc = hc__http_get_json(h, path, results, &cli->fail);
    if (rc == 0 || cli->fail.http_status != 409)
        return rc;
    /* 409: no results yet.  A job that failed or was cancelled will never
     * have any, which is the outcome exit 1 stands for. */
    hc__failure not_ready = cli->fail;
    json_t *job;
    if (hc__job_get(cli, id, &job) != 0) {
        cli->fail = not_ready;
        return rc;
    }
    const char *state = json_string_value(json_object_get(job, "state"));
    const char *error = json_string_value(json_object_get(job, "error"));
    if (state && (strcmp(state, "failed") == 0 ||
                  strcmp(state, "cancelled") == 0))
        rc = hc__failf(cli, HC__EXIT_JOB, "job %ld %s%s%s: it has no results",
                       id, state, error ? ": " : "", error ? error : "");
    else
        cli->fail = not_ready;
    json_decref(job);
    return rc;
}

bool hc__job_state_final(const char *state)
{
    return state && (strcmp(state, "succeeded") == 0 ||
                     strcmp(state, "failed") == 0 ||
                     strcmp(state, "cancelled") == 0);
}

int hc__job_exit_code(const json_t *job)
{
    const char *state = json_string_value(json_object_get(job, "state"));
    return state && strcmp(state, "succeeded") == 0 ? HC__EXIT_OK
                                                    : HC__EXIT_JOB;
}

/* Sleep for ms milliseconds (restarted on EINTR by nanosleep's remainder). */
static void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L}, rem;
    while (nanosleep(&ts, &rem) != 0)
        ts = rem;
}

int hc__job_wait(hc__cli *cli, long id, json_t **final)
{
    *final = NULL;
    hc__progress bar;
    hc__progress_init(&bar, stderr, !cli->quiet && isatty(STDERR_FILENO));
    int retries = 0;
    bool answered = false;  /* the server was there once for this job */
    for (;;) {
        json_t *job;
        int rc = hc__job_get(cli, id, &job);
        if (rc == HC__EXIT_SERVER && cli->fail.http_status == 0 && answered &&
            retries < HC__WAIT_RETRIES) {
            /* No reply at all after earlier ones: the daemon may be
             * restarting (it resumes jobs from checkpoints), so keep asking
             * for a while.  A server never reached fails at once. */
            retries++;
            sleep_ms(HC__POLL_MS);
            continue;
        }
        if (rc) {
            if (bar.drawn)
                fputc('\n', stderr);
            return rc;
        }
        retries = 0;
        answered = true;
        const char *state = json_string_value(json_object_get(job, "state"));
        if (hc__job_state_final(state)) {
            hc__progress_finish(&bar, job);
            *final = job;
            return 0;
        }
        hc__progress_update(&bar, job);
        json_decref(job);
        sleep_ms(HC__POLL_MS);
    }
}

/* One line for a finished job on stdout: "17 succeeded" plus the error or
 * the cache origin. */
static void print_outcome(const json_t *job)
{
    json_int_t id = json_integer_value(json_object_get(job, "id"));
    const char *state = json_string_value(json_object_get(job, "state"));
    const char *error = json_string_value(json_object_get(job, "error"));
    char st[64], err[1024];
    printf("%lld %s", (long long)id, hc__safe(st, sizeof st, state, "?"));
    if (error)
        printf(": %s", hc__safe(err, sizeof err, error, ""));
    if (json_is_true(json_object_get(job, "cached")))
        printf(" (cached)");
    putchar('\n');
}

int hc__job_ids_parse(hc__cli *cli, const char *cmd, const hc__args *a,
                      long **ids, json_t **jobs)
{
    *ids = NULL;
    *jobs = NULL;
    if (a->npos == 0)
        return hc__usage(cli, "%s: missing job ID", cmd);
    if (!(*ids = calloc((size_t)a->npos, sizeof **ids)) || !(*jobs = json_array()))
        return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
    int rc = 0;
    for (int i = 0; i < a->npos && !rc; i++)
        rc = hc__parse_job_id(cli, a->pos[i], &(*ids)[i]);
    return rc;
}

int hc__print_jobs_json(hc__cli *cli, json_t *jobs)
{
    json_t *out = json_pack("{sO}", "jobs", jobs);
    int rc = 0;
    if (!out || hc__print_json(out) != 0)
        rc = hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
    json_decref(out);
    return rc;
}

int hc__cmd_wait(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "wait", NULL, 0, argc, argv, &a);
    if (rc)
        return rc;
    long *ids = NULL;
    json_t *jobs = NULL;
    /* Every id is checked before waiting on the first, so a typo in the
     * third is reported now and not after an hour. */
    if ((rc = hc__job_ids_parse(cli, "wait", &a, &ids, &jobs)))
        goto done;
    int outcome = HC__EXIT_OK;
    for (int i = 0; i < a.npos && !rc; i++) {
        json_t *job;
        rc = hc__job_wait(cli, ids[i], &job);
        if (rc)
            break;
        if (hc__job_exit_code(job) != HC__EXIT_OK && outcome == HC__EXIT_OK) {
            const char *state = json_string_value(json_object_get(job, "state"));
            const char *error = json_string_value(json_object_get(job, "error"));
            outcome = hc__failf(cli, HC__EXIT_JOB, "job %ld %s%s%s", ids[i],
                                state ? state : "ended", error ? ": " : "",
                                error ? error : "");
        }
        if (!cli->json)
            print_outcome(job);
        json_array_append_new(jobs, job);
    }
    if (!rc && cli->json)
        rc = hc__print_jobs_json(cli, jobs);
    if (!rc)
        rc = outcome;
done:
    json_decref(jobs);
    free(ids);
    hc__args_free(&a);
    return rc;
}
