/* hertzchain — text made safe for where it is shown: a terminal (control
 * characters escaped) and a spreadsheet (CSV cells that would be evaluated
 * as formulas neutralised).  Used by the client and the daemon's CSV.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Pure functions; nothing here prints, and only hc_text_escape_dup
 * allocates.
 */
#ifndef HC_TEXT_SAFE_H
#define HC_TEXT_SAFE_H

#include <stdbool.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Escape s (NUL-terminated, any bytes) for a terminal into out (cap bytes,
 * always NUL-terminated when cap > 0):
 *   LF, CR, TAB            -> \n  \r  \t
 *   other C0, DEL          -> \xHH        (ESC -> \x1b, BEL -> \x07)
 *   C1 (U+0080..U+009F)    -> \u0080 .. \u009f
 *   bidi overrides/isolates (U+202A..U+202E, U+2066..U+2069) -> \u202e ...
 *   bytes that are not UTF-8 -> \xHH each
 * Everything else (printable ASCII, valid UTF-8 text) is copied as is.  The
 * result holds only printable characters, so escaping it again changes
 * nothing.  When it does not fit, it is cut before the first character or
 * escape that would not fit (never in the middle of one).  Returns the
 * length the whole escaped text needs (without the NUL), like snprintf. */
size_t hc_text_escape(char *out, size_t cap, const char *s);

/* hc_text_escape into a new malloc'ed string the caller frees; s == NULL
 * gives NULL, as does an allocation failure. */
char *hc_text_escape_dup(const char *s);

/* Whether s holds anything hc_text_escape would change. */
bool hc_text_needs_escape(const char *s);

/* Whether s is a plain decimal number a spreadsheet reads as one:
 * [+-]? (digits [. digits?] | . digits) ([eE] [+-]? digits)?  */
bool hc_text_is_number(const char *s);

/* Whether a CSV text cell would be evaluated by a spreadsheet (it starts
 * with '=', '+', '-', '@', TAB or CR) and is not a number: such a cell is
 * written with a leading "'" (OWASP's CSV-injection advice), so "=1+1"
 * stays text while "-1.5e-3" stays a number. */
bool hc_csv_cell_needs_guard(const char *s);

#ifdef __cplusplus
}
#endif

#endif
