/* hertzchain — repeated log lines, rate-limited and summarised.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A probe that opens and drops thousands of connections must not write
 * thousands of lines: each kind of message (keyed by its format string,
 * a pointer that is the same for every line of that kind) may print
 * HC_LOG_BURST lines per HC_LOG_WINDOW_S window; the rest are counted and
 * summarised in one line when the window closes ("... 871 more like this
 * in the last 10 s").  A fixed table of kinds: a kind that finds no free
 * slot shares the last one, so memory is bounded whatever is logged.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "http/http_internal.h"

#define HC_LOG_KINDS 32
#define HC_LOG_BURST 3
#define HC_LOG_WINDOW_S 10.0
#define HC_LOG_LINE_MAX 300

typedef struct log_kind {
    const char *key;          /* the format string; NULL: free slot */
    double window_start;      /* monotonic seconds */
    unsigned printed;         /* in this window */
    unsigned long suppressed; /* in this window */
    char sample[96];          /* the start of the last suppressed line */
} log_kind;

struct hc__log_limiter {
    pthread_mutex_t mu;
    FILE *out;
    log_kind kinds[HC_LOG_KINDS];
};

hc__log_limiter *hc__log_limiter_new(FILE *out)
{
    hc__log_limiter *l = calloc(1, sizeof *l);
    if (!l)
        return NULL;
    if (pthread_mutex_init(&l->mu, NULL) != 0) {
        free(l);
        return NULL;
    }
    l->out = out;
    return l;
}

/* Print the summary of a kind whose window has closed; under l->mu. */
static void summarise(hc__log_limiter *l, log_kind *k)
{
    if (k->suppressed)
        fprintf(l->out,
                "hertzchaind: ... %lu more like \"%s\" in the last %.0f s "
                "(rate-limited)\n",
                k->suppressed, k->sample, HC_LOG_WINDOW_S);
    k->printed = 0;
    k->suppressed = 0;
}

void hc__log_limiter_free(hc__log_limiter *l)
{
    if (!l)
        return;
    for (int i = 0; i < HC_LOG_KINDS; i++)
        if (l->kinds[i].key)
            summarise(l, &l->kinds[i]);
    fflush(l->out);
    pthread_mutex_destroy(&l->mu);
    free(l);
}

void hc__log_vlimited(hc__log_limiter *l, const char *fmt, va_list ap)
{
    char line[HC_LOG_LINE_MAX];
    vsnprintf(line, sizeof line, fmt, ap);
    size_t n = strlen(line);
    while (n && (line[n - 1] == '\n' || line[n - 1] == '\r'))
        line[--n] = '\0';
    /* The line may quote what a client sent: no control characters
     * reach the terminal or the log file. */
    for (size_t i = 0; i < n; i++)
        if ((unsigned char)line[i] < 0x20 || line[i] == 0x7f)
            line[i] = '?';
    double now = hc__now_monotonic();
    pthread_mutex_lock(&l->mu);
    /* This kind's slot, else the first free one, else the shared last. */
    log_kind *k = &l->kinds[HC_LOG_KINDS - 1];
    for (int i = 0; i < HC_LOG_KINDS - 1; i++)
        if (l->kinds[i].key == fmt || !l->kinds[i].key) {
            k = &l->kinds[i];
            break;
        }
    if (k->key != fmt && k->key)
        summarise(l, k);   /* the shared last slot changes kind */
    if (k->key != fmt) {
        k->key = fmt;
        k->window_start = now;
        k->printed = 0;
        k->suppressed = 0;
    }
    if (now - k->window_start >= HC_LOG_WINDOW_S) {
        summarise(l, k);
        k->window_start = now;
    }
    if (k->printed < HC_LOG_BURST) {
        k->printed++;
        fprintf(l->out, "hertzchaind: %s\n", line);
        fflush(l->out);
    } else {
        k->suppressed++;
        snprintf(k->sample, sizeof k->sample, "%s", line);
    }
    pthread_mutex_unlock(&l->mu);
}

void hc__log_limited(hc__log_limiter *l, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    hc__log_vlimited(l, fmt, ap);
    va_end(ap);
}

void hc__log_limiter_tick(hc__log_limiter *l)
{
    double now = hc__now_monotonic();
    pthread_mutex_lock(&l->mu);
    bool any = false;
    for (int i = 0; i < HC_LOG_KINDS; i++) {
        log_kind *k = &l->kinds[i];
        if (k->key && k->suppressed &&
            now - k->window_start >= HC_LOG_WINDOW_S) {
            summarise(l, k);
            k->window_start = now;
            any = true;
        }
    }
    if (any)
        fflush(l->out);
    pthread_mutex_unlock(&l->mu);
}

/* libmicrohttpd's messages (MHD_OPTION_EXTERNAL_LOGGER). */
void hc__log_mhd(void *cls, const char *fmt, va_list ap)
{
    hc__log_vlimited(cls, fmt, ap);
}
