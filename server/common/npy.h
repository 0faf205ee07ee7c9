/* hertzchain — the header of a NumPy .npy file, written without NumPy.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The format (numpy/lib/format.py, "NEP 1"): the magic "\x93NUMPY", a
 * major and a minor version byte, the header's length (little-endian
 * uint16 in version 1.0, uint32 in 2.0), then the header: the text of a
 * Python dict literal {'descr': …, 'fortran_order': False, 'shape': (n,)}
 * padded with spaces and ended by '\n' so that the data starts at a
 * multiple of 64 bytes (NumPy's ARRAY_ALIGN).  The data follows: the
 * records in C order.
 *
 * What is written here is always a one-dimensional array of nrows records
 * of ncols little-endian doubles, one named field per column — the
 * structured dtype [('t_us', '<f8'), ('kinetic_j', '<f8'), …].  The row
 * count is part of the header, so a streamed reply must know it before its
 * first byte (the stream reader does: hc_store_reader_info's nrows).
 * Version 1.0 while the header fits its 16-bit length (about 2500
 * columns), else 2.0.  NumPy's np.load refuses headers above 10000 bytes
 * unless told max_header_size (a guard against pickled dtypes, which this
 * header never holds): that is from about 400 columns on, the
 * ke_density of a long chain.
 *
 * Pure text production: no I/O, no allocation.
 */
#ifndef HC_COMMON_NPY_H
#define HC_COMMON_NPY_H

#include <stddef.h>
#include <stdint.h>

/* Bytes of the whole header (magic to the '\n', a multiple of 64) for
 * these column names and nrows records.  0 when a name is empty or the
 * header would pass 2^32 bytes (never for the streams' columns). */
size_t hc__npy_header_size(const char *const *names, size_t ncols,
                           uint64_t nrows);

/* Write that header into buf, which has room for hc__npy_header_size
 * bytes; returns the bytes written (that size, or 0 as it does). */
size_t hc__npy_header_write(char *buf, const char *const *names,
                            size_t ncols, uint64_t nrows);

/* Store x as the 8 bytes of a little-endian IEEE double at out. */
void hc__npy_put_f8(unsigned char out[8], double x);

#endif
