/* hertzchain — the spec paths a sweep axis may vary, and setting them.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The table mirrors schema/job-spec-v1.schema.json (tests/sweep checks
 * that every path here exists in the schema).  Value types are checked
 * here so that a request is rejected with the axis value's pointer; the
 * ranges are left to hc_spec_from_json, which sees each whole point.
 */
#include "sweep/sweep.h"
#include "sweep/sweep_internal.h"

#include <math.h>
#include <string.h>

typedef enum path_kind {
    PK_STRING,
    PK_INTEGER,
    PK_NUMBER,
    PK_BOOLEAN,
    PK_MATERIAL,      /* a table name or a material object */
    PK_WALL,          /* a wall object (or a material name) */
    PK_ARRAY,
    PK_OBJECT,
} path_kind;

typedef struct path_entry {
    const char *path;
    path_kind kind;
} path_entry;

static const path_entry k_paths[] = {
    {"name", PK_STRING},
    {"chain", PK_OBJECT},
    {"chain.n", PK_INTEGER},
    {"chain.radius_mm", PK_NUMBER},
    {"chain.material", PK_MATERIAL},
    {"chain.segments", PK_ARRAY},
    {"walls", PK_OBJECT},
    {"walls.left", PK_WALL},
    {"walls.right", PK_WALL},
    {"walls.left.d_prefactor", PK_NUMBER},
    {"walls.right.d_prefactor", PK_NUMBER},
    {"walls.left.material", PK_MATERIAL},
    {"walls.right.material", PK_MATERIAL},
    {"kicks", PK_ARRAY},
    {"contact_exponent", PK_NUMBER},
    {"t_end_us", PK_NUMBER},
    {"dt_us", PK_NUMBER},
    {"tolerance", PK_NUMBER},
    {"record", PK_OBJECT},
    {"record.every_us", PK_NUMBER},
    {"record.ke_density_every_us", PK_NUMBER},
    {"record.grain_velocities", PK_ARRAY},
    {"record.grain_velocities_every_us", PK_NUMBER},
    {"record.late_fraction", PK_NUMBER},
    {"record.late_velocities", PK_BOOLEAN},
    {"analyses", PK_ARRAY},
    {"analysis_options", PK_OBJECT},
    {"analysis_options.ke_interval_us", PK_NUMBER},
    {"analysis_options.dct_window_us", PK_NUMBER},
    {"analysis_options.dct_cut_hz", PK_NUMBER},
    {"analysis_options.histogram_bins", PK_INTEGER},
    {"analysis_options.rebound_fraction", PK_NUMBER},
    {"cache", PK_BOOLEAN},
};

static const path_entry *find_path(const char *path)
{
    for (size_t i = 0; i < sizeof k_paths / sizeof k_paths[0]; i++)
        if (strcmp(k_paths[i].path, path) == 0)
            return &k_paths[i];
    return NULL;
}

/* Checks that path names a field of the v1 spec. */
int hc_sweep_check_path(const char *path, hc_error *err)
{
    if (!path || !*path)
        return hc_error_set(err, HC_EINVAL, NULL, "empty path");
    if (!find_path(path))
        return hc_error_set(err, HC_EINVAL, NULL, "unknown path %s", path);
    return HC_OK;
}

static const char *kind_name(path_kind k)
{
    switch (k) {
    case PK_STRING: return "a string";
    case PK_INTEGER: return "an integer";
    case PK_NUMBER: return "a number";
    case PK_BOOLEAN: return "true or false";
    case PK_MATERIAL: return "a material name or a material object";
    case PK_WALL: return "a wall object";
    case PK_ARRAY: return "an array";
    case PK_OBJECT: return "an object";
    }
    return "?";
}

