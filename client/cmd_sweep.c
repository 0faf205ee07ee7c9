/* hertzchain — `sweep` (create, show, list, wait, cancel, scenes),
 * `submit --scene NAME` and `report SCENE...`: the client side of
 * /v1/sweeps and /v1/scenes (schema/api-v1.md, "Sweeps and scenes").
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Like the rest of the client, no physics: every number printed comes from
 * the server; the report only sets the server's table beside the numbers
 * the paper states.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <jansson.h>

#include "client.h"
#include "cmd_sweep.h"
#include "http.h"
#include "table.h"

#define SWEEP_POLL_MS 500

const char hc__usage_sweep[] =
    "usage: hertzchain sweep SPEC.json --axis PATH[+PATH...]=V1,V2,... [--axis ...]\n"
    "                        [--name NAME] [--replicas K] [--perturbation EPS] [--wait]\n"
    "       hertzchain sweep show ID [--csv]\n"
    "       hertzchain sweep wait ID\n"
    "       hertzchain sweep list\n"
    "       hertzchain sweep cancel ID\n"
    "       hertzchain sweep delete ID\n"
    "       hertzchain sweep scenes [NAME]\n"
    "\n"
    "Run SPEC.json (the base) at every combination of the axes: one job per\n"
    "point and replica, scheduled like any other job.  Paths joined by '+'\n"
    "move together (walls.left.d_prefactor+walls.right.d_prefactor=0.5,5,19);\n"
    "several --axis make a product.  Values are JSON (numbers, \"strings\",\n"
    "objects) or bare words (material names); a value list starting with '['\n"
    "is read as one JSON array.  Prints the new sweep's id (--json: the\n"
    "sweep object); --wait waits and prints its table.\n"
    "\n"
    "show: the table (one row per point: axis values, derived rho D, the\n"
    "main results, mean +- spread over replicas) and the power-law fits;\n"
    "--csv prints the server's full CSV table.  wait: until every run has\n"
    "finished (exit 1 when some failed or were cancelled).  scenes: the\n"
    "paper's presets (hertzchain submit --scene NAME runs one).\n";

const char hc__usage_report[] =
    "usage: hertzchain report SCENE... [--replicas K]\n"
    "\n"
    "Run each scene (GET /v1/scenes) as a sweep, wait for it (identical runs\n"
    "come from the server's cache), and print its table and fits beside the\n"
    "numbers the paper states for that figure.\n";

/* Sleeps ms milliseconds. */
static void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* GET path into *out; 0 or an exit code with cli->fail set. */
static int get_json(hc__cli *cli, const char *path, json_t **out)
{
    hc__http *h = hc__cli_http(cli);
    if (!h)
        return cli->fail.exit_code;
    return hc__http_get_json(h, path, out, &cli->fail);
}

/* POSTs body (or nothing) to path into *out; 0 or an exit code with
 * cli->fail set. */
static int post_json(hc__cli *cli, const char *path, const json_t *body,
                     json_t **out)
{
    hc__http *h = hc__cli_http(cli);
    if (!h)
        return cli->fail.exit_code;
    char *text = body ? json_dumps(body, JSON_COMPACT | JSON_REAL_PRECISION(17))
                      : NULL;
    if (body && !text)
        return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
    int rc = hc__http_post_json(h, path, text, text ? strlen(text) : 0, out,
                                &cli->fail);
    free(text);
    return rc;
}

/* One value of an --axis: JSON when it parses, else the bare word as a
 * string (material names).  New reference. */
static json_t *axis_value(const char *text, size_t len)
{
    json_t *v = json_loadb(text, len, JSON_DECODE_ANY, NULL);
    return v ? v : json_stringn(text, len);
}

/* Parses "PATH[+PATH]=V1,V2,..." into {"paths": [...], "values": [...]}. */
static int parse_axis(hc__cli *cli, const char *arg, json_t **out)
{
    *out = NULL;
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg || !eq[1])
        return hc__usage(cli, "sweep: --axis %s: expected PATH=V1,V2,...", arg);
    json_t *paths = json_array(), *values = NULL;
    const char *p = arg;
    while (p < eq) {
        const char *plus = memchr(p, '+', (size_t)(eq - p));
        const char *end = plus ? plus : eq;
        if (end == p) {
            json_decref(paths);
            return hc__usage(cli, "sweep: --axis %s: empty path", arg);
        }
        json_array_append_new(paths, json_stringn(p, (size_t)(end - p)));
        p = end + (plus ? 1 : 0);
    }
    const char *vs = eq + 1;
    if (vs[0] == '[') {
        json_error_t jerr;
        values = json_loads(vs, 0, &jerr);
        if (!json_is_array(values)) {
            json_decref(values);
            json_decref(paths);
            return hc__usage(cli, "sweep: --axis %s: not a JSON array: %s", arg,
                             jerr.text);
        }
    } else {
        values = json_array();
        for (const char *c = vs;;) {
            const char *comma = strchr(c, ',');
            size_t len = comma ? (size_t)(comma - c) : strlen(c);
            if (len == 0) {
                json_decref(values);
                json_decref(paths);
                return hc__usage(cli, "sweep: --axis %s: empty value", arg);
            }
            json_array_append_new(values, axis_value(c, len));
            if (!comma)
                break;
            c = comma + 1;
        }
    }
    *out = json_pack("{s:o, s:o}", "paths", paths, "values", values);
    return *out ? 0 : hc__failf(cli, HC__EXIT_SERVER, "out of memory");
}

