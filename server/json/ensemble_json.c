/* hertzchain — the ensemble section of results.json (ensemble_json.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The aggregate is computed from the replicas' stored results.json
 * documents, not from the analyses' C structs: a section's layout is
 * analysis_json.c's business, and every scalar it writes is aggregated
 * without a list here to keep in step with it.
 */
#include "json/ensemble_json.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "json/json_build.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* STAT of the numbers at members[r] (NULL or a non-number: missing). */
static json_t *number_stat(json_t *const *members, size_t k)
{
    int ok = 1;
    json_t *values = json_array();
    double *x = malloc((k ? k : 1) * sizeof *x);
    if (!x) {
        json_decref(values);
        return NULL;
    }
    size_t n = 0;
    double sum = 0;
    for (size_t r = 0; r < k; r++) {
        const json_t *m = members[r];
        double v = m && json_is_number(m) ? json_number_value(m) : NAN;
        if (isfinite(v)) {
            x[n++] = v;
            sum += v;
            hc__json_append(&ok, values, json_real(v));
        } else {
            hc__json_append(&ok, values, json_null());
        }
    }
    double mean = n ? sum / (double)n : NAN;
    double ss = 0;
    for (size_t i = 0; i < n; i++)
        ss += (x[i] - mean) * (x[i] - mean);
    double sd = n >= 2 ? sqrt(ss / (double)(n - 1)) : NAN;
    double median = NAN;
    if (n) {
        qsort(x, n, sizeof *x, cmp_double);
        median = n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
    }
    free(x);
    json_t *o = json_object();
    hc__json_set(&ok, o, "mean", hc__json_real_or_null(mean));
    hc__json_set(&ok, o, "stderr",
                 hc__json_real_or_null(n >= 2 ? sd / sqrt((double)n) : NAN));
    hc__json_set(&ok, o, "std", hc__json_real_or_null(sd));
    hc__json_set(&ok, o, "median", hc__json_real_or_null(median));
    hc__json_set(&ok, o, "n", json_integer((json_int_t)n));
    hc__json_set(&ok, o, "values", values);
    return hc__json_built(o, ok);
}

static json_t *bool_stat(json_t *const *members, size_t k)
{
    int ok = 1;
    json_t *values = json_array();
    json_int_t t = 0, n = 0;
    for (size_t r = 0; r < k; r++) {
        const json_t *m = members[r];
        if (m && json_is_boolean(m)) {
            n++;
            t += json_is_true(m);
            hc__json_append(&ok, values, json_boolean(json_is_true(m)));
        } else {
            hc__json_append(&ok, values, json_null());
        }
    }
    json_t *o = json_object();
    hc__json_set(&ok, o, "true", json_integer(t));
    hc__json_set(&ok, o, "n", json_integer(n));
    hc__json_set(&ok, o, "values", values);
    return hc__json_built(o, ok);
}

static json_t *aggregate(json_t *const *members, size_t k, int depth);

/* Objects: the union of the replicas' keys, each aggregated (a key whose
 * members are neither numbers, booleans, objects nor arrays of objects is
 * left out: strings, reasons). */
static json_t *object_stat(json_t *const *members, size_t k, int depth)
{
    int ok = 1;
    json_t *out = json_object();
    json_t **sub = malloc((k ? k : 1) * sizeof *sub);
    if (!out || !sub) {
        free(sub);
        json_decref(out);
        return NULL;
    }
    for (size_t r = 0; r < k && ok; r++) {
        if (!members[r] || !json_is_object(members[r]))
            continue;
        const char *key;
        json_t *v;
        json_object_foreach((json_t *)members[r], key, v) {
            if (json_object_get(out, key))
                continue;
            /* A section a replica did not compute ("computed": false)
             * gives no number, whatever it carries. */
            for (size_t q = 0; q < k; q++) {
                const json_t *m = members[q];
                bool dead = m && json_is_object(m) &&
                            json_is_false(json_object_get(m, "computed")) &&
                            strcmp(key, "computed") != 0;
                sub[q] = m && json_is_object(m) && !dead
                             ? json_object_get(m, key) : NULL;
            }
            json_t *a = aggregate(sub, k, depth + 1);
            if (a)
                hc__json_set(&ok, out, key, a);
        }
    }
    free(sub);
    if (ok && json_object_size(out) == 0) {
        json_decref(out);
        return NULL;
    }
    return hc__json_built(out, ok);
}

/* An array of objects (a section's list, e.g. the dct's grains), element
 * by element; only at a section's top level. */
static json_t *array_stat(json_t *const *members, size_t k, int depth)
{
    size_t len = 0;
    for (size_t r = 0; r < k; r++)
        if (members[r] && json_is_array(members[r]) &&
            json_array_size(members[r]) > len)
            len = json_array_size(members[r]);
    if (depth > 1 || len == 0)
        return NULL;
    int ok = 1;
    json_t *out = json_array();
    json_t **sub = malloc(k * sizeof *sub);
    if (!out || !sub) {
        free(sub);
        json_decref(out);
        return NULL;
    }
    for (size_t i = 0; i < len && ok; i++) {
        for (size_t q = 0; q < k; q++)
            sub[q] = members[q] && json_is_array(members[q])
                         ? json_array_get(members[q], i) : NULL;
        json_t *a = object_stat(sub, k, depth + 1);
        hc__json_append(&ok, out, a ? a : json_null());
    }
    free(sub);
    return hc__json_built(out, ok);
}

