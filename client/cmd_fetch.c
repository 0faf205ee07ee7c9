/* hertzchain — fetching what a job recorded: results, series, ke-density,
 * grain-velocities.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Streams are copied from the socket to the output as they arrive (a full
 * series with --max-points 0 can be hundreds of MiB); with -o FILE they go
 * to a temporary file beside FILE that is renamed over it only when the
 * download completed, so a failed download never leaves a truncated FILE
 * nor clobbers an earlier good one.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <jansson.h>

#include "client.h"
#include "http.h"
#include "table.h"

const char hc__usage_results[] =
    "usage: hertzchain results ID [--json]\n"
    "\n"
    "Print the results of a succeeded job (its results.json): dt used, steps,\n"
    "energy errors, timings and one section per analysis, in readable form,\n"
    "or as the JSON document with --json.  An ensemble job (\"ensemble\" in\n"
    "its spec) shows replica 0's document, then every figure over the\n"
    "replicas: mean ± std/sqrt(n), std and n (the replicas that gave a\n"
    "number; each replica's value is in the --json output).  Exit status 1 when the job failed\n"
    "or was cancelled (it has no results), 3 while it is still queued or\n"
    "running (the server answers 409).\n";

#define STREAM_USAGE(cmd, what)                                               \
    "usage: hertzchain " cmd " ID [--from-us A] [--to-us B] [--max-points K]\n" \
    "       [--csv | --json | --npy] [-o FILE]\n"                              \
    "\n"                                                                      \
    "Download " what " of a job, as CSV (the default: a header row\n"          \
    "with the API's column names, one row per point), as the API's\n"         \
    "column-oriented JSON with --json, or as a NumPy .npy file with --npy\n"   \
    "(a structured array, one field per column: numpy.load(FILE)), to\n"      \
    "stdout or to FILE.\n"                                                    \
    "\n"                                                                      \
    "  --from-us A, --to-us B  time window in µs (inclusive; default all)\n"  \
    "  --max-points K          decimate to about K points keeping each bin's\n" \
    "                          min and max (0 = every point); the default is\n" \
    "                          every point with -o FILE or --npy, the\n"     \
    "                          server's 2000 for text on stdout\n"             \
    "  -o FILE                 write the complete data to FILE (replaced only\n" \
    "                          when the download completed; - is stdout)\n"    \
    "\n"                                                                      \
    "The data is streamed to the output as it arrives, never held whole.\n"

const char hc__usage_series[] =
    STREAM_USAGE("series", "the energy/force series (t_us, kinetic_j, …)");
const char hc__usage_ke_density[] = STREAM_USAGE(
    "ke-density", "the kinetic-energy density matrix (t_us, then\n"
    "g<i>_ke_fraction: grain i's kinetic energy over the total energy)");
const char hc__usage_grain_velocities[] = STREAM_USAGE(
    "grain-velocities", "the velocities of the listed grains (t_us, v<i>_mm_us)");

static const hc__optspec stream_opts[] = {
    {"from-us", 0, true, false},
    {"to-us", 0, true, false},
    {"max-points", 0, true, false},
    {"csv", 0, false, false},
    {"npy", 0, false, false},
    {"output", 'o', true, false},
};

int hc__cmd_results(hc__cli *cli, int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, "results", NULL, 0, argc, argv, &a);
    if (rc)
        return rc;
    json_t *results = NULL;
    long id;
    if (a.npos != 1) {
        rc = hc__usage(cli, "results: %s", a.npos ? "takes one job ID"
                                                   : "missing job ID");
        goto done;
    }
    if ((rc = hc__parse_job_id(cli, a.pos[0], &id)) ||
        (rc = hc__job_results(cli, id, &results)))
        goto done;
    if (cli->json) {
        if (hc__print_json(results) != 0)
            rc = hc__failf(cli, HC__EXIT_SERVER, "writing the output failed");
    } else {
        hc__print_results_readable(stdout, results, 0);
    }
done:
    json_decref(results);
    hc__args_free(&a);
    return rc;
}

/* Append "&key=value" (value checked as a number, then escaped) to the
 * query in q. */
static int add_query(hc__cli *cli, hc__http *h, char *q, size_t cap,
                     const char *key, const char *flag, const char *value,
                     bool integer)
{
    if (integer) {
        long n;
        if (hc__parse_long(cli, flag, value, &n))
            return HC__EXIT_USAGE;
        if (n < 0)
            return hc__usage(cli, "%s: must be 0 (every point) or more", flag);
    } else {
        double d;
        if (hc__parse_double(cli, flag, value, &d))
            return HC__EXIT_USAGE;
    }
    char *e = hc__http_escape(h, value);
    if (!e)
        return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
    size_t len = strlen(q);
    snprintf(q + len, cap - len, "&%s=%s", key, e);
    free(e);
    return 0;
}

