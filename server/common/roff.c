/* hertzchain — help text as roff (see roff.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "roff.h"

#include <stdbool.h>

void hc__roff_text(FILE *out, const char *s)
{
    bool line_start = true;
    for (; *s; s++) {
        if (line_start && (*s == '.' || *s == '\''))
            fputs("\\&", out);
        line_start = *s == '\n';
        if (*s == '\\')
            fputs("\\e", out);
        else if (*s == '-')
            fputs("\\-", out);
        else
            fputc(*s, out);
    }
}

void hc__roff_verbatim(FILE *out, const char *s)
{
    fputs(".nf\n", out);
    hc__roff_text(out, s);
    size_t n = 0;
    while (s[n])
        n++;
    if (n > 0 && s[n - 1] != '\n')
        fputc('\n', out);
    fputs(".fi\n", out);
}
