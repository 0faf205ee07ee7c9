/* hertzchain — the lookups generated from HC_STATUS_TABLE (status.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "common/status.h"

#include <stddef.h>

/* Every engine code has exactly one E row: the counts agree, and the
 * switch in row_index (one case per row) does not compile with a value
 * twice.  E rows name engine enumerators, so together that is a bijection. */
#define HC__COUNT_ENGINE(name, value, msg) +1
#define HC__COUNT_E(name, http, api, reply) +1
#define HC__COUNT_NONE(name, value, msg, http, api, reply)
_Static_assert(0 HC_ERROR_TABLE(HC__COUNT_ENGINE) ==
                   0 HC_STATUS_TABLE(HC__COUNT_E, HC__COUNT_NONE),
               "every engine status (HC_ERROR_TABLE) needs one E row in "
               "HC_STATUS_TABLE");

/* The engine's messages, read from its table's macro (so no link
 * dependency on the engine library), one named array per code. */
#define HC__ENGINE_MSG(name, value, msg) static const char hc__msg_##name[] = msg;
HC_ERROR_TABLE(HC__ENGINE_MSG)
#undef HC__ENGINE_MSG

static const hc_status_row rows[] = {
#define HC__ROW_E(name, http, api, reply)                                     \
    {name, #name, hc__msg_##name, http, api, HC_STATUS_REPLY_##reply},
#define HC__ROW_X(name, value, msg, http, api, reply)                         \
    {name, #name, msg, http, api, HC_STATUS_REPLY_##reply},
    HC_STATUS_TABLE(HC__ROW_E, HC__ROW_X)
#undef HC__ROW_E
#undef HC__ROW_X
};

static const hc_status_row unknown_row = {
    -1, "HC_EUNKNOWN", "unknown error", 500, "internal",
    HC_STATUS_REPLY_INTERNAL};

/* Index of code in rows[], or -1.  A switch, so that a value given twice
 * is a compile error. */
static int row_index(int code)
{
    enum {
#define HC__IDX_E(name, http, api, reply) HC__I_##name,
#define HC__IDX_X(name, value, msg, http, api, reply) HC__I_##name,
        HC_STATUS_TABLE(HC__IDX_E, HC__IDX_X)
#undef HC__IDX_E
#undef HC__IDX_X
    };
    switch (code) {
#define HC__CASE_E(name, http, api, reply) case name: return HC__I_##name;
#define HC__CASE_X(name, value, msg, http, api, reply)                        \
    case value: return HC__I_##name;
        HC_STATUS_TABLE(HC__CASE_E, HC__CASE_X)
#undef HC__CASE_E
#undef HC__CASE_X
    default: return -1;
    }
}

const hc_status_row *hc_status_row_of(int code)
{
    int i = row_index(code);
    return i < 0 ? &unknown_row : &rows[i];
}

const char *hc_server_status_name(int code)
{
    return hc_status_row_of(code)->name;
}

const char *hc_server_status_message(int code)
{
    return hc_status_row_of(code)->message;
}

const hc_status_row *hc_status_row_for_http(unsigned http)
{
    /* The http layer's rows, one per status: a switch again, so that two
     * rows claiming one status do not compile. */
    switch (http) {
#define HC__HTTP_E(name, h, api, reply)
#define HC__HTTP_X(name, value, msg, h, api, reply)                           \
    case (value >= 300 && value < 400 ? h : 100000 + value):                  \
        return hc_status_row_of(name);
        HC_STATUS_TABLE(HC__HTTP_E, HC__HTTP_X)
#undef HC__HTTP_E
#undef HC__HTTP_X
    default: return NULL;
    }
}
