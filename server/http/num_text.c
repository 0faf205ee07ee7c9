/* hertzchain — doubles as text, byte for byte what printf("%.17g") gives,
 * about twenty times faster.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Why: a streamed million-row series is twelve million numbers, and glibc's
 * printf takes about 1 µs for each of them on this machine (~20 MB/s of
 * CSV); the streaming goal is 100 MB/s.  The replies keep %.17g (which
 * round-trips every double) so that their bytes do not change.
 *
 * How: %.17g is the value correctly rounded to 17 significant digits.  The
 * value times 10^(16 - k), with k its decimal exponent, is computed in
 * x87 extended precision (64-bit significand): the product of the exact
 * 53-bit double and 10^p (exact for 0 <= p <= 27, as 5^27 < 2^64; division
 * by an exact 10^-p for -27 <= p < 0) carries a relative error below
 * 2^-63, i.e. below 0.011 on a number under 10^17 (twice that when 10^p
 * itself is rounded).  Rounding to the nearest integer is then certain
 * unless the fraction is within that bound of one half, and only then is
 * printf asked (a few per cent of random doubles, none of the integers).
 * Without an extended long double the code always asks printf.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "http/http_internal.h"

/* Exact powers of ten 10^0 .. 10^27 in long double. */
static long double pow10_exact(int p)
{
    long double r = 1.0L;
    for (int i = 0; i < p; i++)
        r *= 10.0L;
    return r;
}

/* Write the 17 digits of d (10^16 <= d < 10^17) with decimal exponent x in
 * %g style (precision 17, trailing zeros removed); returns the length. */
static size_t g_style(char *out, uint64_t d, int x, bool neg)
{
    char dig[17];
    for (int i = 16; i >= 0; i--) {
        dig[i] = (char)('0' + d % 10);
        d /= 10;
    }
    int nd = 17;
    while (nd > 1 && dig[nd - 1] == '0')
        nd--;
    char *p = out;
    if (neg)
        *p++ = '-';
    if (x < -4 || x >= 17) {
        *p++ = dig[0];
        if (nd > 1) {
            *p++ = '.';
            memcpy(p, dig + 1, (size_t)nd - 1);
            p += nd - 1;
        }
        *p++ = 'e';
        *p++ = x < 0 ? '-' : '+';
        int e = x < 0 ? -x : x;
        if (e >= 100) {
            *p++ = (char)('0' + e / 100);
            e %= 100;
            *p++ = (char)('0' + e / 10);
        } else {
            *p++ = (char)('0' + e / 10);
        }
        *p++ = (char)('0' + e % 10);
    } else if (x >= 0) {
        /* x + 1 integer digits, then the rest after a point. */
        memcpy(p, dig, (size_t)x + 1);
        p += x + 1;
        if (nd > x + 1) {
            *p++ = '.';
            memcpy(p, dig + x + 1, (size_t)(nd - x - 1));
            p += nd - x - 1;
        }
    } else {
        *p++ = '0';
        *p++ = '.';
        for (int i = 0; i < -x - 1; i++)
            *p++ = '0';
        memcpy(p, dig, (size_t)nd);
        p += nd;
    }
    *p = '\0';
    return (size_t)(p - out);
}

size_t hc__format_g17(double v, char out[HC_NUM_TEXT_MAX])
{
#if LDBL_MANT_DIG >= 64 && LDBL_MAX_EXP >= 16384
    if (v == 0) {
        size_t n = 0;
        if (signbit(v))
            out[n++] = '-';
        out[n++] = '0';
        out[n] = '\0';
        return n;
    }
    if (!isfinite(v))
        goto slow;
    bool neg = v < 0;
    double a = neg ? -v : v;
    /* Whole numbers below 10^15: their digits, as %.17g prints them. */
    if (a < 1e15 && a == floor(a)) {
        uint64_t u = (uint64_t)a;
        char tmp[20];
        int n = 0;
        do {
            tmp[n++] = (char)('0' + u % 10);
            u /= 10;
        } while (u);
        char *p = out;
        if (neg)
            *p++ = '-';
        while (n)
            *p++ = tmp[--n];
        *p = '\0';
        return (size_t)(p - out);
    }
    int k = (int)floor(log10(a));
    for (int tries = 0; tries < 3; tries++) {
        int p = 16 - k;
        long double s;
        double margin;
        if (p >= 0 && p <= 27) {
            s = (long double)a * pow10_exact(p);
            margin = 0.02;
        } else if (p < 0 && p >= -27) {
            s = (long double)a / pow10_exact(-p);
            margin = 0.02;
        } else {
            s = (long double)a * powl(10.0L, (long double)p);
            margin = 0.05;
        }
        if (s < 1e16L) {
            k--;
            continue;
        }
        if (s >= 1e17L) {
            k++;
            continue;
        }
        long double fl = floorl(s);
        double frac = (double)(s - fl);
        if (fabs(frac - 0.5) < margin)
            goto slow;
        uint64_t d = (uint64_t)fl + (frac > 0.5);
        int x = k;
        if (d >= 100000000000000000ull) {
            d /= 10;
            x++;
        }
        return g_style(out, d, x, neg);
    }
slow:
#endif
    {
        int n = snprintf(out, HC_NUM_TEXT_MAX, "%.17g", v);
        return n > 0 ? (size_t)n : 0;
    }
}
