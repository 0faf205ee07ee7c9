/* hertzchain — `hertzchaind check --db PATH`: the full integrity check.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * serve runs a bounded PRAGMA quick_check at every start; this runs
 * PRAGMA integrity_check (which also checks every index against its
 * table) without a time limit, read-only, and says how to repair.
 */
#include <stdio.h>
#include <string.h>

#include "cmd_paths.h"
#include "commands.h"
#include "store/store.h"

int hc_cmd_check(int argc, char **argv)
{
    const char *db = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--db") == 0 && i + 1 < argc) {
            db = argv[++i];
        } else if (strncmp(argv[i], "--db=", 5) == 0) {
            db = argv[i] + 5;
        } else if (strcmp(argv[i], "--help") == 0) {
            printf("usage: hertzchaind check [--db PATH]\n\n"
                   "Run SQLite's full PRAGMA integrity_check on the database "
                   "(read-only; the\ndefault path when --db is not given). "
                   "Exit 0 when it is sound, 3 when it\nis damaged or cannot "
                   "be read, with the way to repair it.\n");
            return HC_EXIT_OK;
        } else {
            fprintf(stderr, "hertzchaind check: unknown argument '%s' "
                            "(usage: hertzchaind check [--db PATH])\n",
                    argv[i]);
            return HC_EXIT_USAGE;
        }
    }
    char path[4096];
    if (!hc__command_db_path("check", db, path, sizeof path))
        return HC_EXIT_USAGE;
    hc_error err;
    hc_error_clear(&err);
    if (hc_store_check_file(path, HC_STORE_FILE_EXISTING, NULL, &err) !=
        HC_OK) {
        fprintf(stderr, "hertzchaind check: %s\n", err.message);
        return err.code == HC_EINVAL ? HC_EXIT_USAGE : HC_EXIT_IO;
    }
    bool finished = false;
    if (hc_store_check_integrity(path, 0, &finished, &err) != HC_OK) {
        fprintf(stderr, "hertzchaind check: %s\n", err.message);
        return HC_EXIT_IO;
    }
    printf("%s: integrity_check ok\n", path);
    return HC_EXIT_OK;
}