/* A cell "mean ± stderr (n)" of a results column of a point row: the
 * stderr is std/sqrt(n) over the replicas, or with one replica that run's
 * own (marked "run": it lacks the chaotic spread). */
static void stat_cell(const json_t *row, const char *col, char *buf, size_t cap)
{
    const json_t *st = json_object_get(json_object_get(row, "results"), col);
    const json_t *mean = json_object_get(st, "mean"), *se = json_object_get(st, "stderr");
    const char *from = json_string_value(json_object_get(st, "stderr_from"));
    long long n = (long long)json_integer_value(json_object_get(st, "n"));
    if (!json_is_number(mean)) {
        snprintf(buf, cap, "-");
        return;
    }
    if (json_is_number(se))
        snprintf(buf, cap, "%.4g ± %.2g (%s)", json_number_value(mean),
                 json_number_value(se),
                 from && strcmp(from, "run") == 0 ? "run" : "");
    else
        snprintf(buf, cap, "%.4g", json_number_value(mean));
    /* "(n)" with the count of replicas, or "(run)" for a run's own error. */
    size_t len = strlen(buf);
    if (len >= 2 && strcmp(buf + len - 2, "()") == 0)
        snprintf(buf + len - 2, cap - (len - 2), "(n %lld)", n);
}

static const char *const k_show_cols[] = {"tau_star_us", "sigma_us", "kappa_final",
                                          "ke_fraction", "kt_j", "dwell_us",
                                          "impulse_slope_right_kn", "dct_peak_hz"};
#define N_SHOW (sizeof k_show_cols / sizeof k_show_cols[0])

/* Prints a sweep for a human: identity, progress, table, fits, failures. */
static void print_sweep(FILE *f, const json_t *sw)
{
    const json_t *prog = json_object_get(sw, "progress");
    char name[512], state[64], owner[160];
    fprintf(f, "sweep %lld  %s  (%s)  owner %s\n",
            (long long)json_integer_value(json_object_get(sw, "id")),
            hc__safe(name, sizeof name, json_string_value(json_object_get(sw, "name")), "-"),
            hc__safe(state, sizeof state, json_string_value(json_object_get(sw, "state")), "?"),
            hc__safe(owner, sizeof owner, json_string_value(json_object_get(sw, "owner")), "?"));
    fprintf(f, "runs: %lld done of %lld (%lld succeeded, %lld failed, %lld cancelled, "
               "%lld running, %lld queued), %.0f %%\n",
            (long long)json_integer_value(json_object_get(prog, "done")),
            (long long)json_integer_value(json_object_get(prog, "runs")),
            (long long)json_integer_value(json_object_get(prog, "succeeded")),
            (long long)json_integer_value(json_object_get(prog, "failed")),
            (long long)json_integer_value(json_object_get(prog, "cancelled")),
            (long long)json_integer_value(json_object_get(prog, "running")),
            (long long)json_integer_value(json_object_get(prog, "queued")),
            100.0 * json_number_value(json_object_get(prog, "fraction")));
    const json_t *axes = json_object_get(sw, "axes");
    const json_t *points = json_object_get(sw, "points");
    if (json_array_size(points)) {
        size_t na = json_array_size(axes), ncols = na + 3 + N_SHOW;
        const char **hdr = calloc(ncols, sizeof *hdr);
        char **cells = calloc(ncols, sizeof *cells);
        for (size_t i = 0; i < ncols; i++)
            cells[i] = malloc(64);
        hdr[0] = "point";
        for (size_t a = 0; a < na; a++)
            hdr[1 + a] = json_string_value(json_array_get(axes, a));
        hdr[1 + na] = "rho_d_w";
        hdr[2 + na] = "state";
        for (size_t c = 0; c < N_SHOW; c++)
            hdr[3 + na + c] = k_show_cols[c];
        hc__table *t = hc__table_new(ncols, hdr);
        size_t i;
        const json_t *row;
        json_array_foreach(points, i, row) {
            snprintf(cells[0], 64, "%zu", i);
            for (size_t a = 0; a < na; a++)
                hc__fmt_scalar(json_object_get(json_object_get(row, "values"),
                                               hdr[1 + a]),
                               cells[1 + a], 64);
            hc__fmt_scalar(json_object_get(json_object_get(row, "derived"),
                                           "rho_d_w_right_us2_mm2"),
                           cells[1 + na], 64);
            hc__safe(cells[2 + na], 64,
                     json_string_value(json_object_get(row, "state")), "?");
            for (size_t c = 0; c < N_SHOW; c++)
                stat_cell(row, k_show_cols[c], cells[3 + na + c], 64);
            if (t)
                hc__table_add(t, (const char *const *)cells);
        }
        if (t) {
            fputc('\n', f);
            hc__table_print(t, f);
        }
        hc__table_free(t);
        for (size_t k = 0; k < ncols; k++)
            free(cells[k]);
        free(cells);
        free(hdr);
    }
    const json_t *fits = json_object_get(sw, "fits");
    size_t i;
    const json_t *fit;
    bool header = false;
    json_array_foreach(fits, i, fit) {
        if (!json_is_true(json_object_get(fit, "computed")))
            continue;
        if (!header)
            fprintf(f, "\nfits (y = prefactor x^exponent):\n");
        header = true;
        char fname[160];
        fprintf(f, "  %-24s exponent %.4g ± %.2g, prefactor %.4g, R² %.3f, %lld points, %s",
                hc__safe(fname, sizeof fname,
                         json_string_value(json_object_get(fit, "name")), "?"),
                json_number_value(json_object_get(fit, "exponent")),
                json_number_value(json_object_get(fit, "exponent_stderr")),
                json_number_value(json_object_get(fit, "prefactor")),
                json_number_value(json_object_get(fit, "r2")),
                (long long)json_integer_value(json_object_get(fit, "points")),
                json_is_true(json_object_get(fit, "weighted")) ? "weighted" : "unweighted");
        const json_t *chi = json_object_get(fit, "chi2_dof");
        if (json_is_number(chi))
            fprintf(f, ", chi²/dof %.2f", json_number_value(chi));
        fputc('\n', f);
    }
    const json_t *failed = json_object_get(sw, "failed");
    const json_t *fl;
    json_array_foreach(failed, i, fl) {
        if (i == 0)
            fprintf(f, "\nfailed runs:\n");
        char job[32], error[1024];
        hc__fmt_scalar(json_object_get(fl, "job_id"), job, sizeof job);
        fprintf(f, "  point %lld replica %lld (job %s): %s\n",
                (long long)json_integer_value(json_object_get(fl, "point")),
                (long long)json_integer_value(json_object_get(fl, "replica")), job,
                hc__safe(error, sizeof error,
                         json_string_value(json_object_get(fl, "error")), "?"));
    }
}

