/* hertzchain — looking up and reading the embedded scenes.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "sweep/scenes.h"

#include <string.h>

/* The embedded scene table (static, read-only) and its length. */
const hc_scene *hc_scenes(size_t *count)
{
    *count = hc__scene_table_count;
    return hc__scene_table;
}

/* The scene called name, or NULL; the entry is static. */
const hc_scene *hc_scene_find(const char *name)
{
    for (size_t i = 0; name && i < hc__scene_table_count; i++)
        if (strcmp(hc__scene_table[i].name, name) == 0)
            return &hc__scene_table[i];
    return NULL;
}

/* Parses a scene and checks its envelope (the body is checked where it is
 * used: by the sweep parser or the spec parser). */
json_t *hc_scene_json(const hc_scene *scene, hc_error *err)
{
    json_error_t jerr;
    json_t *j = json_loads(scene->text, JSON_REJECT_DUPLICATES, &jerr);
    if (!j) {
        hc_error_set(err, HC_EINTERNAL, NULL, "scene %s: %s (line %d)",
                     scene->name, jerr.text, jerr.line);
        return NULL;
    }
    static const char *const keys[] = {"name", "title", "figure",
                                       "description", "kind"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
        if (!json_is_string(json_object_get(j, keys[i]))) {
            hc_error_set(err, HC_EINTERNAL, NULL, "scene %s: no string \"%s\"",
                         scene->name, keys[i]);
            json_decref(j);
            return NULL;
        }
    const char *kind = json_string_value(json_object_get(j, "kind"));
    if ((strcmp(kind, "spec") != 0 && strcmp(kind, "sweep") != 0) ||
        !json_is_object(json_object_get(j, "body"))) {
        hc_error_set(err, HC_EINTERNAL, NULL,
                     "scene %s: kind must be spec or sweep, with an object body",
                     scene->name);
        json_decref(j);
        return NULL;
    }
    return j;
}

/* The scene as a sweep request (a new reference the caller owns). */
json_t *hc_scene_sweep_request(const json_t *scene, hc_error *err)
{
    const char *kind = json_string_value(json_object_get(scene, "kind"));
    json_t *body = json_object_get(scene, "body");
    if (!kind || !json_is_object(body)) {
        hc_error_set(err, HC_EINVAL, NULL, "not a scene");
        return NULL;
    }
    if (strcmp(kind, "sweep") == 0)
        return json_deep_copy(body);
    json_t *req = json_pack("{s:O, s:O}", "name", json_object_get(scene, "name"),
                            "base", body);
    if (!req)
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    return req;
}
