/* schema/job-spec-v1.schema.json says the same as the code: its material
 * and analysis names are the tables', its properties at every level are
 * exactly the fields of the canonical form, every default it documents is
 * the one the parser fills in, and every example spec in schema/examples
 * is accepted and round-trips.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <dirent.h>

#include "hc_config.h"
#include "json/spec_json.h"

static json_t *load_schema(void)
{
    json_error_t jerr;
    json_t *s = json_load_file(HC_SOURCE_SCHEMA_DIR "/job-spec-v1.schema.json",
                               JSON_REJECT_DUPLICATES, &jerr);
    if (!s)
        fail_msg("cannot load the schema: %s (line %d)", jerr.text, jerr.line);
    return s;
}

/* Follow "#/$defs/<name>" references. */
static json_t *resolve(json_t *schema, json_t *node)
{
    json_t *ref = json_object_get(node, "$ref");
    if (!ref)
        return node;
    const char *r = json_string_value(ref);
    assert_true(strncmp(r, "#/$defs/", 8) == 0);
    json_t *target = json_object_get(json_object_get(schema, "$defs"), r + 8);
    assert_non_null(target);
    return target;
}

/* The sub-schema of an object property path, e.g. {"chain", "segments"}
 * descends into array items too. */
static json_t *props_of(json_t *schema, json_t *node)
{
    node = resolve(schema, node);
    json_t *items = json_object_get(node, "items");
    if (items)
        node = resolve(schema, items);
    return json_object_get(node, "properties");
}

static void test_material_names(void **state)
{
    (void)state;
    json_t *s = load_schema();
    json_t *mat = json_object_get(json_object_get(s, "$defs"), "material");
    json_t *names = json_object_get(
        json_array_get(json_object_get(mat, "oneOf"), 0), "enum");
    size_t count;
    const hc_material *table = hc_material_table(&count);
    assert_int_equal(count, 18);
    assert_int_equal(json_array_size(names), count);
    for (size_t i = 0; i < count; i++)
        assert_string_equal(json_string_value(json_array_get(names, i)),
                            table[i].name);
    json_decref(s);
}

static void test_analysis_names(void **state)
{
    (void)state;
    json_t *s = load_schema();
    json_t *an = json_object_get(json_object_get(s, "properties"), "analyses");
    json_t *names = json_object_get(json_object_get(an, "items"), "enum");
    assert_int_equal(json_array_size(names), HC_ANALYSIS_COUNT);
    for (int i = 0; i < HC_ANALYSIS_COUNT; i++)
        assert_string_equal(json_string_value(json_array_get(names, (size_t)i)),
                            hc_analysis_name(i));
    json_decref(s);
}

/* The keys of an object and of a schema "properties" are the same set. */
static void assert_same_keys(json_t *props, json_t *obj, const char *where)
{
    const char *k;
    json_t *v;
    assert_non_null(props);
    assert_non_null(obj);
    json_object_foreach(obj, k, v) {
        if (!json_object_get(props, k))
            fail_msg("%s: canonical field %s is not in the schema", where, k);
    }
    json_object_foreach(props, k, v) {
        if (!json_object_get(obj, k))
            fail_msg("%s: schema property %s is not in the canonical form",
                     where, k);
    }
}

/* A spec that uses every field, so that its canonical form has them all
 * (dt_us and tolerance exclude each other: both forms are checked). */
static const char *const full_spec =
    "{\"name\": \"all\", \"chain\": {\"n\": 5, \"radius_mm\": 6, \"material\": "
    "\"pyrex\", \"segments\": [{\"first\": 2, \"last\": 3, \"radius_mm\": 3, "
    "\"material\": \"cork\"}]}, \"walls\": {\"left\": {\"d_prefactor\": 19}, "
    "\"right\": {\"absent\": true}}, \"kicks\": [{\"grain\": 1, "
    "\"velocity_mm_us\": 1e-4}], \"contact_exponent\": 2.5, \"t_end_us\": "
    "100, \"%s\": %s, \"record\": {\"every_us\": 1, \"ke_density_every_us\": "
    "10, \"grain_velocities\": [3], \"grain_velocities_every_us\": 2, "
    "\"late_fraction\": 0.2, \"late_velocities\": true}, \"analyses\": "
    "[\"dct\"], \"analysis_options\": {\"ke_interval_us\": 10, "
    "\"dct_window_us\": 50, \"dct_cut_hz\": 100, \"histogram_bins\": 10, "
    "\"rebound_fraction\": 0.3}, \"cache\": false, \"ensemble\": "
    "{\"replicas\": 2, \"perturbation\": 1e-6, \"mode\": \"nudge\"}}";