/* Whether a sweep state is final (no run left to finish). */
static bool sweep_final(const char *state)
{
    return state && strcmp(state, "queued") != 0 && strcmp(state, "running") != 0 &&
           strcmp(state, "cancelling") != 0;
}

/* Polls sweep id until every run is final; *out is the final object. */
static int sweep_wait(hc__cli *cli, long id, json_t **out)
{
    char path[64];
    snprintf(path, sizeof path, "/v1/sweeps/%ld", id);
    bool tty = !cli->quiet && isatty(STDERR_FILENO);
    for (;;) {
        json_t *sw;
        int rc = get_json(cli, path, &sw);
        if (rc)
            return rc;
        const char *state = json_string_value(json_object_get(sw, "state"));
        const json_t *prog = json_object_get(sw, "progress");
        if (tty) {
            char st[64];
            fprintf(stderr, "\rsweep %ld: %s, %lld of %lld runs done, %.0f %%   ", id,
                    hc__safe(st, sizeof st, state, "?"), (long long)json_integer_value(json_object_get(prog, "done")),
                    (long long)json_integer_value(json_object_get(prog, "runs")),
                    100.0 * json_number_value(json_object_get(prog, "fraction")));
            fflush(stderr);
        }
        if (sweep_final(state)) {
            if (tty)
                fputc('\n', stderr);
            *out = sw;
            return 0;
        }
        json_decref(sw);
        sleep_ms(SWEEP_POLL_MS);
    }
}

/* The exit code of a final sweep: 0 when every run succeeded, else 1. */
static int sweep_exit(const json_t *sw)
{
    const char *state = json_string_value(json_object_get(sw, "state"));
    return state && strcmp(state, "succeeded") == 0 ? 0 : HC__EXIT_JOB;
}

/* Prints a sweep (--json or human) and returns the exit code for it. */
static int emit_sweep(hc__cli *cli, const json_t *sw, bool final)
{
    if (cli->json)
        hc__print_json(sw);
    else
        print_sweep(stdout, sw);
    return final ? sweep_exit(sw) : 0;
}

/* The single positional sweep id of a subcommand. */
static int parse_id(hc__cli *cli, hc__args *a, const char *what, long *id)
{
    if (a->npos != 1)
        return hc__usage(cli, "sweep %s: takes one sweep ID", what);
    return hc__parse_job_id(cli, a->pos[0], id);
}

/* The server's CSV on stdout: byte for byte into a pipe or a file; on a
 * terminal line by line with control characters inside cells escaped
 * (hc__safe), so a text cell holding ESC cannot drive the terminal. */
static int csv_to_stdout(hc__cli *cli, hc__http *h, const char *path)
{
    if (!isatty(STDOUT_FILENO))
        return hc__http_get_to_file(h, path, "text/csv", stdout, &cli->fail);
    FILE *tmp = tmpfile();
    if (!tmp)
        return hc__failf(cli, HC__EXIT_SERVER, "cannot create a temporary file");
    int rc = hc__http_get_to_file(h, path, "text/csv", tmp, &cli->fail);
    if (!rc) {
        rewind(tmp);
        char line[4096], safe[4 * sizeof line];
        while (fgets(line, sizeof line, tmp)) {
            size_t n = strlen(line);
            bool eol = n && line[n - 1] == '\n';
            line[n - eol] = '\0';
            if (eol && n > 1 && line[n - 2] == '\r')
                line[n - 2] = '\0';
            fputs(hc__safe(safe, sizeof safe, line, ""), stdout);
            if (eol)
                fputc('\n', stdout);
        }
        if (ferror(tmp) || fflush(stdout) != 0)
            rc = hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
    }
    fclose(tmp);
    return rc;
}

