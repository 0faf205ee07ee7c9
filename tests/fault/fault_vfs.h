/* A fault-injecting SQLite VFS and allocation countdowns for the tests of
 * tests/fault (SQLite's own test_vfs / malloc-countdown idea).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * hcf_vfs_install registers "hcfault", a shim over the default "unix" VFS,
 * as the process's default VFS, so every connection the store and the pool
 * open goes through it.  It counts xRead, xWrite and xSync calls on every
 * file (database, WAL, journal) and, once armed, makes the N-th call of one
 * kind fail: a read with SQLITE_IOERR_READ, a write with SQLITE_FULL or
 * SQLITE_IOERR_WRITE, a sync with SQLITE_IOERR_FSYNC — once (a transient
 * fault) or from the N-th call on (a dead or full disk).  The shim's files
 * offer no memory map (io_methods version 2), so every page read is an
 * xRead and can fail.
 *
 * hcf_malloc_install wraps SQLite's allocator (SQLITE_CONFIG_MALLOC, before
 * sqlite3_initialize) and hcf_json_alloc_install jansson's
 * (json_set_alloc_funcs); armed, the N-th allocation fails.  Those two
 * hooks take no context pointer, so their countdown lives in file-scope
 * atomics of fault_vfs.c: test-only state, never in the daemon.
 */
#ifndef HC_FAULT_VFS_H
#define HC_FAULT_VFS_H

#include <stdbool.h>

typedef enum hcf_kind {
    HCF_READ = 0,
    HCF_WRITE = 1,
    HCF_SYNC = 2,
    HCF_SQLITE_MALLOC = 3,
    HCF_JSON_MALLOC = 4,
    HCF_KINDS = 5
} hcf_kind;

/* "read", "write", ... */
const char *hcf_kind_name(hcf_kind kind);

/* Register the shim as the default VFS; 0 or an SQLite error code. */
int hcf_vfs_install(void);

/* Wrap SQLite's allocator; must run before any other SQLite call.  0 or an
 * SQLite error code. */
int hcf_malloc_install(void);

/* Route jansson's allocations through the countdown. */
void hcf_json_alloc_install(void);

/* Reset every counter and arm kind: the n-th call from now fails (n >= 1)
 * with SQLite code rc (I/O kinds; allocation kinds just return NULL), and
 * so does every later one when persistent.  n = 0 only counts. */
void hcf_arm(hcf_kind kind, long n, bool persistent, int rc);

/* Stop failing (counting goes on). */
void hcf_disarm(void);

/* Calls of kind since the last hcf_arm. */
long hcf_count(hcf_kind kind);

/* Faults injected since the last hcf_arm. */
long hcf_injected(void);

#endif
