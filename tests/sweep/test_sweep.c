/* Sweeps: expansion of a product of axes (paths moving together, the first
 * axis slowest), replicas (kick velocities scaled by 1 + k·eps, replica 0
 * untouched), explicit lists, every request error with its field, the
 * derived quantities against the paper's numbers, the table as JSON and
 * CSV, and the power-law fits on synthetic results of a known exponent.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "hc_config.h"
#include "hertzchain/material.h"
#include "hertzchain/spec.h"
#include "json/ensemble_json.h"
#include "json/spec_json.h"
#include "jobs/jobs.h"
#include "sweep/scenes.h"
#include "sweep/sweep.h"
#include "sweep/sweep_internal.h"

/* cmocka 1.1 has only a float comparison: doubles to within eps. */
#define assert_double_equal(a, b, eps)                                        \
    do {                                                                      \
        double a_ = (a), b_ = (b);                                            \
        if (!(fabs(a_ - b_) <= (eps)))                                        \
            fail_msg("%s = %.17g, expected %.17g within %g", #a, a_, b_,      \
                     (double)(eps));                                          \
    } while (0)

static json_t *parse(const char *text)
{
    json_error_t jerr;
    json_t *j = json_loads(text, 0, &jerr);
    if (!j)
        fail_msg("bad test JSON: %s at %d:%d", jerr.text, jerr.line, jerr.column);
    return j;
}

#define BASE_STEEL                                                            \
    "{\"chain\": {\"n\": 38, \"radius_mm\": 6.0, \"material\": "              \
    "\"stainless_steel\"}, \"t_end_us\": 1000, \"tolerance\": 1e-4}"

/* Request text -> expansion; fails the test on any error. */
static hc_sweep_expansion *expand_ok(const char *text)
{
    json_t *j = parse(text);
    hc_sweep_request *req = NULL;
    hc_error err;
    int rc = hc_sweep_request_from_json(j, &req, &err);
    if (rc != HC_OK)
        fail_msg("request rejected: %s", err.message);
    hc_sweep_expansion *ex = NULL;
    rc = hc_sweep_expand(req, &ex, &err);
    if (rc != HC_OK)
        fail_msg("expansion failed: %s", err.message);
    hc_sweep_request_free(req);
    json_decref(j);
    return ex;
}

/* Request text -> the error (request or expansion stage). */
static hc_error expand_err(const char *text)
{
    json_t *j = parse(text);
    hc_sweep_request *req = NULL;
    hc_sweep_expansion *ex = NULL;
    hc_error err;
    hc_error_clear(&err);
    if (hc_sweep_request_from_json(j, &req, &err) == HC_OK) {
        assert_non_null(req);
        if (hc_sweep_expand(req, &ex, &err) == HC_OK)
            fail_msg("expected an error for %s", text);
        assert_null(ex);
    } else {
        assert_null(req);
    }
    hc_sweep_request_free(req);
    json_decref(j);
    assert_int_not_equal(err.code, HC_OK);
    return err;
}

static double spec_number(const json_t *spec, const char *a, const char *b,
                          const char *c)
{
    const json_t *v = json_object_get(spec, a);
    if (b)
        v = json_object_get(v, b);
    if (c)
        v = json_object_get(v, c);
    assert_true(json_is_number(v));
    return json_number_value(v);
}

/* Two axes make a product; the two wall paths of one axis move together;
 * the first axis varies slowest; every point spec is a valid v1 spec. */
static void test_product_of_axes(void **state)
{
    (void)state;
    hc_sweep_expansion *ex = expand_ok(
        "{\"name\": \"dw x n\", \"base\": " BASE_STEEL ", \"axes\": ["
        "{\"paths\": [\"walls.left.d_prefactor\", \"walls.right.d_prefactor\"],"
        " \"values\": [0.5, 5, 19]},"
        "{\"paths\": [\"chain.n\"], \"values\": [38, 76]}]}");
    assert_int_equal(ex->n_points, 6);
    assert_int_equal(ex->n_runs, 6);
    assert_int_equal(ex->replicas, 1);
    assert_string_equal(ex->axis_labels[0],
                        "walls.left.d_prefactor+walls.right.d_prefactor");
    assert_string_equal(ex->axis_labels[1], "chain.n");
    const double dw[] = {0.5, 0.5, 5, 5, 19, 19};
    const int n[] = {38, 76, 38, 76, 38, 76};
    hc_spec *s = malloc(sizeof *s);
    for (size_t p = 0; p < 6; p++) {
        const json_t *spec = ex->runs[p].spec;
        assert_int_equal(ex->runs[p].point, p);
        assert_int_equal(ex->runs[p].replica, 0);
        assert_double_equal(spec_number(spec, "walls", "left", "d_prefactor"),
                            dw[p], 0);
        assert_double_equal(spec_number(spec, "walls", "right", "d_prefactor"),
                            dw[p], 0);
        assert_true(json_is_integer(json_object_get(
            json_object_get(spec, "chain"), "n")));
        assert_int_equal((int)spec_number(spec, "chain", "n", NULL), n[p]);
        /* The point's values are the axis values, in axis order. */
        assert_double_equal(json_number_value(json_array_get(ex->points[p].values, 0)),
                            dw[p], 0);
        assert_int_equal(json_integer_value(json_array_get(ex->points[p].values, 1)),
                         n[p]);
        hc_error err;
        assert_int_equal(hc_spec_from_json(spec, s, &err), HC_OK);
        /* Derived: D_w as given, rho of steel (7.82) times it. */
        const hc_sweep_derived *d = &ex->points[p].derived;
        assert_int_equal(d->n, n[p]);
        assert_double_equal(d->d_w_left, dw[p], 0);
        assert_double_equal(d->rho_d_w_right, 7.82 * dw[p], 1e-12);
        assert_false(d->homogeneous);
        /* rho D of steel grains as printed in the paper's table. */
        assert_double_equal(d->rho_d, 0.0551, 0.0551 * 0.01);
        /* Names carry the values so that the jobs are recognisable. */
        const char *name = json_string_value(json_object_get(spec, "name"));
        assert_non_null(strstr(name, "dw x n ["));
        assert_non_null(strstr(name, "walls.left.d_prefactor="));
    }
    free(s);
    hc_sweep_expansion_free(ex);
}

/* Replicas (default "nudge"): replica k gives the middle grain (n+1)/2 an
 * extra k·eps·v_ref toward the right wall; replica 0 is the point itself.
 * "scale" multiplies every kick by 1 + k·eps, including the default kick
 * of a base that gives none. */
