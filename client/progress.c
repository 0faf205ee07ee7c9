/* hertzchain — the terminal progress bar of `wait`.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "progress.h"

#include <math.h>
#include <string.h>

#include "common/clock.h"

#include "table.h"

#define HC__BAR_WIDTH 24

void hc__progress_init(hc__progress *p, FILE *out, bool enabled)
{
    memset(p, 0, sizeof *p);
    p->out = out;
    p->enabled = enabled;
}

/* A number from a JSON object's member, or fallback when absent/not one. */
static double num(const json_t *obj, const char *key, double fallback)
{
    const json_t *v = json_object_get(obj, key);
    return json_is_number(v) ? json_number_value(v) : fallback;
}

/* Format a duration in seconds compactly: 42s, 3m05s, 2h07m, 3d04h. */
static void fmt_duration(double s, char *buf, size_t cap)
{
    if (!isfinite(s) || s < 0) {
        snprintf(buf, cap, "?");
        return;
    }
    long t = (long)(s + 0.5);
    if (t < 60)
        snprintf(buf, cap, "%lds", t);
    else if (t < 3600)
        snprintf(buf, cap, "%ldm%02lds", t / 60, t % 60);
    else if (t < 86400)
        snprintf(buf, cap, "%ldh%02ldm", t / 3600, (t % 3600) / 60);
    else
        snprintf(buf, cap, "%ldd%02ldh", t / 86400, (t % 86400) / 3600);
}

void hc__progress_format(const json_t *job, bool with_job, char *buf,
                         size_t cap)
{
    const char *state = json_string_value(json_object_get(job, "state"));
    json_int_t id = json_integer_value(json_object_get(job, "id"));
    const json_t *pr = json_object_get(job, "progress");
    if (!json_is_object(pr))
        pr = NULL;
    double steps = num(pr, "steps", 0), total = num(pr, "steps_total", 0);
    double frac = num(pr, "fraction", total > 0 ? steps / total : 0);
    if (state && strcmp(state, "succeeded") == 0)
        frac = 1.0;
    if (!(frac >= 0))
        frac = 0;
    if (frac > 1)
        frac = 1;
    char bar[HC__BAR_WIDTH + 1];
    int filled = (int)(frac * HC__BAR_WIDTH + 0.5);
    for (int i = 0; i < HC__BAR_WIDTH; i++)
        bar[i] = i < filled ? '#' : '.';
    bar[HC__BAR_WIDTH] = '\0';

    const json_t *spec = json_object_get(job, "spec");
    double t_end = num(spec, "t_end_us", NAN);
    double t_us = num(pr, "t_us", NAN);
    /* A succeeded job ran to its end whatever the last sample said. */
    if (state && strcmp(state, "succeeded") == 0 && isfinite(t_end))
        t_us = t_end;
    char tpart[64] = "", rate[48] = "", eta[48] = "";
    if (isfinite(t_us) && isfinite(t_end))
        snprintf(tpart, sizeof tpart, "  t %.6g/%.10g µs", t_us, t_end);
    else if (isfinite(t_us))
        snprintf(tpart, sizeof tpart, "  t %.6g µs", t_us);
    double sps = num(pr, "steps_per_s", NAN);
    /* Rate and ETA only once the server has measured a rate: before that
     * its ETA is a placeholder (0), not an estimate. */
    bool measured = isfinite(sps) && sps > 0 && state &&
                    strcmp(state, "running") == 0;
    if (measured)
        snprintf(rate, sizeof rate, "  %.3g steps/s", sps);
    double eta_s = num(pr, "eta_s", NAN);
    if (measured && isfinite(eta_s)) {
        char d[24];
        fmt_duration(eta_s, d, sizeof d);
        snprintf(eta, sizeof eta, "  ETA %s", d);
    }
    char st[32];
    if (with_job)
        snprintf(buf, cap, "job %lld %-9s [%s] %5.1f%%%s%s%s", (long long)id,
                 hc__safe(st, sizeof st, state, "?"), bar, 100.0 * frac, tpart,
                 rate, eta);
    else
        snprintf(buf, cap, "[%s] %5.1f%%%s%s%s", bar, 100.0 * frac, tpart,
                 rate, eta);
}

/* Draw the line over the previous one ("\r" then erase to end of line). */
static void draw(hc__progress *p, const json_t *job)
{
    char line[256];
    hc__progress_format(job, true, line, sizeof line);
    fprintf(p->out, "\r%s\033[K", line);
    fflush(p->out);
    p->drawn = true;
}

void hc__progress_update(hc__progress *p, const json_t *job)
{
    if (!p->enabled)
        return;
    double now = hc__now_monotonic();
    if (p->have_last &&
        (now - p->last) * 1e3 < HC__PROGRESS_MIN_INTERVAL_MS)
        return;
    p->last = now;
    p->have_last = true;
    draw(p, job);
}

void hc__progress_finish(hc__progress *p, const json_t *job)
{
    if (!p->enabled)
        return;
    draw(p, job);
    fputc('\n', p->out);
    fflush(p->out);
    p->drawn = false;
    p->have_last = false;
}