/* `sweep show ID [--csv]`. */
static int cmd_show(hc__cli *cli, int argc, char **argv)
{
    static const hc__optspec opts[] = {{"csv", 0, false, false}};
    hc__args a;
    int rc = hc__args_parse(cli, "sweep show", opts, 1, argc, argv, &a);
    long id = 0;
    if (rc || (rc = parse_id(cli, &a, "show", &id))) {
        hc__args_free(&a);
        return rc;
    }
    char path[80];
    if (hc__args_has(&a, "csv")) {
        snprintf(path, sizeof path, "/v1/sweeps/%ld?format=csv", id);
        hc__http *h = hc__cli_http(cli);
        rc = h ? csv_to_stdout(cli, h, path) : cli->fail.exit_code;
    } else {
        snprintf(path, sizeof path, "/v1/sweeps/%ld", id);
        json_t *sw;
        if (!(rc = get_json(cli, path, &sw))) {
            emit_sweep(cli, sw, false);
            json_decref(sw);
        }
    }
    hc__args_free(&a);
    return rc;
}

/* `sweep wait ID`. */
static int cmd_wait(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "sweep wait", NULL, 0, argc, argv, &a);
    long id = 0;
    if (!rc && !(rc = parse_id(cli, &a, "wait", &id))) {
        json_t *sw;
        if (!(rc = sweep_wait(cli, id, &sw))) {
            rc = emit_sweep(cli, sw, true);
            json_decref(sw);
        }
    }
    hc__args_free(&a);
    return rc;
}

/* `sweep cancel ID`. */
static int cmd_cancel(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "sweep cancel", NULL, 0, argc, argv, &a);
    long id = 0;
    if (!rc && !(rc = parse_id(cli, &a, "cancel", &id))) {
        char path[80];
        snprintf(path, sizeof path, "/v1/sweeps/%ld/cancel", id);
        json_t *sw;
        if (!(rc = post_json(cli, path, NULL, &sw))) {
            if (cli->json)
                hc__print_json(sw);
            else {
                char state[64];
                printf("sweep %ld: %s\n", id,
                       hc__safe(state, sizeof state,
                                json_string_value(json_object_get(sw, "state")), "?"));
            }
            json_decref(sw);
        }
    }
    hc__args_free(&a);
    return rc;
}

/* `sweep delete ID`: the sweep and every job of it. */
static int cmd_delete(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "sweep delete", NULL, 0, argc, argv, &a);
    long id = 0;
    if (!rc && !(rc = parse_id(cli, &a, "delete", &id))) {
        char path[80];
        snprintf(path, sizeof path, "/v1/sweeps/%ld", id);
        hc__http *h = hc__cli_http(cli);
        json_t *reply = NULL;
        if (!h)
            rc = cli->fail.exit_code;
        else if (!(rc = hc__http_delete_json(h, path, &reply, &cli->fail))) {
            if (cli->json)
                hc__print_json(reply);
            else
                printf("sweep %ld deleted\n", id);
        }
        json_decref(reply);
    }
    hc__args_free(&a);
    return rc;
}

/* `sweep list`. */
static int cmd_list(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "sweep list", NULL, 0, argc, argv, &a);
    json_t *doc = NULL;
    if (!rc && a.npos)
        rc = hc__usage(cli, "sweep list: takes no arguments");
    if (!rc && !(rc = get_json(cli, "/v1/sweeps", &doc))) {
        if (cli->json) {
            hc__print_json(doc);
        } else {
            static const char *const hdr[] = {"id", "name", "state", "points",
                                              "runs", "done", "owner", "created"};
            hc__table *t = hc__table_new(8, hdr);
            size_t i;
            const json_t *s;
            json_array_foreach(json_object_get(doc, "sweeps"), i, s) {
                char c[8][160];
                const json_t *prog = json_object_get(s, "progress");
                hc__fmt_scalar(json_object_get(s, "id"), c[0], sizeof c[0]);
                hc__fmt_scalar(json_object_get(s, "name"), c[1], sizeof c[1]);
                hc__fmt_scalar(json_object_get(s, "state"), c[2], sizeof c[2]);
                hc__fmt_scalar(json_object_get(s, "n_points"), c[3], sizeof c[3]);
                hc__fmt_scalar(json_object_get(s, "n_runs"), c[4], sizeof c[4]);
                hc__fmt_scalar(json_object_get(prog, "done"), c[5], sizeof c[5]);
                hc__fmt_scalar(json_object_get(s, "owner"), c[6], sizeof c[6]);
                hc__fmt_scalar(json_object_get(s, "created_at"), c[7], sizeof c[7]);
                const char *cells[8] = {c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]};
                if (t)
                    hc__table_add(t, cells);
            }
            if (t)
                hc__table_print(t, stdout);
            hc__table_free(t);
        }
        json_decref(doc);
    }
    hc__args_free(&a);
    return rc;
}