static void test_replicas(void **state)
{
    (void)state;
    hc_sweep_expansion *ex = expand_ok(
        "{\"name\": \"rep\", \"base\": " BASE_STEEL ", \"axes\": ["
        "{\"paths\": [\"walls.left.d_prefactor\", \"walls.right.d_prefactor\"],"
        " \"values\": [5, 19]}], \"replicas\": 3, \"replica_perturbation\": 1e-6}");
    /* One ensemble job per point, its replicas by hc_spec_replica. */
    assert_int_equal(ex->n_points, 2);
    assert_int_equal(ex->n_runs, 2);
    assert_int_equal(ex->replicas, 1);
    assert_int_equal(ex->ensemble_replicas, 3);
    hc_spec *s = malloc(sizeof *s), *pt = malloc(sizeof *pt);
    for (size_t r = 0; r < 6; r++) {
        assert_int_equal(ex->runs[r / 3].point, r / 3);
        hc_error err;
        assert_int_equal(hc_spec_from_json(ex->runs[r / 3].spec, pt, &err), HC_OK);
        assert_int_equal(pt->ensemble.replicas, 3);
        assert_double_equal(pt->ensemble.perturbation, 1e-6, 0);
        assert_int_equal(pt->ensemble.mode, HC_REPLICA_NUDGE);
        assert_int_equal(hc_spec_replica(pt, pt->ensemble.mode, (int)(r % 3),
                                         pt->ensemble.perturbation, s, &err), HC_OK);
        double k = (double)(r % 3);
        /* The paper's kick is untouched. */
        assert_int_equal(s->kicks[0].grain, 1);
        assert_double_equal(s->kicks[0].velocity_mm_us, HC_PAPER_V0_MM_US, 0);
        if (r % 3 == 0) {
            assert_null(json_object_get(ex->runs[r / 3].spec, "kicks"));
            assert_int_equal(s->n_kicks, 1);
        } else {
            assert_int_equal(s->n_kicks, 2);
            assert_int_equal(s->kicks[1].grain, 19);
            assert_double_equal(s->kicks[1].velocity_mm_us,
                                k * 1e-6 * HC_PAPER_V0_MM_US, 1e-25);
        }
    }
    hc_sweep_expansion_free(ex);

    ex = expand_ok(
        "{\"name\": \"rep\", \"base\": " BASE_STEEL ", \"replicas\": 3,"
        " \"replica_perturbation\": 1e-6, \"replica_mode\": \"scale\"}");
    assert_int_equal(ex->n_runs, 1);
    for (size_t r = 0; r < 3; r++) {
        hc_error err;
        assert_int_equal(hc_spec_from_json(ex->runs[0].spec, pt, &err), HC_OK);
        assert_int_equal(pt->ensemble.mode, HC_REPLICA_SCALE);
        assert_int_equal(hc_spec_replica(pt, pt->ensemble.mode, (int)r,
                                         pt->ensemble.perturbation, s, &err), HC_OK);
        assert_int_equal(s->n_kicks, 1);
        assert_double_equal(s->kicks[0].velocity_mm_us,
                            HC_PAPER_V0_MM_US * (1.0 + (double)r * 1e-6),
                            HC_PAPER_V0_MM_US * 1e-15);
    }
    hc_sweep_expansion_free(ex);

    /* Two-ended kicks (the toy model): the middle grain 20 of 39 is nudged
     * by eps times the largest kick speed; in scale mode both kicks scale,
     * signs kept. */
    ex = expand_ok(
        "{\"name\": \"toy\", \"base\": {\"chain\": {\"n\": 39}, \"t_end_us\": 100,"
        " \"kicks\": [{\"grain\": 1, \"velocity_mm_us\": 1e-4},"
        "             {\"grain\": 39, \"velocity_mm_us\": -2e-4}]}, \"replicas\": 2}");
    hc_error err;
    assert_int_equal(hc_spec_from_json(ex->runs[0].spec, pt, &err), HC_OK);
    assert_int_equal(hc_spec_replica(pt, pt->ensemble.mode, 1,
                                     pt->ensemble.perturbation, s, &err), HC_OK);
    assert_int_equal(s->n_kicks, 3);
    assert_int_equal(s->kicks[2].grain, 20);
    assert_double_equal(s->kicks[2].velocity_mm_us,
                        2e-4 * HC_SWEEP_DEFAULT_PERTURBATION, 1e-25);
    hc_sweep_expansion_free(ex);
    ex = expand_ok(
        "{\"name\": \"toy\", \"base\": {\"chain\": {\"n\": 39}, \"t_end_us\": 100,"
        " \"kicks\": [{\"grain\": 1, \"velocity_mm_us\": 1e-4},"
        "             {\"grain\": 39, \"velocity_mm_us\": -1e-4}]}, \"replicas\": 2,"
        " \"replica_mode\": \"scale\"}");
    assert_int_equal(hc_spec_from_json(ex->runs[0].spec, pt, &err), HC_OK);
    assert_int_equal(hc_spec_replica(pt, pt->ensemble.mode, 1,
                                     pt->ensemble.perturbation, s, &err), HC_OK);
    assert_int_equal(s->n_kicks, 2);
    assert_double_equal(s->kicks[1].velocity_mm_us,
                        -1e-4 * (1.0 + HC_SWEEP_DEFAULT_PERTURBATION), 1e-20);
    hc_sweep_expansion_free(ex);
    free(s);
    free(pt);
}

/* An explicit list: one point per spec, its own name kept; homogeneous
 * chains are recognised and their rho D matches the paper's table. */
static void test_explicit_list(void **state)
{
    (void)state;
    hc_sweep_expansion *ex = expand_ok(
        "{\"name\": \"two\", \"specs\": ["
        "{\"name\": \"diamond\", \"chain\": {\"n\": 38, \"material\": \"diamond\"},"
        " \"t_end_us\": 100},"
        "{\"chain\": {\"n\": 20, \"material\": \"silicone_rubber\"}, \"t_end_us\": 100,"
        " \"walls\": {\"left\": {\"absent\": true}}}]}");
    assert_int_equal(ex->n_points, 2);
    /* One pseudo-axis: the specs' names. */
    assert_int_equal(ex->n_axes, 1);
    assert_string_equal(ex->axis_labels[0], "name");
    assert_string_equal(json_string_value(json_array_get(ex->points[1].values, 0)),
                        "two [1]");
    assert_string_equal(json_string_value(json_object_get(ex->runs[0].spec, "name")),
                        "diamond");
    assert_string_equal(json_string_value(json_object_get(ex->runs[1].spec, "name")),
                        "two [1]");
    assert_true(ex->points[0].derived.homogeneous);
    assert_double_equal(ex->points[0].derived.rho_d,
                        hc_material_paper_rho_d("diamond"), 0.00415 * 0.01);
    /* A homogeneous wall's D equals the grains' D (the paper's D_g = D_w). */
    assert_double_equal(ex->points[0].derived.d_w_left, ex->points[0].derived.d_grain,
                        1e-15);
    assert_false(ex->points[1].derived.homogeneous);
    assert_true(isnan(ex->points[1].derived.d_w_left));
    assert_double_equal(ex->points[1].derived.rho_d, 52.4, 52.4 * 0.01);
    hc_sweep_expansion_free(ex);
}

