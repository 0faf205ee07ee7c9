/* hertzchain — a growable text buffer with a hard maximum (curl's dynbuf),
 * and the text escaping that writes into it.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The one growable buffer of the tree: the daemon's CSV, /metrics and
 * event-stream text, the sweep tables, the client's reply bodies.  Every
 * buffer has a maximum, given at init; an append that would pass it (or
 * finds no memory) fails, marks the buffer failed, and every later append
 * fails too, so a writer may append a whole document and check once.  The
 * contents are always NUL-terminated once anything was appended.
 *
 * init/finish do not allocate the struct (it lives in the caller); take
 * hands the bytes over.  No I/O.
 */
#ifndef HC_COMMON_TEXTBUF_H
#define HC_COMMON_TEXTBUF_H

#include <stdbool.h>
#include <stddef.h>

typedef struct hc__textbuf {
    char *data;         /* NULL until the first append */
    size_t len, cap;    /* bytes used (without the NUL) and allocated */
    size_t max;         /* the hard maximum of len + 1 */
    bool failed;        /* an append failed: out of memory or over max */
    bool over_max;      /* ... and it was the maximum that refused it */
} hc__textbuf;

/* An empty buffer that never holds more than max - 1 bytes of text. */
void hc__textbuf_init(hc__textbuf *b, size_t max);

/* Append len bytes of s; false (and b->failed) past max or out of memory. */
bool hc__textbuf_append(hc__textbuf *b, const char *s, size_t len);

/* Room for n more bytes at the end, for a writer that formats in place
 * (numbers, binary records): a pointer to write at most n bytes at, or
 * NULL (and b->failed) past max or out of memory.  hc__textbuf_commit then
 * counts the k <= n bytes written.  The maximum holds as for an append. */
char *hc__textbuf_room(hc__textbuf *b, size_t n);

/* Count k bytes written at hc__textbuf_room's pointer (k <= its n). */
void hc__textbuf_commit(hc__textbuf *b, size_t k);

/* Append the NUL-terminated s. */
bool hc__textbuf_puts(hc__textbuf *b, const char *s);

/* Append formatted text; on failure sets b->failed and returns false. */
bool hc__textbuf_printf(hc__textbuf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Append s as one CSV text cell (RFC 4180): as it is, or in double quotes
 * with quotes doubled when it holds a comma, a quote, CR or LF; led by "'"
 * when a spreadsheet would evaluate it (hc_csv_cell_needs_guard: starts
 * with =, +, -, @, TAB or CR and is not a number). */
bool hc__textbuf_csv_cell(hc__textbuf *b, const char *s);

/* Append s as a JSON string literal: quote and backslash escaped, control
 * characters (below 0x20) as \u00XX; bytes from 0x80 are copied (s is
 * UTF-8). */
bool hc__textbuf_json_string(hc__textbuf *b, const char *s);

/* Hand the text to the caller (who frees it; "" when nothing was
 * appended, NULL out of memory), *len its length when len is not NULL, and
 * reset b to empty (its maximum kept). */
char *hc__textbuf_take(hc__textbuf *b, size_t *len);

/* Empty b again, keeping its storage and maximum, and clear its failure:
 * the next piece of a document written piece by piece. */
void hc__textbuf_reset(hc__textbuf *b);

/* Release the storage; b may be initialised again.  Accepts a buffer that
 * was taken or never appended to. */
void hc__textbuf_finish(hc__textbuf *b);

#endif