/* `sweep scenes [NAME]`. */
static int cmd_scenes(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "sweep scenes", NULL, 0, argc, argv, &a);
    json_t *doc = NULL;
    if (!rc && a.npos > 1)
        rc = hc__usage(cli, "sweep scenes: takes at most one scene name");
    if (!rc) {
        char path[256];
        if (a.npos)
            snprintf(path, sizeof path, "/v1/scenes/%s", a.pos[0]);
        else
            snprintf(path, sizeof path, "/v1/scenes");
        rc = get_json(cli, path, &doc);
    }
    if (!rc) {
        if (cli->json) {
            hc__print_json(doc);
        } else if (a.npos) {
            /* One scene for a human: what it is, then its body (a job spec
             * or a sweep request) one "path: value" per line. */
            char runs[32];
            hc__fmt_scalar(json_object_get(doc, "runs"), runs, sizeof runs);
            static const char *const keys[] = {"name", "title", "figure", "kind"};
            for (size_t k = 0; k < sizeof keys / sizeof *keys; k++) {
                char v[512];
                hc__fmt_scalar(json_object_get(doc, keys[k]), v, sizeof v);
                printf("%-12s %s\n", keys[k], v);
            }
            printf("%-12s %s\n", "runs", runs);
            const char *desc = json_string_value(json_object_get(doc, "description"));
            if (desc) {
                char safe[2048];
                printf("\n%s\n", hc__safe(safe, sizeof safe, desc, ""));
            }
            const char *kind = json_string_value(json_object_get(doc, "kind"));
            printf("\n%s:\n", kind && strcmp(kind, "sweep") == 0 ? "sweep request"
                                                                 : "spec");
            hc__print_readable(stdout, json_object_get(doc, "body"), NULL, 2);
            printf("\n(run it: hertzchain submit --scene %s; --json prints the "
                   "document)\n", a.pos[0]);
        } else {
            size_t i;
            const json_t *s;
            json_array_foreach(json_object_get(doc, "scenes"), i, s) {
                char nm[128], kind[32], fig[128], title[512];
                printf("%-26s %-5s %3lld runs  %s\n    %s\n",
                       hc__safe(nm, sizeof nm, json_string_value(json_object_get(s, "name")), "?"),
                       hc__safe(kind, sizeof kind, json_string_value(json_object_get(s, "kind")), "?"),
                       (long long)json_integer_value(json_object_get(s, "runs")),
                       hc__safe(fig, sizeof fig, json_string_value(json_object_get(s, "figure")), "-"),
                       hc__safe(title, sizeof title, json_string_value(json_object_get(s, "title")), "-"));
            }
        }
        json_decref(doc);
    }
    hc__args_free(&a);
    return rc;
}

static const hc__optspec k_create_opts[] = {
    {"axis", 0, true, true},       {"name", 0, true, false},
    {"replicas", 0, true, false},  {"perturbation", 0, true, false},
    {"wait", 0, false, false},
};

/* Creates a sweep from a base spec file and --axis options. */
static int cmd_create(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "sweep", k_create_opts,
                            sizeof k_create_opts / sizeof *k_create_opts, argc,
                            argv, &a);
    if (rc)
        return rc;
    json_t *req = NULL, *sw = NULL, *final = NULL;
    if (a.npos != 1) {
        rc = hc__usage(cli, "sweep: takes one base SPEC.json (see hertzchain help sweep)");
        goto done;
    }
    json_error_t jerr;
    json_t *base = strcmp(a.pos[0], "-") == 0 ? json_loadf(stdin, 0, &jerr)
                                             : json_load_file(a.pos[0], 0, &jerr);
    if (!base) {
        rc = hc__usage(cli, "%s:%d:%d: %s", a.pos[0], jerr.line, jerr.column, jerr.text);
        goto done;
    }
    json_t *axes = json_array();
    int ia = hc__args_index(&a, "axis");
    for (int i = 0; ia >= 0 && i < a.count[ia]; i++) {
        json_t *ax;
        if ((rc = parse_axis(cli, a.values[ia][i], &ax))) {
            json_decref(axes);
            json_decref(base);
            goto done;
        }
        json_array_append_new(axes, ax);
    }
    const json_t *bname = json_object_get(base, "name");
    req = json_pack("{s:s, s:o, s:o}", "name",
                    hc__args_get(&a, "name") ? hc__args_get(&a, "name")
                    : json_is_string(bname)  ? json_string_value(bname)
                                             : "sweep",
                    "base", base, "axes", axes);
    if (hc__args_has(&a, "replicas")) {
        long k;
        if ((rc = hc__parse_long(cli, "--replicas", hc__args_get(&a, "replicas"), &k)))
            goto done;
        json_object_set_new(req, "replicas", json_integer(k));
    }
    if (hc__args_has(&a, "perturbation")) {
        double e;
        if ((rc = hc__parse_double(cli, "--perturbation",
                                   hc__args_get(&a, "perturbation"), &e)))
            goto done;
        json_object_set_new(req, "replica_perturbation", json_real(e));
    }
    if ((rc = post_json(cli, "/v1/sweeps", req, &sw)))
        goto done;
    long id = (long)json_integer_value(json_object_get(sw, "id"));
    if (hc__args_has(&a, "wait")) {
        if (!(rc = sweep_wait(cli, id, &final)))
            rc = emit_sweep(cli, final, true);
    } else if (cli->json) {
        hc__print_json(sw);
    } else {
        printf("%ld\n", id);
    }
