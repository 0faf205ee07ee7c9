/* The v1 job spec as JSON: every kind of mistake is rejected with the JSON
 * pointer of the field at fault (and a message that starts with it), every
 * default of the schema is filled in, the canonical form round-trips, and
 * the cache hash depends on the physics only.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Specs are written with single quotes for readability; spec_text() turns
 * them into JSON's double quotes.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <float.h>
#include <math.h>

#include "common/sha256.h"
#include "hertzchain/sim.h"
#include "json/json_build.h"
#include "json/spec_json.h"

/* Single quotes to double quotes, in a buffer owned by the caller. */
static char *spec_text(const char *single_quoted)
{
    char *t = strdup(single_quoted);
    assert_non_null(t);
    for (char *p = t; *p; p++)
        if (*p == '\'')
            *p = '"';
    return t;
}

/* Parse a single-quoted spec into a heap spec (the struct is large). */
static int parse(const char *single_quoted, hc_spec *out, hc_error *err)
{
    char *t = spec_text(single_quoted);
    int rc = hc_spec_from_text(t, strlen(t), out, err);
    free(t);
    return rc;
}

static hc_spec *parse_ok(const char *single_quoted)
{
    hc_spec *s = malloc(sizeof *s);
    hc_error err;
    assert_non_null(s);
    int rc = parse(single_quoted, s, &err);
    if (rc != HC_OK)
        fail_msg("expected a valid spec, got: %s", err.message);
    return s;
}

/* The spec must be rejected with err.field == field, a message that starts
 * with "<field>: " and contains what (when not NULL). */
static void expect_error_at(const char *single_quoted, const char *field,
                            const char *what, int line)
{
    hc_spec *s = malloc(sizeof *s);
    hc_error err;
    assert_non_null(s);
    int rc = parse(single_quoted, s, &err);
    if (rc != HC_EINVAL)
        fail_msg("line %d: expected HC_EINVAL at %s, got %d", line, field, rc);
    if (strcmp(err.field, field) != 0)
        fail_msg("line %d: expected field %s, got %s (%s)", line, field,
                 err.field, err.message);
    char prefix[HC_ERROR_FIELD_MAX + 4];
    snprintf(prefix, sizeof prefix, "%s: ", field[0] ? field : "(root)");
    if (strncmp(err.message, prefix, strlen(prefix)) != 0)
        fail_msg("line %d: message does not start with \"%s\": %s", line,
                 prefix, err.message);
    if (what && !strstr(err.message, what))
        fail_msg("line %d: message lacks \"%s\": %s", line, what, err.message);
    /* A rejected spec leaves the defaults, never a half-parsed spec. */
    assert_int_equal(s->n, 38);
    assert_true(s->t_end_us == 0);
    free(s);
}
#define expect_error(spec, field, what)                                        \
    expect_error_at(spec, field, what, __LINE__)

/* The issue's example spec. */
static const char *const issue_example =
    "{ 'name': 'steel grains, rubber walls',"
    "  'chain': { 'n': 38, 'radius_mm': 6.0, 'material': 'stainless_steel',"
    "             'segments': [ {'first': 19, 'last': 21, 'radius_mm': 3.0,"
    "                            'material': 'rubber_hard'} ] },"
    "  'walls': { 'left': {'d_prefactor': 19.0}, 'right': {'material': "
    "'rubber_hard'} },"
    "  'kicks': [ {'grain': 1, 'velocity_mm_us': 9.899e-5} ],"
    "  't_end_us': 100000, 'dt_us': 0.01,"
    "  'record': { 'every_us': 1.0, 'ke_density_every_us': 10.0, "
    "'grain_velocities': [19], 'late_fraction': 0.1 },"
    "  'analyses': ['erfc_fit', 'dct'] }";

static void test_issue_example(void **state)
{
    (void)state;
    hc_spec *s = parse_ok(issue_example);
    assert_string_equal(s->name, "steel grains, rubber walls");
    assert_int_equal(s->n, 38);
    assert_true(s->radius_mm == 6.0);
    assert_string_equal(s->material.name, "stainless_steel");
    assert_int_equal(s->n_segments, 1);
    assert_int_equal(s->segments[0].first, 19);
    assert_int_equal(s->segments[0].last, 21);
    assert_true(s->segments[0].has_radius && s->segments[0].radius_mm == 3.0);
    assert_true(s->segments[0].has_material);
    assert_string_equal(s->segments[0].material.name, "rubber_hard");
    assert_int_equal(s->left.kind, HC_WALL_PREFACTOR);
    assert_true(s->left.d_prefactor == 19.0);
    assert_int_equal(s->right.kind, HC_WALL_MATERIAL);
    assert_string_equal(s->right.material.name, "rubber_hard");
    assert_int_equal(s->n_kicks, 1);
    assert_int_equal(s->kicks[0].grain, 1);
    assert_true(s->kicks[0].velocity_mm_us == 9.899e-5);
    assert_true(s->t_end_us == 100000.0);
    assert_true(s->dt_us == 0.01);
    assert_true(s->record.every_us == 1.0);
    assert_true(s->record.ke_density_every_us == 10.0);
    assert_int_equal(s->record.n_grain_velocities, 1);
    assert_int_equal(s->record.grain_velocities[0], 19);
    assert_true(s->analyses_given);
    assert_int_equal(s->analyses, HC_ANALYSIS_BIT(HC_ANALYSIS_ERFC_FIT) |
                                      HC_ANALYSIS_BIT(HC_ANALYSIS_DCT));
    /* Materials by name carry the table's constants. */
    assert_true(s->material.youngs_modulus_gpa == 193.0);
    assert_true(s->material.poisson_ratio == 0.305);
    assert_true(s->material.density_mg_mm3 == 7.82);
    free(s);
}

