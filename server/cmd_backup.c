/* hertzchain — `hertzchaind backup [--db PATH] OUT`: an online backup.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A consistent copy of the database taken while the daemon serves it
 * (hc_store_backup: SQLite's backup API in one read transaction; no
 * single-daemon lock taken, so the daemon neither stops nor waits).
 * Restoring is serving the copy: a job that was running at the snapshot
 * is re-queued by the next start and resumes from its last checkpoint
 * (README.md, "Backup and restore").
 */
#include <stdio.h>
#include <string.h>

#include "cmd_paths.h"
#include "commands.h"
#include "store/store.h"

static const char backup_usage[] =
    "usage: hertzchaind backup [--db PATH] OUT\n"
    "\n"
    "Copy the database (the default path when --db is not given) to OUT\n"
    "while the daemon goes on serving it: SQLite's online backup API, one\n"
    "snapshot at one commit, without the daemon's lock.  OUT must not exist\n"
    "(it is never replaced); it is written as OUT.partial (mode 0600),\n"
    "checked with PRAGMA quick_check and renamed, so OUT is whole or absent.\n"
    "Restore: stop the daemon, then serve the copy (hertzchaind serve --db\n"
    "OUT), or move it over the database with its -wal and -shm removed;\n"
    "jobs running at the snapshot resume from their last checkpoint.\n";

int hc_cmd_backup(int argc, char **argv)
{
    const char *db = NULL, *out = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--db") == 0 && i + 1 < argc) {
            db = argv[++i];
        } else if (strncmp(argv[i], "--db=", 5) == 0) {
            db = argv[i] + 5;
        } else if (strcmp(argv[i], "--help") == 0 ||
                   strcmp(argv[i], "-h") == 0) {
            fputs(backup_usage, stdout);
            return HC_EXIT_OK;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "hertzchaind backup: unknown argument '%s' "
                            "(usage: hertzchaind backup [--db PATH] OUT)\n",
                    argv[i]);
            return HC_EXIT_USAGE;
        } else if (out) {
            fprintf(stderr, "hertzchaind backup: one OUT only ('%s' and "
                            "'%s')\n", out, argv[i]);
            return HC_EXIT_USAGE;
        } else {
            out = argv[i];
        }
    }
    if (!out) {
        fprintf(stderr, "hertzchaind backup: missing OUT (usage: hertzchaind "
                        "backup [--db PATH] OUT)\n");
        return HC_EXIT_USAGE;
    }
    char path[4096];
    if (!hc__command_db_path("backup", db, path, sizeof path))
        return HC_EXIT_USAGE;
    hc_error err;
    hc_error_clear(&err);
    hc_store_backup_stats st;
    if (hc_store_backup(path, out, &st, &err) != HC_OK) {
        fprintf(stderr, "hertzchaind backup: %s\n", err.message);
        return err.code == HC_EINVAL ? HC_EXIT_USAGE : HC_EXIT_IO;
    }
    printf("%s: backed up to %s: %d pages of %d bytes (%.1f MiB), %lld jobs "
           "(%lld queued or running, which resume from their last checkpoint "
           "when the copy is served), in %.2f s\n",
           path, out, st.pages, st.page_size,
           (double)st.pages * st.page_size / 1048576.0, (long long)st.jobs,
           (long long)st.running, st.seconds);
    return HC_EXIT_OK;
}
