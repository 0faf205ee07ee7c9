/* hertzchain — `hertzchain submit`: a spec file, stdin, or a quick spec
 * built from flags.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The client does not validate physics: the daemon checks every field and
 * names the one at fault.  The client only checks what it must to build a
 * request (flags parse as numbers, a file is JSON and within the API's
 * 1 MiB body limit) so that such mistakes are usage errors with exit 2.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "client.h"
#include "cmd_sweep.h"
#include "http.h"
#include "table.h"

/* The API refuses larger bodies with 413 before parsing them. */
#define HC__MAX_SPEC_BYTES (1024u * 1024u)

const char hc__usage_submit[] =
    "usage: hertzchain submit SPEC.json|- [--wait] [-q] [--json]\n"
    "       hertzchain submit --scene NAME [--replicas K] [--wait] [-q] [--json]\n"
    "       hertzchain submit --n N --t-end US [--material NAME] [--radius MM]\n"
    "                         [--wall-d D | --wall-material NAME]\n"
    "                         [--dt US | --tolerance TOL] [--kick GRAIN:V]...\n"
    "                         [--record-every US] [--grain-velocities I,J,...]\n"
    "                         [--analyses A,B,...]\n"
    "                         [--name TEXT] [--wait] [-q] [--json]\n"
    "\n"
    "Submit a v1 job spec (schema/api-v1.md) from a file, from stdin (-), or\n"
    "built from flags, and print the new job's id (--json: the job object).\n"
    "\n"
    "Quick-spec flags (every other field takes the spec's default):\n"
    "  --n N               number of grains (chain.n), required\n"
    "  --t-end US          simulated time in µs (t_end_us), required\n"
    "  --material NAME     grain material (chain.material), e.g. stainless_steel\n"
    "  --radius MM         grain radius in mm (chain.radius_mm)\n"
    "  --wall-d D          both walls as a prefactor D_w in mm·µs²/mg\n"
    "  --wall-material NAME  both walls of this material\n"
    "  --dt US             fixed time step in µs (dt_us)\n"
    "  --tolerance TOL     largest relative energy error (tolerance)\n"
    "  --kick GRAIN:V      initial velocity in mm/µs of a grain (1-based),\n"
    "                      repeatable; default one kick of v0 at grain 1\n"
    "  --record-every US   series interval in µs (record.every_us)\n"
    "  --grain-velocities I,J  record the velocities of these grains\n"
    "                      (record.grain_velocities; the dct analysis uses them)\n"
    "  --analyses A,B      analyses to run, e.g. erfc_fit,dct\n"
    "  --name TEXT         a name for the job\n"
    "\n"
    "--wait then waits for the job (progress bar on a terminal, see\n"
    "`hertzchain help wait`) and prints the id, the final job and a summary\n"
    "of its results: the run's figures and the headline numbers of the\n"
    "analyses that ran (τ* ± err, σ ± err, R², late K/E, κ_final, kT ratio,\n"
    "dwell, DCT peaks; a fit that did not converge says why).  The exit\n"
    "status is 1 when the job failed or was cancelled.  --json with --wait\n"
    "prints {\"job\": job, \"results\": results or null}.\n"
    "\n"
    "--scene NAME [--replicas K] submits one of the paper's presets instead\n"
    "(`hertzchain sweep scenes` lists them): a single-run scene behaves as a\n"
    "spec file would (the id, and with --wait the same summary and --json);\n"
    "a sweep scene, or any scene with --replicas, becomes a sweep (prints\n"
    "\"sweep ID\"; --wait prints its table).\n";

static const hc__optspec submit_opts[] = {
    {"wait", 0, false, false},
    {"n", 0, true, false},
    {"t-end", 0, true, false},
    {"material", 0, true, false},
    {"radius", 0, true, false},
    {"wall-d", 0, true, false},
    {"wall-material", 0, true, false},
    {"dt", 0, true, false},
    {"tolerance", 0, true, false},
    {"kick", 0, true, true},
    {"record-every", 0, true, false},
    {"grain-velocities", 0, true, false},
    {"analyses", 0, true, false},
    {"name", 0, true, false},
};