/* Everything but chain.n and t_end_us has the documented default. */
static void test_defaults(void **state)
{
    (void)state;
    hc_spec *s = parse_ok("{'chain': {'n': 10}, 't_end_us': 500}");
    assert_int_equal(s->n, 10);
    assert_true(s->t_end_us == 500.0);
    assert_true(s->radius_mm == 6.0);
    assert_string_equal(s->material.name, "stainless_steel");
    assert_int_equal(s->n_segments, 0);
    assert_int_equal(s->left.kind, HC_WALL_MATERIAL);
    assert_int_equal(s->right.kind, HC_WALL_MATERIAL);
    assert_string_equal(s->left.material.name, "stainless_steel");
    assert_string_equal(s->right.material.name, "stainless_steel");
    assert_int_equal(s->n_kicks, 1);
    assert_int_equal(s->kicks[0].grain, 1);
    assert_true(s->kicks[0].velocity_mm_us == HC_PAPER_V0_MM_US);
    assert_true(s->contact_exponent == 2.5);
    assert_true(s->dt_us == 0);
    assert_true(s->tolerance == HC_DEFAULT_TOLERANCE);
    /* The row budget (hc_record_budget_apply): t_end 500 us is within
     * 20 000 series rows at 1 us; 10 grains get 4 000 KE-density rows,
     * 500/4000 = 0.125 us, raised to the 1 us floor. */
    assert_true(s->record.every_us == 1.0);
    assert_true(s->record.ke_density_every_us == 1.0);
    assert_int_equal(s->record.n_grain_velocities, 0);
    assert_true(s->record.grain_velocities_every_us == 1.0);
    assert_true(s->record.late_fraction == 0.1);
    assert_false(s->record.late_velocities);
    assert_false(s->analyses_given);
    assert_true(s->analysis_options.ke_interval_us == 100.0);
    assert_true(s->analysis_options.dct_window_us == 100000.0);
    assert_true(s->analysis_options.dct_cut_hz == 200.0);
    assert_int_equal(s->analysis_options.histogram_bins, 60);
    assert_true(s->analysis_options.rebound_fraction == 0.1);
    assert_true(s->cache);
    free(s);

    /* Walls left out are of the chain's own material, whichever it is. */
    s = parse_ok("{'chain': {'n': 3, 'material': 'rubber_hard'}, "
                 "'t_end_us': 1, 'walls': {'right': {'absent': true}}}");
    assert_string_equal(s->left.material.name, "rubber_hard");
    assert_int_equal(s->left.kind, HC_WALL_MATERIAL);
    assert_int_equal(s->right.kind, HC_WALL_ABSENT);
    free(s);

    /* The listed grains follow the series interval unless given. */
    s = parse_ok("{'chain': {'n': 3}, 't_end_us': 10, 'record': "
                 "{'every_us': 2.5, 'grain_velocities': [2, 3]}}");
    assert_true(s->record.grain_velocities_every_us == 2.5);
    free(s);
    s = parse_ok("{'chain': {'n': 3}, 't_end_us': 10, 'record': "
                 "{'every_us': 2.5, 'grain_velocities_every_us': 0.5}}");
    assert_true(s->record.grain_velocities_every_us == 0.5);
    free(s);

    /* A tolerance replaces the default one; a dt means no tolerance. */
    s = parse_ok("{'chain': {'n': 3}, 't_end_us': 10, 'tolerance': 1e-6}");
    assert_true(s->tolerance == 1e-6 && s->dt_us == 0);
    free(s);
    s = parse_ok("{'chain': {'n': 3}, 't_end_us': 10, 'dt_us': 0.01}");
    assert_true(s->dt_us == 0.01 && s->tolerance == 0);
    free(s);

    /* An empty analyses list means none, not the default set. */
    s = parse_ok("{'chain': {'n': 3}, 't_end_us': 10, 'analyses': []}");
    assert_true(s->analyses_given);
    assert_int_equal(s->analyses, 0);
    free(s);
}

static void test_custom_material(void **state)
{
    (void)state;
    hc_spec *s = parse_ok(
        "{'chain': {'n': 4, 'material': {'youngs_modulus_gpa': 100, "
        "'poisson_ratio': 0.25, 'density_mg_mm3': 5}}, 't_end_us': 1}");
    assert_string_equal(s->material.name, "custom");
    assert_true(s->material.youngs_modulus_gpa == 100.0);
    assert_true(s->material.poisson_ratio == 0.25);
    assert_true(s->material.density_mg_mm3 == 5.0);
    free(s);
}

static void test_unknown_fields(void **state)
{
    (void)state;
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'colour': 'red'}",
                 "/colour", "unknown field");
    expect_error("{'chain': {'n': 38, 'colour': 'red'}, 't_end_us': 1}",
                 "/chain/colour", "unknown field");
    expect_error("{'chain': {'n': 38, 'segments': [{'first': 1, 'last': 2, "
                 "'colour': 1}]}, 't_end_us': 1}",
                 "/chain/segments/0/colour", "unknown field");
    expect_error("{'chain': {'n': 38, 'material': {'youngs_modulus_gpa': 1, "
                 "'poisson_ratio': 0.3, 'density_mg_mm3': 1, 'hardness': 2}}, "
                 "'t_end_us': 1}",
                 "/chain/material/hardness", "unknown field");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'top': {}}}",
                 "/walls/top", "unknown field");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'left': "
                 "{'stiffness': 1}}}",
                 "/walls/left/stiffness", "unknown field");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'kicks': [{'grain': 1, "
                 "'velocity_mm_us': 1e-4, 'angle': 0}]}",
                 "/kicks/0/angle", "unknown field");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'record': "
                 "{'every_ms': 1}}",
                 "/record/every_ms", "unknown field");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'analysis_options': "
                 "{'bins': 3}}",
                 "/analysis_options/bins", "unknown field");
    /* Keys are escaped as JSON pointers (RFC 6901). */
    expect_error("{'chain': {'n': 38, 'a/b~c': 1}, 't_end_us': 1}",
                 "/chain/a~1b~0c", "unknown field");
    /* The message lists the fields that are known there. */
    expect_error("{'chain': {'n': 38, 'colour': 'red'}, 't_end_us': 1}",
                 "/chain/colour", "n, radius_mm, material, segments");
}

static void test_wrong_types(void **state)
{
    (void)state;
    expect_error("{'chain': {'n': 38}, 't_end_us': '100'}", "/t_end_us",
                 "expected a number, got string");
    expect_error("{'chain': {'n': 38.5}, 't_end_us': 1}", "/chain/n",
                 "expected an integer");
    expect_error("{'chain': {'n': '38'}, 't_end_us': 1}", "/chain/n",
                 "expected an integer, got string");
    expect_error("{'chain': [38], 't_end_us': 1}", "/chain",
                 "expected an object, got array");
    expect_error("{'chain': {'n': 38, 'radius_mm': null}, 't_end_us': 1}",
                 "/chain/radius_mm", "expected a number, got null");
    expect_error("{'chain': {'n': 38, 'segments': {}}, 't_end_us': 1}",
                 "/chain/segments", "expected an array");
    expect_error("{'chain': {'n': 38, 'segments': [3]}, 't_end_us': 1}",
                 "/chain/segments/0", "expected an object, got number");
    expect_error("{'chain': {'n': 38, 'material': 7}, 't_end_us': 1}",
                 "/chain/material", "expected a material name or an object");
    expect_error("{'name': 5, 'chain': {'n': 38}, 't_end_us': 1}", "/name",
                 "expected a string");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'cache': 'yes'}",
                 "/cache", "expected a boolean");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'kicks': {'grain': 1}}",
                 "/kicks", "expected an array");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'kicks': [{'grain': 1, "
                 "'velocity_mm_us': 'fast'}]}",
                 "/kicks/0/velocity_mm_us", "expected a number");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'left': "
                 "{'d_prefactor': '19'}}}",
                 "/walls/left/d_prefactor", "expected a number");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'left': 19}}",
                 "/walls/left", "expected an object");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'record': "
                 "{'grain_velocities': ['19']}}",
                 "/record/grain_velocities/0", "expected an integer");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'record': "
                 "{'late_velocities': 1}}",
                 "/record/late_velocities", "expected a boolean");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'analyses': 'dct'}",
                 "/analyses", "expected an array");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'analyses': [7]}",
                 "/analyses/0", "expected an analysis name");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'analysis_options': "
                 "{'histogram_bins': 20.5}}",
                 "/analysis_options/histogram_bins", "expected an integer");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'contact_exponent': "
                 "true}",
                 "/contact_exponent", "expected a number, got boolean");
    /* Integers too large for the struct are out of range, not wrapped. */
    expect_error("{'chain': {'n': 4294967334}, 't_end_us': 1}", "/chain/n",
                 "out of range");
}

static void test_required(void **state)
{
    (void)state;
    expect_error("{'t_end_us': 1}", "/chain", "is required");
    expect_error("{'chain': {'radius_mm': 6}, 't_end_us': 1}", "/chain/n",
                 "is required");
    expect_error("{'chain': {'n': 38}}", "/t_end_us", "is required");
    expect_error("{'chain': {'n': 38, 'segments': [{'last': 2}]}, "
                 "'t_end_us': 1}",
                 "/chain/segments/0/first", "is required");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'kicks': [{'grain': 1}]}",
                 "/kicks/0/velocity_mm_us", "is required");
    expect_error("{'chain': {'n': 38, 'material': {'youngs_modulus_gpa': 1, "
                 "'poisson_ratio': 0.3}}, 't_end_us': 1}",
                 "/chain/material/density_mg_mm3", "is required");
}