done:
    json_decref(req);
    json_decref(sw);
    json_decref(final);
    hc__args_free(&a);
    return rc;
}

/* `hertzchain sweep ...`: a subcommand, or creating a sweep. */
int hc__cmd_sweep(hc__cli *cli, int argc, char **argv)
{
    static const struct {
        const char *name;
        hc__command_fn fn;
    } subs[] = {{"show", cmd_show},     {"wait", cmd_wait},
                {"cancel", cmd_cancel}, {"delete", cmd_delete},
                {"list", cmd_list},
                {"scenes", cmd_scenes}};
    if (argc > 0)
        for (size_t i = 0; i < sizeof subs / sizeof subs[0]; i++)
            if (strcmp(argv[0], subs[i].name) == 0)
                return subs[i].fn(cli, argc - 1, argv + 1);
    return cmd_create(cli, argc, argv);
}

/* Whether the submit arguments ask for a scene (--scene NAME or
 * --scene=NAME). */
bool hc__argv_wants_scene(int argc, char **argv)
{
    for (int i = 0; i < argc; i++)
        if (strcmp(argv[i], "--scene") == 0 || strncmp(argv[i], "--scene=", 8) == 0)
            return true;
    return false;
}

/* Submits scene NAME: a spec scene as one job, a sweep scene as a sweep. */
static int submit_scene(hc__cli *cli, const char *name, const char *replicas,
                        bool wait, json_t **sweep_out)
{
    json_t *scene = NULL, *reply = NULL, *final = NULL;
    char path[256];
    snprintf(path, sizeof path, "/v1/scenes/%s", name);
    int rc = get_json(cli, path, &scene);
    if (rc) {
        if (cli->fail.http_status == 404)
            hc__failf(cli, HC__EXIT_USAGE,
                      "no scene called %s (hertzchain sweep scenes lists them)", name);
        return rc;
    }
    const char *kind = json_string_value(json_object_get(scene, "kind"));
    if (kind && strcmp(kind, "spec") == 0 && !replicas && !sweep_out) {
        if ((rc = post_json(cli, "/v1/jobs", json_object_get(scene, "body"), &reply)))
            goto done;
        long id = (long)json_integer_value(json_object_get(reply, "id"));
        if (wait) {
            /* Exactly what `submit FILE --wait` prints. */
            rc = hc__submit_wait_print(cli, id);
        } else if (cli->json) {
            hc__print_json(reply);
        } else {
            printf("%ld\n", id);
        }
        goto done;
    }
    json_t *req = json_pack("{s:s}", "scene", name);
    if (replicas)
        json_object_set_new(req, "replicas", json_integer(atol(replicas)));
    rc = post_json(cli, "/v1/sweeps", req, &reply);
    json_decref(req);
    if (rc)
        goto done;
    long id = (long)json_integer_value(json_object_get(reply, "id"));
    if (wait || sweep_out) {
        if ((rc = sweep_wait(cli, id, &final)))
            goto done;
        if (sweep_out) {
            *sweep_out = json_incref(final);
            rc = 0;
        } else {
            rc = emit_sweep(cli, final, true);
        }
    } else if (cli->json) {
        hc__print_json(reply);
    } else {
        printf("sweep %ld\n", id);
    }
done:
    json_decref(scene);
    json_decref(reply);
    json_decref(final);
    return rc;
}

/* `hertzchain submit --scene NAME [--replicas K] [--wait]`. */
int hc__cmd_submit_scene(hc__cli *cli, int argc, char **argv)
{
    static const hc__optspec opts[] = {{"scene", 0, true, false},
                                       {"replicas", 0, true, false},
                                       {"wait", 0, false, false}};
    hc__args a;
    int rc = hc__args_parse(cli, "submit", opts, 3, argc, argv, &a);
    if (rc)
        return rc;
    if (a.npos)
        rc = hc__usage(cli, "submit --scene NAME takes no spec file");
    else
        rc = submit_scene(cli, hc__args_get(&a, "scene"), hc__args_get(&a, "replicas"),
                          hc__args_has(&a, "wait"), NULL);
    hc__args_free(&a);
    return rc;
}

/* The mean over the sweep's points of a results column's means, NAN when
 * no point has it; *err (may be NULL) its error sqrt(sum stderr_i^2)/n
 * (NAN when a point has none). */
