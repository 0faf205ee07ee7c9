/* hertzchain — text files compiled into the binary (internal).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * hc_embed_files (server/common/embed_files.c) turns files of schema/ into
 * a table of these at build time, so that a binary always carries exactly
 * the migrations and scenes it was built with and reads nothing from the
 * source tree at run time. */
#ifndef HC_EMBEDDED_FILE_H
#define HC_EMBEDDED_FILE_H

#include <stddef.h>

typedef struct hc_embedded_file {
    const char *name;   /* the file's base name without its suffix */
    const char *text;   /* its bytes, NUL-terminated (files hold no NUL) */
} hc_embedded_file;

#endif
