/* hertzchain — recording and printing what went wrong in the client.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A command records one failure and returns its exit code; main prints it
 * once on stderr, so that stdout only ever carries the command's output.
 */
#include <stdarg.h>
#include <stdio.h>

#include "client.h"
#include "table.h"

/* Fill fail from a va_list; returns exit_code. */
static int vfail(hc__failure *fail, int exit_code, const char *fmt,
                 va_list ap)
{
    fail->exit_code = exit_code;
    fail->http_status = 0;
    fail->code[0] = fail->field[0] = fail->hint[0] = '\0';
    vsnprintf(fail->message, sizeof fail->message, fmt, ap);
    return exit_code;
}

int hc__failf_raw(hc__failure *fail, int exit_code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vfail(fail, exit_code, fmt, ap);
    va_end(ap);
    return rc;
}

int hc__failf(hc__cli *cli, int exit_code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vfail(&cli->fail, exit_code, fmt, ap);
    va_end(ap);
    return rc;
}

int hc__usage(hc__cli *cli, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vfail(&cli->fail, HC__EXIT_USAGE, fmt, ap);
    va_end(ap);
    return rc;
}

/* The message, field, code and hint may come from the server's reply: all
 * of it is escaped (hc__safe), so an error cannot drive the terminal or
 * forge a second line either.  The client's own messages hold no control
 * characters, so escaping leaves them unchanged. */
void hc__failure_print(const hc__failure *fail, FILE *f)
{
    if (!fail->message[0])
        return;
    char buf[4 * sizeof fail->message];
    fprintf(f, "hertzchain: %s", hc__safe(buf, sizeof buf, fail->message, ""));
    if (fail->field[0] || fail->http_status) {
        fputs(" (", f);
        if (fail->field[0])
            fprintf(f, "field %s%s", hc__safe(buf, sizeof buf, fail->field, ""),
                    fail->http_status ? "; " : "");
        if (fail->http_status)
            fprintf(f, "HTTP %ld%s%s", fail->http_status,
                    fail->code[0] ? " " : "", hc__safe(buf, sizeof buf, fail->code, ""));
        fputc(')', f);
    }
    fputc('\n', f);
    if (fail->hint[0])
        fprintf(f, "hertzchain: hint: %s\n", hc__safe(buf, sizeof buf, fail->hint, ""));
}