/* The quick-spec flags: any of them means "build the spec from flags". */
static const char *const quick_flags[] = {
    "n", "t-end", "material", "radius", "wall-d", "wall-material", "dt",
    "tolerance", "kick", "record-every", "grain-velocities", "analyses", "name",
};

/* Read a spec file (or stdin for "-") into *text, refusing more than the
 * API's body limit.  Returns 0 or 2. */
static int read_spec(hc__cli *cli, const char *path, char **text, size_t *len)
{
    bool is_stdin = strcmp(path, "-") == 0;
    const char *shown = is_stdin ? "stdin" : path;
    FILE *f = is_stdin ? stdin : fopen(path, "rb");
    if (!f)
        return hc__usage(cli, "cannot open %s: %s", path, strerror(errno));
    char *buf = malloc(HC__MAX_SPEC_BYTES + 2);
    int rc = 0;
    if (!buf) {
        rc = hc__failf(cli, HC__EXIT_SERVER, "out of memory");
        goto done;
    }
    size_t n = fread(buf, 1, HC__MAX_SPEC_BYTES + 1, f);
    if (ferror(f)) {
        rc = hc__usage(cli, "cannot read %s", shown);
        goto done;
    }
    if (n > HC__MAX_SPEC_BYTES) {
        rc = hc__usage(cli, "%s is larger than the server's 1 MiB limit for "
                            "a spec", shown);
        goto done;
    }
    buf[n] = '\0';
    *text = buf;
    *len = n;
    buf = NULL;
done:
    free(buf);
    if (!is_stdin)
        fclose(f);
    return rc;
}

/* Parse "GRAIN:V" into a kick object appended to kicks. */
static int add_kick(hc__cli *cli, json_t *kicks, const char *text)
{
    const char *colon = strchr(text, ':');
    char grain_text[32];
    if (!colon || (size_t)(colon - text) >= sizeof grain_text)
        return hc__usage(cli, "--kick: '%s' is not GRAIN:VELOCITY (e.g. "
                              "1:9.899e-5)", text);
    memcpy(grain_text, text, (size_t)(colon - text));
    grain_text[colon - text] = '\0';
    long grain;
    double v;
    if (hc__parse_long(cli, "--kick grain", grain_text, &grain) ||
        hc__parse_double(cli, "--kick velocity", colon + 1, &v))
        return HC__EXIT_USAGE;
    json_array_append_new(kicks, json_pack("{sIsf}", "grain", (json_int_t)grain,
                                           "velocity_mm_us", v));
    return 0;
}

/* Append the integers of the comma-separated text to list. */
static int add_int_list(hc__cli *cli, json_t *list, const char *flag,
                        const char *text)
{
    const char *p = text;
    while (*p) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char item[32];
        if (len == 0 || len >= sizeof item)
            return hc__usage(cli, "%s: '%s' is not a list of grain numbers "
                                  "(e.g. 1,19,38)", flag, text);
        memcpy(item, p, len);
        item[len] = '\0';
        long n;
        if (hc__parse_long(cli, flag, item, &n))
            return HC__EXIT_USAGE;
        json_array_append_new(list, json_integer(n));
        p += len + (comma ? 1 : 0);
    }
    return 0;
}

/* Set key of obj to the number in text (as a JSON real). */
static int set_number(hc__cli *cli, json_t *obj, const char *key,
                      const char *flag, const char *text)
{
    double v;
    if (hc__parse_double(cli, flag, text, &v))
        return HC__EXIT_USAGE;
    json_object_set_new(obj, key, json_real(v));
    return 0;
}