static double points_mean_err(const json_t *sw, const char *col, double *err)
{
    double sum = 0, var = 0;
    int n = 0;
    size_t i;
    const json_t *p;
    json_array_foreach(json_object_get(sw, "points"), i, p) {
        const json_t *st = json_object_get(json_object_get(p, "results"), col);
        const json_t *m = json_object_get(st, "mean"), *se = json_object_get(st, "stderr");
        if (json_is_number(m)) {
            sum += json_number_value(m);
            var += json_is_number(se) ? json_number_value(se) * json_number_value(se)
                                      : NAN;
            n++;
        }
    }
    if (err)
        *err = n ? sqrt(var) / n : NAN;
    return n ? sum / n : NAN;
}

static double points_mean(const json_t *sw, const char *col)
{
    return points_mean_err(sw, col, NULL);
}

/* A results column's mean and stderr at the point whose wall prefactor is
 * d_w. */
static double at_d_w(const json_t *sw, double d_w, const char *col, double *err)
{
    size_t i;
    const json_t *p;
    *err = NAN;
    json_array_foreach(json_object_get(sw, "points"), i, p) {
        const json_t *d = json_object_get(json_object_get(p, "derived"),
                                          "d_w_right_mm_us2_mg");
        if (json_is_number(d) && fabs(json_number_value(d) - d_w) < 1e-12) {
            const json_t *st = json_object_get(json_object_get(p, "results"), col);
            const json_t *m = json_object_get(st, "mean"), *se = json_object_get(st, "stderr");
            if (json_is_number(se))
                *err = json_number_value(se);
            return json_is_number(m) ? json_number_value(m) : NAN;
        }
    }
    return NAN;
}

/* A fit of the sweep by name, or NULL. */
static const json_t *find_fit(const json_t *sw, const char *name)
{
    size_t i;
    const json_t *f;
    json_array_foreach(json_object_get(sw, "fits"), i, f) {
        const char *fn = json_string_value(json_object_get(f, "name"));
        if (fn && strcmp(fn, name) == 0)
            return f;
    }
    return NULL;
}

/* One claim of the paper beside the measured value ± its error and whether
 * they agree: the value agrees when it lies within [lo - 2 err, hi + 2 err]
 * (lo..hi: the paper's stated value or range, with its own precision). */
static void claim(const char *paper, double x, double err, double lo, double hi,
                  const char *what)
{
    char here[96];
    if (!isfinite(x))
        snprintf(here, sizeof here, "no value");
    else if (isfinite(err))
        snprintf(here, sizeof here, "%s %.4g ± %.2g", what, x, err);
    else
        snprintf(here, sizeof here, "%s %.4g (no error)", what, x);
    const char *agree = !isfinite(x) ? "-"
                        : !isfinite(err) ? (x >= lo && x <= hi ? "yes (no error)" : "no (no error)")
                        : x >= lo - 2.0 * err && x <= hi + 2.0 * err ? "yes" : "no";
    printf("%-48s | %-34s | %s\n", paper, here, agree);
}

/* A claim about a fitted exponent: within [lo, hi] at 2 stderr, or why the
 * fit is missing. */
static void claim_fit(const char *paper, const json_t *sw, const char *name,
                      double lo, double hi)
{
    const json_t *f = find_fit(sw, name);
    if (!f || !json_is_true(json_object_get(f, "computed"))) {
        char msg[512];
        printf("%-48s | %-34s | -\n", paper,
               f ? hc__safe(msg, sizeof msg,
                            json_string_value(json_object_get(f, "message")), "?")
                 : "no such fit");
        return;
    }
    claim(paper, json_number_value(json_object_get(f, "exponent")),
          json_number_value(json_object_get(f, "exponent_stderr")), lo, hi, "exponent");
}

/* The paper's stated numbers per scene, each beside this sweep's value ±
 * its error and whether they agree at 2 errors.  The errors are
 * std/sqrt(n) over the replicas (chaotic spread included) or, with one
 * replica, a run's own (which lacks it). */
