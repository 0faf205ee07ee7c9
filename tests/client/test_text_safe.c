/* Terminal escaping and CSV formula guards (server/common/text_safe.c),
 * against the requirement of issue 12: no byte a terminal acts on (C0,
 * DEL, C1, bidi controls, broken UTF-8) reaches it raw, readable text is
 * left alone, and CSV cells a spreadsheet would evaluate are neutralised
 * while numbers, negative ones and exponents included, stay numbers.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "common/text_safe.h"

/* Escape s into a roomy buffer and compare. */
static void check(const char *s, const char *want)
{
    char out[256];
    size_t n = hc_text_escape(out, sizeof out, s);
    assert_string_equal(out, want);
    assert_int_equal(n, strlen(want));
    assert_int_equal(hc_text_needs_escape(s), strcmp(s, want) != 0);
}

/* No byte of the output is a control character or DEL, and no UTF-8 C1 or
 * bidi control survives: the property the CLI relies on. */
static void assert_printable(const char *s)
{
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        assert_true(*p >= 0x20 && *p != 0x7F);
        if (p[0] == 0xC2)
            assert_false(p[1] >= 0x80 && p[1] <= 0x9F);
        if (p[0] == 0xE2 && p[1] == 0x80)
            assert_false(p[2] >= 0xAA && p[2] <= 0xAE);
        if (p[0] == 0xE2 && p[1] == 0x81)
            assert_false(p[2] >= 0xA6 && p[2] <= 0xA9);
    }
}

static void test_terminal_controls_are_escaped(void **state)
{
    (void)state;
    check("a\x1b[2Jb", "a\\x1b[2Jb");        /* ESC: clear screen */
    check("ring\a", "ring\\x07");             /* BEL */
    check("ok\rforged", "ok\\rforged");       /* CR: overwrite the line */
    check("one\ntwo", "one\\ntwo");           /* LF: a forged second line */
    check("tab\there", "tab\\there");
    check("\x01\x1f\x7f", "\\x01\\x1f\\x7f");
    /* C1 controls as UTF-8 (CSI U+009B, NEL U+0085). */
    check("x\xc2\x9b" "31m", "x\\u009b31m");
    check("\xc2\x85", "\\u0085");
    /* Bidi override (U+202E) and isolate (U+2066). */
    check("abc\xe2\x80\xae" "def", "abc\\u202edef");
    check("\xe2\x81\xa6", "\\u2066");
}

static void test_text_is_left_alone(void **state)
{
    (void)state;
    check("", "");
    check("steel N=38 D_w=19 [run 2]", "steel N=38 D_w=19 [run 2]");
    check("µs ρD τ* κ — ±", "µs ρD τ* κ — ±");
    check("\xc2\xa0", "\xc2\xa0");            /* U+00A0, just above C1 */
    check("\xf0\x9f\x98\x80", "\xf0\x9f\x98\x80"); /* U+1F600 */
    check("back\\slash", "back\\slash");
}

static void test_broken_utf8_is_escaped_bytewise(void **state)
{
    (void)state;
    check("\x80", "\\x80");                   /* stray continuation */
    check("\x9b" "2J", "\\x9b2J");            /* 8-bit CSI */
    check("\xc0\xaf", "\\xc0\\xaf");          /* overlong '/' */
    check("\xed\xa0\x80", "\\xed\\xa0\\x80"); /* a UTF-16 surrogate */
    check("\xf4\x90\x80\x80", "\\xf4\\x90\\x80\\x80"); /* above U+10FFFF */
    check("\xe2\x82", "\\xe2\\x82");          /* cut short by the NUL */
    check("\xff", "\\xff");
}

/* Every single byte and every two-byte pair comes out printable, and a
 * second escape changes nothing (the CLI escapes table cells that
 * hc__fmt_scalar already escaped). */
static void test_every_byte_pair_is_printable_and_idempotent(void **state)
{
    (void)state;
    char in[3] = {0}, once[64], twice[64];
    for (int a = 1; a < 256; a++) {
        for (int b = 0; b < 256; b++) {
            in[0] = (char)a;
            in[1] = (char)b;
            hc_text_escape(once, sizeof once, in);
            assert_printable(once);
            hc_text_escape(twice, sizeof twice, once);
            assert_string_equal(once, twice);
        }
    }
}

/* A small buffer gets a prefix cut before the first unit that does not
 * fit; the return value is the full length, as with snprintf. */
static void test_truncation_never_splits_a_unit(void **state)
{
    (void)state;
    char out[6];
    assert_int_equal(hc_text_escape(out, sizeof out, "ab\x1b" "cd"), 8);
    assert_string_equal(out, "ab");            /* "\x1b" needs 4 more */
    assert_int_equal(hc_text_escape(out, sizeof out, "abcdµ"), 6);
    assert_string_equal(out, "abcd");          /* µ is 2 bytes */
    assert_int_equal(hc_text_escape(out, 1, "abc"), 3);
    assert_string_equal(out, "");
    assert_int_equal(hc_text_escape(NULL, 0, "a\nb"), 4);
    char *d = hc_text_escape_dup("x\ay");
    assert_string_equal(d, "x\\x07y");
    free(d);
    assert_null(hc_text_escape_dup(NULL));
}

static void test_numbers(void **state)
{
    (void)state;
    const char *yes[] = {"0", "-1", "+2", "3.5", "-0.25", ".5", "-.5", "5.",
                         "1e3", "-1.5e-3", "2E+10", "6.02214076e23"};
    const char *no[] = {"", "-", "+", ".", "e3", "1e", "1e+", "--1", "1-2",
                        "-1+2", "0x10", "inf", "-inf", "nan", " 1", "1 ",
                        "1,5", "-1.5e-3x"};
    for (size_t i = 0; i < sizeof yes / sizeof *yes; i++)
        assert_true(hc_text_is_number(yes[i]));
    for (size_t i = 0; i < sizeof no / sizeof *no; i++)
        assert_false(hc_text_is_number(no[i]));
}

static void test_csv_formula_guard(void **state)
{
    (void)state;
    const char *guard[] = {"=1+1", "=HYPERLINK(\"http://x\",\"y\")", "+cmd",
                           "-2+3", "-inf", "@SUM(A1:A9)", "\tx", "\rx",
                           "-", "+"};
    const char *keep[] = {"-1", "-0.5", "+2", "1e-3", "-6.0e+23", "steel",
                          "rubber (silicone)", "x=1", "", "'=already"};
    for (size_t i = 0; i < sizeof guard / sizeof *guard; i++)
        assert_true(hc_csv_cell_needs_guard(guard[i]));
    for (size_t i = 0; i < sizeof keep / sizeof *keep; i++)
        assert_false(hc_csv_cell_needs_guard(keep[i]));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_terminal_controls_are_escaped),
        cmocka_unit_test(test_text_is_left_alone),
        cmocka_unit_test(test_broken_utf8_is_escaped_bytewise),
        cmocka_unit_test(test_every_byte_pair_is_printable_and_idempotent),
        cmocka_unit_test(test_truncation_never_splits_a_unit),
        cmocka_unit_test(test_numbers),
        cmocka_unit_test(test_csv_formula_guard),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