/* chain.material takes names or objects; walls switch kind cleanly. */
static void test_material_values_and_wall_kinds(void **state)
{
    (void)state;
    hc_sweep_expansion *ex = expand_ok(
        "{\"name\": \"m\", \"base\": {\"chain\": {\"n\": 10}, \"t_end_us\": 100,"
        " \"walls\": {\"left\": {\"material\": \"rubber_hard\"},"
        "             \"right\": {\"material\": \"rubber_hard\"}}},"
        " \"axes\": [{\"paths\": [\"chain.material\"], \"values\": [\"diamond\","
        "   {\"youngs_modulus_gpa\": 193, \"poisson_ratio\": 0.305, \"density_mg_mm3\": 7.82}]},"
        "  {\"paths\": [\"walls.left.d_prefactor\", \"walls.right.d_prefactor\"],"
        "   \"values\": [19]}]}");
    assert_int_equal(ex->n_points, 2);
    for (size_t p = 0; p < 2; p++) {
        const json_t *left = json_object_get(json_object_get(ex->runs[p].spec, "walls"),
                                             "left");
        /* The axis' d_prefactor replaced the base's material wall. */
        assert_int_equal(json_object_size(left), 1);
        assert_double_equal(json_number_value(json_object_get(left, "d_prefactor")), 19,
                            0);
    }
    /* The custom steel object gives steel's D: 0.0071 of the paper. */
    assert_double_equal(ex->points[1].derived.d_grain, 0.0071, 0.0071 * 0.01);
    assert_double_equal(ex->points[0].derived.rho_mg_mm3, 3.52, 1e-12);
    hc_sweep_expansion_free(ex);
}

#define ASSERT_ERR(text, field_, needle)                                      \
    do {                                                                      \
        hc_error e_ = expand_err(text);                                       \
        assert_string_equal(e_.field, field_);                                \
        if (!strstr(e_.message, needle))                                      \
            fail_msg("message \"%s\" lacks \"%s\"", e_.message, needle);      \
        /* Every message starts with the field it names. */                   \
        assert_true(strncmp(e_.message, field_, strlen(field_)) == 0);       \
    } while (0)

static void test_errors_name_the_field(void **state)
{
    (void)state;
    ASSERT_ERR("{\"name\": \"x\", \"base\": " BASE_STEEL ", \"axes\": ["
               "{\"paths\": [\"chain.n\", \"chain.colour\"], \"values\": [1]}]}",
               "/axes/0/paths/1", "/axes/0/paths/1: unknown path chain.colour");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"axes\": [{\"paths\": [\"chain.radius_mm\"],"
               " \"values\": [6]}, {\"paths\": [\"chain.n\"], \"values\": [38, \"many\"]}]}",
               "/axes/1/values/1", "chain.n takes an integer");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"axes\": [{\"paths\": [\"chain.n\"],"
               " \"values\": [38.5]}]}",
               "/axes/0/values/0", "integer");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"axes\": [{\"paths\": [\"chain.material\"],"
               " \"values\": [7]}]}",
               "/axes/0/values/0", "material name or a material object");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"axes\": [{\"paths\": [], \"values\": [1]}]}",
               "/axes/0/paths", "non-empty");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"axes\": [{\"paths\": [\"chain.n\"]}]}",
               "/axes/0/values", "required");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"axes\": [{\"paths\": [\"walls.left\"],"
               " \"values\": [{\"absent\": true}]}, {\"paths\": [\"walls.left.d_prefactor\"],"
               " \"values\": [1]}]}",
               "/axes/1/paths/0", "overlaps walls.left");
    ASSERT_ERR("{\"name\": \"x\"}", "/base", "required");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"specs\": [" BASE_STEEL "]}", "/specs",
               "not both");
    ASSERT_ERR("{\"base\": 3}", "/base", "v1 job spec object");
    ASSERT_ERR("{\"specs\": []}", "/specs", "non-empty");
    ASSERT_ERR("{\"specs\": [" BASE_STEEL ", 4]}", "/specs/1", "object");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"replicas\": 0}", "/replicas", "1 to");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"replica_perturbation\": -1}",
               "/replica_perturbation", "0 to");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"replicas\": 2, \"replica_perturbation\": 0}",
               "/replica_perturbation", "> 0");
    ASSERT_ERR("{\"name\": 5, \"base\": " BASE_STEEL "}", "/name", "string");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"replica_mode\": \"shake\"}",
               "/replica_mode", "nudge");

    /* More than the limit: 101 x 100 = 10100 points; the message gives it. */
    {
        json_t *j = parse("{\"base\": " BASE_STEEL ", \"axes\": []}");
        json_t *axes = json_object_get(j, "axes");
        const char *paths[] = {"chain.radius_mm", "t_end_us"};
        for (int a = 0; a < 2; a++) {
            json_t *vals = json_array();
            for (int i = 0; i < (a ? 100 : 101); i++)
                json_array_append_new(vals, json_real(1.0 + i));
            json_array_append_new(axes, json_pack("{s:[s], s:o}", "paths", paths[a],
                                                  "values", vals));
        }
        hc_sweep_request *req = NULL;
        hc_error err;
        assert_int_equal(hc_sweep_request_from_json(j, &req, &err), HC_EINVAL);
        assert_string_equal(err.field, "/axes");
        assert_non_null(strstr(err.message, "10000"));
        json_decref(j);
    }

    /* A bad point is reported with its index and the axis value at fault,
     * before anything is stored. */
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"axes\": [{\"paths\": "
               "[\"walls.left.d_prefactor\", \"walls.right.d_prefactor\"],"
               " \"values\": [0.5, 5, -1]}]}",
               "/axes/0/values/2", "point 2");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"axes\": [{\"paths\": [\"chain.n\"],"
               " \"values\": [38, 0]}, {\"paths\": [\"chain.radius_mm\"], \"values\": [6, 3]}]}",
               "/axes/0/values/1", "point 2: /chain/n");
    ASSERT_ERR("{\"base\": " BASE_STEEL ", \"axes\": [{\"paths\": [\"chain.material\"],"
               " \"values\": [\"diamond\", \"unobtainium\"]}]}",
               "/axes/0/values/1", "unknown material");
    /* A fault of the base itself points into the base. */
    ASSERT_ERR("{\"base\": {\"chain\": {\"n\": 38}, \"t_end_us\": -5},"
               " \"axes\": [{\"paths\": [\"chain.n\"], \"values\": [10]}]}",
               "/base/t_end_us", "point 0");
    ASSERT_ERR("{\"specs\": [" BASE_STEEL ", {\"chain\": {\"n\": 0}, \"t_end_us\": 1}]}",
               "/specs/1/chain/n", "point 1");
}

