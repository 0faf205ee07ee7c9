/* hc__format_g17 against the C library's printf("%.17g"), which it must
 * match byte for byte: special values, every power of ten, integers near
 * the fast path's edge, halfway-looking values, and 300 000 random bit
 * patterns and random values of the magnitudes the streams hold.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "http/http_internal.h"

static void same(double v)
{
    char want[64], got[HC_NUM_TEXT_MAX];
    snprintf(want, sizeof want, "%.17g", v);
    size_t n = hc__format_g17(v, got);
    if (strcmp(want, got) != 0 || n != strlen(want)) {
        uint64_t bits;
        memcpy(&bits, &v, 8);
        fail_msg("0x%016llx: printf gives %s, hc__format_g17 %s (%zu)",
                 (unsigned long long)bits, want, got, n);
    }
}

static uint64_t next_u64(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

static void test_special_values(void **state)
{
    (void)state;
    double v[] = {0.0, -0.0, 1.0, -1.0, 0.1, 0.2, 0.3, 1.0 / 3, 2.0 / 3,
                  5e-324, -5e-324, 2.2250738585072014e-308, DBL_MAX, -DBL_MAX,
                  DBL_EPSILON, 1e15, 1e15 - 1, 1e15 + 1, 999999999999999.5,
                  1e16, 1e17, 1e17 - 16, 9.9999999999999999e16, 123456789012345678.0,
                  1e-4, 1e-5, 0.0001, 0.00001234, 3.4665843045279285e-05,
                  9.8989999999999999e-05, 9.899e-05, 100000.0, 0.5, 2.5, 1e21,
                  1e22, 1e23, 1e300, 1e-300, 4.35e-310};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        same(v[i]);
        same(-v[i]);
    }
    for (int e = -325; e <= 308; e++) {
        char s[32];
        snprintf(s, sizeof s, "1e%d", e);
        double x = strtod(s, NULL);
        same(x);
        same(nextafter(x, 0));
        same(nextafter(x, INFINITY));
        same(x * 3.0);
    }
}

static void test_integers_and_halves(void **state)
{
    (void)state;
    for (int64_t i = -100000; i <= 100000; i++) {
        same((double)i);
        same((double)i + 0.5);
        same((double)i * 0.25);
        same((double)i * 1e-3);
    }
    uint64_t s = 12345;
    for (int i = 0; i < 200000; i++) {
        /* Integers of 15 to 18 digits, and values of 17 digits + 1/2. */
        uint64_t u = next_u64(&s) % 1000000000000000000ull;
        same((double)u);
        same((double)(u % 100000000000000000ull) / 10.0 + 0.05);
    }
}

static void test_random(void **state)
{
    (void)state;
    uint64_t s = 0x243f6a8885a308d3u;
    for (int i = 0; i < 300000; i++) {
        uint64_t bits = next_u64(&s);
        double v;
        memcpy(&v, &bits, 8);
        if (isfinite(v))
            same(v);
        /* Magnitudes of the series: energies 1e-5 J, speeds 1e-4 mm/µs,
         * forces, times. */
        double u = (double)(next_u64(&s) >> 11) * 0x1.0p-53;
        same(u * 1e-5);
        same(u * 1e-4 - 5e-5);
        same(u * 1e6);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_special_values),
        cmocka_unit_test(test_integers_and_halves),
        cmocka_unit_test(test_random),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