/* Checks that value has the JSON type the path takes. */
int hc_sweep_check_value(const char *path, const json_t *value, hc_error *err)
{
    const path_entry *e = find_path(path);
    if (!e)
        return hc_error_set(err, HC_EINVAL, NULL, "unknown path %s", path);
    bool ok = false;
    switch (e->kind) {
    case PK_STRING: ok = json_is_string(value); break;
    case PK_INTEGER:
        ok = json_is_integer(value) ||
             (json_is_real(value) && isfinite(json_real_value(value)) &&
              json_real_value(value) == floor(json_real_value(value)) &&
              fabs(json_real_value(value)) < 1e15);
        break;
    case PK_NUMBER:
        ok = json_is_number(value) && isfinite(json_number_value(value));
        break;
    case PK_BOOLEAN: ok = json_is_boolean(value); break;
    case PK_MATERIAL: ok = json_is_string(value) || json_is_object(value); break;
    case PK_WALL: ok = json_is_object(value); break;
    case PK_ARRAY: ok = json_is_array(value); break;
    case PK_OBJECT: ok = json_is_object(value); break;
    }
    if (!ok)
        return hc_error_set(err, HC_EINVAL, NULL, "%s takes %s", path,
                            kind_name(e->kind));
    return HC_OK;
}

/* Keys of a wall object that exclude each other (the schema's oneOf). */
static const char *const k_wall_kinds[] = {"d_prefactor", "material",
                                           "absent"};

/* Sets root[path] = value (a new reference is taken), creating the
 * intermediate objects and removing the fields the new one excludes. */
int hc_sweep_set_path(json_t *root, const char *path, json_t *value,
                      hc_error *err)
{
    int rc = hc_sweep_check_value(path, value, err);
    if (rc != HC_OK)
        return rc;
    /* Known to exist now: hc_sweep_check_value refused unknown paths. */
    const path_entry *entry = find_path(path);
    if (!entry)
        return hc_error_set(err, HC_EINVAL, NULL, "unknown path %s", path);
    if (!json_is_object(root))
        return hc_error_set(err, HC_EINVAL, NULL, "the spec is not an object");

    char buf[128];
    if (strlen(path) >= sizeof buf)
        return hc_error_set(err, HC_EINVAL, NULL, "path too long");
    strcpy(buf, path);

    json_t *obj = root;
    char *seg = buf;
    for (;;) {
        char *dot = strchr(seg, '.');
        if (!dot)
            break;
        *dot = '\0';
        json_t *child = json_object_get(obj, seg);
        if (!json_is_object(child)) {
            /* A missing intermediate object is created; a non-object one
             * cannot be in a valid spec and is replaced. */
            json_t *fresh = json_object();
            if (!fresh || json_object_set_new(obj, seg, fresh) != 0)
                return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
            child = fresh;
        }
        obj = child;
        seg = dot + 1;
    }

    /* The leaf's parent is a wall object when the path is walls.X.<kind>. */
    bool wall_leaf = strncmp(path, "walls.", 6) == 0 &&
                     strchr(path + 6, '.') != NULL;
    if (wall_leaf)
        for (size_t i = 0; i < sizeof k_wall_kinds / sizeof k_wall_kinds[0];
             i++)
            if (strcmp(k_wall_kinds[i], seg) != 0)
                json_object_del(obj, k_wall_kinds[i]);
    if (obj == root && strcmp(seg, "dt_us") == 0)
        json_object_del(root, "tolerance");
    if (obj == root && strcmp(seg, "tolerance") == 0)
        json_object_del(root, "dt_us");

    /* An integral real (38.0) for an integer field is stored as an integer:
     * the spec parser is strict about the JSON type. */
    json_t *stored = json_is_real(value) && entry->kind == PK_INTEGER
                         ? json_integer((json_int_t)json_real_value(value))
                         : json_incref(value);
    if (!stored || json_object_set_new(obj, seg, stored) != 0)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    return HC_OK;
}

/* The table, for tests that keep it in sync with the schema. */
const char *hc__sweep_path_at(size_t i)
{
    return i < sizeof k_paths / sizeof k_paths[0] ? k_paths[i].path : NULL;
}
