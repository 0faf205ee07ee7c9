/* hertzchain — the doubling growth of a malloc'ed array.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The one home of "grow the array before element n is written": readers
 * that collect rows of unknown count (the store's lists, the Slurm
 * executor's squeue lines) call it when n == *cap.
 */
#ifndef HC_COMMON_GROW_H
#define HC_COMMON_GROW_H

#include <stdint.h>
#include <stdlib.h>

/* p (of *cap elements of elem bytes each, NULL when *cap is 0) grown by
 * realloc to twice *cap, or to first when empty; *cap updated.  NULL when
 * memory or the size's range runs out: p is then unchanged and still the
 * caller's to free. */
static inline void *hc__grow(void *p, size_t *cap, size_t elem, size_t first)
{
    size_t ncap = *cap ? 2 * *cap : first;
    if (ncap < *cap || elem == 0 || ncap > SIZE_MAX / elem)
        return NULL;
    void *grown = realloc(p, ncap * elem);
    if (grown)
        *cap = ncap;
    return grown;
}

#endif