/* One case per range rule of hc_spec_check, reached through the JSON. */
static void test_out_of_range(void **state)
{
    (void)state;
    expect_error("{'chain': {'n': 0}, 't_end_us': 1}", "/chain/n", NULL);
    expect_error("{'chain': {'n': 100001}, 't_end_us': 1}", "/chain/n",
                 "100000");
    expect_error("{'chain': {'n': 38, 'radius_mm': 0}, 't_end_us': 1}",
                 "/chain/radius_mm", NULL);
    expect_error("{'chain': {'n': 38, 'radius_mm': -6}, 't_end_us': 1}",
                 "/chain/radius_mm", NULL);
    /* The issue's own wording. */
    expect_error("{'chain': {'n': 38, 'segments': [{'first': 19, 'last': 45, "
                 "'radius_mm': 3}]}, 't_end_us': 1}",
                 "/chain/segments/0/last", "45 is beyond n = 38");
    expect_error("{'chain': {'n': 38, 'segments': [{'first': 19, 'last': 20},"
                 "{'first': 39, 'last': 39}]}, 't_end_us': 1}",
                 "/chain/segments/1/first", "39");
    expect_error("{'chain': {'n': 38, 'segments': [{'first': 0, 'last': 2}]}, "
                 "'t_end_us': 1}",
                 "/chain/segments/0/first", NULL);
    expect_error("{'chain': {'n': 38, 'segments': [{'first': 5, 'last': 4}]}, "
                 "'t_end_us': 1}",
                 "/chain/segments/0/last", NULL);
    expect_error("{'chain': {'n': 38, 'segments': [{'first': 5, 'last': 6, "
                 "'radius_mm': -1}]}, 't_end_us': 1}",
                 "/chain/segments/0/radius_mm", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'kicks': [{'grain': 0, "
                 "'velocity_mm_us': 1e-4}]}",
                 "/kicks/0/grain", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'kicks': [{'grain': 1, "
                 "'velocity_mm_us': 1e-4}, {'grain': 39, 'velocity_mm_us': "
                 "-1e-4}]}",
                 "/kicks/1/grain", "39");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'kicks': [{'grain': 1, "
                 "'velocity_mm_us': 50}]}",
                 "/kicks/0/velocity_mm_us", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'kicks': [{'grain': 1, "
                 "'velocity_mm_us': 0}]}",
                 "/kicks", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'kicks': []}", "/kicks",
                 NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'contact_exponent': 1}",
                 "/contact_exponent", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 0}", "/t_end_us", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': -5}", "/t_end_us", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'dt_us': 0}", "/dt_us",
                 NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'dt_us': -0.1}",
                 "/dt_us", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'dt_us': 20}", "/dt_us",
                 NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'tolerance': 0}",
                 "/tolerance", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'tolerance': 0.5}",
                 "/tolerance", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'record': "
                 "{'every_us': 0}}",
                 "/record/every_us", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'record': "
                 "{'ke_density_every_us': -1}}",
                 "/record/ke_density_every_us", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'record': "
                 "{'grain_velocities_every_us': -1}}",
                 "/record/grain_velocities_every_us", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'record': "
                 "{'grain_velocities': [19, 0]}}",
                 "/record/grain_velocities/1", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'record': "
                 "{'grain_velocities': [39]}}",
                 "/record/grain_velocities/0", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'record': "
                 "{'grain_velocities': [19, 19]}}",
                 "/record/grain_velocities/1", "twice");
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'record': "
                 "{'late_fraction': 0}}",
                 "/record/late_fraction", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'record': "
                 "{'late_fraction': 1.5}}",
                 "/record/late_fraction", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'analysis_options': "
                 "{'ke_interval_us': 0}}",
                 "/analysis_options/ke_interval_us", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'analysis_options': "
                 "{'dct_window_us': -1}}",
                 "/analysis_options/dct_window_us", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'analysis_options': "
                 "{'dct_cut_hz': -1}}",
                 "/analysis_options/dct_cut_hz", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'analysis_options': "
                 "{'histogram_bins': 2}}",
                 "/analysis_options/histogram_bins", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'analysis_options': "
                 "{'rebound_fraction': 1}}",
                 "/analysis_options/rebound_fraction", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'left': "
                 "{'d_prefactor': 0}}}",
                 "/walls/left/d_prefactor", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'right': "
                 "{'d_prefactor': -19}}}",
                 "/walls/right/d_prefactor", NULL);
}

static void test_kick_and_step_rules(void **state)
{
    (void)state;
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'kicks': [{'grain': 1, "
                 "'velocity_mm_us': 1e-4}, {'grain': 1, 'velocity_mm_us': "
                 "2e-4}]}",
                 "/kicks/1/grain", "already kicked");
    expect_error("{'chain': {'n': 38}, 't_end_us': 10, 'dt_us': 0.01, "
                 "'tolerance': 1e-8}",
                 "/tolerance", "not both");
}

static void test_integrator_and_precision(void **state)
{
    (void)state;
    /* Defaults: velocity Verlet in double precision, as before these
     * members existed. */
    hc_spec *s = parse_ok("{'chain': {'n': 3}, 't_end_us': 10}");
    assert_int_equal(s->integrator, HC_INTEGRATOR_VERLET);
    assert_int_equal(s->precision, HC_PRECISION_DOUBLE);
    free(s);
    s = parse_ok("{'chain': {'n': 3}, 't_end_us': 10, 'dt_us': 0.1, "
                 "'integrator': 'blanes_moan4', 'precision': 'compensated'}");
    assert_int_equal(s->integrator, HC_INTEGRATOR_BLANES_MOAN4);
    assert_int_equal(s->precision, HC_PRECISION_COMPENSATED);
    free(s);
    s = parse_ok("{'chain': {'n': 3}, 't_end_us': 10, 'tolerance': 1e-9, "
                 "'integrator': 'auto', 'precision': 'auto'}");
    assert_int_equal(s->integrator, HC_CHOICE_AUTO);
    assert_int_equal(s->precision, HC_CHOICE_AUTO);
    free(s);
    /* An unknown name lists the valid ones; a wrong type names the field. */
    expect_error("{'chain': {'n': 3}, 't_end_us': 10, 'integrator': 'rk4'}",
                 "/integrator", "blanes_moan4");
    expect_error("{'chain': {'n': 3}, 't_end_us': 10, 'precision': 2}",
                 "/precision", "compensated");
    /* "auto" is chosen against a tolerance: with a fixed dt it has none. */
    expect_error("{'chain': {'n': 3}, 't_end_us': 10, 'dt_us': 0.1, "
                 "'integrator': 'auto'}",
                 "/integrator", "tolerance");
    expect_error("{'chain': {'n': 3}, 't_end_us': 10, 'dt_us': 0.1, "
                 "'precision': 'auto'}",
                 "/precision", "tolerance");
}

static void test_materials(void **state)
{
    (void)state;
    /* A bad name lists the valid ones. */
    expect_error("{'chain': {'n': 38, 'material': 'steel'}, 't_end_us': 1}",
                 "/chain/material", "unknown material \"steel\"");
    expect_error("{'chain': {'n': 38, 'material': 'steel'}, 't_end_us': 1}",
                 "/chain/material", "stainless_steel");
    expect_error("{'chain': {'n': 38, 'material': 'steel'}, 't_end_us': 1}",
                 "/chain/material", "silicone_rubber");
    expect_error("{'chain': {'n': 38, 'segments': [{'first': 1, 'last': 2, "
                 "'material': 'unobtainium'}]}, 't_end_us': 1}",
                 "/chain/segments/0/material", "unknown material");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'right': "
                 "{'material': 'rubber'}}}",
                 "/walls/right/material", "rubber_hard");
    /* Custom materials with values outside the physical ranges. */
    expect_error("{'chain': {'n': 38, 'material': {'youngs_modulus_gpa': -1, "
                 "'poisson_ratio': 0.3, 'density_mg_mm3': 1}}, 't_end_us': 1}",
                 "/chain/material/youngs_modulus_gpa", NULL);
    expect_error("{'chain': {'n': 38, 'material': {'youngs_modulus_gpa': 1, "
                 "'poisson_ratio': 0.6, 'density_mg_mm3': 1}}, 't_end_us': 1}",
                 "/chain/material/poisson_ratio", NULL);
    expect_error("{'chain': {'n': 38, 'material': {'youngs_modulus_gpa': 1, "
                 "'poisson_ratio': -1, 'density_mg_mm3': 1}}, 't_end_us': 1}",
                 "/chain/material/poisson_ratio", NULL);
    expect_error("{'chain': {'n': 38, 'material': {'youngs_modulus_gpa': 1, "
                 "'poisson_ratio': 0.3, 'density_mg_mm3': 0}}, 't_end_us': 1}",
                 "/chain/material/density_mg_mm3", NULL);
    expect_error("{'chain': {'n': 38, 'segments': [{'first': 1, 'last': 2, "
                 "'material': {'youngs_modulus_gpa': 0, 'poisson_ratio': 0.3, "
                 "'density_mg_mm3': 1}}]}, 't_end_us': 1}",
                 "/chain/segments/0/material/youngs_modulus_gpa", NULL);
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'left': "
                 "{'material': {'youngs_modulus_gpa': 1, 'poisson_ratio': 0.3, "
                 "'density_mg_mm3': -2}}}}",
                 "/walls/left/material/density_mg_mm3", NULL);
}

