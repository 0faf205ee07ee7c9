/* hertzchain — status codes and the error struct.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include "hertzchain/error.h"

#include <stdio.h>
#include <string.h>

const char *hc_status_name(int code)
{
    switch (code) {
#define HC__NAME(name, value, msg) case value: return #name;
    HC_ERROR_TABLE(HC__NAME)
#undef HC__NAME
    default: return "HC_EUNKNOWN";
    }
}

const char *hc_status_message(int code)
{
    switch (code) {
#define HC__MSG(name, value, msg) case value: return msg;
    HC_ERROR_TABLE(HC__MSG)
#undef HC__MSG
    default: return "unknown error";
    }
}

void hc_error_clear(hc_error *err)
{
    if (!err)
        return;
    err->code = HC_OK;
    err->field[0] = '\0';
    err->message[0] = '\0';
}

int hc_error_setv(hc_error *err, int code, const char *field,
                  const char *fmt, va_list ap)
{
    if (!err)
        return code;
    err->code = code;
    snprintf(err->field, sizeof err->field, "%s", field ? field : "");
    if (fmt)
        vsnprintf(err->message, sizeof err->message, fmt, ap);
    else
        snprintf(err->message, sizeof err->message, "%s",
                 hc_status_message(code));
    return code;
}

int hc_error_set(hc_error *err, int code, const char *field,
                 const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    hc_error_setv(err, code, field, fmt, ap);
    va_end(ap);
    return code;
}
