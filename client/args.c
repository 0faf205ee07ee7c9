/* hertzchain — the client's option parser.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * `--name value`, `--name=value`, `-x value`, flags, `--` to end options and
 * `-` as a positional (stdin).  The global options are accepted anywhere
 * after the command too, so `hertzchain list --json` and
 * `hertzchain --json list` mean the same.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "client.h"

/* Options every command accepts, applied straight to cli. */
static bool take_global(hc__cli *cli, const char *arg, const char *value,
                        bool *used_value, bool *is_global, int *rc)
{
    *used_value = false;
    *is_global = true;
    *rc = 0;
    if (strcmp(arg, "--json") == 0) {
        cli->json = true;
    } else if (strcmp(arg, "-q") == 0 || strcmp(arg, "--quiet") == 0) {
        cli->quiet = true;
    } else if (strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0) {
        cli->help = true;
    } else if (strcmp(arg, "--server") == 0 || strcmp(arg, "--token") == 0 ||
               strcmp(arg, "--cacert") == 0) {
        if (!value) {
            *rc = hc__usage(cli, "%s needs a value", arg);
            return true;
        }
        if (arg[2] == 's')
            cli->server_arg = value;
        else if (arg[2] == 't')
            cli->token_arg = value;
        else
            cli->cacert_arg = value;
        *used_value = true;
    } else {
        *is_global = false;
    }
    return *is_global;
}

void hc__args_free(hc__args *a)
{
    for (size_t i = 0; i < HC__MAX_OPTS; i++) {
        free(a->values[i]);
        a->values[i] = NULL;
    }
    free(a->pos);
    a->pos = NULL;
    a->npos = 0;
}

/* Store value (may be NULL for a flag) as an occurrence of option i. */
static int add_value(hc__cli *cli, hc__args *a, size_t i, const char *value,
                     int argc)
{
    if (a->count[i] && !a->specs[i].repeatable)
        return hc__usage(cli, "--%s given twice", a->specs[i].name);
    if (!a->values[i] && !(a->values[i] = calloc((size_t)argc + 1,
                                                 sizeof(char *))))
        return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
    a->values[i][a->count[i]++] = value;
    return 0;
}

int hc__args_parse(hc__cli *cli, const char *command, const hc__optspec *specs,
                   size_t nspecs, int argc, char **argv, hc__args *out)
{
    memset(out, 0, sizeof *out);
    out->specs = specs;
    out->nspecs = nspecs < HC__MAX_OPTS ? nspecs : HC__MAX_OPTS;
    if (!(out->pos = calloc((size_t)argc + 1, sizeof(char *))))
        return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
    bool options_done = false;
    int rc = 0;
    for (int k = 0; k < argc && !rc; k++) {
        char *arg = argv[k];
        if (options_done || arg[0] != '-' || strcmp(arg, "-") == 0) {
            out->pos[out->npos++] = arg;
            continue;
        }
        if (strcmp(arg, "--") == 0) {
            options_done = true;
            continue;
        }
        /* Split --name=value. */
        char name[64];
        const char *inline_value = NULL;
        const char *eq = arg[1] == '-' ? strchr(arg, '=') : NULL;
        size_t nlen = eq ? (size_t)(eq - arg) : strlen(arg);
        if (nlen >= sizeof name) {
            rc = hc__usage(cli, "unknown option %.60s… for '%s'", arg, command);
            break;
        }
        memcpy(name, arg, nlen);
        name[nlen] = '\0';
        if (eq)
            inline_value = eq + 1;
        const char *next = inline_value ? inline_value
                                        : (k + 1 < argc ? argv[k + 1] : NULL);

        bool used, is_global;
        if (take_global(cli, name, next, &used, &is_global, &rc)) {
            if (!rc && used && !inline_value)
                k++;
            if (!rc && !used && inline_value)
                rc = hc__usage(cli, "%s takes no value", name);
            continue;
        }
        size_t i = 0;
        for (; i < out->nspecs; i++) {
            const hc__optspec *s = &specs[i];
            if ((name[1] == '-' && strcmp(name + 2, s->name) == 0) ||
                (name[1] != '-' && name[2] == '\0' && s->short_name &&
                 name[1] == s->short_name))
                break;
        }
        if (i == out->nspecs) {
            rc = hc__usage(cli,
                           "unknown option %s for '%s' (see hertzchain help %s)",
                           name, command, command);
            break;
        }
        if (specs[i].takes_value) {
            if (!next) {
                rc = hc__usage(cli, "%s needs a value", name);
                break;
            }
            rc = add_value(cli, out, i, next, argc);
            if (!inline_value)
                k++;
        } else {
            if (inline_value) {
                rc = hc__usage(cli, "%s takes no value", name);
                break;
            }
            rc = add_value(cli, out, i, NULL, argc);
        }
    }
    if (rc)
        hc__args_free(out);
    return rc;
}

int hc__args_index(const hc__args *a, const char *name)
{
    for (size_t i = 0; i < a->nspecs; i++)
        if (strcmp(a->specs[i].name, name) == 0)
            return (int)i;
    return -1;
}

bool hc__args_has(const hc__args *a, const char *name)
{
    int i = hc__args_index(a, name);
    return i >= 0 && a->count[i] > 0;
}

const char *hc__args_get(const hc__args *a, const char *name)
{
    int i = hc__args_index(a, name);
    if (i < 0 || a->count[i] == 0)
        return NULL;
    return a->values[i][a->count[i] - 1];
}

int hc__parse_double(hc__cli *cli, const char *what, const char *text,
                     double *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v))
        return hc__usage(cli, "%s: '%s' is not a number", what, text);
    *out = v;
    return 0;
}

int hc__parse_long(hc__cli *cli, const char *what, const char *text,
                   long *out)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end != '\0' || errno == ERANGE)
        return hc__usage(cli, "%s: '%s' is not an integer", what, text);
    *out = v;
    return 0;
}

int hc__parse_job_id(hc__cli *cli, const char *text, long *out)
{
    long v;
    if (hc__parse_long(cli, "job id", text, &v) != 0 || v <= 0)
        return hc__usage(cli, "'%s' is not a job id (a positive integer)",
                         text);
    *out = v;
    return 0;
}
