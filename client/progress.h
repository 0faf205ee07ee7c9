/* hertzchain — the terminal progress bar of `wait` (internal to client/).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Drawn on stderr only when it is a terminal and -q is not given, so that
 * scripts and logs never see carriage returns.  At most one redraw per
 * HC__PROGRESS_MIN_INTERVAL_MS (≤ 10 a second) whatever the caller's rate.
 */
#ifndef HC_CLIENT_PROGRESS_H
#define HC_CLIENT_PROGRESS_H

#include <stdbool.h>
#include <stdio.h>

#include <jansson.h>

#define HC__PROGRESS_MIN_INTERVAL_MS 100

typedef struct hc__progress {
    FILE *out;              /* borrowed; the terminal */
    bool enabled;
    bool drawn;             /* a line is on screen without its newline */
    bool have_last;
    double last;            /* hc__now_monotonic() of the last redraw */
} hc__progress;

/* Set p up to draw on out when enabled.  Does not allocate. */
void hc__progress_init(hc__progress *p, FILE *out, bool enabled);

/* Redraw the bar for job (an API job object) unless the last redraw was
 * less than the minimum interval ago. */
void hc__progress_update(hc__progress *p, const json_t *job);

/* Draw the job's final line (whatever the rate limit) and end it with a
 * newline. */
void hc__progress_finish(hc__progress *p, const json_t *job);

/* Format the bar's line for job into buf (also used by `show`): job id
 * and state when with_job, bar, percent, simulated time, steps/s, ETA. */
void hc__progress_format(const json_t *job, bool with_job, char *buf,
                         size_t cap);

#endif