/* Every variable path exists in the v1 schema (following $ref, oneOf). */
static int schema_has(json_t *schema, json_t *node, const char *path)
{
    const char *dot = strchr(path, '.');
    size_t len = dot ? (size_t)(dot - path) : strlen(path);
    json_t *ref = json_object_get(node, "$ref");
    if (ref)
        node = json_object_get(json_object_get(schema, "$defs"),
                               json_string_value(ref) + strlen("#/$defs/"));
    json_t *alts = json_object_get(node, "oneOf");
    if (alts) {
        size_t i;
        json_t *alt;
        json_array_foreach(alts, i, alt) if (schema_has(schema, alt, path)) return 1;
        return 0;
    }
    json_t *props = json_object_get(node, "properties");
    json_t *child = NULL;
    const char *key;
    json_t *v;
    json_object_foreach(props, key, v) if (strlen(key) == len &&
                                           strncmp(key, path, len) == 0) child = v;
    if (!child)
        return 0;
    return dot ? schema_has(schema, child, dot + 1) : 1;
}

static void test_paths_match_schema(void **state)
{
    (void)state;
    json_error_t jerr;
    json_t *schema = json_load_file(HC_SOURCE_SCHEMA_DIR "/job-spec-v1.schema.json", 0,
                                    &jerr);
    assert_non_null(schema);
    size_t i = 0;
    for (const char *p; (p = hc__sweep_path_at(i)); i++)
        if (!schema_has(schema, schema, p))
            fail_msg("sweep path %s is not in the v1 schema", p);
    assert_true(i > 20);
    json_decref(schema);
}

/* A results.json as the daemon writes it, with only the fields the table
 * reads; computed false hides a section's numbers. */
static json_t *fake_results(double tau, double sigma, double kappa,
                            bool kappa_computed, double slope)
{
    return json_pack("{s:{s:b, s:f, s:f, s:f}, s:{s:b, s:f},"
                     " s:{s:b, s:{s:b, s:f}, s:{s:b, s:f}}}",
                     "erfc_fit", "computed", 1, "tau_star_us", tau, "sigma_us",
                     sigma, "r2", 0.9, "ke_fluctuation", "computed",
                     kappa_computed, "kappa_final", kappa, "wall_impulse",
                     "computed", 1, "left", "computed", 1, "slope", slope,
                     "right", "computed", 1, "slope", slope);
}

/* A sweep's point is one ensemble job: its results.json from the k
 * replicas' (reps[0 … k-1], NULL for one without results) as the runner
 * makes it (hc_ensemble_results_json, replica 0's document with the
 * ensemble section).  New reference. */
static json_t *ensemble_of(const hc_sweep_expansion *ex, size_t p,
                           json_t *const *reps, int k)
{
    hc_spec *s = malloc(sizeof *s);
    hc_error err;
    assert_int_equal(hc_spec_from_json(ex->runs[p].spec, s, &err), HC_OK);
    assert_int_equal(s->ensemble.replicas, k);
    json_t *doc = hc_ensemble_results_json(s, reps, (size_t)k);
    free(s);
    assert_non_null(doc);
    return doc;
}

static size_t col(const char *name)
{
    size_t n;
    const hc_sweep_column *c = hc_sweep_columns(&n);
    for (size_t i = 0; i < n; i++)
        if (strcmp(c[i].name, name) == 0)
            return i;
    fail_msg("no column %s", name);
    return 0;
}

/* Mean and sample std over replicas; missing and uncomputed values are
 * left out and counted; JSON and CSV carry the same numbers. */
