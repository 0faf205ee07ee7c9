/* hertzchain — section statuses, the curves of a result set and its
 * lifetime.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "analysis/analysis_internal.h"

#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

/* Fill st with code and a formatted sentence. */
int hc__status_set(hc_section_status *st, int code, const char *fmt, ...)
{
    st->code = code;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(st->message, sizeof st->message, fmt, ap);
    va_end(ap);
    return code;
}

/* Mark st as computed. */
void hc__status_ok(hc_section_status *st)
{
    st->code = HC_OK;
    st->message[0] = '\0';
}

static pthread_once_t gsl_quiet_once = PTHREAD_ONCE_INIT;

static void gsl_quiet_now(void)
{
    gsl_set_error_handler_off();
}

/* See analysis_internal.h.  gsl_set_error_handler_off() writes GSL's
 * process-wide handler pointer; the value is always the same, but writes
 * from several worker threads at once would still be a data race, so the
 * write happens exactly once (pthread_once).  This once-flag is static
 * state of the library by necessity: it guards a library-global setting. */
void hc__gsl_quiet(void)
{
    pthread_once(&gsl_quiet_once, gsl_quiet_now);
}

/* Append a curve; the result set owns the copy. */
double *hc__results_add_curve(hc_analysis_results *r, const char *name,
                              size_t ncols, const char *const *columns,
                              size_t nrows, const double *src)
{
    if (ncols == 0 || ncols > 8)
        return NULL;
    struct hc__curve_slot *slots =
        realloc(r->curves, (r->n_curves + 1) * sizeof *slots);
    if (!slots)
        return NULL;
    r->curves = slots;
    double *data = malloc((nrows ? nrows : 1) * ncols * sizeof *data);
    if (!data)
        return NULL;
    if (src && nrows)
        memcpy(data, src, nrows * ncols * sizeof *data);
    struct hc__curve_slot *s = &slots[r->n_curves];
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "%s", name);
    for (size_t j = 0; j < ncols; j++)
        s->columns[j] = columns[j];
    s->data = data;
    s->curve.ncols = ncols;
    s->curve.nrows = nrows;
    r->n_curves++;
    /* Pointers inside the slots are fixed up in hc_analysis_curve, since a
     * later realloc may move the slots. */
    return data;
}

/* Free a result set and its curves. */
void hc_analysis_results_free(hc_analysis_results *r)
{
    if (!r)
        return;
    for (size_t i = 0; i < r->n_curves; i++)
        free(r->curves[i].data);
    free(r->curves);
    free(r);
}

size_t hc_analysis_curve_count(const hc_analysis_results *r)
{
    return r ? r->n_curves : 0;
}

/* Curve i, valid until the result set is freed; NULL when out of range. */
const hc_curve *hc_analysis_curve(const hc_analysis_results *r, size_t i)
{
    if (!r || i >= r->n_curves)
        return NULL;
    /* The slot is owned by r; refreshing its self-pointers (which a realloc
     * during construction may have left stale) does not change what it
     * describes, so the const view is honoured. */
    struct hc__curve_slot *s = &r->curves[i];
    s->curve.name = s->name;
    s->curve.columns = s->columns;
    s->curve.data = s->data;
    return &s->curve;
}

/* The curve called name, or NULL. */
const hc_curve *hc_analysis_curve_find(const hc_analysis_results *r,
                                       const char *name)
{
    for (size_t i = 0; r && i < r->n_curves; i++)
        if (strcmp(r->curves[i].name, name) == 0)
            return hc_analysis_curve(r, i);
    return NULL;
}