static void test_walls(void **state)
{
    (void)state;
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'left': "
                 "{'material': 'rubber_hard', 'd_prefactor': 19}}}",
                 "/walls/left", "exactly one");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'right': "
                 "{'absent': true, 'd_prefactor': 19}}}",
                 "/walls/right", "exactly one");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'left': {}}}",
                 "/walls/left", "exactly one");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'walls': {'left': "
                 "{'absent': false}}}",
                 "/walls/left/absent", "must be true");
}

static void test_analyses(void **state)
{
    (void)state;
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'analyses': ['erfc_fit', "
                 "'fourier']}",
                 "/analyses/1", "unknown analysis \"fourier\"");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'analyses': ['fourier']}",
                 "/analyses/0", "dct");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'analyses': ['dct', "
                 "'dct']}",
                 "/analyses/1", "twice");
    /* Every name of the table is accepted. */
    for (int id = 0; id < HC_ANALYSIS_COUNT; id++) {
        char buf[200];
        snprintf(buf, sizeof buf,
                 "{'chain': {'n': 38}, 't_end_us': 1, 'analyses': ['%s']}",
                 hc_analysis_name(id));
        hc_spec *s = parse_ok(buf);
        assert_int_equal(s->analyses, HC_ANALYSIS_BIT(id));
        free(s);
    }
}

static void test_document_level(void **state)
{
    (void)state;
    expect_error("[1, 2]", "", "expected an object, got array");
    expect_error("38", "", "expected an object");
    expect_error("{'chain': {'n': 38}, ", "", "not valid JSON");
    expect_error("", "", "not valid JSON");
    /* Duplicate keys are a mistake, not a choice between two values. */
    expect_error("{'chain': {'n': 38, 'n': 39}, 't_end_us': 1}", "",
                 "duplicate");
    expect_error("{'name': 'a\\u0000b', 'chain': {'n': 38}, 't_end_us': 1}",
                 "", "not valid JSON");

    /* Nesting far too deep is refused without recursion running away. */
    size_t depth = 100000;
    char *deep = malloc(2 * depth + 64);
    assert_non_null(deep);
    size_t k = 0;
    k += (size_t)sprintf(deep, "{'chain': ");
    for (size_t i = 0; i < depth; i++)
        deep[k++] = '[';
    for (size_t i = 0; i < depth; i++)
        deep[k++] = ']';
    deep[k++] = '}';
    deep[k] = '\0';
    expect_error(deep, "", "not valid JSON");
    free(deep);

    /* Moderately deep nesting inside a known field is a type error there. */
    expect_error("{'chain': {'n': [[[[[[38]]]]]]}, 't_end_us': 1}", "/chain/n",
                 "expected an integer, got array");
    expect_error("{'chain': {'n': 38}, 't_end_us': 1, 'name': "
                 "'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx"
                 "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx"
                 "'}",
                 "/name", "at most 127 bytes");

    hc_spec s;
    hc_error err;
    assert_int_equal(hc_spec_from_json(NULL, &s, &err), HC_EINVAL);
}

/* Field-by-field equality of two specs. */
static void assert_material_equal(const hc_material *a, const hc_material *b)
{
    assert_string_equal(a->name, b->name);
    assert_true(a->youngs_modulus_gpa == b->youngs_modulus_gpa);
    assert_true(a->poisson_ratio == b->poisson_ratio);
    assert_true(a->density_mg_mm3 == b->density_mg_mm3);
}

static void assert_wall_equal(const hc_wall *a, const hc_wall *b)
{
    assert_int_equal(a->kind, b->kind);
    if (a->kind == HC_WALL_MATERIAL)
        assert_material_equal(&a->material, &b->material);
    assert_true(a->d_prefactor == b->d_prefactor);
}

static void assert_spec_equal(const hc_spec *a, const hc_spec *b)
{
    assert_string_equal(a->name, b->name);
    assert_int_equal(a->n, b->n);
    assert_true(a->radius_mm == b->radius_mm);
    assert_material_equal(&a->material, &b->material);
    assert_int_equal(a->n_segments, b->n_segments);
    for (int i = 0; i < a->n_segments; i++) {
        const hc_segment *x = &a->segments[i], *y = &b->segments[i];
        assert_int_equal(x->first, y->first);
        assert_int_equal(x->last, y->last);
        assert_int_equal(x->has_radius, y->has_radius);
        if (x->has_radius)
            assert_true(x->radius_mm == y->radius_mm);
        assert_int_equal(x->has_material, y->has_material);
        if (x->has_material)
            assert_material_equal(&x->material, &y->material);
    }
    assert_wall_equal(&a->left, &b->left);
    assert_wall_equal(&a->right, &b->right);
    assert_int_equal(a->n_kicks, b->n_kicks);
    for (int i = 0; i < a->n_kicks; i++) {
        assert_int_equal(a->kicks[i].grain, b->kicks[i].grain);
        assert_true(a->kicks[i].velocity_mm_us == b->kicks[i].velocity_mm_us);
    }
    assert_true(a->contact_exponent == b->contact_exponent);
    assert_true(a->t_end_us == b->t_end_us);
    assert_true(a->dt_us == b->dt_us);
    assert_true(a->tolerance == b->tolerance);
    assert_int_equal(a->integrator, b->integrator);
    assert_int_equal(a->precision, b->precision);
    const hc_record *r = &a->record, *q = &b->record;
    assert_true(r->every_us == q->every_us);
    assert_true(r->ke_density_every_us == q->ke_density_every_us);
    assert_int_equal(r->n_grain_velocities, q->n_grain_velocities);
    for (int i = 0; i < r->n_grain_velocities; i++)
        assert_int_equal(r->grain_velocities[i], q->grain_velocities[i]);
    assert_true(r->grain_velocities_every_us == q->grain_velocities_every_us);
    assert_true(r->late_fraction == q->late_fraction);
    assert_int_equal(r->late_velocities, q->late_velocities);
    assert_int_equal(a->analyses_given, b->analyses_given);
    assert_int_equal(a->analyses, b->analyses);
    const hc_analysis_options *o = &a->analysis_options,
                              *p = &b->analysis_options;
    assert_true(o->ke_interval_us == p->ke_interval_us);
    assert_true(o->dct_window_us == p->dct_window_us);
    assert_true(o->dct_cut_hz == p->dct_cut_hz);
    assert_int_equal(o->histogram_bins, p->histogram_bins);
    assert_true(o->rebound_fraction == p->rebound_fraction);
    assert_int_equal(a->cache, b->cache);
}