static void test_table(void **state)
{
    (void)state;
    hc_sweep_expansion *ex = expand_ok(
        "{\"name\": \"t\", \"base\": " BASE_STEEL ", \"axes\": ["
        "{\"paths\": [\"walls.left.d_prefactor\", \"walls.right.d_prefactor\"],"
        " \"values\": [5, 19]}, {\"paths\": [\"record.grain_velocities\"], \"values\": "
        "[[19, 21]]}], \"replicas\": 3}");
    assert_int_equal(ex->n_runs, 2);
    json_t *reps[6] = {
        fake_results(10, 1, 0.2, true, 1e-3), fake_results(12, 2, 0.3, true, 1e-3),
        fake_results(14, 3, 0.4, false, 1e-3),
        fake_results(100, 7, 0.1, true, 2e-3), NULL, NULL};
    json_t *res[2] = {ensemble_of(ex, 0, reps, 3), ensemble_of(ex, 1, reps + 3, 3)};
    size_t ncol;
    hc_sweep_columns(&ncol);
    hc_sweep_stat *st = calloc(ncol, sizeof *st);
    hc_sweep_point_stats(ex, 0, res, st);
    assert_int_equal(st[col("tau_star_us")].n, 3);
    assert_double_equal(st[col("tau_star_us")].mean, 12.0, 1e-12);
    assert_double_equal(st[col("tau_star_us")].std, 2.0, 1e-12);
    assert_double_equal(st[col("tau_star_us")].median, 12.0, 0);
    /* The error of the mean over replicas: std / sqrt(n). */
    assert_double_equal(st[col("tau_star_us")].stderr, 2.0 / sqrt(3.0), 1e-12);
    assert_string_equal(st[col("tau_star_us")].stderr_from, "replicas");
    /* The third replica's kappa was not computed: two values. */
    assert_int_equal(st[col("kappa_final")].n, 2);
    assert_double_equal(st[col("kappa_final")].mean, 0.25, 1e-12);
    assert_double_equal(st[col("kappa_final")].std, sqrt(0.005), 1e-12);
    assert_double_equal(st[col("kappa_final")].median, 0.25, 1e-15);
    assert_int_equal(st[col("dwell_us")].n, 0);
    assert_true(isnan(st[col("dwell_us")].mean));
    hc_sweep_point_stats(ex, 1, res, st);
    assert_int_equal(st[col("tau_star_us")].n, 1);
    assert_double_equal(st[col("tau_star_us")].mean, 100.0, 0);
    assert_true(isnan(st[col("tau_star_us")].std));
    /* One replica whose results carry no stderr: no error at all. */
    assert_true(isnan(st[col("tau_star_us")].stderr));
    assert_null(st[col("tau_star_us")].stderr_from);

    json_t *table = hc_sweep_table_json(ex, res);
    assert_int_equal(json_array_size(table), 2);
    json_t *row0 = json_array_get(table, 0);
    json_t *tau = json_object_get(json_object_get(row0, "results"), "tau_star_us");
    assert_double_equal(json_real_value(json_object_get(tau, "mean")), 12.0, 1e-12);
    assert_double_equal(json_real_value(json_object_get(tau, "std")), 2.0, 1e-12);
    assert_true(json_is_null(json_object_get(
        json_object_get(json_object_get(json_array_get(table, 1), "results"),
                        "tau_star_us"),
        "std")));
    assert_double_equal(
        json_number_value(json_object_get(json_object_get(row0, "values"),
                                          "walls.left.d_prefactor+walls.right.d_prefactor")),
        5, 0);
    assert_double_equal(json_number_value(json_object_get(
                            json_object_get(row0, "derived"), "rho_d_w_left_us2_mm2")),
                        7.82 * 5, 1e-9);
    json_decref(table);

    char *csv = hc_sweep_table_csv(ex, res);
    assert_non_null(csv);
    /* Header: point, the axes, the derived columns, X and X_std. */
    assert_true(strncmp(csv, "point,walls.left.d_prefactor+walls.right.d_prefactor,"
                             "record.grain_velocities,n,rho_d_us2_mm2,", 86) == 0);
    assert_non_null(strstr(csv, ",tau_star_us,tau_star_us_stderr,tau_star_us_std,"
                                "tau_star_us_median,"));
    char *line1 = strstr(csv, "\r\n") + 2;
    /* An array value is written as compact JSON, quoted for its comma. */
    assert_true(strncmp(line1, "0,5,\"[19,21]\",38,", 17) == 0);
    /* Count the cells of the header and of each row: all equal. */
    size_t cells[3] = {0, 0, 0};
    int line = 0;
    bool quoted = false;
    for (const char *c = csv; *c && line < 3; c++) {
        if (*c == '"')
            quoted = !quoted;
        else if (*c == ',' && !quoted)
            cells[line]++;
        else if (*c == '\n')
            line++;
    }
    assert_int_equal(line, 3);
    assert_int_equal(cells[0], cells[1]);
    assert_int_equal(cells[0], cells[2]);
    /* Row 0's tau: 12, its stderr 2/sqrt 3, its std 2, its median 12. */
    assert_non_null(strstr(line1, ",12,1.154700538,2,12,"));
    free(csv);

    for (int i = 0; i < 6; i++)
        json_decref(reps[i]);
    json_decref(res[0]);
    json_decref(res[1]);
    free(st);
    hc_sweep_expansion_free(ex);
}

/* The i-th CSV cell (0-based) of a line, RFC 4180 quotes removed, into
 * out.  Returns false past the line's end. */
static bool csv_cell(const char *line, size_t i, char *out, size_t cap)
{
    size_t k = 0, n = 0;
    bool quoted = false;
    for (const char *c = line; *c; c++) {
        if (quoted) {
            if (*c == '"' && c[1] == '"') {
                c++;
            } else if (*c == '"') {
                quoted = false;
                continue;
            }
        } else if (*c == '"') {
            quoted = true;
            continue;
        } else if (*c == ',' || *c == '\r') {
            if (k++ == i) {
                out[n] = '\0';
                return true;
            }
            if (*c == '\r')
                return false;
            continue;
        }
        if (k == i && n + 1 < cap)
            out[n++] = *c;
    }
    return false;
}

/* Text cells a spreadsheet would evaluate (=, +, -, @, TAB, CR first) are
 * led by "'" (OWASP's advice against CSV injection); numbers, negative ones
 * and exponents included, and ordinary text are written as they are. */
static void test_csv_neutralises_formulas(void **state)
{
    (void)state;
    static const char *const names[][2] = {
        {"=1+1", "'=1+1"},
        {"@SUM(A1:A9)", "'@SUM(A1:A9)"},
        {"+cmd|' /C calc'!A0", "'+cmd|' /C calc'!A0"},
        {"-2+3", "'-2+3"},
        {"=HYPERLINK(\\\"http://x\\\"),\\\"y\\\"", "'=HYPERLINK(\"http://x\"),\"y\""},
        {"\\tSUM", "'\tSUM"},
        {"-1.5e-3", "-1.5e-3"},
        {"steel, N=38", "steel, N=38"},
    };
    const size_t n = sizeof names / sizeof names[0];
    char text[2048];
    size_t len = (size_t)snprintf(text, sizeof text,
        "{\"name\": \"csv\", \"base\": " BASE_STEEL ", \"axes\": ["
        "{\"paths\": [\"name\"], \"values\": [");
    for (size_t i = 0; i < n; i++)
        len += (size_t)snprintf(text + len, sizeof text - len, "%s\"%s\"",
                                i ? ", " : "", names[i][0]);
    snprintf(text + len, sizeof text - len, "]}]}");
    hc_sweep_expansion *ex = expand_ok(text);
    assert_int_equal(ex->n_runs, n);
    /* Negative impulse slopes: their mean must stay a number. */
    json_t **res = calloc(n, sizeof *res);
    for (size_t i = 0; i < n; i++)
        res[i] = fake_results(10, 1, 0.2, true, -2.5e-3);
    char *csv = hc_sweep_table_csv(ex, res);
    assert_non_null(csv);
    size_t slope_cell = 0;
    char cell[256];
    for (size_t c = 0; csv_cell(csv, c, cell, sizeof cell); c++)
        if (strcmp(cell, "impulse_slope_right_kn") == 0)
            slope_cell = c;
    assert_true(slope_cell > 0);
    const char *line = csv;
    for (size_t i = 0; i < n; i++) {
        line = strstr(line, "\r\n") + 2;
        assert_true(csv_cell(line, 1, cell, sizeof cell));
        assert_string_equal(cell, names[i][1]);
        assert_true(csv_cell(line, slope_cell, cell, sizeof cell));
        assert_string_equal(cell, "-0.0025");
    }
    free(csv);
    for (size_t i = 0; i < n; i++)
        json_decref(res[i]);
    free(res);
    hc_sweep_expansion_free(ex);
}

