/* hertzchain — `hertzchain materials`, `hertzchain health` and
 * `hertzchain me`.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The materials table comes from the server (the engine's table of the
 * paper's appendix), so the client carries no physics of its own.
 */
#include <stdio.h>
#include <string.h>

#include <jansson.h>

#include "client.h"
#include "http.h"
#include "table.h"

const char hc__usage_materials[] =
    "usage: hertzchain materials [--json]\n"
    "\n"
    "List the materials the server knows by name (the paper's appendix\n"
    "table): Young's modulus in GPa, Poisson ratio, density in mg/mm³ and\n"
    "rho·D.  Use a name in a spec or with `submit --material`.\n";

const char hc__usage_health[] =
    "usage: hertzchain health [--json]\n"
    "\n"
    "Ask the server whether it is up (no token needed): status, version,\n"
    "engine, workers, queued and running jobs.  Exit 0 when it answers\n"
    "\"ok\", 3 otherwise.\n";

/* Run a command that takes no arguments: GET path into *reply. */
static int get_simple(hc__cli *cli, const char *command, const char *path,
                      int argc, char **argv, json_t **reply)
{
    hc__args a;
    int rc = hc__args_parse(cli, command, NULL, 0, argc, argv, &a);
    if (rc)
        return rc;
    if (a.npos) {
        rc = hc__usage(cli, "%s: unexpected argument '%s'", command, a.pos[0]);
    } else {
        hc__http *h = hc__cli_http(cli);
        rc = h ? hc__http_get_json(h, path, reply, &cli->fail)
               : cli->fail.exit_code;
    }
    hc__args_free(&a);
    return rc;
}

int hc__cmd_materials(hc__cli *cli, int argc, char **argv)
{
    json_t *reply = NULL;
    int rc = get_simple(cli, "materials", "/v1/materials", argc, argv, &reply);
    if (rc)
        return rc;
    if (cli->json) {
        if (hc__print_json(reply) != 0)
            rc = hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
        json_decref(reply);
        return rc;
    }
    static const char *const head[] = {"NAME", "YOUNGS_MODULUS_GPA",
                                       "POISSON_RATIO", "DENSITY_MG_MM3",
                                       "RHO_D_US2_MM2"};
    hc__table *t = hc__table_new(5, head);
    if (!t) {
        json_decref(reply);
        return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
    }
    size_t i;
    json_t *m;
    json_array_foreach(json_object_get(reply, "materials"), i, m) {
        char c[5][64];
        static const char *const keys[] = {"name", "youngs_modulus_gpa",
                                           "poisson_ratio", "density_mg_mm3",
                                           "rho_d_us2_mm2"};
        for (int k = 0; k < 5; k++)
            hc__fmt_scalar(json_object_get(m, keys[k]), c[k], sizeof c[k]);
        const char *row[] = {c[0], c[1], c[2], c[3], c[4]};
        if (hc__table_add(t, row) != 0) {
            rc = hc__failf(cli, HC__EXIT_SERVER, "out of memory");
            break;
        }
    }
    if (!rc)
        hc__table_print(t, stdout);
    hc__table_free(t);
    json_decref(reply);
    return rc;
}

int hc__cmd_health(hc__cli *cli, int argc, char **argv)
{
    json_t *reply = NULL;
    int rc = get_simple(cli, "health", "/v1/health", argc, argv, &reply);
    if (rc)
        return rc;
    if (cli->json) {
        if (hc__print_json(reply) != 0)
            rc = hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
    } else {
        printf("server:   %s\n", cli->server);
        hc__print_readable(stdout, reply, NULL, 0);
    }
    const char *status = json_string_value(json_object_get(reply, "status"));
    if (!rc && (!status || strcmp(status, "ok") != 0))
        rc = hc__failf(cli, HC__EXIT_SERVER, "the server reports status '%s'",
                       status ? status : "(none)");
    json_decref(reply);
    return rc;
}

const char hc__usage_me[] =
    "usage: hertzchain me [--json]\n"
    "\n"
    "Who the token belongs to, what you store and use, and your limits:\n"
    "stored and reserved bytes against your storage quota, CPU seconds of\n"
    "your jobs, jobs queued and running, the per-job limits.\n";

/* "1.23 GiB" (binary prefixes, as the daemon's flags) of a JSON number. */
static void fmt_bytes(json_t *v, char *buf, size_t len)
{
    double b = json_number_value(v);
    static const char *const unit[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB"};
    int u = 0;
    while (b >= 1024.0 && u < 5) {
        b /= 1024.0;
        u++;
    }
    snprintf(buf, len, "%.3g %s", b, unit[u]);
}

int hc__cmd_me(hc__cli *cli, int argc, char **argv)
{
    json_t *reply = NULL;
    int rc = get_simple(cli, "me", "/v1/me", argc, argv, &reply);
    if (rc)
        return rc;
    if (cli->json) {
        if (hc__print_json(reply) != 0)
            rc = hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
        json_decref(reply);
        return rc;
    }
    json_t *st = json_object_get(reply, "storage");
    json_t *jobs = json_object_get(reply, "jobs");
    json_t *lim = json_object_get(reply, "limits");
    char stored[32], reserved[32], quota[32], job_max[32], disk[32];
    fmt_bytes(json_object_get(st, "stored_bytes"), stored, sizeof stored);
    fmt_bytes(json_object_get(st, "reserved_bytes"), reserved, sizeof reserved);
    fmt_bytes(json_object_get(st, "quota_bytes"), quota, sizeof quota);
    fmt_bytes(json_object_get(lim, "max_job_storage_bytes"), job_max,
              sizeof job_max);
    fmt_bytes(json_object_get(lim, "min_free_disk_bytes"), disk, sizeof disk);
    double q = json_number_value(json_object_get(st, "quota_bytes"));
    double used = json_number_value(json_object_get(st, "stored_bytes")) +
                  json_number_value(json_object_get(st, "reserved_bytes"));
    printf("user:        %s%s\n",
           json_string_value(json_object_get(reply, "name")),
           json_is_true(json_object_get(reply, "admin")) ? " (admin)" : "");
    printf("storage:     %s stored, %s reserved by queued/running jobs, "
           "quota %s%s (%.1f%% used)\n",
           stored, reserved, quota,
           json_is_true(json_object_get(st, "quota_default")) ? " (default)"
                                                              : "",
           q > 0 ? 100.0 * used / q : 0.0);
    printf("cpu:         %.1f s\n",
           json_number_value(json_object_get(reply, "cpu_seconds")));
    printf("jobs:        %lld queued, %lld running, %lld in all\n",
           (long long)json_integer_value(json_object_get(jobs, "queued")),
           (long long)json_integer_value(json_object_get(jobs, "running")),
           (long long)json_integer_value(json_object_get(jobs, "total")));
    printf("limits:      %s per job, %.3g grain-steps per job, %lld queued "
           "jobs, %s free disk kept\n",
           job_max,
           json_number_value(json_object_get(lim, "max_job_size_grain_steps")),
           (long long)json_integer_value(json_object_get(lim, "max_queued_jobs")),
           disk);
    json_decref(reply);
    return rc;
}
