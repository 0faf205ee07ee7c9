/* hertzchain — the monotonic clock (see clock.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "common/clock.h"

#include <time.h>

double hc__now_monotonic(void)
{
    struct timespec ts;
    /* CLOCK_MONOTONIC exists on every POSIX.1-2008 system we build on;
     * clock_gettime can then fail only on a bad pointer. */
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
