/* hertzchain — `hertzchaind prune --older-than DAYS [--state S,…]`: delete
 * old finished jobs directly on the database and return the pages.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Only final jobs (succeeded, failed, cancelled) are ever pruned, so this
 * is safe while the daemon runs: no worker writes a final job, and each
 * deletion is one transaction (hc_store_job_delete: cache hits of a
 * deleted job keep their results).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cmd_paths.h"
#include "commands.h"
#include "store/store.h"

static void prune_usage(FILE *out)
{
    fprintf(out,
            "usage: hertzchaind prune --older-than DAYS "
            "[--state succeeded,failed,cancelled] [--db PATH]\n"
            "\n"
            "Delete the jobs that finished more than DAYS days ago (a "
            "fraction is fine)\n"
            "and are in one of the states (default: every final state), "
            "with everything\n"
            "they stored; then return the freed pages to the file system.  "
            "Queued and\n"
            "running jobs are never pruned.  Safe while the daemon "
            "serves.\n");
}

/* Bits 1 << state of a comma list; 0 on an unknown name (named). */
static unsigned parse_states(const char *list)
{
    unsigned mask = 0;
    char buf[256];
    snprintf(buf, sizeof buf, "%s", list);
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        int s = hc_job_state_from_name(tok);
        if (s < 0 || !hc_job_state_final(s)) {
            fprintf(stderr, "hertzchaind prune: --state: '%s' is not one of "
                            "succeeded, failed, cancelled\n",
                    tok);
            return 0;
        }
        mask |= 1u << (unsigned)s;
    }
    return mask;
}

static long long file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long long)st.st_size : -1;
}

int hc_cmd_prune(int argc, char **argv)
{
    const char *db_arg = NULL;
    double days = -1;
    unsigned mask = (1u << HC_JOB_SUCCEEDED) | (1u << HC_JOB_FAILED) |
                    (1u << HC_JOB_CANCELLED);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            prune_usage(stdout);
            return HC_EXIT_OK;
        } else if (strcmp(a, "--older-than") == 0 && v) {
            char *end;
            days = strtod(v, &end);
            if (end == v || *end || !(days >= 0) || days > 1e6) {
                fprintf(stderr, "hertzchaind prune: --older-than: '%s' is not "
                                "a number of days in 0 … 1e6\n",
                        v);
                return HC_EXIT_USAGE;
            }
            i++;
        } else if (strcmp(a, "--state") == 0 && v) {
            if (!(mask = parse_states(v)))
                return HC_EXIT_USAGE;
            i++;
        } else if (strcmp(a, "--db") == 0 && v) {
            db_arg = v;
            i++;
        } else {
            fprintf(stderr, "hertzchaind prune: unexpected argument '%s'%s "
                            "(see hertzchaind prune --help)\n",
                    a, v ? "" : " or a missing value");
            return HC_EXIT_USAGE;
        }
    }
    if (days < 0) {
        fprintf(stderr, "hertzchaind prune: --older-than DAYS is required\n");
        prune_usage(stderr);
        return HC_EXIT_USAGE;
    }
    int code;
    char path[4096];
    hc_store *db = hc__open_command_db("prune", db_arg, false, path,
                                       sizeof path, &code);
    if (!db)
        return code;
    hc_error err;
    hc_error_clear(&err);
    code = HC_EXIT_IO;
    long long before = file_size(path);
    int64_t stored0 = 0, stored1 = 0;
    int64_t *ids = NULL;
    size_t n = 0, deleted = 0;
    int64_t cutoff = hc_store_now_us() - (int64_t)llround(days * 86400e6);
    if (hc_store_total_bytes(db, &stored0, &err) != HC_OK ||
        hc_store_job_ids_to_prune(db, cutoff, mask, &ids, &n, &err) != HC_OK)
        goto fail;
    for (size_t i = 0; i < n; i++) {
        int rc = hc_store_job_delete(db, ids[i], &err);
        if (rc == HC_OK)
            deleted++;
        else if (rc != HC_STORE_ENOTFOUND)
            goto fail;
    }
    int64_t freed = 0;
    bool vac = false;
    if (hc_store_vacuum_setup(db, &vac, &err) != HC_OK ||
        hc_store_reclaim(db, &freed, &err) != HC_OK ||
        hc_store_total_bytes(db, &stored1, &err) != HC_OK)
        goto fail;
    hc_store_close(db);
    db = NULL;
    printf("pruned %zu job%s; stored bytes %lld -> %lld; file %lld -> %lld "
           "bytes%s\n",
           deleted, deleted == 1 ? "" : "s", (long long)stored0,
           (long long)stored1, before, file_size(path),
           vac ? " (switched to incremental auto-vacuum)" : "");
    code = HC_EXIT_OK;
    goto out;
fail:
    fprintf(stderr, "hertzchaind prune: %s\n", err.message);
out:
    free(ids);
    hc_store_close(db);
    return code;
}
