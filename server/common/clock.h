/* hertzchain — the monotonic clock, for intervals (progress rates,
 * deadlines, durations in logs and metrics).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Shared by the engine, the analyses, the daemon's modules, the client and
 * the tests: the only call it makes is clock_gettime(CLOCK_MONOTONIC), so
 * the pure library may use it.  Never for timestamps that are stored
 * (those are CLOCK_REALTIME, in the store) and never for anything that
 * feeds a trajectory (runs are deterministic).
 */
#ifndef HC_COMMON_CLOCK_H
#define HC_COMMON_CLOCK_H

/* Seconds on CLOCK_MONOTONIC since an unspecified origin; only
 * differences mean anything.  Thread-safe. */
double hc__now_monotonic(void);

#endif