static const json_t *fit_named(const json_t *fits, const char *name)
{
    size_t i;
    json_t *f;
    json_array_foreach(fits, i, f) if (strcmp(json_string_value(json_object_get(f, "name")),
                                              name) == 0) return f;
    fail_msg("no fit %s", name);
    return NULL;
}

/* Synthetic results of a known exponent come back with it. */
static void test_fits_known_exponents(void **state)
{
    (void)state;
    /* Homogeneous chains: tau* = 3000 (rho D)^0.45, sigma = 800 (rho D)^0.6. */
    hc_sweep_expansion *ex = expand_ok(
        "{\"name\": \"h\", \"base\": " BASE_STEEL ", \"axes\": [{\"paths\": "
        "[\"chain.material\"], \"values\": [\"diamond\", \"pyrex\", \"stainless_steel\","
        " \"teflon\", \"cork\", \"silicone_rubber\"]}]}");
    json_t *res[6];
    for (size_t p = 0; p < 6; p++) {
        double x = ex->points[p].derived.rho_d;
        assert_true(ex->points[p].derived.homogeneous);
        res[p] = fake_results(3000 * pow(x, 0.45), 800 * pow(x, 0.6), 0.15, true, 1e-3);
    }
    json_t *fits = hc_sweep_fits_json(ex, res);
    const json_t *f = fit_named(fits, "tau_star_vs_rho_d");
    assert_true(json_is_true(json_object_get(f, "computed")));
    assert_int_equal(json_integer_value(json_object_get(f, "points")), 6);
    assert_double_equal(json_real_value(json_object_get(f, "exponent")), 0.45, 1e-9);
    assert_double_equal(json_real_value(json_object_get(f, "prefactor")), 3000, 1e-6);
    f = fit_named(fits, "sigma_vs_rho_d");
    assert_double_equal(json_real_value(json_object_get(f, "exponent")), 0.6, 1e-9);
    /* One n only: the kappa(N) fit says why it is missing. */
    f = fit_named(fits, "kappa_final_vs_n");
    assert_true(json_is_false(json_object_get(f, "computed")));
    assert_non_null(strstr(json_string_value(json_object_get(f, "message")), "3 or more"));
    /* The walls fits see no inhomogeneous point. */
    assert_true(json_is_false(json_object_get(fit_named(fits, "tau_star_vs_rho_d_w"),
                                              "computed")));
    json_decref(fits);
    for (int i = 0; i < 6; i++)
        json_decref(res[i]);
    hc_sweep_expansion_free(ex);

    /* Chain lengths: kappa = 0.9 N^-1/2 (the paper's Fig. 5b/d). */
    ex = expand_ok("{\"name\": \"n\", \"base\": " BASE_STEEL ", \"axes\": [{\"paths\": "
                   "[\"chain.n\"], \"values\": [10, 20, 38, 76, 150]}]}");
    json_t *rn[5];
    for (size_t p = 0; p < 5; p++)
        rn[p] = fake_results(1, 1, 0.9 / sqrt((double)ex->points[p].derived.n), true, 1);
    fits = hc_sweep_fits_json(ex, rn);
    f = fit_named(fits, "kappa_final_vs_n");
    assert_true(json_is_true(json_object_get(f, "computed")));
    assert_double_equal(json_real_value(json_object_get(f, "exponent")), -0.5, 1e-9);
    assert_double_equal(json_real_value(json_object_get(f, "r2")), 1.0, 1e-9);
    json_decref(fits);
    for (int i = 0; i < 5; i++)
        json_decref(rn[i]);
    hc_sweep_expansion_free(ex);

    /* D_w sweep: impulse slope = 2e-3 D_w^-0.3, tau* = 5000 (rho D_w)^0.2;
     * a point without results is left out of the fits. */
    ex = expand_ok("{\"name\": \"dw\", \"base\": " BASE_STEEL ", \"axes\": [{\"paths\": "
                   "[\"walls.left.d_prefactor\", \"walls.right.d_prefactor\"],"
                   " \"values\": [0.05, 0.5, 5, 19, 75]}]}");
    json_t *rw[5];
    for (size_t p = 0; p < 5; p++) {
        const hc_sweep_derived *d = &ex->points[p].derived;
        rw[p] = p == 2 ? NULL
                       : fake_results(5000 * pow(d->rho_d_w_left, 0.2), 10, 0.15, true,
                                      2e-3 * pow(d->d_w_left, -0.3));
    }
    fits = hc_sweep_fits_json(ex, rw);
    f = fit_named(fits, "impulse_slope_vs_d_w");
    assert_int_equal(json_integer_value(json_object_get(f, "points")), 4);
    assert_double_equal(json_real_value(json_object_get(f, "exponent")), -0.3, 1e-9);
    f = fit_named(fits, "tau_star_vs_rho_d_w");
    assert_double_equal(json_real_value(json_object_get(f, "exponent")), 0.2, 1e-9);
    json_decref(fits);
    for (int i = 0; i < 5; i++)
        json_decref(rw[i]);
    hc_sweep_expansion_free(ex);

    /* Replicas: one of three lands in a far minimum (a negative tau*, as
     * the erfc fit sometimes does); the fit goes through the medians, so
     * the exponent is still exact, while the table's mean shows the
     * outlier. */
    ex = expand_ok("{\"name\": \"dwr\", \"base\": " BASE_STEEL ", \"axes\": [{\"paths\": "
                   "[\"walls.left.d_prefactor\", \"walls.right.d_prefactor\"],"
                   " \"values\": [0.5, 5, 19, 75]}], \"replicas\": 3}");
    json_t *reps[12], *rr[4];
    for (size_t r = 0; r < 12; r++) {
        double x = ex->points[r / 3].derived.rho_d_w_left;
        double tau = 5000 * pow(x, 0.2);
        double v = r % 3 == 0 ? tau * 0.999 : r % 3 == 1 ? tau : -4000.0;
        reps[r] = fake_results(v, 10, 0.15, true, 1e-3);
    }
    for (size_t p = 0; p < 4; p++)
        rr[p] = ensemble_of(ex, p, reps + 3 * p, 3);
    fits = hc_sweep_fits_json(ex, rr);
    f = fit_named(fits, "tau_star_vs_rho_d_w");
    assert_int_equal(json_integer_value(json_object_get(f, "points")), 4);
    assert_double_equal(json_real_value(json_object_get(f, "exponent")), 0.2, 1e-9);
    json_decref(fits);
    size_t ncol;
    hc_sweep_columns(&ncol);
    hc_sweep_stat *st = calloc(ncol, sizeof *st);
    hc_sweep_point_stats(ex, 0, rr, st);
    assert_true(st[col("tau_star_us")].mean < st[col("tau_star_us")].median);
    assert_double_equal(st[col("tau_star_us")].median,
                        0.999 * 5000 * pow(ex->points[0].derived.rho_d_w_left, 0.2), 1e-9);
    free(st);
    for (int i = 0; i < 12; i++)
        json_decref(reps[i]);
    for (int i = 0; i < 4; i++)
        json_decref(rr[i]);
    hc_sweep_expansion_free(ex);
}

