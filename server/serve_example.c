/* hertzchaind serve --example: the README's main job.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * On a database that holds no job yet, submit the paper's steel-grain /
 * rubber-wall chain (schema/examples/steel-grains-rubber-walls.json) as
 * the first administrator, wait for it like any other job of the pool, and
 * print its figures and the page that shows it, so that a new user sees a
 * finished example in the browser at once.  A database that already holds
 * jobs is left alone. */
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "hc_config.h"
#include "json/spec_json.h"
#include "serve_example.h"

#define EXAMPLE_FILE "examples/steel-grains-rubber-walls.json"
/* The example takes about a second; a loaded machine gets ample slack. */
#define EXAMPLE_WAIT_S 600.0

/* The example spec's text from the source tree or the installed schema
 * folder; malloc'ed, or NULL with a message on stderr. */
static char *read_example(size_t *len)
{
    const char *dirs[] = {HC_SOURCE_SCHEMA_DIR, HC_INSTALL_SCHEMA_DIR};
    for (size_t i = 0; i < sizeof dirs / sizeof dirs[0]; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dirs[i], EXAMPLE_FILE);
        FILE *f = fopen(path, "rb");
        if (!f)
            continue;
        char *buf = malloc(1 << 20);
        size_t n = buf ? fread(buf, 1, (1 << 20) - 1, f) : 0;
        fclose(f);
        if (!buf)
            break;
        buf[n] = '\0';
        *len = n;
        return buf;
    }
    fprintf(stderr, "hertzchaind serve: --example: %s not found under %s or "
                    "%s\n",
            EXAMPLE_FILE, HC_SOURCE_SCHEMA_DIR, HC_INSTALL_SCHEMA_DIR);
    return NULL;
}

/* The first administrator that is not revoked. */
static int first_admin(hc_store *db, hc_user *out, hc_error *err)
{
    hc_user *users = NULL;
    size_t n = 0;
    int rc = hc_store_user_list(db, &users, &n, err);
    if (rc)
        return rc;
    rc = HC_STORE_ENOTFOUND;
    for (size_t i = 0; i < n; i++)
        if (users[i].admin && !users[i].revoked) {
            *out = users[i];
            rc = HC_OK;
            break;
        }
    free(users);
    if (rc)
        hc_error_set(err, rc, NULL, "no administrator to own the example");
    return rc;
}

static void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* Append "label value unit" to line when section.key is a number. */
static void figure(char *line, size_t size, json_t *r, const char *section,
                   const char *key, const char *label, const char *unit)
{
    json_t *obj = section ? json_object_get(r, section) : r;
    json_t *v = json_object_get(obj, key);
    if (!json_is_number(v))
        return;
    size_t used = strlen(line);
    if (json_is_integer(v))
        snprintf(line + used, size - used, "%s%s %lld%s", used ? ", " : "",
                 label, (long long)json_integer_value(v), unit);
    else
        snprintf(line + used, size - used, "%s%s %.6g%s", used ? ", " : "",
                 label, json_number_value(v), unit);
}

/* One line of the example's figures from its results.json. */
static void print_figures(hc_store *db, int64_t id)
{
    char *text = NULL;
    hc_error err;
    if (hc_store_results_get(db, id, &text, &err) != HC_OK)
        return;
    json_t *r = json_loads(text, 0, NULL);
    free(text);
    if (!r)
        return;
    char line[512] = "";
    figure(line, sizeof line, r, NULL, "dt_us", "dt", " us");
    figure(line, sizeof line, r, NULL, "steps", "steps", "");
    figure(line, sizeof line, r, "energy", "max_rel_error",
           "max energy error", "");
    figure(line, sizeof line, r, "erfc_fit", "tau_star_us", "tau*", " us");
    figure(line, sizeof line, r, "erfc_fit", "sigma_us", "sigma", " us");
    figure(line, sizeof line, r, "erfc_fit", "r2", "R^2", "");
    figure(line, sizeof line, r, NULL, "wall_seconds", "wall time", " s");
    json_t *dct = json_object_get(r, "dct");
    if (json_is_array(dct) && json_array_size(dct) > 0) {
        json_t *d0 = json_array_get(dct, 0);
        size_t used = strlen(line);
        snprintf(line + used, sizeof line - used,
                 ", DCT of grain %lld peaks at %.0f Hz",
                 (long long)json_integer_value(json_object_get(d0, "grain")),
                 json_number_value(json_object_get(d0, "peak_hz")));
    }
    printf("example job %lld: %s\n", (long long)id, line);
    json_decref(r);
}

int hc__serve_example(hc_pool *pool, hc_store *db, const char *url)
{
    hc_error err;
    hc_error_clear(&err);
    int64_t counts[HC_JOB_STATE_COUNT];
    if (hc_store_job_counts(db, 0, counts, &err) != HC_OK)
        goto fail;
    int64_t total = 0;
    for (int s = 0; s < HC_JOB_STATE_COUNT; s++)
        total += counts[s];
    if (total > 0) {
        printf("example: the database already holds %lld job%s; see %s\n",
               (long long)total, total == 1 ? "" : "s", url);
        fflush(stdout);
        return HC_OK;
    }

    size_t len = 0;
    char *text = read_example(&len);
    if (!text)
        return HC_EIO;
    hc_spec *spec = malloc(sizeof *spec);
    int rc = spec ? hc_spec_from_text(text, len, spec, &err) : HC_ENOMEM;
    free(text);
    hc_user admin;
    int64_t id = 0;
    if (rc == HC_OK)
        rc = first_admin(db, &admin, &err);
    if (rc == HC_OK)
        rc = hc_pool_submit(pool, db, &admin, spec, &id, &err);
    free(spec);
    if (rc)
        goto fail;
    printf("example job %lld submitted (the paper's steel grains with rubber "
           "walls, 100000 us)\n",
           (long long)id);
    fflush(stdout);

    hc_job job;
    memset(&job, 0, sizeof job);
    for (long waited = 0; waited < (long)(EXAMPLE_WAIT_S * 1000); waited += 100) {
        hc_job_clear(&job);
        if (hc_store_job_get(db, id, false, &job, &err) != HC_OK)
            goto fail;
        if (hc_job_state_final(job.state))
            break;
        sleep_ms(100);
    }
    if (job.state == HC_JOB_SUCCEEDED) {
        print_figures(db, id);
        printf("example job %lld succeeded: open %s/#/job/%lld\n",
               (long long)id, url, (long long)id);
    } else {
        printf("example job %lld is %s%s%s\n", (long long)id,
               hc_job_state_name(job.state), job.error ? ": " : "",
               job.error ? job.error : "");
    }
    hc_job_clear(&job);
    fflush(stdout);
    return HC_OK;

fail:
    fprintf(stderr, "hertzchaind serve: --example: %s\n", err.message);
    return err.code ? err.code : HC_EINTERNAL;
}