/* from_json(to_json(s)) == s, and to_json is a fixed point after that. */
static void round_trip(const char *single_quoted)
{
    hc_spec *s = parse_ok(single_quoted);
    hc_spec *t = malloc(sizeof *t);
    hc_error err;
    assert_non_null(t);
    json_t *j = hc_spec_to_json(s);
    assert_non_null(j);
    if (hc_spec_from_json(j, t, &err) != HC_OK)
        fail_msg("canonical form rejected: %s", err.message);
    assert_spec_equal(s, t);
    json_t *k = hc_spec_to_json(t);
    char *a = json_dumps(j, JSON_REAL_PRECISION(17));
    char *b = json_dumps(k, JSON_REAL_PRECISION(17));
    assert_string_equal(a, b);
    /* Every default is written out: the canonical form has all the
     * top-level keys of the schema ("analyses" only when listed). */
    static const char *const keys[] = {"name", "chain", "walls", "kicks",
                                       "contact_exponent", "t_end_us",
                                       "record", "analysis_options", "cache"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
        assert_non_null(json_object_get(j, keys[i]));
    assert_true((json_object_get(j, "dt_us") != NULL) !=
                (json_object_get(j, "tolerance") != NULL));
    free(a);
    free(b);
    json_decref(j);
    json_decref(k);
    free(s);
    free(t);
}

static void test_round_trip(void **state)
{
    (void)state;
    round_trip(issue_example);
    round_trip("{'chain': {'n': 1}, 't_end_us': 3}");
    round_trip(
        "{'name': 'toy \\u00e9', 'chain': {'n': 40, 'radius_mm': 6, 'segments': "
        "[{'first': 19, 'last': 22, 'radius_mm': 3, 'material': "
        "'rubber_hard'}, {'first': 2, 'last': 3, 'material': "
        "{'youngs_modulus_gpa': 0.1234567890123, 'poisson_ratio': 0.1, "
        "'density_mg_mm3': 0.3333333333333333}}, {'first': 5, 'last': 5, "
        "'radius_mm': 2.5}]}, 'walls': {'left': {'absent': true}, 'right': "
        "{'material': {'youngs_modulus_gpa': 3, 'poisson_ratio': -0.5, "
        "'density_mg_mm3': 1}}}, 'kicks': [{'grain': 1, 'velocity_mm_us': "
        "9.899e-5}, {'grain': 40, 'velocity_mm_us': -9.899e-5}], "
        "'contact_exponent': 2, 't_end_us': 12345.678, 'tolerance': 3e-9, "
        "'record': {'every_us': 0.5, 'ke_density_every_us': 10, "
        "'grain_velocities': [21, 19], 'grain_velocities_every_us': 5, "
        "'late_fraction': 0.25, 'late_velocities': true}, 'analyses': "
        "['dct', 'ergodicity', 'erfc_fit'], 'integrator': 'auto', "
        "'precision': 'compensated', 'analysis_options': "
        "{'ke_interval_us': 50, 'dct_window_us': 5000, 'dct_cut_hz': 0, "
        "'histogram_bins': 33, 'rebound_fraction': 0.2}, 'cache': false}");
    round_trip("{'chain': {'n': 38, 'material': {'youngs_modulus_gpa': 193, "
               "'poisson_ratio': 0.305, 'density_mg_mm3': 7.82}}, 'walls': "
               "{'left': {'d_prefactor': 0.0041}}, 't_end_us': 1, "
               "'analyses': []}");
}

static void hash_of(const char *single_quoted, char hex[65])
{
    hc_spec *s = parse_ok(single_quoted);
    hc_spec_canonical_hash(s, hex);
    free(s);
}

/* hc_spec_canonical_text prints a spec once and cuts the hashed text out
 * of that printing.  Checked against the long way: the stored text must be
 * byte for byte the shortest printing of hc_spec_to_json, and the hash the
 * SHA-256 of the same tree with "name" and "cache" deleted (by jansson, not
 * by cutting text) -- of the spec with its materials named, when a custom
 * material has a table entry's constants -- then the engine version. */
static void test_canonical_text_is_one_printing(void **state)
{
    (void)state;
    static const struct {
        const char *spec;
        const char *named;   /* the same spec with table names, or NULL */
    } cases[] = {
        {"{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100}", NULL},
        {"{'name': 'q\\u00e9 \\\\ \\' , x', 'cache': false, "
         "'chain': {'n': 7, 'material': 'pyrex'}, 't_end_us': 1e-1}", NULL},
        {"{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
         "'ensemble': {'replicas': 3, 'perturbation': 1e-9}}", NULL},
        {"{'cache': false, 'chain': {'n': 5, 'material': 'pyrex'}, "
         "'t_end_us': 100, 'ensemble': {'replicas': 2, 'mode': 'scale', "
         "'perturbation': 1e-6}}", NULL},
        {"{'chain': {'n': 5, 'material': {'youngs_modulus_gpa': 67, "
         "'poisson_ratio': 0.2, 'density_mg_mm3': 2.23}}, 't_end_us': 100}",
         "{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100}"},
        {"{'chain': {'n': 5, 'material': {'youngs_modulus_gpa': 67, "
         "'poisson_ratio': 0.2, 'density_mg_mm3': 2.25}}, 't_end_us': 100}",
         NULL},
        {"{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
         "'walls': {'right': {'material': {'youngs_modulus_gpa': 67, "
         "'poisson_ratio': 0.2, 'density_mg_mm3': 2.23}}}}",
         "{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
         "'walls': {'right': {'material': 'pyrex'}}}"},
        {issue_example, NULL},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        hc_spec *s = parse_ok(cases[i].spec);
        char *text = NULL, hex[65];
        assert_int_equal(hc_spec_canonical_text(s, &text, hex), HC_OK);
        json_t *j = hc_spec_to_json(s);
        char *whole = hc__json_dumps_shortest(j, JSON_COMPACT);
        assert_non_null(whole);
        if (strcmp(text, whole) != 0)
            fail_msg("case %zu: stored text\n%s\nis not the printing\n%s",
                     i, text, whole);

        hc_spec *h = cases[i].named ? parse_ok(cases[i].named) : s;
        json_t *hj = hc_spec_to_json(h);
        json_object_del(hj, "name");
        json_object_del(hj, "cache");
        char *hashed = hc__json_dumps_shortest(hj, JSON_COMPACT);
        hc_sha256_ctx ctx;
        unsigned char digest[HC_SHA256_DIGEST_SIZE];
        char want[65], again[65];
        hc_sha256_init(&ctx);
        hc_sha256_update(&ctx, hashed, strlen(hashed));
        hc_sha256_update(&ctx, HC_ENGINE_VERSION, strlen(HC_ENGINE_VERSION));
        hc_sha256_final(&ctx, digest);
        hc_sha256_hex(digest, want);
        if (strcmp(hex, want) != 0)
            fail_msg("case %zu: hash %s, the hashed text's is %s", i, hex,
                     want);
        hc_spec_canonical_hash(s, again);
        assert_string_equal(again, hex);
        free(hashed);
        json_decref(hj);
        if (h != s)
            free(h);
        free(whole);
        json_decref(j);
        free(text);
        free(s);
    }
}

/* The direct writer of hc__json_dumps_shortest writes what jansson's own
 * printing, reals rewritten, writes (hc__json_dumps_rewritten) -- byte for
 * byte, for every flag set it serves -- and every real reads back as the
 * same double. */
static void expect_same_text(const json_t *doc, size_t flags, const char *what)
{
    char *fast = hc__json_dumps_shortest(doc, flags);
    char *slow = hc__json_dumps_rewritten(doc, flags);
    if (!fast || !slow)
        fail_msg("%s (flags %#zx): direct %s, jansson %s", what, flags,
                 fast ? "a text" : "NULL", slow ? "a text" : "NULL");
    size_t at = 0;
    while (fast[at] && fast[at] == slow[at])
        at++;
    if (fast[at] || slow[at])
        fail_msg("%s (flags %#zx): from byte %zu, direct <%.60s>, jansson "
                 "<%.60s>", what, flags, at, fast + (at > 20 ? at - 20 : 0),
                 slow + (at > 20 ? at - 20 : 0));
    json_t *back = json_loads(fast, JSON_DECODE_ANY | JSON_ALLOW_NUL, NULL);
    if (!back || !json_equal(back, doc))
        fail_msg("%s: %s does not read back as the document", what, fast);
    json_decref(back);
    free(fast);
    free(slow);
}

static void test_direct_writer_matches_jansson(void **state)
{
    (void)state;
    static const size_t flag_sets[] = {
        JSON_COMPACT, JSON_COMPACT | JSON_ENSURE_ASCII,
        JSON_COMPACT | JSON_ENSURE_ASCII | JSON_ENCODE_ANY,
        JSON_COMPACT | JSON_ENCODE_ANY};
    const double reals[] = {
        0.0, -0.0, 1.0, -1.0, 100.0, 38.0, 0.1, 0.2, 2.23, 1e-6, 9.899e-5,
        1.0 / 3.0, 2.0 / 3.0, 1e300, -1e-300, 5e-324, DBL_MAX, DBL_MIN,
        123456789012345.0, 999999999999999.0, 1e15, 1e16, 1e17, 1e22,
        4503599627370496.5, -2.5, 6.000000000001, 0.30000000000000004,
        1e21, 12345.678, 7e-7, 1.5e-5};
    json_t *doc = json_object();
    json_t *arr = json_array();
    for (size_t i = 0; i < sizeof reals / sizeof reals[0]; i++)
        json_array_append_new(arr, json_real(reals[i]));
    /* Doubles of every magnitude and digit count (a fixed LCG). */
    uint64_t x = 0x9e3779b97f4a7c15u;
    for (int i = 0; i < 3000; i++) {
        x = x * 6364136223846793005u + 1442695040888963407u;
        double d;
        uint64_t bits = x;
        memcpy(&d, &bits, sizeof d);
        if (isfinite(d))
            json_array_append_new(arr, json_real(d));
        json_array_append_new(arr, json_real((double)(x >> 40) / 1024.0));
    }
    json_object_set_new(doc, "reals", arr);
    json_object_set_new(doc, "ints",
                        json_pack("[I,I,I,I]", (json_int_t)0, (json_int_t)-7,
                                  (json_int_t)INT64_MAX, (json_int_t)INT64_MIN));
    json_object_set_new(doc, "strings",
                        json_pack("[s,s,s,s,s,s]", "plain", "q\"u\\o/te",
                                  "tab\tnl\ncr\r\x01\x1f\x7f", "\xc2\xb5s \xcf\x81" "D",
                                  "\xf0\x9f\x98\x80 emoji", ""));
    json_array_append_new(json_object_get(doc, "strings"),
                          json_stringn("nul\0inside", 11));
    json_object_set_new(doc, "k\"ey \xc2\xb5", json_true());
    json_object_set_new(doc, "empty", json_pack("{s:[], s:{}, s:n, s:b}", "a",
                                                "o", "z", "f", 0));
    json_object_set_new(doc, "nested",
                        json_pack("[[[{s:[f,i]}]]]", "deep", 1.25, 3));
    hc_spec *spec = parse_ok(issue_example);
    json_object_set_new(doc, "spec", hc_spec_to_json(spec));
    free(spec);
    for (size_t f = 0; f < sizeof flag_sets / sizeof flag_sets[0]; f++) {
        expect_same_text(doc, flag_sets[f], "document");
        expect_same_text(json_object_get(doc, "spec"), flag_sets[f], "spec");
    }
    /* Scalars need JSON_ENCODE_ANY, as for json_dumps. */
    json_t *r = json_real(0.1);
    assert_null(hc__json_dumps_shortest(r, JSON_COMPACT));
    expect_same_text(r, JSON_COMPACT | JSON_ENCODE_ANY, "a real");
    json_decref(r);
    json_decref(doc);
}

static void test_canonical_hash(void **state)
{
    (void)state;
    char a[65], b[65];
    hash_of(issue_example, a);
    assert_int_equal(strlen(a), 64);
    assert_true(strspn(a, "0123456789abcdef") == 64);

    /* Key order does not matter. */
    hash_of("{'t_end_us': 100, 'chain': {'material': 'pyrex', 'n': 5}}", a);
    hash_of("{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100}", b);
    assert_string_equal(a, b);
    /* 1.0 and 1 are the same number; 1e2 and 100 too. */
    hash_of("{'chain': {'n': 5.0, 'radius_mm': 6, 'material': 'pyrex'}, "
            "'t_end_us': 1e2}",
            b);
    assert_string_equal(a, b);
    hash_of("{'chain': {'n': 5, 'radius_mm': 6.0, 'material': 'pyrex'}, "
            "'t_end_us': 100.0}",
            b);
    assert_string_equal(a, b);
    /* Defaults written out or left implicit: the same spec. */
    hash_of("{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
            "'tolerance': 1e-8, 'walls': {'left': {'material': 'pyrex'}}, "
            "'kicks': [{'grain': 1, 'velocity_mm_us': 9.899e-5}], "
            "'record': {'every_us': 1, 'grain_velocities_every_us': 1}}",
            b);
    assert_string_equal(a, b);
    /* A table material written as its constants is the same grains. */
    hash_of("{'chain': {'n': 5, 'material': {'youngs_modulus_gpa': 67, "
            "'poisson_ratio': 0.2, 'density_mg_mm3': 2.23}}, 't_end_us': 100, "
            "'walls': {'left': {'material': 'pyrex'}, 'right': {'material': "
            "{'youngs_modulus_gpa': 67, 'poisson_ratio': 0.2, "
            "'density_mg_mm3': 2.23}}}}",
            b);
    assert_string_equal(a, b);
    /* "name" and "cache" change neither the physics nor the output. */
    hash_of("{'name': 'x', 'cache': false, 'chain': {'n': 5, 'material': "
            "'pyrex'}, 't_end_us': 100}",
            b);
    assert_string_equal(a, b);

    /* Different physics, different hash. */
    static const char *const other[] = {
        "{'chain': {'n': 6, 'material': 'pyrex'}, 't_end_us': 100}",
        "{'chain': {'n': 5, 'material': 'quartz'}, 't_end_us': 100}",
        "{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 101}",
        "{'chain': {'n': 5, 'material': 'pyrex', 'radius_mm': 6.000000000001},"
        " 't_end_us': 100}",
        "{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
        "'tolerance': 1e-9}",
        "{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
        "'dt_us': 0.001}",
        "{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
        "'walls': {'right': {'d_prefactor': 19}}}",
        "{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
        "'walls': {'right': {'absent': true}}}",
        "{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
        "'kicks': [{'grain': 1, 'velocity_mm_us': 1e-4}]}",
        "{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
        "'contact_exponent': 3}",
        "{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
        "'record': {'every_us': 2}}",
        "{'chain': {'n': 5, 'material': 'pyrex'}, 't_end_us': 100, "
        "'analyses': ['dct']}",
        "{'chain': {'n': 5, 'material': {'youngs_modulus_gpa': 67, "
        "'poisson_ratio': 0.2, 'density_mg_mm3': 2.2300000000000004}}, "
        "'t_end_us': 100}",
        "{'chain': {'n': 5, 'material': 'pyrex', 'segments': [{'first': 2, "
        "'last': 2, 'radius_mm': 3}]}, 't_end_us': 100}",
    };
    for (size_t i = 0; i < sizeof other / sizeof other[0]; i++) {
        hash_of(other[i], b);
        if (strcmp(a, b) == 0)
            fail_msg("same hash for a different spec: %s", other[i]);
    }
}

static void test_to_json_shape(void **state)
{
    (void)state;
    hc_spec *s = parse_ok(issue_example);
    json_t *j = hc_spec_to_json(s);
    /* Table materials are written by name, the prefactor wall as such. */
    assert_string_equal(
        json_string_value(json_object_get(json_object_get(j, "chain"),
                                          "material")),
        "stainless_steel");
    json_t *left = json_object_get(json_object_get(j, "walls"), "left");
    assert_true(json_real_value(json_object_get(left, "d_prefactor")) == 19.0);
    assert_int_equal(json_object_size(left), 1);
    /* Keys come in the schema's fixed order. */
    const char *order[] = {"name",       "chain",      "walls",
                           "kicks",      "contact_exponent", "t_end_us",
                           "dt_us",      "integrator", "precision",
                           "record",     "analyses",   "analysis_options",
                           "cache"};
    size_t i = 0;
    const char *key;
    json_t *v;
    json_object_foreach(j, key, v) {
        assert_true(i < sizeof order / sizeof order[0]);
        assert_string_equal(key, order[i]);
        i++;
    }
    assert_int_equal(i, sizeof order / sizeof order[0]);
    json_decref(j);
    free(s);
}

/* results.json of a real (tiny) run: the contract's keys, holding the
 * summary's figures; ½ m v0² as the initial energy; non-finite -> null. */
static json_t *run_results(const char *single_quoted, hc_run_summary *sum_out)
{
    hc_spec *s = parse_ok(single_quoted);
    hc_record_plan plan;
    hc_error err;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, NULL), HC_OK);
    hc_sim *sim = hc_sim_new(s, &plan, &err);
    if (!sim)
        fail_msg("hc_sim_new: %s", err.message);
    if (hc_sim_run(sim, NULL, &err) != HC_OK)
        fail_msg("hc_sim_run: %s", err.message);
    *sum_out = *hc_sim_summary(sim);
    json_t *r = hc_results_to_json(s, hc_sim_system(sim), sum_out, NULL);
    assert_non_null(r);
    hc_sim_free(sim);
    free(s);
    return r;
}