/* Build the v1 spec from the quick-spec flags into *out. */
static int spec_from_flags(hc__cli *cli, const hc__args *a, json_t **out)
{
    int rc = 0;
    json_t *spec = json_object(), *chain = json_object();
    const char *v;
    if (!spec || !chain) {
        rc = hc__failf(cli, HC__EXIT_SERVER, "out of memory");
        goto fail;
    }
    if (!hc__args_has(a, "n") || !hc__args_has(a, "t-end")) {
        rc = hc__usage(cli, "submit: --n and --t-end are required without a "
                            "spec file (see hertzchain help submit)");
        goto fail;
    }
    if (hc__args_has(a, "dt") && hc__args_has(a, "tolerance")) {
        rc = hc__usage(cli, "submit: give --dt or --tolerance, not both");
        goto fail;
    }
    if (hc__args_has(a, "wall-d") && hc__args_has(a, "wall-material")) {
        rc = hc__usage(cli, "submit: give --wall-d or --wall-material, not both");
        goto fail;
    }
    if ((v = hc__args_get(a, "name")))
        json_object_set_new(spec, "name", json_string(v));
    long n;
    if ((rc = hc__parse_long(cli, "--n", hc__args_get(a, "n"), &n)))
        goto fail;
    json_object_set_new(chain, "n", json_integer(n));
    if ((v = hc__args_get(a, "radius")) &&
        (rc = set_number(cli, chain, "radius_mm", "--radius", v)))
        goto fail;
    if ((v = hc__args_get(a, "material")))
        json_object_set_new(chain, "material", json_string(v));
    json_object_set(spec, "chain", chain);

    json_t *wall = NULL;
    if ((v = hc__args_get(a, "wall-d"))) {
        double d;
        if ((rc = hc__parse_double(cli, "--wall-d", v, &d)))
            goto fail;
        wall = json_pack("{sf}", "d_prefactor", d);
    } else if ((v = hc__args_get(a, "wall-material"))) {
        wall = json_pack("{ss}", "material", v);
    }
    if (wall) {
        /* Both walls alike: the paper's setups are symmetric. */
        json_object_set_new(spec, "walls", json_pack("{sOsO}", "left", wall,
                                                     "right", wall));
        json_decref(wall);
    }

    int ki = hc__args_index(a, "kick");
    if (a->count[ki]) {
        json_t *kicks = json_array();
        for (int i = 0; i < a->count[ki] && !rc; i++)
            rc = add_kick(cli, kicks, a->values[ki][i]);
        json_object_set_new(spec, "kicks", kicks);
        if (rc)
            goto fail;
    }
    if ((rc = set_number(cli, spec, "t_end_us", "--t-end",
                         hc__args_get(a, "t-end"))))
        goto fail;
    if ((v = hc__args_get(a, "dt")) &&
        (rc = set_number(cli, spec, "dt_us", "--dt", v)))
        goto fail;
    if ((v = hc__args_get(a, "tolerance")) &&
        (rc = set_number(cli, spec, "tolerance", "--tolerance", v)))
        goto fail;
    json_t *record = NULL;
    if ((v = hc__args_get(a, "record-every"))) {
        record = json_object();
        json_object_set_new(spec, "record", record);
        if ((rc = set_number(cli, record, "every_us", "--record-every", v)))
            goto fail;
    }
    if ((v = hc__args_get(a, "grain-velocities"))) {
        if (!record) {
            record = json_object();
            json_object_set_new(spec, "record", record);
        }
        json_t *list = json_array();
        json_object_set_new(record, "grain_velocities", list);
        if ((rc = add_int_list(cli, list, "--grain-velocities", v)))
            goto fail;
    }
    if ((v = hc__args_get(a, "analyses"))) {
        json_t *list = json_array();
        json_object_set_new(spec, "analyses", list);
        const char *p = v;
        while (*p) {
            const char *comma = strchr(p, ',');
            size_t len = comma ? (size_t)(comma - p) : strlen(p);
            if (len == 0) {
                rc = hc__usage(cli, "--analyses: empty name in '%s'", v);
                goto fail;
            }
            json_array_append_new(list, json_stringn(p, len));
            p += len + (comma ? 1 : 0);
        }
    }
    json_decref(chain);
    *out = spec;
    return 0;
fail:
    json_decref(chain);
    json_decref(spec);
    return rc;
}