/* With replicas, a fit goes through the points' medians weighted by their
 * errors (sqrt(pi/2) std/sqrt(n)): replicas at 0.95, 1, 1.05, 1 x 5000
 * (rho D_w)^0.2 give the exponent exactly and its error the analytic one
 * of a line through ln y with those (relative) errors, chi^2 = 0. */
static void test_fits_weighted_by_replica_errors(void **state)
{
    (void)state;
    hc_sweep_expansion *ex = expand_ok(
        "{\"name\": \"w\", \"base\": " BASE_STEEL ", \"axes\": [{\"paths\": "
        "[\"walls.left.d_prefactor\", \"walls.right.d_prefactor\"],"
        " \"values\": [0.05, 0.5, 5, 19, 75]}], \"replicas\": 4}");
    const double fac[4] = {0.95, 1.0, 1.05, 1.0};
    json_t *reps[20], *rr[5];
    double lx[5], mean_lx = 0.0;
    for (size_t r = 0; r < 20; r++) {
        double x = ex->points[r / 4].derived.rho_d_w_left;
        reps[r] = fake_results(5000 * pow(x, 0.2) * fac[r % 4], 10, 0.15, true, 1e-3);
    }
    for (size_t p = 0; p < 5; p++)
        rr[p] = ensemble_of(ex, p, reps + 4 * p, 4);
    for (size_t p = 0; p < 5; p++) {
        lx[p] = log(ex->points[p].derived.rho_d_w_left);
        mean_lx += lx[p] / 5;
    }
    double sxx = 0.0;
    for (size_t p = 0; p < 5; p++)
        sxx += (lx[p] - mean_lx) * (lx[p] - mean_lx);
    /* sd of the factors (n - 1), over sqrt(4): the relative error. */
    double sd = sqrt((0.05 * 0.05 * 2) / 3.0), rel = 1.2533141373155003 /* sqrt(pi/2) */ * sd / 2.0;
    json_t *fits = hc_sweep_fits_json(ex, rr);
    const json_t *f = fit_named(fits, "tau_star_vs_rho_d_w");
    assert_true(json_is_true(json_object_get(f, "weighted")));
    assert_double_equal(json_real_value(json_object_get(f, "exponent")), 0.2, 1e-9);
    assert_double_equal(json_real_value(json_object_get(f, "exponent_stderr")),
                        rel / sqrt(sxx), 1e-9);
    assert_true(json_real_value(json_object_get(f, "chi2_dof")) < 1e-9);
    json_decref(fits);
    for (int i = 0; i < 20; i++)
        json_decref(reps[i]);
    for (int i = 0; i < 5; i++)
        json_decref(rr[i]);
    hc_sweep_expansion_free(ex);
}

/* Two derived records are the same numbers (NaN where absent). */
static void assert_derived_equal(const hc_sweep_derived *a,
                                 const hc_sweep_derived *b)
{
    const double x[] = {a->rho_mg_mm3, a->d_grain, a->rho_d, a->d_w_left,
                        a->d_w_right, a->rho_d_w_left, a->rho_d_w_right};
    const double y[] = {b->rho_mg_mm3, b->d_grain, b->rho_d, b->d_w_left,
                        b->d_w_right, b->rho_d_w_left, b->rho_d_w_right};
    assert_int_equal(a->n, b->n);
    assert_int_equal(a->homogeneous, b->homogeneous);
    for (size_t i = 0; i < sizeof x / sizeof x[0]; i++)
        if (!(x[i] == y[i] || (isnan(x[i]) && isnan(y[i]))))
            fail_msg("derived quantity %zu: %.17g, expected %.17g", i, x[i],
                     y[i]);
}

/* The stored form reads back to the same runs and derived quantities. */
static void test_stored_round_trip(void **state)
{
    (void)state;
    hc_sweep_expansion *ex = expand_ok(
        "{\"name\": \"rt\", \"base\": " BASE_STEEL ", \"axes\": [{\"paths\": "
        "[\"walls.left.d_prefactor\", \"walls.right.d_prefactor\"], \"values\": [5, 19]},"
        " {\"paths\": [\"chain.n\"], \"values\": [10, 20]}], \"replicas\": 2}");
    json_t *stored = hc_sweep_expansion_to_json(ex);
    char *text = json_dumps(stored, JSON_COMPACT);
    json_t *back_j = json_loads(text, 0, NULL);
    hc_sweep_expansion *back = NULL, *none_yet = NULL;
    hc_error err;
    assert_int_equal(hc_sweep_expansion_from_json(back_j, &back, &err), HC_OK);
    assert_int_equal(back->n_points, 4);
    assert_int_equal(back->n_runs, 4);
    assert_int_equal(back->replicas, 1);
    assert_int_equal(back->ensemble_replicas, 2);
    assert_string_equal(back->axis_labels[1], "chain.n");
    /* Format 2 stores no run specs (each run's job has its own). */
    assert_null(json_object_get(stored, "runs"));
    for (size_t r = 0; r < 4; r++) {
        assert_null(back->runs[r].spec);
        assert_int_equal(back->runs[r].point, ex->runs[r].point);
        assert_int_equal(back->runs[r].replica, ex->runs[r].replica);
    }
    for (size_t p = 0; p < 4; p++) {
        assert_true(json_equal(back->points[p].values, ex->points[p].values));
        assert_derived_equal(&back->points[p].derived,
                             &ex->points[p].derived);
    }

    /* A sweep stored before format 2 (every run's spec in "runs") still
     * reads, its derived quantities recomputed from the specs. */
    json_t *old = json_deep_copy(stored);
    json_t *old_points = json_array(), *old_runs = json_array();
    json_object_del(old, "format");
    for (size_t p = 0; p < 4; p++)
        json_array_append_new(old_points, json_pack("{s:O}", "values",
                                                    ex->points[p].values));
    for (size_t r = 0; r < 4; r++)
        json_array_append_new(old_runs, json_pack("{s:I, s:i, s:O}", "point",
                                                  (json_int_t)r, "replica", 0,
                                                  "spec", ex->runs[r].spec));
    json_object_set_new(old, "points", old_points);
    json_object_set_new(old, "runs", old_runs);
    hc_sweep_expansion *was = NULL;
    assert_int_equal(hc_sweep_expansion_from_json(old, &was, &err), HC_OK);
    assert_int_equal(was->n_runs, 4);
    for (size_t p = 0; p < 4; p++) {
        assert_true(json_equal(was->runs[p].spec, ex->runs[p].spec));
        assert_derived_equal(&was->points[p].derived, &ex->points[p].derived);
    }
    hc_sweep_expansion_free(was);
    json_decref(old);

    /* A format-2 point without its derived quantities is refused. */
    json_t *lame = json_deep_copy(stored);
    json_object_del(json_array_get(json_object_get(lame, "points"), 1),
                    "derived");
    assert_int_equal(hc_sweep_expansion_from_json(lame, &none_yet, &err),
                     HC_EINVAL);
    assert_null(none_yet);
    json_decref(lame);
    json_t *bad = parse("{\"axes\": [], \"points\": [], \"runs\": [1]}");
    hc_sweep_expansion *none = NULL;
    assert_int_equal(hc_sweep_expansion_from_json(bad, &none, &err), HC_EINVAL);
    assert_null(none);
    json_decref(bad);
    hc_sweep_expansion_free(back);
    json_decref(back_j);
    free(text);
    json_decref(stored);
    hc_sweep_expansion_free(ex);
}