static double num(json_t *o, const char *key)
{
    json_t *v = json_object_get(o, key);
    if (!json_is_number(v))
        fail_msg("results.json: %s is not a number", key);
    return json_number_value(v);
}

static void test_results_json(void **state)
{
    (void)state;
    hc_run_summary sum;
    json_t *r = run_results("{'name': 'pair', 'chain': {'n': 2}, "
                            "'t_end_us': 200, 'dt_us': 0.01}",
                            &sum);
    assert_string_equal(json_string_value(json_object_get(r, "engine")),
                        HC_ENGINE_VERSION);
    assert_string_equal(json_string_value(json_object_get(r, "name")), "pair");
    assert_int_equal(json_integer_value(json_object_get(r, "n")), 2);
    assert_true(num(r, "dt_us") == 0.01);
    assert_int_equal(json_integer_value(json_object_get(r, "steps")),
                     sum.steps);
    assert_true(fabs(num(r, "t_end_us") - 200.0) < 1e-9);
    json_t *e = json_object_get(r, "energy");
    /* E0 = ½ m v0², m = 4/3 π R³ ρ of a steel grain of R = 6 mm. */
    double m = 4.0 / 3.0 * 3.14159265358979323846 * 216.0 * 7.82;
    double e0 = 0.5 * m * HC_PAPER_V0_MM_US * HC_PAPER_V0_MM_US;
    assert_true(fabs(num(e, "initial_j") - e0) < 1e-12 * e0);
    assert_true(num(e, "max_rel_error") == sum.max_rel_error);
    assert_true(num(e, "final_rel_error") == sum.final_rel_error);
    assert_true(num(e, "max_rel_error") >= num(e, "final_rel_error"));
    assert_true(num(r, "wall_seconds") == sum.wall_seconds);
    assert_true(num(r, "ns_per_grain_step") == sum.ns_per_grain_step);
    /* dt was given: there is no tolerance it was chosen for. */
    assert_true(json_is_null(json_object_get(r, "tolerance")));
    json_t *iv = json_object_get(r, "intervals_us");
    assert_true(num(iv, "series") == 1.0);
    /* The row budget's KE density: 2 grains, 200 us / 4000 rows, raised
     * to the 1 us floor, a whole number of dt = 0.01 steps. */
    assert_true(fabs(num(iv, "ke_density") - 1.0) < 1e-12);
    /* No analyses ran: nothing was analysed. */
    assert_true(num(iv, "series_analysed") == 0.0);
    assert_true(num(r, "t_contact_min_us") == sum.t_contact_min_us);
    assert_string_equal(json_string_value(json_object_get(r,
                                                          "stiffest_contact")),
                        sum.stiffest_contact_name);
    json_decref(r);

    /* A free grain has no contact: its natural time is infinite, which
     * JSON cannot hold. */
    r = run_results("{'chain': {'n': 1}, 'walls': {'left': {'absent': true}, "
                    "'right': {'absent': true}}, 't_end_us': 5}",
                    &sum);
    assert_true(isinf(sum.t_contact_min_us));
    assert_true(json_is_null(json_object_get(r, "t_contact_min_us")));
    assert_true(num(r, "tolerance") == HC_DEFAULT_TOLERANCE);
    json_decref(r);
}

