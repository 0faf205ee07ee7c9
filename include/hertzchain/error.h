/* hertzchain — error reporting shared by the engine, the analyses and the
 * modules around them.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Every fallible call returns an int status (HC_OK = 0, otherwise one of the
 * codes below) and, where it takes one, fills an hc_error with a human
 * message and, for input mistakes, the JSON-pointer path of the field at
 * fault ("/chain/segments/0/last").  The library never prints or exits.
 */
#ifndef HERTZCHAIN_ERROR_H
#define HERTZCHAIN_ERROR_H

#include <stdarg.h>

#ifdef __cplusplus
extern "C" {
#endif

/* One table generates the enum, the names and the default messages
 * (libuv's pattern).  Codes are stable: they are stored in the database. */
#define HC_ERROR_TABLE(X)                                                     \
    X(HC_OK, 0, "ok")                                                         \
    X(HC_EINVAL, 1, "invalid input")                                          \
    X(HC_ENOMEM, 2, "out of memory")                                          \
    X(HC_EUNSTABLE, 3, "integration became unstable")                         \
    X(HC_ECANCELLED, 4, "cancelled")                                          \
    X(HC_ESINK, 5, "the sample sink failed")                                  \
    X(HC_ENOCONVERGE, 6, "fit did not converge")                              \
    X(HC_EIO, 7, "input/output error")                                        \
    X(HC_ENODATA, 8, "not enough data")                                       \
    X(HC_ECHECKPOINT, 9, "checkpoint does not match this run")                \
    X(HC_EINTERNAL, 10, "internal error")

typedef enum hc_status {
#define HC__ENUM(name, value, msg) name = value,
    HC_ERROR_TABLE(HC__ENUM)
#undef HC__ENUM
} hc_status;

#define HC_ERROR_FIELD_MAX 128
#define HC_ERROR_MESSAGE_MAX 512

typedef struct hc_error {
    int code;                          /* an hc_status */
    char field[HC_ERROR_FIELD_MAX];    /* JSON pointer of the bad field, or "" */
    char message[HC_ERROR_MESSAGE_MAX];/* one sentence for a human */
} hc_error;

/* Name of a status code ("HC_EINVAL"); never NULL. */
const char *hc_status_name(int code);

/* Default message of a status code; never NULL. */
const char *hc_status_message(int code);

/* Clear an error to HC_OK.  err may be NULL. */
void hc_error_clear(hc_error *err);

/* Fill err (which may be NULL) and return code, so that callers can write
 * `return hc_error_set(err, HC_EINVAL, "/t_end_us", "must be > 0");`.
 * field may be NULL.  The message is truncated to fit. */
int hc_error_set(hc_error *err, int code, const char *field,
                 const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

int hc_error_setv(hc_error *err, int code, const char *field,
                  const char *fmt, va_list ap);

#ifdef __cplusplus
}
#endif
#endif
