/* hertzchain — `hertzchain show ID` and the readable form of a job.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <math.h>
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
        hc__print_results_readable(f, results, 2);
    }
}

void hc__print_results_readable(FILE *f, const json_t *results, int indent)
{
    const json_t *ens = json_object_get(results, "ensemble");
    if (!json_is_object(ens)) {
        hc__print_readable(f, results, NULL, indent);
        /* The errors above are one trajectory's (results "uncertainties"):
         * say where the chaotic spread is measured. */
        if (json_is_string(json_object_get(results, "uncertainties")))
            fprintf(f, "note: every stderr above is this run's own (its "
                       "correlation in time included); none includes the "
                       "chaotic spread between trajectories. For that run "
                       "an ensemble: \"ensemble\": {\"replicas\": 8} in the "
                       "spec, or a sweep with --replicas K (hertzchain help "
                       "sweep)\n");
        return;
    }
    /* An ensemble: replica 0's document, then every scalar over the
     * replicas (the values themselves: --json). */
    json_t *body = json_copy((json_t *)hc__unconst(results));
    json_object_del(body, "ensemble");
    fprintf(f, "%*sreplica 0 (the spec itself):\n", indent, "");
    hc__print_readable(f, body, NULL, indent + 2);
    json_decref(body);
    hc__print_ensemble(f, results, indent);
}

/* One STAT of the ensemble section as a table row: path, mean ± stderr,
 * std and n of K; booleans as "k of n true". */
static void ensemble_row(FILE *f, const char *path, const json_t *st, long k,
                         int indent)
{
    char safe[256];
    hc__safe(safe, sizeof safe, path, "");
    const json_t *t = json_object_get(st, "true");
    long n = (long)json_integer_value(json_object_get(st, "n"));
    if (json_is_integer(t)) {
        fprintf(f, "%*s%-44s %lld of %ld true (of %ld replicas)\n", indent, "",
                safe, (long long)json_integer_value(t), n, k);
        return;
    }
    const json_t *m = json_object_get(st, "mean"), *se = json_object_get(st, "stderr"),
                 *sd = json_object_get(st, "std");
    if (n == 0) {
        fprintf(f, "%*s%-44s no replica gave a number\n", indent, "", safe);
        return;
    }
    char cell[96];
    if (json_is_number(se))
        snprintf(cell, sizeof cell, "%.6g ± %.2g", json_number_value(m),
                 json_number_value(se));
    else
        snprintf(cell, sizeof cell, "%.6g", json_number_value(m));
    fprintf(f, "%*s%-44s %-24s std %-9.3g n %ld of %ld\n", indent, "", safe,
            cell, json_is_number(sd) ? json_number_value(sd) : NAN, n, k);
}

/* Walk the aggregate: objects with "n" are STATs, other objects and
 * arrays (the dct's grains) are descended with a dotted path. */
static void ensemble_walk(FILE *f, const json_t *node, const char *path,
                          long k, int indent)
{
    if (json_is_object(node) && json_object_get(node, "n") &&
        json_object_get(node, "values")) {
        ensemble_row(f, path, node, k, indent);
        return;
    }
    char sub[256];
    if (json_is_object(node)) {
        const char *key;
        json_t *v;
        json_object_foreach((json_t *)hc__unconst(node), key, v) {
            snprintf(sub, sizeof sub, "%s%s%s", path, *path ? "." : "", key);
            ensemble_walk(f, v, sub, k, indent);
        }
    } else if (json_is_array(node)) {
        size_t i;
        json_t *v;
        json_array_foreach((json_t *)hc__unconst(node), i, v) {
            snprintf(sub, sizeof sub, "%s[%zu]", path, i);
            ensemble_walk(f, v, sub, k, indent);
        }
    }
}

