/* A fault-injecting SQLite VFS and allocation countdowns; see fault_vfs.h.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "fault_vfs.h"

#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>
#include <sqlite3.h>

/* The countdown, shared by the VFS (through pAppData) and the allocator
 * hooks (which have no context argument). */
typedef struct hcf_state {
    atomic_long count[HCF_KINDS];
    atomic_long injected;
    atomic_int armed_kind;          /* -1: none */
    atomic_long fail_at;
    atomic_bool persistent;
    atomic_int rc;
} hcf_state;

static hcf_state g_state = {.armed_kind = -1};
static sqlite3_mem_methods g_mem_orig;

const char *hcf_kind_name(hcf_kind kind)
{
    static const char *const names[HCF_KINDS] = {"read", "write", "sync",
                                                 "sqlite-malloc", "json-malloc"};
    return kind < HCF_KINDS ? names[kind] : "?";
}

void hcf_arm(hcf_kind kind, long n, bool persistent, int rc)
{
    atomic_store(&g_state.armed_kind, -1);
    for (int k = 0; k < HCF_KINDS; k++)
        atomic_store(&g_state.count[k], 0);
    atomic_store(&g_state.injected, 0);
    atomic_store(&g_state.fail_at, n);
    atomic_store(&g_state.persistent, persistent);
    atomic_store(&g_state.rc, rc);
    atomic_store(&g_state.armed_kind, n > 0 ? (int)kind : -1);
}

void hcf_disarm(void)
{
    atomic_store(&g_state.armed_kind, -1);
}

long hcf_count(hcf_kind kind)
{
    return atomic_load(&g_state.count[kind]);
}

long hcf_injected(void)
{
    return atomic_load(&g_state.injected);
}

/* Count one call of kind; whether it must fail. */
static bool hit(hcf_state *st, hcf_kind kind)
{
    long n = atomic_fetch_add(&st->count[kind], 1) + 1;
    if (atomic_load(&st->armed_kind) != (int)kind)
        return false;
    long at = atomic_load(&st->fail_at);
    if (n == at || (n > at && atomic_load(&st->persistent))) {
        atomic_fetch_add(&st->injected, 1);
        return true;
    }
    return false;
}

/* ---- the VFS shim -------------------------------------------------- */

typedef struct hcf_file {
    sqlite3_file base;
    hcf_state *st;
    sqlite3_file *real;             /* follows this struct in memory */
} hcf_file;

#define REAL(f) (((hcf_file *)(f))->real)

static int f_close(sqlite3_file *f)
{
    return REAL(f)->pMethods->xClose(REAL(f));
}

static int f_read(sqlite3_file *f, void *buf, int n, sqlite3_int64 off)
{
    if (hit(((hcf_file *)f)->st, HCF_READ))
        return SQLITE_IOERR_READ;
    return REAL(f)->pMethods->xRead(REAL(f), buf, n, off);
}

static int f_write(sqlite3_file *f, const void *buf, int n, sqlite3_int64 off)
{
    hcf_state *st = ((hcf_file *)f)->st;
    if (hit(st, HCF_WRITE))
        return atomic_load(&st->rc);
    return REAL(f)->pMethods->xWrite(REAL(f), buf, n, off);
}

static int f_truncate(sqlite3_file *f, sqlite3_int64 size)
{
    return REAL(f)->pMethods->xTruncate(REAL(f), size);
}

static int f_sync(sqlite3_file *f, int flags)
{
    if (hit(((hcf_file *)f)->st, HCF_SYNC))
        return SQLITE_IOERR_FSYNC;
    return REAL(f)->pMethods->xSync(REAL(f), flags);
}

static int f_size(sqlite3_file *f, sqlite3_int64 *size)
{
    return REAL(f)->pMethods->xFileSize(REAL(f), size);
}

static int f_lock(sqlite3_file *f, int l)
{
    return REAL(f)->pMethods->xLock(REAL(f), l);
}

static int f_unlock(sqlite3_file *f, int l)
{
    return REAL(f)->pMethods->xUnlock(REAL(f), l);
}

static int f_reserved(sqlite3_file *f, int *out)
{
    return REAL(f)->pMethods->xCheckReservedLock(REAL(f), out);
}

static int f_control(sqlite3_file *f, int op, void *arg)
{
    return REAL(f)->pMethods->xFileControl(REAL(f), op, arg);
}

static int f_sector(sqlite3_file *f)
{
    return REAL(f)->pMethods->xSectorSize(REAL(f));
}

static int f_device(sqlite3_file *f)
{
    return REAL(f)->pMethods->xDeviceCharacteristics(REAL(f));
}

static int f_shm_map(sqlite3_file *f, int pg, int pgsz, int extend,
                     void volatile **pp)
{
    return REAL(f)->pMethods->xShmMap(REAL(f), pg, pgsz, extend, pp);
}

static int f_shm_lock(sqlite3_file *f, int offset, int n, int flags)
{
    return REAL(f)->pMethods->xShmLock(REAL(f), offset, n, flags);
}

static void f_shm_barrier(sqlite3_file *f)
{
    REAL(f)->pMethods->xShmBarrier(REAL(f));
}

static int f_shm_unmap(sqlite3_file *f, int del)
{
    return REAL(f)->pMethods->xShmUnmap(REAL(f), del);
}

/* Version 2: WAL's shared memory, but no xFetch, so no memory map. */
static const sqlite3_io_methods k_io = {
    2, f_close, f_read, f_write, f_truncate, f_sync, f_size, f_lock,
    f_unlock, f_reserved, f_control, f_sector, f_device, f_shm_map,
    f_shm_lock, f_shm_barrier, f_shm_unmap, NULL, NULL,
};