/* Every embedded scene is a valid scene whose request expands into valid
 * point specs, small enough to run in minutes (grains x steps below 2e10,
 * about 20-40 s at the engine's 1-2 ns per grain-step), with the paper's
 * parameters. */
static void test_scenes(void **state)
{
    (void)state;
    size_t count;
    const hc_scene *scenes = hc_scenes(&count);
    assert_true(count >= 7);
    hc_spec *spec = malloc(sizeof *spec);
    for (size_t i = 0; i < count; i++) {
        hc_error err;
        json_t *scene = hc_scene_json(&scenes[i], &err);
        if (!scene)
            fail_msg("%s", err.message);
        assert_string_equal(json_string_value(json_object_get(scene, "name")),
                            scenes[i].name);
        assert_ptr_equal(hc_scene_find(scenes[i].name), &scenes[i]);
        json_t *req_json = hc_scene_sweep_request(scene, &err);
        hc_sweep_request *req = NULL;
        hc_sweep_expansion *ex = NULL;
        if (hc_sweep_request_from_json(req_json, &req, &err) != HC_OK ||
            hc_sweep_expand(req, &ex, &err) != HC_OK)
            fail_msg("scene %s: %s", scenes[i].name, err.message);
        double total = 0;
        for (size_t r = 0; r < ex->n_runs; r++) {
            double size;
            assert_int_equal(hc_spec_from_json(ex->runs[r].spec, spec, &err), HC_OK);
            assert_int_equal(hc_job_size(spec, &size, &err), HC_OK);
            /* Per replica: an ensemble job runs them in parallel. */
            if (size / spec->ensemble.replicas > 2e10)
                fail_msg("scene %s run %zu: %.3g grain-steps", scenes[i].name, r, size);
            total += size;
            /* Every scene kicks with the paper's v0. */
            assert_double_equal(fabs(spec->kicks[0].velocity_mm_us), HC_PAPER_V0_MM_US,
                                1e-20);
            assert_double_equal(spec->radius_mm, 6.0, 0);
        }
        print_message("# scene %-26s %3zu runs, %.3g grain-steps\n", scenes[i].name,
                      ex->n_runs, total);

        if (strcmp(scenes[i].name, "wall-softness") == 0) {
            const double dw[] = {0.0041, 0.0071, 0.05, 0.5, 5, 10, 19, 30, 50, 75};
            assert_int_equal(ex->n_points, 10);
            for (size_t p = 0; p < 10; p++) {
                assert_double_equal(ex->points[p].derived.d_w_left, dw[p], 0);
                assert_double_equal(ex->points[p].derived.d_w_right, dw[p], 0);
                assert_int_equal(ex->points[p].derived.n, 38);
                assert_double_equal(ex->points[p].derived.d_grain, 0.0071, 0.0071 * 0.01);
            }
        } else if (strcmp(scenes[i].name, "homogeneous-materials") == 0) {
            size_t nmat;
            const hc_material *table = hc_material_table(&nmat);
            assert_int_equal(ex->n_points, 18);
            assert_int_equal(nmat, 18);
            for (size_t p = 0; p < 18; p++) {
                assert_true(ex->points[p].derived.homogeneous);
                assert_double_equal(ex->points[p].derived.rho_d,
                                    hc_material_paper_rho_d(table[p].name),
                                    0.01 * hc_material_paper_rho_d(table[p].name));
            }
        } else if (strncmp(scenes[i].name, "toy-n", 5) == 0) {
            int n = atoi(scenes[i].name + 5);
            assert_int_equal(hc_spec_from_json(ex->runs[0].spec, spec, &err), HC_OK);
            assert_int_equal(spec->n, n);
            assert_int_equal(spec->n_segments, 1);
            assert_int_equal(spec->segments[0].first, 19);
            assert_int_equal(spec->segments[0].last, n == 39 ? 21 : 22);
            assert_double_equal(spec->segments[0].radius_mm, 3.0, 0);
            assert_string_equal(spec->segments[0].material.name, "rubber_hard");
            assert_string_equal(spec->left.material.name, "rubber_hard");
            assert_int_equal(spec->n_kicks, 2);
            assert_int_equal(spec->kicks[1].grain, n);
            assert_double_equal(spec->kicks[1].velocity_mm_us, -HC_PAPER_V0_MM_US, 0);
        } else if (strncmp(scenes[i].name, "chain-length", 12) == 0) {
            assert_true(ex->n_points >= 5);
        }
        hc_sweep_expansion_free(ex);
        hc_sweep_request_free(req);
        json_decref(req_json);
        json_decref(scene);
    }
    free(spec);
    assert_null(hc_scene_find("no-such-scene"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_product_of_axes),
        cmocka_unit_test(test_replicas),
        cmocka_unit_test(test_explicit_list),
        cmocka_unit_test(test_material_values_and_wall_kinds),
        cmocka_unit_test(test_errors_name_the_field),
        cmocka_unit_test(test_paths_match_schema),
        cmocka_unit_test(test_table),
        cmocka_unit_test(test_csv_neutralises_formulas),
        cmocka_unit_test(test_fits_known_exponents),
        cmocka_unit_test(test_fits_weighted_by_replica_errors),
        cmocka_unit_test(test_stored_round_trip),
        cmocka_unit_test(test_scenes),
    };
    return cmocka_run_group_tests_name("sweep", tests, NULL, NULL);
}