/* Download stream (the API's path segment) of the job in argv. */
static int fetch_stream(hc__cli *cli, const char *command, const char *stream,
                        int argc, char **argv)
{
    hc__args a;
    int rc = hc__args_parse(cli, command, stream_opts,
                            sizeof stream_opts / sizeof *stream_opts, argc,
                            argv, &a);
    if (rc)
        return rc;
    char *tmp = NULL;
    FILE *out = NULL;
    long id;
    if (a.npos != 1) {
        rc = hc__usage(cli, "%s: %s", command,
                       a.npos ? "takes one job ID" : "missing job ID");
        goto done;
    }
    if ((rc = hc__parse_job_id(cli, a.pos[0], &id)))
        goto done;
    bool npy = hc__args_has(&a, "npy");
    bool csv = !cli->json && !npy;
    if ((hc__args_has(&a, "csv") + cli->json + npy) > 1) {
        rc = hc__usage(cli, "%s: give one of --csv, --json and --npy", command);
        goto done;
    }
    const char *format = npy ? "npy" : csv ? "csv" : "json";
    const char *accept = npy   ? "application/octet-stream"
                         : csv ? "text/csv"
                               : "application/json";
    const char *file = hc__args_get(&a, "output");
    bool to_file = file && strcmp(file, "-") != 0;
    /* Binary on a terminal is noise that can leave it in a strange state. */
    if (npy && !to_file && isatty(STDOUT_FILENO)) {
        rc = hc__usage(cli, "%s --npy: the .npy file is binary; give -o FILE "
                       "or redirect stdout", command);
        goto done;
    }
    hc__http *h = hc__cli_http(cli);
    if (!h) {
        rc = cli->fail.exit_code;
        goto done;
    }
    char path[768];
    snprintf(path, sizeof path, "/v1/jobs/%ld/%s?format=%s", id, stream,
             format);
    const char *v;
    if ((v = hc__args_get(&a, "from-us")) &&
        (rc = add_query(cli, h, path, sizeof path, "from_us", "--from-us", v,
                        false)))
        goto done;
    if ((v = hc__args_get(&a, "to-us")) &&
        (rc = add_query(cli, h, path, sizeof path, "to_us", "--to-us", v,
                        false)))
        goto done;
    /* A file (or a .npy, which is for numpy) is for analysis: every
     * recorded point unless --max-points says otherwise.  The terminal
     * keeps the server's default decimation (a screenful, not hundreds of
     * MiB). */
    if (!(v = hc__args_get(&a, "max-points")) && (to_file || npy))
        v = "0";
    if (v && (rc = add_query(cli, h, path, sizeof path, "max_points",
                             "--max-points", v, true)))
        goto done;

    if (!to_file) {
        rc = hc__http_get_to_file(h, path, accept, stdout, &cli->fail);
        goto done;
    }
    size_t n = strlen(file) + sizeof ".partXXXXXX";
    if (!(tmp = malloc(n))) {
        rc = hc__failf(cli, HC__EXIT_SERVER, "out of memory");
        goto done;
    }
    snprintf(tmp, n, "%s.partXXXXXX", file);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        rc = hc__usage(cli, "-o %s: cannot create a file there: %s", file,
                       strerror(errno));
        free(tmp);
        tmp = NULL;
        goto done;
    }
    /* mkstemp makes the file 0600; a download is an ordinary file, so give it
     * the mode open(2) would have: 0666 less the umask. */
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    if (!(out = fdopen(fd, "wb"))) {
        close(fd);
        rc = hc__failf(cli, HC__EXIT_SERVER, "-o %s: %s", file, strerror(errno));
        goto done;
    }
    rc = hc__http_get_to_file(h, path, accept, out, &cli->fail);
    int close_rc = fclose(out);
    out = NULL;
    if (!rc && close_rc != 0)
        rc = hc__failf(cli, HC__EXIT_SERVER, "-o %s: writing failed: %s", file,
                       strerror(errno));
    if (!rc && rename(tmp, file) != 0)
        rc = hc__failf(cli, HC__EXIT_SERVER, "-o %s: %s", file, strerror(errno));
done:
    if (out)
        fclose(out);
    if (tmp) {
        if (rc)
            unlink(tmp);
        free(tmp);
    }
    hc__args_free(&a);
    return rc;
}

int hc__cmd_series(hc__cli *cli, int argc, char **argv)
{
    return fetch_stream(cli, "series", "series", argc, argv);
}

int hc__cmd_ke_density(hc__cli *cli, int argc, char **argv)
{
    return fetch_stream(cli, "ke-density", "ke_density", argc, argv);
}

int hc__cmd_grain_velocities(hc__cli *cli, int argc, char **argv)
{
    return fetch_stream(cli, "grain-velocities", "grain_velocities", argc,
                        argv);
}
