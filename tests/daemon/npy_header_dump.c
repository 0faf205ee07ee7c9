/* hertzchain — tests: print the .npy header common/npy.c writes for the
 * given row count and column names, so that NumPy itself can judge it
 * (e2e_npy.py) at row counts and widths no test job would reach.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Usage: npy_header_dump NROWS NAME...   (the header on stdout)
 */
#include <stdio.h>
#include <stdlib.h>

#include "common/npy.h"

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: npy_header_dump NROWS NAME...\n");
        return 2;
    }
    char *end;
    unsigned long long nrows = strtoull(argv[1], &end, 10);
    if (*end) {
        fprintf(stderr, "npy_header_dump: NROWS: '%s' is not a count\n",
                argv[1]);
        return 2;
    }
    const char *const *names = (const char *const *)argv + 2;
    size_t ncols = (size_t)argc - 2;
    size_t n = hc__npy_header_size(names, ncols, nrows);
    char *buf = n ? malloc(n) : NULL;
    if (!buf) {
        fprintf(stderr, "npy_header_dump: no header (size %zu)\n", n);
        return 1;
    }
    size_t w = hc__npy_header_write(buf, names, ncols, nrows);
    int rc = w == n && fwrite(buf, 1, n, stdout) == n ? 0 : 1;
    free(buf);
    return rc;
}