static void print_paper(const char *scene, const json_t *sw)
{
    double e;
    printf("\n%-48s | %-34s | agrees (2 errors)\n", "paper", "here");
    if (strcmp(scene, "wall-softness") == 0 || strcmp(scene, "reference-dw19") == 0) {
        double x = at_d_w(sw, 19.0, "dwell_us", &e);
        /* Read off Fig. 1: the paper gives no precision; 10 %. */
        claim("rebound delay ~1600 us for D_w = 19 (Fig. 1)", x, e, 1440, 1760, "dwell_us");
        x = points_mean_err(sw, "ke_fraction", &e);
        claim("late K/E = 5/9 = 0.556", x, e, 5.0 / 9.0, 5.0 / 9.0, "ke_fraction");
        x = points_mean_err(sw, "kappa_final", &e);
        claim("kappa(t->inf) ~ 15 % for N = 38", x, e, 0.145, 0.155, "kappa_final");
        x = points_mean_err(sw, "ke_ratio", &e);
        /* Fig. 6b shows the two "in agreement" as overlapping markers,
         * no closer than ~2 %.  With the ML temperature the ratio is
         * 1 - N wbar^2/2<K> on the same snapshots (the chain's drift), so
         * its replica error is tiny and a bare 1 would call a real 5e-4
         * drift a disagreement with the paper. */
        claim("N kT/2 = measured KE (ratio 1, Fig. 6b)", x, e, 0.98, 1.02, "ke_ratio");
        claim_fit("tau* grows as the walls soften (Fig. 4b)", sw, "tau_star_vs_rho_d_w",
                  0.0, INFINITY);
        claim_fit("sigma grows as the walls soften (Fig. 4a)", sw, "sigma_vs_rho_d_w",
                  0.0, INFINITY);
        claim_fit("impulse slope falls as the walls soften (7b)", sw,
                  "impulse_slope_vs_d_w", -INFINITY, 0.0);
    } else if (strcmp(scene, "homogeneous-materials") == 0) {
        /* A homogeneous chain's times scale with its contact time,
         * (rho D)^(2/5); the paper fits power laws (Fig. 4c-d). */
        claim_fit("tau* ~ (rho D)^(2/5) (Fig. 4d)", sw, "tau_star_vs_rho_d", 0.4, 0.4);
        claim_fit("sigma ~ (rho D)^(2/5) (Fig. 4c)", sw, "sigma_vs_rho_d", 0.4, 0.4);
        double x = points_mean_err(sw, "ke_ratio", &e);
        /* As Fig. 6b's (above): overlapping markers, ~2 %. */
        claim("N kT/2 = measured KE (ratio 1, Fig. 6d)", x, e, 0.98, 1.02, "ke_ratio");
    } else if (strncmp(scene, "chain-length", 12) == 0) {
        /* "approximately": the paper's lines have slope -1/2; +-0.05. */
        claim_fit("kappa(t->inf) ~ N^-0.5 (Fig. 5b/d)", sw, "kappa_final_vs_n", -0.55, -0.45);
    } else if (strcmp(scene, "toy-n39") == 0) {
        claim("DCT of grain 19: one band in 4000-5000 Hz", points_mean(sw, "dct_peak_hz"),
              NAN, 4000, 5000, "peak Hz");
    } else if (strcmp(scene, "toy-n40") == 0) {
        double x = points_mean(sw, "dct_peak_hz");
        claim("DCT of grain 21: bands near 4000 and 1000 Hz", x, NAN,
              x < 2500 ? 500 : 3000, x < 2500 ? 1500 : 5000, "peak Hz");
    }
}

/* The DCT bands of the first run of every point (the toy models' Fig. 10):
 * centre, extent and share of the power, from the job's results. */
static int print_dct_bands(hc__cli *cli, const json_t *sw)
{
    size_t i;
    const json_t *p;
    json_array_foreach(json_object_get(sw, "points"), i, p) {
        const json_t *job = json_object_get(json_array_get(json_object_get(p, "runs"), 0),
                                            "job_id");
        if (!json_is_integer(job))
            continue;
        char path[80];
        snprintf(path, sizeof path, "/v1/jobs/%lld/results",
                 (long long)json_integer_value(job));
        json_t *res;
        int rc = get_json(cli, path, &res);
        if (rc)
            return rc;
        size_t g;
        const json_t *d;
        json_array_foreach(json_object_get(res, "dct"), g, d) {
            printf("DCT bands of grain %lld (job %lld; centre Hz [lo-hi], share of power):\n",
                   (long long)json_integer_value(json_object_get(d, "grain")),
                   (long long)json_integer_value(job));
            size_t b;
            const json_t *band;
            json_array_foreach(json_object_get(d, "bands"), b, band)
                printf("  %7.0f  [%.0f-%.0f]  %4.1f %%\n",
                       json_number_value(json_object_get(band, "centre_hz")),
                       json_number_value(json_object_get(band, "lo_hz")),
                       json_number_value(json_object_get(band, "hi_hz")),
                       100.0 * json_number_value(json_object_get(band, "fraction")));
        }
        json_decref(res);
    }
    return 0;
}

/* `hertzchain report SCENE...`: run, wait, print table, fits and the paper's
 * numbers. */
int hc__cmd_report(hc__cli *cli, int argc, char **argv)
{
    static const hc__optspec opts[] = {{"replicas", 0, true, false}};
    hc__args a;
    int rc = hc__args_parse(cli, "report", opts, 1, argc, argv, &a);
    if (rc)
        return rc;
    if (a.npos == 0) {
        hc__args_free(&a);
        return hc__usage(cli, "report: name at least one scene (hertzchain sweep scenes)");
    }
    int worst = 0;
    for (int i = 0; i < a.npos; i++) {
        json_t *sw = NULL;
        rc = submit_scene(cli, a.pos[i], hc__args_get(&a, "replicas"), true, &sw);
        if (rc) {
            hc__args_free(&a);
            return rc;
        }
        if (cli->json) {
            hc__print_json(sw);
        } else {
            printf("==== %s ====\n", a.pos[i]);
            print_sweep(stdout, sw);
            print_paper(a.pos[i], sw);
            if (strncmp(a.pos[i], "toy-", 4) == 0 && (rc = print_dct_bands(cli, sw))) {
                json_decref(sw);
                hc__args_free(&a);
                return rc;
            }
            printf("\n");
        }
        if (sweep_exit(sw) > worst)
            worst = sweep_exit(sw);
        json_decref(sw);
    }
    hc__args_free(&a);
    return worst;
}
