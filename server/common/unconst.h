/* hertzchain — the one place a const is dropped for a C library's sake.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Some interfaces we call take a non-const pointer although they only read
 * through it: jansson's object iteration (json_object_iter and so
 * json_object_foreach) and libmicrohttpd's persistent response buffers
 * (MHD_RESPMEM_PERSISTENT, which MHD never writes).  Their callers keep
 * their own pointers const and convert here, so -Wcast-qual stays on for
 * everything else.  Never use it for memory that the callee may write.
 */
#ifndef HC_COMMON_UNCONST_H
#define HC_COMMON_UNCONST_H

#include <stdint.h>

/* p itself, without const, for an interface that only reads through it. */
static inline void *hc__unconst(const void *p)
{
    return (void *)(uintptr_t)p;
}

#endif