#define UNDER(v) ((sqlite3_vfs *)((sqlite3_vfs *)(v))->pAppData)

static int v_open(sqlite3_vfs *vfs, const char *name, sqlite3_file *file,
                  int flags, int *out_flags)
{
    hcf_file *p = (hcf_file *)file;
    p->st = &g_state;
    p->real = (sqlite3_file *)(p + 1);
    int rc = UNDER(vfs)->xOpen(UNDER(vfs), name, p->real, flags, out_flags);
    p->base.pMethods = p->real->pMethods ? &k_io : NULL;
    return rc;
}

static int v_delete(sqlite3_vfs *vfs, const char *name, int sync_dir)
{
    return UNDER(vfs)->xDelete(UNDER(vfs), name, sync_dir);
}

static int v_access(sqlite3_vfs *vfs, const char *name, int flags, int *out)
{
    return UNDER(vfs)->xAccess(UNDER(vfs), name, flags, out);
}

static int v_full(sqlite3_vfs *vfs, const char *name, int n, char *out)
{
    return UNDER(vfs)->xFullPathname(UNDER(vfs), name, n, out);
}

static void *v_dlopen(sqlite3_vfs *vfs, const char *name)
{
    return UNDER(vfs)->xDlOpen(UNDER(vfs), name);
}

static void v_dlerror(sqlite3_vfs *vfs, int n, char *msg)
{
    UNDER(vfs)->xDlError(UNDER(vfs), n, msg);
}

static void (*v_dlsym(sqlite3_vfs *vfs, void *h, const char *sym))(void)
{
    return UNDER(vfs)->xDlSym(UNDER(vfs), h, sym);
}

static void v_dlclose(sqlite3_vfs *vfs, void *h)
{
    UNDER(vfs)->xDlClose(UNDER(vfs), h);
}

static int v_random(sqlite3_vfs *vfs, int n, char *out)
{
    return UNDER(vfs)->xRandomness(UNDER(vfs), n, out);
}

static int v_sleep(sqlite3_vfs *vfs, int us)
{
    return UNDER(vfs)->xSleep(UNDER(vfs), us);
}

static int v_time(sqlite3_vfs *vfs, double *t)
{
    return UNDER(vfs)->xCurrentTime(UNDER(vfs), t);
}

static int v_lasterr(sqlite3_vfs *vfs, int n, char *msg)
{
    return UNDER(vfs)->xGetLastError(UNDER(vfs), n, msg);
}

static int v_time64(sqlite3_vfs *vfs, sqlite3_int64 *t)
{
    return UNDER(vfs)->xCurrentTimeInt64(UNDER(vfs), t);
}

int hcf_vfs_install(void)
{
    static sqlite3_vfs vfs;     /* registered for the process's life */
    sqlite3_vfs *unix_vfs = sqlite3_vfs_find("unix");
    if (!unix_vfs)
        return SQLITE_ERROR;
    memset(&vfs, 0, sizeof vfs);
    vfs.iVersion = 2;
    vfs.szOsFile = (int)sizeof(hcf_file) + unix_vfs->szOsFile;
    vfs.mxPathname = unix_vfs->mxPathname;
    vfs.zName = "hcfault";
    vfs.pAppData = unix_vfs;
    vfs.xOpen = v_open;
    vfs.xDelete = v_delete;
    vfs.xAccess = v_access;
    vfs.xFullPathname = v_full;
    vfs.xDlOpen = v_dlopen;
    vfs.xDlError = v_dlerror;
    vfs.xDlSym = v_dlsym;
    vfs.xDlClose = v_dlclose;
    vfs.xRandomness = v_random;
    vfs.xSleep = v_sleep;
    vfs.xCurrentTime = v_time;
    vfs.xGetLastError = v_lasterr;
    vfs.xCurrentTimeInt64 = v_time64;
    return sqlite3_vfs_register(&vfs, 1);
}

/* ---- allocation countdowns ----------------------------------------- */

static void *m_malloc(int n)
{
    return hit(&g_state, HCF_SQLITE_MALLOC) ? NULL : g_mem_orig.xMalloc(n);
}

static void m_free(void *p)
{
    g_mem_orig.xFree(p);
}

static void *m_realloc(void *p, int n)
{
    return hit(&g_state, HCF_SQLITE_MALLOC) ? NULL : g_mem_orig.xRealloc(p, n);
}

static int m_size(void *p)
{
    return g_mem_orig.xSize(p);
}

static int m_roundup(int n)
{
    return g_mem_orig.xRoundup(n);
}

static int m_init(void *app)
{
    (void)app;
    return g_mem_orig.xInit(g_mem_orig.pAppData);
}

static void m_shutdown(void *app)
{
    (void)app;
    g_mem_orig.xShutdown(g_mem_orig.pAppData);
}

int hcf_malloc_install(void)
{
    static sqlite3_mem_methods mem;
    int rc = sqlite3_config(SQLITE_CONFIG_GETMALLOC, &g_mem_orig);
    if (rc != SQLITE_OK)
        return rc;
    mem = (sqlite3_mem_methods){m_malloc, m_free, m_realloc, m_size,
                                m_roundup, m_init, m_shutdown, NULL};
    return sqlite3_config(SQLITE_CONFIG_MALLOC, &mem);
}

static void *j_malloc(size_t n)
{
    return hit(&g_state, HCF_JSON_MALLOC) ? NULL : malloc(n);
}

void hcf_json_alloc_install(void)
{
    json_set_alloc_funcs(j_malloc, free);
}
