/* hertzchain — the paper's systems as named presets (schema/scenes/NAME.json,
 * embedded in the binary at build time by hc_embed_files).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A scene is {"name", "title", "figure", "description", "kind": "spec" |
 * "sweep", "body"}: body is a v1 job spec or a sweep request
 * (sweep/sweep.h).
 */
#ifndef HC_SWEEP_SCENES_H
#define HC_SWEEP_SCENES_H

#include <stddef.h>

#include <jansson.h>

#include "hertzchain/error.h"

#include "common/embedded_file.h"

/* A scene: name ("wall-softness") and the file's JSON text. */
typedef hc_embedded_file hc_scene;

/* The embedded table (generated); sorted as the build lists the files. */
extern const hc_scene hc__scene_table[];
extern const size_t hc__scene_table_count;

/* Every scene; static and read-only. */
const hc_scene *hc_scenes(size_t *count);

/* The scene called name, or NULL. */
const hc_scene *hc_scene_find(const char *name);

/* The scene parsed (new reference), or NULL with err filled when its text
 * is not a valid scene (a build-time mistake the tests catch). */
json_t *hc_scene_json(const hc_scene *scene, hc_error *err);

/* The scene as a sweep request (new reference): a "sweep" scene's body, or
 * {"name": <scene name>, "base": body} for a "spec" scene, so that either
 * kind can go through POST /v1/sweeps.  NULL with err filled. */
json_t *hc_scene_sweep_request(const json_t *scene, hc_error *err);

#endif
