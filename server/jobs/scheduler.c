/* hertzchain — the fair queue of the job pool.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Round-robin over owners with queued jobs, oldest job first within an
 * owner: if user A queues 500 jobs and user B one, B's job is at most the
 * second pick (one A job may be picked first, then B's turn comes).
 */
#include <stdlib.h>
#include <string.h>

#include "common/grow.h"
#include "jobs/jobs_internal.h"

/* An empty queue. */
void hc__sched_init(hc__sched *s)
{
    memset(s, 0, sizeof *s);
}

/* Free every owner's queue; s is empty afterwards. */
void hc__sched_free(hc__sched *s)
{
    for (size_t i = 0; i < s->nowners; i++)
        free(s->owners[i].ids);
    free(s->owners);
    free(s->parked);
    memset(s, 0, sizeof *s);
}

/* The queue of owner, created in order when missing; NULL on ENOMEM. */
static hc__owner_queue *owner_queue(hc__sched *s, int64_t owner)
{
    size_t lo = 0, hi = s->nowners;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (s->owners[mid].owner < owner)
            lo = mid + 1;
        else
            hi = mid;
    }
    if (lo < s->nowners && s->owners[lo].owner == owner)
        return &s->owners[lo];
    if (s->nowners == s->cap) {
        hc__owner_queue *grown = hc__grow(s->owners, &s->cap,
                                          sizeof *grown, 8);
        if (!grown)
            return NULL;
        s->owners = grown;
    }
    memmove(&s->owners[lo + 1], &s->owners[lo],
            (s->nowners - lo) * sizeof *s->owners);
    memset(&s->owners[lo], 0, sizeof s->owners[lo]);
    s->owners[lo].owner = owner;
    s->nowners++;
    return &s->owners[lo];
}

int hc__sched_push(hc__sched *s, int64_t owner, int64_t id)
{
    hc__owner_queue *q = owner_queue(s, owner);
    if (!q)
        return HC_ENOMEM;
    if (q->head > 0 && q->head + q->len == q->cap) {
        memmove(q->ids, q->ids + q->head, q->len * sizeof *q->ids);
        q->head = 0;
    }
    if (q->head + q->len == q->cap) {
        int64_t *grown = hc__grow(q->ids, &q->cap, sizeof *grown, 16);
        if (!grown)
            return HC_ENOMEM;
        q->ids = grown;
    }
    /* Ids normally arrive ascending; keep the order when they do not
     * (start-up re-queues) by inserting in place. */
    size_t pos = q->len;
    while (pos > 0 && q->ids[q->head + pos - 1] > id)
        pos--;
    memmove(&q->ids[q->head + pos + 1], &q->ids[q->head + pos],
            (q->len - pos) * sizeof *q->ids);
    q->ids[q->head + pos] = id;
    q->len++;
    s->total++;
    return HC_OK;
}

bool hc__sched_pop(hc__sched *s, int64_t *id, int64_t *owner)
{
    if (s->total == 0 || s->nowners == 0)
        return false;
    /* First owner after last_owner, wrapping around. */
    size_t start = 0;
    while (start < s->nowners && s->owners[start].owner <= s->last_owner)
        start++;
    for (size_t k = 0; k < s->nowners; k++) {
        hc__owner_queue *q = &s->owners[(start + k) % s->nowners];
        if (q->len == 0)
            continue;
        *id = q->ids[q->head];
        *owner = q->owner;
        q->head++;
        q->len--;
        if (q->len == 0)
            q->head = 0;
        s->total--;
        s->last_owner = q->owner;
        return true;
    }
    return false;
}

int hc__sched_park(hc__sched *s, int64_t owner, int64_t id)
{
    if (s->nparked == s->cap_parked) {
        int64_t(*grown)[2] = hc__grow(s->parked, &s->cap_parked,
                                      sizeof *grown, 16);
        if (!grown)
            return HC_ENOMEM;
        s->parked = grown;
    }
    s->parked[s->nparked][0] = owner;
    s->parked[s->nparked][1] = id;
    s->nparked++;
    return HC_OK;
}

void hc__sched_unpark(hc__sched *s)
{
    size_t kept = 0;
    for (size_t i = 0; i < s->nparked; i++)
        if (hc__sched_push(s, s->parked[i][0], s->parked[i][1]) != HC_OK) {
            /* No memory to queue it: it stays parked for the next try. */
            s->parked[kept][0] = s->parked[i][0];
            s->parked[kept][1] = s->parked[i][1];
            kept++;
        }
    s->nparked = kept;
}

/* Parked entry i out of the list (order of the rest kept). */
static void unpark_at(hc__sched *s, size_t i)
{
    memmove(&s->parked[i], &s->parked[i + 1],
            (s->nparked - i - 1) * sizeof *s->parked);
    s->nparked--;
}

bool hc__sched_remove(hc__sched *s, int64_t id)
{
    for (size_t i = 0; i < s->nparked; i++) {
        if (s->parked[i][1] != id)
            continue;
        unpark_at(s, i);
        return true;
    }
    for (size_t o = 0; o < s->nowners; o++) {
        hc__owner_queue *q = &s->owners[o];
        for (size_t i = 0; i < q->len; i++) {
            if (q->ids[q->head + i] != id)
                continue;
            memmove(&q->ids[q->head + i], &q->ids[q->head + i + 1],
                    (q->len - i - 1) * sizeof *q->ids);
            q->len--;
            if (q->len == 0)
                q->head = 0;
            s->total--;
            return true;
        }
    }
    return false;
}

size_t hc__sched_remove_range(hc__sched *s, int64_t lo, int64_t hi)
{
    size_t removed = 0;
    for (size_t o = 0; o < s->nowners; o++) {
        hc__owner_queue *q = &s->owners[o];
        size_t kept = 0;
        for (size_t i = 0; i < q->len; i++) {
            int64_t id = q->ids[q->head + i];
            if (id >= lo && id <= hi)
                removed++;
            else
                q->ids[q->head + kept++] = id;
        }
        s->total -= (int64_t)(q->len - kept);
        q->len = kept;
        if (q->len == 0)
            q->head = 0;
    }
    return removed;
}

bool hc__sched_take_owner(hc__sched *s, int64_t owner, int64_t *id)
{
    /* Parked jobs are queued jobs too. */
    for (size_t i = s->nparked; i-- > 0;) {
        if (s->parked[i][0] != owner)
            continue;
        *id = s->parked[i][1];
        unpark_at(s, i);
        return true;
    }
    for (size_t o = 0; o < s->nowners; o++) {
        hc__owner_queue *q = &s->owners[o];
        if (q->owner != owner || q->len == 0)
            continue;
        *id = q->ids[q->head + q->len - 1];
        if (--q->len == 0)
            q->head = 0;
        s->total--;
        return true;
    }
    return false;
}