int hc__submit_wait_print(hc__cli *cli, long id)
{
    json_t *final = NULL, *results = NULL;
    int rc;
    if (!cli->json) {
        /* The id first, so that an interrupted wait still tells it. */
        printf("%ld\n", id);
        fflush(stdout);
    }
    if ((rc = hc__job_wait(cli, id, &final)))
        goto done;
    if (hc__job_exit_code(final) == HC__EXIT_OK &&
        (rc = hc__job_results(cli, id, &results)))
        goto done;
    if (cli->json) {
        json_t *out = json_pack("{sOsO}", "job", final, "results",
                                results ? results : json_null());
        if (!out || hc__print_json(out) != 0)
            rc = hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
        json_decref(out);
    } else {
        hc__print_job(stdout, final, false, NULL);
        if (results)
            hc__print_results_summary(stdout, id, results);
    }
    if (!rc && hc__job_exit_code(final) != HC__EXIT_OK) {
        const char *state = json_string_value(json_object_get(final, "state"));
        const char *error = json_string_value(json_object_get(final, "error"));
        rc = hc__failf(cli, HC__EXIT_JOB, "job %ld %s%s%s", id,
                       state ? state : "ended", error ? ": " : "",
                       error ? error : "");
    }
done:
    json_decref(results);
    json_decref(final);
    return rc;
}

int hc__cmd_submit(hc__cli *cli, int argc, char **argv)
{
    /* --scene NAME: the paper's presets (client/cmd_sweep.c). */
    if (hc__argv_wants_scene(argc, argv))
        return hc__cmd_submit_scene(cli, argc, argv);
    hc__args a;
    int rc = hc__args_parse(cli, "submit", submit_opts,
                            sizeof submit_opts / sizeof *submit_opts, argc,
                            argv, &a);
    if (rc)
        return rc;
    char *text = NULL, *owned_text = NULL;
    size_t len = 0;
    json_t *spec = NULL, *job = NULL;
    bool quick = false;
    for (size_t i = 0; i < sizeof quick_flags / sizeof *quick_flags; i++)
        quick = quick || hc__args_has(&a, quick_flags[i]);
    if (a.npos > 1) {
        rc = hc__usage(cli, "submit: takes one spec file, got %d arguments",
                       a.npos);
        goto done;
    }
    if (a.npos == 1 && quick) {
        rc = hc__usage(cli, "submit: give a spec file or quick-spec flags, "
                            "not both");
        goto done;
    }
    if (a.npos == 0 && !quick) {
        rc = hc__usage(cli, "submit: missing SPEC.json (or - for stdin, or "
                            "--n and --t-end)");
        goto done;
    }
    if (quick) {
        if ((rc = spec_from_flags(cli, &a, &spec)))
            goto done;
        if (!(owned_text = json_dumps(spec, JSON_COMPACT | JSON_REAL_PRECISION(17)))) {
            rc = hc__failf(cli, HC__EXIT_SERVER, "out of memory");
            goto done;
        }
        text = owned_text;
        len = strlen(text);
    } else {
        if ((rc = read_spec(cli, a.pos[0], &owned_text, &len)))
            goto done;
        text = owned_text;
        /* A syntax error is caught here with its line and column; the
         * bytes sent are the file's own, so numbers keep their digits. */
        json_error_t jerr;
        json_t *check = json_loadb(text, len, 0, &jerr);
        if (!check) {
            rc = hc__usage(cli, "%s:%d:%d: not valid JSON: %s",
                           strcmp(a.pos[0], "-") ? a.pos[0] : "stdin",
                           jerr.line, jerr.column, jerr.text);
            goto done;
        }
        json_decref(check);
    }
    hc__http *h = hc__cli_http(cli);
    if (!h) {
        rc = cli->fail.exit_code;
        goto done;
    }
    if ((rc = hc__http_post_json(h, "/v1/jobs", text, len, &job, &cli->fail)))
        goto done;
    json_int_t id = json_integer_value(json_object_get(job, "id"));
    if (id <= 0) {
        rc = hc__failf(cli, HC__EXIT_SERVER, "the server's reply has no job id");
        goto done;
    }
    if (!hc__args_has(&a, "wait")) {
        if (cli->json) {
            if (hc__print_json(job) != 0)
                rc = hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
        } else {
            printf("%lld\n", (long long)id);
        }
        goto done;
    }
    rc = hc__submit_wait_print(cli, (long)id);
done:
    json_decref(job);
    json_decref(spec);
    free(owned_text);
    hc__args_free(&a);
    return rc;
}