static void test_properties_match_canonical_form(void **state)
{
    (void)state;
    json_t *s = load_schema();
    json_t *root = json_object_get(s, "properties");
    for (int form = 0; form < 2; form++) {
        char text[2048];
        snprintf(text, sizeof text, full_spec, form ? "tolerance" : "dt_us",
                 form ? "1e-7" : "0.01");
        hc_spec *spec = malloc(sizeof *spec);
        hc_error err;
        assert_int_equal(hc_spec_from_text(text, strlen(text), spec, &err),
                         HC_OK);
        json_t *c = hc_spec_to_json(spec);
        /* At the root the schema has both dt_us and tolerance. */
        json_t *rootc = json_deep_copy(c);
        json_object_set_new(rootc, form ? "dt_us" : "tolerance", json_real(1));
        assert_same_keys(root, rootc, "root");
        json_decref(rootc);
        static const char *const objects[] = {"chain", "walls", "record",
                                              "analysis_options", "ensemble"};
        for (size_t i = 0; i < sizeof objects / sizeof objects[0]; i++)
            assert_same_keys(props_of(s, json_object_get(root, objects[i])),
                             json_object_get(c, objects[i]), objects[i]);
        json_t *chain = json_object_get(c, "chain");
        assert_same_keys(
            props_of(s, json_object_get(
                            json_object_get(json_object_get(root, "chain"),
                                            "properties"),
                            "segments")),
            json_array_get(json_object_get(chain, "segments"), 0),
            "segment");
        assert_same_keys(props_of(s, json_object_get(root, "kicks")),
                         json_array_get(json_object_get(c, "kicks"), 0),
                         "kick");
        json_decref(c);
        free(spec);
    }
    json_decref(s);
}

/* Every "default" the schema documents is what the parser fills in. */
static void check_defaults(json_t *props, json_t *canon, const char *where)
{
    const char *k;
    json_t *p;
    json_object_foreach(props, k, p) {
        json_t *def = json_object_get(p, "default");
        if (!def)
            continue;
        json_t *got = json_object_get(canon, k);
        if (!got)
            fail_msg("%s/%s: default documented, field missing", where, k);
        if (!json_equal(def, got) &&
            !(json_is_number(def) && json_is_number(got) &&
              json_number_value(def) == json_number_value(got))) {
            char *a = json_dumps(def, JSON_ENCODE_ANY);
            char *b = json_dumps(got, JSON_ENCODE_ANY);
            fail_msg("%s/%s: schema default %s, parser default %s", where, k,
                     a, b);
        }
    }
}

static void test_documented_defaults(void **state)
{
    (void)state;
    json_t *s = load_schema();
    json_t *root = json_object_get(s, "properties");
    const char *min = "{\"chain\": {\"n\": 38}, \"t_end_us\": 1000}";
    hc_spec *spec = malloc(sizeof *spec);
    hc_error err;
    assert_int_equal(hc_spec_from_text(min, strlen(min), spec, &err), HC_OK);
    json_t *c = hc_spec_to_json(spec);
    check_defaults(root, c, "");
    check_defaults(props_of(s, json_object_get(root, "chain")),
                   json_object_get(c, "chain"), "/chain");
    check_defaults(props_of(s, json_object_get(root, "record")),
                   json_object_get(c, "record"), "/record");
    check_defaults(props_of(s, json_object_get(root, "analysis_options")),
                   json_object_get(c, "analysis_options"),
                   "/analysis_options");
    /* grain_velocities_every_us documents "default: every_us". */
    json_t *rec = json_object_get(c, "record");
    assert_true(json_number_value(json_object_get(rec, "every_us")) ==
                json_number_value(
                    json_object_get(rec, "grain_velocities_every_us")));
    json_decref(c);
    free(spec);
    json_decref(s);
}

