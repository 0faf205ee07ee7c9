/* hertzchain — writing help text as roff, for the man pages generated at
 * build time from the very strings `--help` prints (hertzchaind(8),
 * hertzchain(1)), so that the two cannot drift.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_COMMON_ROFF_H
#define HC_COMMON_ROFF_H

#include <stdio.h>

/* s as roff text to be filled: backslashes as \e, '-' as \- (so that
 * flags can be searched and copied), a line starting with '.' or '\''
 * guarded with \&.  Newlines are kept (roff fills them). */
void hc__roff_text(FILE *out, const char *s);

/* s as a no-fill block (.nf … .fi), escaped as above: for usage lines and
 * the tables of help text whose layout matters. */
void hc__roff_verbatim(FILE *out, const char *s);

#endif