/* Systematic mutations of valid specs: at every node, replace the value by
 * each JSON type (and -1, 1.5), delete object members, add an unknown
 * member to every object.  Each mutant is either valid or rejected with a
 * field at or below the mutated node, and a message that starts with it. */
typedef struct mutation_stats {
    int tried, rejected;
} mutation_stats;

static void check_mutant(json_t *root, const char *node, bool exact,
                         const char *parent, mutation_stats *st)
{
    hc_spec *s = malloc(sizeof *s);
    hc_error err;
    assert_non_null(s);
    int rc = hc_spec_from_json(root, s, &err);
    st->tried++;
    if (rc != HC_OK) {
        st->rejected++;
        size_t nl = strlen(node);
        bool at = strcmp(err.field, node) == 0;
        bool below = !exact && strncmp(err.field, node, nl) == 0 &&
                     err.field[nl] == '/';
        /* A deleted member may leave its object incomplete ("exactly one
         * of …"): then the object is at fault. */
        bool up = parent && strcmp(err.field, parent) == 0;
        if (rc != HC_EINVAL || !(at || below || up))
            fail_msg("mutating %s: error at \"%s\" (%s)", node, err.field,
                     err.message);
        char prefix[HC_ERROR_FIELD_MAX + 4];
        snprintf(prefix, sizeof prefix, "%s: ", err.field);
        if (strncmp(err.message, prefix, strlen(prefix)) != 0)
            fail_msg("mutating %s: message does not start with the field: %s",
                     node, err.message);
    }
    free(s);
}