static void test_examples(void **state)
{
    (void)state;
    DIR *d = opendir(HC_SOURCE_SCHEMA_DIR "/examples");
    assert_non_null(d);
    struct dirent *e;
    int seen = 0;
    while ((e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".json") != 0)
            continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/examples/%s", HC_SOURCE_SCHEMA_DIR,
                 e->d_name);
        json_error_t jerr;
        json_t *j = json_load_file(path, JSON_REJECT_DUPLICATES, &jerr);
        if (!j)
            fail_msg("%s: %s", e->d_name, jerr.text);
        hc_spec *a = malloc(sizeof *a), *b = malloc(sizeof *b);
        hc_error err;
        if (hc_spec_from_json(j, a, &err) != HC_OK)
            fail_msg("%s: %s", e->d_name, err.message);
        /* The paper's runs are 100000 µs long. */
        assert_true(a->t_end_us == 100000.0);
        json_t *c = hc_spec_to_json(a);
        assert_int_equal(hc_spec_from_json(c, b, &err), HC_OK);
        char ha[65], hb[65];
        hc_spec_canonical_hash(a, ha);
        hc_spec_canonical_hash(b, hb);
        assert_string_equal(ha, hb);
        json_decref(c);
        json_decref(j);
        free(a);
        free(b);
        seen++;
    }
    closedir(d);
    assert_true(seen >= 7);
}

/* The paper's systems are what their names say. */
static hc_spec *load_example(const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/examples/%s", HC_SOURCE_SCHEMA_DIR, name);
    json_error_t jerr;
    json_t *j = json_load_file(path, 0, &jerr);
    if (!j)
        fail_msg("%s: %s", name, jerr.text);
    hc_spec *s = malloc(sizeof *s);
    hc_error err;
    if (hc_spec_from_json(j, s, &err) != HC_OK)
        fail_msg("%s: %s", name, err.message);
    json_decref(j);
    return s;
}

static void test_paper_systems(void **state)
{
    (void)state;
    hc_spec *s = load_example("toy-n39-three-soft-grains.json");
    assert_int_equal(s->n, 39);
    for (int i = 1; i <= 39; i++) {
        int soft = i >= 19 && i <= 21;
        assert_string_equal(hc_spec_grain_material(s, i)->name,
                            soft ? "rubber_hard" : "stainless_steel");
        assert_true(hc_spec_grain_radius(s, i) == (soft ? 3.0 : 6.0));
    }
    assert_string_equal(s->left.material.name, "rubber_hard");
    assert_string_equal(s->right.material.name, "rubber_hard");
    assert_int_equal(s->n_kicks, 2);
    assert_true(s->kicks[0].grain == 1 &&
                s->kicks[0].velocity_mm_us == HC_PAPER_V0_MM_US);
    assert_true(s->kicks[1].grain == 39 &&
                s->kicks[1].velocity_mm_us == -HC_PAPER_V0_MM_US);
    free(s);

    s = load_example("toy-n40-four-soft-grains.json");
    assert_int_equal(s->n, 40);
    for (int i = 1; i <= 40; i++)
        assert_string_equal(hc_spec_grain_material(s, i)->name,
                            i >= 19 && i <= 22 ? "rubber_hard"
                                               : "stainless_steel");
    assert_true(s->kicks[1].grain == 40 && s->kicks[1].velocity_mm_us < 0);
    free(s);

    s = load_example("steel-dw19-walls.json");
    assert_true(s->left.kind == HC_WALL_PREFACTOR && s->left.d_prefactor == 19);
    assert_true(s->right.kind == HC_WALL_PREFACTOR &&
                s->right.d_prefactor == 19);
    free(s);

    s = load_example("silicone-rubber-homogeneous.json");
    assert_string_equal(s->material.name, "silicone_rubber");
    assert_string_equal(s->left.material.name, "silicone_rubber");
    assert_string_equal(s->right.material.name, "silicone_rubber");
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_material_names),
        cmocka_unit_test(test_analysis_names),
        cmocka_unit_test(test_properties_match_canonical_form),
        cmocka_unit_test(test_documented_defaults),
        cmocka_unit_test(test_examples),
        cmocka_unit_test(test_paper_systems),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