/* The aggregate of one member over the replicas, by the first replica's
 * type that has it; NULL when there is nothing to aggregate. */
static json_t *aggregate(json_t *const *members, size_t k, int depth)
{
    const json_t *first = NULL;
    for (size_t r = 0; r < k && !first; r++)
        if (members[r] && !json_is_null(members[r]))
            first = members[r];
    if (!first)
        return NULL;
    if (json_is_number(first))
        return number_stat(members, k);
    if (json_is_boolean(first))
        return bool_stat(members, k);
    if (json_is_object(first))
        return object_stat(members, k, depth);
    if (json_is_array(first))
        return array_stat(members, k, depth);
    return NULL;
}

json_t *hc_ensemble_results_json(const hc_spec *spec,
                                 json_t *const *replicas, size_t k)
{
    if (k == 0 || !replicas[0] || !json_is_object(replicas[0]))
        return NULL;
    json_t *doc = json_deep_copy(replicas[0]);
    json_t **sub = malloc(k * sizeof *sub);
    json_t *an = json_object();
    int ok = doc && sub && an;
    size_t with = 0;
    for (size_t r = 0; r < k; r++)
        with += replicas[r] != NULL;
    for (int id = 0; ok && id < HC_ANALYSIS_COUNT; id++) {
        const char *name = hc_analysis_name(id);
        bool any = false;
        for (size_t r = 0; r < k; r++) {
            sub[r] = replicas[r] ? json_object_get(replicas[r], name) : NULL;
            any |= sub[r] != NULL;
        }
        if (!any)
            continue;
        json_t *a = aggregate(sub, k, 0);
        if (a)
            hc__json_set(&ok, an, name, a);
    }
    free(sub);
    json_t *en = json_object();
    hc__json_set(&ok, en, "replicas", json_integer((json_int_t)k));
    hc__json_set(&ok, en, "perturbation",
                 hc__json_real_or_null(spec->ensemble.perturbation));
    hc__json_set(&ok, en, "mode",
                 json_string(spec->ensemble.mode == HC_REPLICA_SCALE
                                 ? "scale" : "nudge"));
    hc__json_set(&ok, en, "with_results", json_integer((json_int_t)with));
    hc__json_set(&ok, en, "counting",
                 json_string(
                     "Every number of every analysis over the replicas: "
                     "values[r] is replica r's (null where it gave none, "
                     "e.g. a fit that did not converge); n counts only the "
                     "replicas that gave a finite number, and mean, median, "
                     "std (n - 1) and stderr = std/sqrt(n) are over those "
                     "(std and stderr null for n < 2). stderr includes the "
                     "chaotic spread between trajectories, which no single "
                     "run's own stderr can. The other sections of this "
                     "document are replica 0's (the spec itself)."));
    /* Maxwell-Boltzmann over the trajectories: a late window's excess
     * kurtosis moves between nudged trajectories by about 3x its own
     * blocking error (test_jobs_ensemble: 0.39 against 0.13 over 16 runs
     * of steel N = 38, D_w = 19), so one window's "consistent" answers
     * for that window only; whether the QEQ state is MB is this test:
     * the mean excess kurtosis over the replicas within 2 stderr of 0. */
    const json_t *ku = json_object_get(json_object_get(an, "maxwell_boltzmann"),
                                       "excess_kurtosis");
    const json_t *km = json_object_get(ku, "mean"), *kse = json_object_get(ku, "stderr");
    if (json_is_number(km) && json_is_number(kse)) {
        double m = json_number_value(km), se = json_number_value(kse);
        json_t *v = json_object();
        hc__json_set(&ok, v, "excess_kurtosis", json_real(m));
        hc__json_set(&ok, v, "excess_kurtosis_stderr", json_real(se));
        hc__json_set(&ok, v, "n", json_integer(json_integer_value(
                                      json_object_get(ku, "n"))));
        hc__json_set(&ok, v, "consistent", json_boolean(fabs(m) <= 2.0 * se));
        hc__json_set(&ok, v, "rule",
                     json_string("the late-window velocity distribution is "
                                 "Maxwell-Boltzmann over the ensemble when the "
                                 "replicas' mean excess kurtosis is within 2 "
                                 "stderr (std/sqrt(n)) of 0; a single window's "
                                 "'consistent' judges that window against its "
                                 "own error, which misses the spread between "
                                 "trajectories"));
        hc__json_set(&ok, en, "maxwell_boltzmann", v);
    }
    hc__json_set(&ok, en, "analyses", an);
    hc__json_set(&ok, doc, "ensemble", en);
    return hc__json_built(doc, ok);
}