static void mutate_tree(json_t *root, json_t *node, const char *path,
                        mutation_stats *st)
{
    char p[HC_ERROR_FIELD_MAX];
    if (json_is_object(node)) {
        /* An unknown member is named exactly. */
        json_object_set_new(node, "zz_unknown", json_true());
        snprintf(p, sizeof p, "%s/zz_unknown", path);
        check_mutant(root, p, true, NULL, st);
        json_object_del(node, "zz_unknown");
        /* Walk a snapshot of the keys: deleting and re-adding a member
         * moves it to the end, which a live iteration would visit again. */
        size_t nkeys = json_object_size(node), k = 0;
        char **keys = calloc(nkeys, sizeof *keys);
        const char *kname;
        json_t *child;
        assert_non_null(keys);
        json_object_foreach(node, kname, child) keys[k++] = strdup(kname);
        for (k = 0; k < nkeys; k++) {
            const char *key = keys[k];
            snprintf(p, sizeof p, "%s/%s", path, key);
            json_t *saved = json_incref(json_object_get(node, key));
            /* Replace by each kind of value. */
            json_t *subs[] = {json_null(),   json_true(),      json_string("x"),
                              json_real(1.5), json_integer(-1), json_array(),
                              json_object()};
            for (size_t i = 0; i < sizeof subs / sizeof subs[0]; i++) {
                json_object_set_new(node, key, subs[i]);
                check_mutant(root, p, false, NULL, st);
            }
            /* Delete it: valid (a default) or "is required" at p. */
            json_object_del(node, key);
            check_mutant(root, p, true, path, st);
            json_object_set_new(node, key, saved);
            mutate_tree(root, json_object_get(node, key), p, st);
        }
        for (k = 0; k < nkeys; k++)
            free(keys[k]);
        free(keys);
    } else if (json_is_array(node)) {
        for (size_t i = 0; i < json_array_size(node); i++) {
            snprintf(p, sizeof p, "%s/%zu", path, i);
            json_t *saved = json_incref(json_array_get(node, i));
            json_t *subs[] = {json_null(), json_string("x"), json_real(1.5),
                              json_integer(-1), json_object()};
            for (size_t k = 0; k < sizeof subs / sizeof subs[0]; k++) {
                json_array_set_new(node, i, subs[k]);
                check_mutant(root, p, false, NULL, st);
            }
            json_array_set_new(node, i, saved);
            mutate_tree(root, json_array_get(node, i), p, st);
        }
    }
}

static void test_mutations(void **state)
{
    (void)state;
    const char *specs[] = {
        issue_example,
        "{'name': 'toy', 'chain': {'n': 39, 'radius_mm': 6, 'material': "
        "'stainless_steel', 'segments': [{'first': 19, 'last': 21, "
        "'radius_mm': 3, 'material': {'youngs_modulus_gpa': 0.03, "
        "'poisson_ratio': 0.48, 'density_mg_mm3': 1.2}}]}, 'walls': {'left': "
        "{'absent': true}, 'right': {'material': 'rubber_hard'}}, 'kicks': "
        "[{'grain': 1, 'velocity_mm_us': 9.899e-5}, {'grain': 39, "
        "'velocity_mm_us': -9.899e-5}], 'contact_exponent': 2.5, "
        "'t_end_us': 1000, 'tolerance': 1e-6, 'record': {'every_us': 1, "
        "'ke_density_every_us': 10, 'grain_velocities': [19], "
        "'grain_velocities_every_us': 2, 'late_fraction': 0.2, "
        "'late_velocities': true}, 'analysis_options': {'ke_interval_us': 50,"
        " 'dct_window_us': 1000, 'dct_cut_hz': 200, 'histogram_bins': 30, "
        "'rebound_fraction': 0.1}, 'cache': true}",
    };
    mutation_stats st = {0, 0};
    for (size_t i = 0; i < sizeof specs / sizeof specs[0]; i++) {
        char *t = spec_text(specs[i]);
        json_error_t jerr;
        json_t *root = json_loads(t, 0, &jerr);
        assert_non_null(root);
        mutate_tree(root, root, "", &st);
        json_decref(root);
        free(t);
    }
    /* The walk really covered the specs (hundreds of mutants, most of
     * them mistakes). */
    assert_true(st.tried > 400);
    assert_true(st.rejected > st.tried / 2);
    print_message("# %d mutants, %d rejected with their field\n", st.tried,
                  st.rejected);
}

/* A curve is written column by column with its names. */
static void test_curve_json(void **state)
{
    (void)state;
    static const char *const cols[] = {"t_us", "kappa"};
    const double data[] = {0.0, 1.5, 100.0, 0.25, 200.0, 1.0 / 0.0};
    hc_curve c = {"ke_fluctuation", 2, cols, 3, data};
    json_t *j = hc_curve_to_json(&c);
    assert_string_equal(json_string_value(json_object_get(j, "name")),
                        "ke_fluctuation");
    json_t *d = json_object_get(j, "data");
    assert_int_equal(json_array_size(d), 2);
    assert_int_equal(json_array_size(json_array_get(d, 0)), 3);
    assert_true(json_real_value(json_array_get(json_array_get(d, 0), 2)) ==
                200.0);
    assert_true(json_real_value(json_array_get(json_array_get(d, 1), 1)) ==
                0.25);
    /* Non-finite values are not valid JSON numbers: they become null. */
    assert_true(json_is_null(json_array_get(json_array_get(d, 1), 2)));
    assert_string_equal(
        json_string_value(json_array_get(json_object_get(j, "columns"), 1)),
        "kappa");
    json_decref(j);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_issue_example),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_custom_material),
        cmocka_unit_test(test_unknown_fields),
        cmocka_unit_test(test_wrong_types),
        cmocka_unit_test(test_required),
        cmocka_unit_test(test_out_of_range),
        cmocka_unit_test(test_kick_and_step_rules),
        cmocka_unit_test(test_integrator_and_precision),
        cmocka_unit_test(test_materials),
        cmocka_unit_test(test_walls),
        cmocka_unit_test(test_analyses),
        cmocka_unit_test(test_document_level),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_canonical_hash),
        cmocka_unit_test(test_canonical_text_is_one_printing),
        cmocka_unit_test(test_direct_writer_matches_jansson),
        cmocka_unit_test(test_to_json_shape),
        cmocka_unit_test(test_results_json),
        cmocka_unit_test(test_mutations),
        cmocka_unit_test(test_curve_json),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
