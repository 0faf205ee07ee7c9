/* hertzchain — `hertzchain show ID` and the readable form of a job.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <stdio.h>
#include <string.h>

#include <jansson.h>

#include "client.h"
#include "common/unconst.h"
#include "progress.h"
#include "table.h"

const char hc__usage_show[] =
    "usage: hertzchain show ID [--json]\n"
    "\n"
    "Show a job: name, owner, state, timings, error, live progress, its spec\n"
    "(with every default filled in) and, once it succeeded, the fitted\n"
    "results in readable form.  --json prints {\"job\": job, \"results\":\n"
    "results or null}.\n";

/* Print "  label: value" when the member is present and not null. */
static void field_line(FILE *f, const json_t *obj, const char *key,
                       const char *label)
{
    const json_t *v = json_object_get(obj, key);
    if (!v || json_is_null(v) ||
        (json_is_string(v) && json_string_length(v) == 0))
        return;
    char buf[512];
    hc__fmt_scalar(v, buf, sizeof buf);
    fprintf(f, "  %-9s %s\n", label, buf);
}

void hc__print_job(FILE *f, const json_t *job, bool with_spec,
                   const json_t *results)
{
    json_int_t id = json_integer_value(json_object_get(job, "id"));
    const char *state = json_string_value(json_object_get(job, "state"));
    fprintf(f, "job %lld\n", (long long)id);
    field_line(f, job, "name", "name:");
    field_line(f, job, "owner", "owner:");
    field_line(f, job, "state", "state:");
    if (json_is_true(json_object_get(job, "cached"))) {
        const json_t *from = json_object_get(job, "cached_from");
        if (json_is_integer(from))
            fprintf(f, "  %-9s results of job %lld (identical spec)\n",
                    "cached:", (long long)json_integer_value(from));
        else
            fprintf(f, "  %-9s results of an identical earlier job\n",
                    "cached:");
    }
    field_line(f, job, "error", "error:");
    field_line(f, job, "created_at", "created:");
    field_line(f, job, "started_at", "started:");
    field_line(f, job, "finished_at", "finished:");
    const json_t *pr = json_object_get(job, "progress");
    if (json_is_object(pr) && state && strcmp(state, "running") == 0) {
        char line[256];
        hc__progress_format(job, false, line, sizeof line);
        fprintf(f, "  progress: %s\n", line);
        field_line(f, pr, "energy_rel_error", "energy error:");
    }
    const json_t *spec = json_object_get(job, "spec");
    if (with_spec && json_is_object(spec)) {
        fputs("spec:\n", f);
        hc__print_readable(f, spec, NULL, 2);
    }
    if (results && json_is_object(results)) {
        fputs("results:\n", f);
        hc__print_readable(f, results, NULL, 2);
    }
}

void hc__print_results_summary(FILE *f, long id, const json_t *results)
{
    fputs("results:\n", f);
    const char *k;
    json_t *v;
    /* The run's own figures: top-level scalars and the energy section. */
    json_object_foreach((json_t *)hc__unconst(results), k, v) {
        if (!json_is_object(v) && !json_is_array(v))
            hc__print_readable(f, v, k, 2);
    }
    json_t *energy = json_object_get(results, "energy");
    if (json_is_object(energy))
        hc__print_readable(f, energy, "energy", 2);
    /* Every other section is an analysis; name them with their outcome. */
    bool any = false;
    json_object_foreach((json_t *)hc__unconst(results), k, v) {
        if (strcmp(k, "energy") == 0 || strcmp(k, "intervals_us") == 0 ||
            !(json_is_object(v) || json_is_array(v)))
            continue;
        const json_t *computed = json_object_get(v, "computed");
        char key[256];
        fprintf(f, "%s%s%s", any ? ", " : "  analyses: ",
                hc__safe(key, sizeof key, k, ""),
                json_is_false(computed) ? " (not computed)" : "");
        any = true;
    }
    if (any)
        fputc('\n', f);
    fprintf(f, "  (every figure: hertzchain results %ld)\n", id);
}

int hc__cmd_show(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "show", NULL, 0, argc, argv, &a);
    if (rc)
        return rc;
    json_t *job = NULL, *results = NULL;
    long id;
    if (a.npos != 1) {
        rc = hc__usage(cli, "show: %s", a.npos ? "takes one job ID"
                                                : "missing job ID");
        goto done;
    }
    if ((rc = hc__parse_job_id(cli, a.pos[0], &id)) != 0)
        goto done;
    if ((rc = hc__job_get(cli, id, &job)) != 0)
        goto done;
    const char *state = json_string_value(json_object_get(job, "state"));
    if (state && strcmp(state, "succeeded") == 0 &&
        (rc = hc__job_results(cli, id, &results)) != 0)
        goto done;
    if (cli->json) {
        json_t *out = json_pack("{sOsO}", "job", job, "results",
                                results ? results : json_null());
        if (!out || hc__print_json(out) != 0)
            rc = hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
        json_decref(out);
    } else {
        hc__print_job(stdout, job, true, results);
    }
done:
    json_decref(results);
    json_decref(job);
    hc__args_free(&a);
    return rc;
}
