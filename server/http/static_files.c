/* hertzchain — the web UI's files, served at / with their content types.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Only regular files under the web folder are reachable: a path with an
 * empty, "." or ".." segment, a hidden segment or a backslash is 404
 * before any file system access; then the path is walked one segment at a
 * time with openat(O_NOFOLLOW) from the web folder, so a symlink anywhere
 * below it (to /etc/passwd, or to a folder outside) is 404, and the last
 * segment is opened O_NONBLOCK and fstat'ed: a FIFO, a device or a socket
 * is 404 and never blocks a connection thread (opening a FIFO for reading
 * without O_NONBLOCK waits for a writer).  The web folder itself may be a
 * symlink (an installed layout); nothing below it may.
 */
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "http/http_internal.h"

static const struct {
    const char *ext;
    const char *type;
} content_types[] = {
    {".html", "text/html; charset=utf-8"},
    {".htm", "text/html; charset=utf-8"},
    {".js", "text/javascript; charset=utf-8"},
    {".mjs", "text/javascript; charset=utf-8"},
    {".css", "text/css; charset=utf-8"},
    {".json", "application/json"},
    {".map", "application/json"},
    {".svg", "image/svg+xml"},
    {".png", "image/png"},
    {".jpg", "image/jpeg"},
    {".jpeg", "image/jpeg"},
    {".gif", "image/gif"},
    {".ico", "image/x-icon"},
    {".webp", "image/webp"},
    {".woff", "font/woff"},
    {".woff2", "font/woff2"},
    {".ttf", "font/ttf"},
    {".txt", "text/plain; charset=utf-8"},
    {".md", "text/markdown; charset=utf-8"},
    {".csv", "text/csv; charset=utf-8"},
    {".wasm", "application/wasm"},
    {".pdf", "application/pdf"},
};

const char *hc__content_type_for(const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(slash ? slash : path, '.');
    if (dot)
        for (size_t i = 0; i < sizeof content_types / sizeof content_types[0];
             i++)
            if (strcasecmp(dot, content_types[i].ext) == 0)
                return content_types[i].type;
    return "application/octet-stream";
}

/* Whether every segment of path ("/a/b.js") is a plain visible name. */
static bool safe_path(const char *path)
{
    if (path[0] != '/' || strchr(path, '\\'))
        return false;
    const char *s = path + 1;
    for (;;) {
        size_t len = strcspn(s, "/");
        if (len == 0 || s[0] == '.')
            return false;
        if (s[len] == '\0')
            return true;
        s += len + 1;
    }
}

/* Open rel ("js/app.js", already checked by safe_path) below dir, never
 * following a symlink and never blocking; -1 when any segment is missing,
 * a symlink, or not a folder where one is needed. */
static int open_below(const char *dir, const char *rel)
{
    int at = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (at < 0)
        return -1;
    char seg[256];
    for (;;) {
        size_t len = strcspn(rel, "/");
        if (len >= sizeof seg) {
            close(at);
            return -1;
        }
        memcpy(seg, rel, len);
        seg[len] = '\0';
        bool last = rel[len] == '\0';
        int flags = O_RDONLY | O_NOFOLLOW | O_CLOEXEC |
                    (last ? O_NONBLOCK | O_NOCTTY : O_DIRECTORY);
        int next = openat(at, seg, flags);
        close(at);
        if (next < 0 || last) {
            /* A regular file does not care about O_NONBLOCK; clear it so
             * that MHD's reads of the file behave as always. */
            if (next >= 0)
                fcntl(next, F_SETFL, 0);
            return next;
        }
        at = next;
        rel += len + 1;
    }
}

enum MHD_Result hc__serve_static(hc__request *rq, const char *web_dir)
{
    const char *path = rq->path;
    if (strcmp(path, "/") == 0)
        path = "/index.html";
    if (!web_dir || !safe_path(path))
        return hc__reply_error(rq, 404, "not_found", NULL, "no such file");

    int fd = open_below(web_dir, path + 1);
    if (fd < 0)
        return hc__reply_error(rq, 404, "not_found", NULL, "no such file");
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        return hc__reply_error(rq, 404, "not_found", NULL, "no such file");
    }
    /* The response owns fd from here and closes it. */
    struct MHD_Response *resp =
        MHD_create_response_from_fd((size_t)st.st_size, fd);
    if (!resp) {
        close(fd);
        return MHD_NO;
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE,
                            hc__content_type_for(path));
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-cache");
    return hc__reply(rq, 200, resp);
}
