/* hertzchain — the shared growable text buffer (server/common/textbuf.h):
 * its hard maximum, and the escaping that writes into it, checked against
 * an independent reader (jansson for JSON strings, an RFC 4180 reader for
 * CSV cells).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "common/clock.h"
#include "common/textbuf.h"

/* Texts with every character the escapers treat specially. */
static const char *const k_texts[] = {
    "", "plain", "a,b", "say \"hi\"", "\"", "\"\"", "line\nbreak", "cr\r",
    "tab\tand\x01 control", "back\\slash", "µs · ρD", ",\",\n\"",
};
#define N_TEXTS (sizeof k_texts / sizeof k_texts[0])

/* An RFC 4180 reader of one cell that fills the whole of s: unquoted text
 * as it is, or a quoted cell with "" for a quote.  NULL when s is not one
 * well-formed cell (an unquoted cell may not hold , " CR or LF). */
static char *csv_read_cell(const char *s)
{
    size_t n = strlen(s);
    char *out = malloc(n + 1), *o = out;
    if (s[0] != '"') {
        if (strpbrk(s, ",\"\r\n")) {
            free(out);
            return NULL;
        }
        memcpy(out, s, n + 1);
        return out;
    }
    const char *c = s + 1;
    for (;;) {
        if (!*c) {
            free(out);
            return NULL;            /* no closing quote */
        }
        if (*c == '"') {
            if (c[1] == '"') {
                *o++ = '"';
                c += 2;
                continue;
            }
            if (c[1] != '\0') {
                free(out);
                return NULL;        /* text after the closing quote */
            }
            *o = '\0';
            return out;
        }
        *o++ = *c++;
    }
}

static void csv_cells_read_back_as_written(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_TEXTS; i++) {
        hc__textbuf b;
        hc__textbuf_init(&b, 1024);
        assert_true(hc__textbuf_csv_cell(&b, k_texts[i]));
        char *back = csv_read_cell(b.data ? b.data : "");
        if (!back || strcmp(back, k_texts[i]) != 0)
            fail_msg("cell %zu: wrote <%s>, read back <%s>", i,
                     b.data ? b.data : "", back ? back : "(not a cell)");
        free(back);
        hc__textbuf_finish(&b);
    }
}

static void json_strings_parse_back_as_written(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_TEXTS; i++) {
        hc__textbuf b;
        hc__textbuf_init(&b, 1024);
        assert_true(hc__textbuf_json_string(&b, k_texts[i]));
        json_error_t jerr;
        json_t *v = json_loads(b.data, JSON_DECODE_ANY, &jerr);
        if (!json_is_string(v) || strcmp(json_string_value(v), k_texts[i]))
            fail_msg("string %zu: wrote %s (%s)", i, b.data, jerr.text);
        json_decref(v);
        hc__textbuf_finish(&b);
    }
}

/* max counts the NUL: a buffer of max 8 holds 7 bytes, the 8th append
 * fails, marks the buffer over_max, and every later append fails too. */
static void the_maximum_is_hard_and_failure_sticks(void **state)
{
    (void)state;
    hc__textbuf b;
    hc__textbuf_init(&b, 8);
    assert_true(hc__textbuf_append(&b, "1234567", 7));
    assert_int_equal(b.len, 7);
    assert_string_equal(b.data, "1234567");
    assert_false(hc__textbuf_append(&b, "8", 1));
    assert_true(b.failed);
    assert_true(b.over_max);
    assert_int_equal(b.len, 7);
    assert_false(hc__textbuf_puts(&b, ""));
    assert_true(b.cap <= 8);
    hc__textbuf_finish(&b);

    /* A length near SIZE_MAX must not wrap past the check. */
    hc__textbuf_init(&b, 64);
    assert_true(hc__textbuf_puts(&b, "x"));
    assert_false(hc__textbuf_append(&b, "y", SIZE_MAX));
    assert_true(b.over_max);
    hc__textbuf_finish(&b);
}

/* printf output longer than its 512-byte fast path lands whole, and a
 * large document grows past the first allocation to exactly what was
 * appended. */
static void printf_and_growth_keep_every_byte(void **state)
{
    (void)state;
    hc__textbuf b;
    hc__textbuf_init(&b, 1 << 20);
    char big[2000];
    memset(big, 'q', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    assert_true(hc__textbuf_printf(&b, "<%s>%d", big, 42));
    assert_int_equal(b.len, sizeof big - 1 + 4);
    assert_int_equal(b.data[0], '<');
    assert_string_equal(b.data + b.len - 3, ">42");
    for (int i = 0; i < 10000; i++)
        assert_true(hc__textbuf_printf(&b, "%04d,", i % 10000));
    size_t len;
    char *text = hc__textbuf_take(&b, &len);
    assert_int_equal(len, sizeof big - 1 + 4 + 50000);
    assert_int_equal(strlen(text), len);
    assert_memory_equal(text + len - 5, "9999,", 5);
    assert_null(b.data);
    free(text);
    /* take of a buffer never appended to is "", not NULL */
    text = hc__textbuf_take(&b, &len);
    assert_non_null(text);
    assert_int_equal(len, 0);
    assert_string_equal(text, "");
    free(text);
    hc__textbuf_finish(&b);
}

/* In-place writing (room, then commit) keeps the same maximum as an
 * append: the room a writer may fill is never more than max - 1 bytes of
 * text, and a refused room fails the buffer like an append. */
static void room_and_commit_keep_the_maximum(void **state)
{
    (void)state;
    hc__textbuf b;
    hc__textbuf_init(&b, 16);
    char *o = hc__textbuf_room(&b, 10);
    assert_non_null(o);
    memcpy(o, "0123456789", 10);
    hc__textbuf_commit(&b, 4);          /* wrote 10, kept 4 */
    assert_int_equal(b.len, 4);
    assert_string_equal(b.data, "0123");
    assert_true(hc__textbuf_append(&b, "abc", 3));
    assert_string_equal(b.data, "0123abc");
    o = hc__textbuf_room(&b, 8);        /* 7 + 8 + NUL = 16: fits */
    assert_non_null(o);
    hc__textbuf_commit(&b, 0);
    assert_string_equal(b.data, "0123abc");
    assert_null(hc__textbuf_room(&b, 9));   /* 7 + 9 + NUL > 16 */
    assert_true(b.failed);
    assert_true(b.over_max);
    assert_false(hc__textbuf_append(&b, "x", 1));
    assert_null(hc__textbuf_room(&b, 0));   /* failure sticks */
    hc__textbuf_reset(&b);
    assert_non_null(hc__textbuf_room(&b, 15));
    hc__textbuf_finish(&b);
}

static void the_monotonic_clock_never_goes_back(void **state)
{
    (void)state;
    double prev = hc__now_monotonic();
    for (int i = 0; i < 100000; i++) {
        double now = hc__now_monotonic();
        assert_true(now >= prev);
        prev = now;
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(csv_cells_read_back_as_written),
        cmocka_unit_test(json_strings_parse_back_as_written),
        cmocka_unit_test(the_maximum_is_hard_and_failure_sticks),
        cmocka_unit_test(printf_and_growth_keep_every_byte),
        cmocka_unit_test(room_and_commit_keep_the_maximum),
        cmocka_unit_test(the_monotonic_clock_never_goes_back),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