void hc__print_ensemble(FILE *f, const json_t *results, int indent)
{
    const json_t *ens = json_object_get(results, "ensemble");
    if (!json_is_object(ens))
        return;
    long k = (long)json_integer_value(json_object_get(ens, "replicas"));
    const json_t *eps = json_object_get(ens, "perturbation");
    const char *mode = json_string_value(json_object_get(ens, "mode"));
    char safe[64];
    fprintf(f, "%*sensemble of %ld replicas (%s, eps %.3g): mean ± std/sqrt(n) "
               "over the replicas that gave a number (chaotic spread "
               "included):\n", indent, "", k,
            hc__safe(safe, sizeof safe, mode, "?"),
            json_is_number(eps) ? json_number_value(eps) : NAN);
    ensemble_walk(f, json_object_get(ens, "analyses"), "", k, indent + 2);
}

/* The number at key of obj, or NAN when absent or not a number. */
static double num(const json_t *obj, const char *key)
{
    const json_t *v = json_object_get(obj, key);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

/* "  label" padded to 12 display columns (labels hold τ, σ, κ: UTF-8). */
static void label_start(FILE *f, const char *label)
{
    size_t w = 0;
    for (const char *c = label; *c; c++)
        w += ((unsigned char)*c & 0xC0) != 0x80;
    fprintf(f, "  %s", label);
    for (; w < 11; w++)
        fputc(' ', f);
    fputc(' ', f);
}

/* The ensemble's STAT of section.key, or NULL (a single run, or no such
 * figure). */
static const json_t *ens_stat(const json_t *results, const char *section,
                              const char *key)
{
    const json_t *an = json_object_get(json_object_get(results, "ensemble"),
                                       "analyses");
    return json_object_get(json_object_get(an, section), key);
}

/* "  label  value ± err unit[, extra]" when value is a number; the error
 * only when it is one too. */
static void headline(FILE *f, const char *label, double value, double err,
                     const char *unit, const char *extra)
{
    if (isnan(value))
        return;
    label_start(f, label);
    fprintf(f, "%.6g", value);
    if (!isnan(err))
        fprintf(f, " ± %.2g", err);
    fprintf(f, "%s%s%s%s\n", *unit ? " " : "", unit, extra ? ", " : "",
            extra ? extra : "");
}

/* Why a section has no numbers, or NULL when it has them: not computed
 * (its message), or a fit that did not converge (its reason when the
 * results carry one). */
static const char *section_gap(const json_t *sec, char *buf, size_t cap)
{
    const char *msg = json_string_value(json_object_get(sec, "message"));
    const char *reason = json_string_value(json_object_get(sec, "reason"));
    if (json_is_false(json_object_get(sec, "computed")))
        snprintf(buf, cap, "not computed%s%s", msg || reason ? ": " : "",
                 msg ? msg : reason ? reason : "");
    else if (json_is_false(json_object_get(sec, "converged")))
        snprintf(buf, cap, "did not converge%s%s", reason || msg ? ": " : "",
                 reason ? reason : msg ? msg : "");
    else
        return NULL;
    return buf;
}

/* The physics of the paper in one screen: each headline figure of the
 * analyses that ran, with its standard error where the results give one
 * (field names of schema/api-v1.md, "Results"). */
/* An ensemble's headline: mean ± std/sqrt(n) over the replicas, n of K. */
static bool ens_headline(FILE *f, const json_t *results, const char *label,
                         const char *section, const char *key,
                         const char *unit)
{
    const json_t *st = ens_stat(results, section, key);
    if (!st)
        return false;
    long k = (long)json_integer_value(
        json_object_get(json_object_get(results, "ensemble"), "replicas"));
    char extra[64];
    long n = (long)json_integer_value(json_object_get(st, "n"));
    snprintf(extra, sizeof extra, "n %ld of %ld replicas", n, k);
    if (n == 0) {
        label_start(f, label);
        fprintf(f, "no replica gave a number (of %ld)\n", k);
        return true;
    }
    headline(f, label, num(st, "mean"), num(st, "stderr"), unit, extra);
    return true;
}

static void print_headlines(FILE *f, const json_t *results)
{
    char why[640], extra[64];
    const json_t *erfc = json_object_get(results, "erfc_fit");
    if (json_is_object(json_object_get(results, "ensemble"))) {
        /* Every ± is std/sqrt(n) over the replicas. */
        ens_headline(f, results, "τ*:", "erfc_fit", "tau_star_us", "µs");
        ens_headline(f, results, "σ:", "erfc_fit", "sigma_us", "µs");
        ens_headline(f, results, "late K/E:", "energy_partition",
                     "ke_fraction", "");
        ens_headline(f, results, "κ_final:", "ke_fluctuation", "kappa_final",
                     "");
        ens_headline(f, results, "kT:", "maxwell_boltzmann", "kt_j", "J");
        ens_headline(f, results, "kT ratio:", "maxwell_boltzmann", "ke_ratio",
                     "(N kT/2 over mean K)");
        ens_headline(f, results, "dwell:", "wall_rebound", "dwell_us", "µs");
        return;
    }
    if (json_is_object(erfc)) {
        if (section_gap(erfc, why, sizeof why)) {
            char safe[1024];
            label_start(f, "erfc fit:");
            fprintf(f, "%s\n", hc__safe(safe, sizeof safe, why, ""));
        } else {
            const json_t *se = json_object_get(erfc, "stderr");
            snprintf(extra, sizeof extra, "R² %.4f", num(erfc, "r2"));
            headline(f, "τ*:", num(erfc, "tau_star_us"),
                     num(se, "tau_star_us"), "µs", extra);
            headline(f, "σ:", num(erfc, "sigma_us"), num(se, "sigma_us"),
                     "µs", NULL);
        }
    }
    const json_t *ep = json_object_get(results, "energy_partition");
    if (json_is_object(ep) && !section_gap(ep, why, sizeof why))
        headline(f, "late K/E:", num(ep, "ke_fraction"),
                 num(ep, "ke_fraction_stderr"), "", NULL);
    const json_t *kf = json_object_get(results, "ke_fluctuation");
    if (json_is_object(kf) && !section_gap(kf, why, sizeof why))
        headline(f, "κ_final:", num(kf, "kappa_final"),
                 num(kf, "kappa_stderr"), "", NULL);
    const json_t *mb = json_object_get(results, "maxwell_boltzmann");
    if (json_is_object(mb) && !section_gap(mb, why, sizeof why)) {
        if (isnan(num(mb, "kt_stderr_j")))
            snprintf(extra, sizeof extra, "kT %.4g J", num(mb, "kt_j"));
        else
            snprintf(extra, sizeof extra, "kT %.4g ± %.2g J", num(mb, "kt_j"),
                     num(mb, "kt_stderr_j"));
        headline(f, "kT ratio:", num(mb, "ke_ratio"),
                 num(mb, "ke_ratio_stderr"), "(N kT/2 over mean K)",
                 isnan(num(mb, "kt_j")) ? NULL : extra);
    }
    const json_t *wr = json_object_get(results, "wall_rebound");
    if (json_is_object(wr) && !section_gap(wr, why, sizeof why))
        headline(f, "dwell:", num(wr, "dwell_us"), NAN, "µs", NULL);
    size_t i;
    const json_t *d;
    json_array_foreach(json_object_get(results, "dct"), i, d) {
        if (section_gap(d, why, sizeof why))
            continue;
        char label[32];
        snprintf(label, sizeof label, "DCT g%lld:",
                 (long long)json_integer_value(json_object_get(d, "grain")));
        headline(f, label, num(d, "peak_hz"), NAN, "Hz (peak)", NULL);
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
    const json_t *ens = json_object_get(results, "ensemble");
    if (json_is_object(ens))
        fprintf(f, "  ensemble:   %lld replicas; every ± below is std/sqrt(n) "
                   "over them\n",
                (long long)json_integer_value(json_object_get(ens, "replicas")));
    print_headlines(f, results);
    /* Every other section is an analysis; name them with their outcome. */
    bool any = false;
    json_object_foreach((json_t *)hc__unconst(results), k, v) {
        if (strcmp(k, "energy") == 0 || strcmp(k, "intervals_us") == 0 ||
            strcmp(k, "ensemble") == 0 ||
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
