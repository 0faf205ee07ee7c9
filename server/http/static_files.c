/* hertzchain — the web UI's files, served at / with their content types.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Only files under the web folder are reachable: a path with an empty,
 * "." or ".." segment, a hidden segment or a backslash is 404 before any
 * file system access, and only regular files are sent.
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

enum MHD_Result hc__serve_static(hc__request *rq, const char *web_dir)
{
    const char *path = rq->path;
    if (strcmp(path, "/") == 0)
        path = "/index.html";
    if (!web_dir || !safe_path(path))
        return hc__reply_error(rq, 404, "not_found", NULL, "no such file");

    char full[4096];
    int k = snprintf(full, sizeof full, "%s%s", web_dir, path);
    if (k < 0 || (size_t)k >= sizeof full)
        return hc__reply_error(rq, 404, "not_found", NULL, "no such file");
    int fd = open(full, O_RDONLY | O_CLOEXEC);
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
    MHD_add_response_header(resp, "X-Content-Type-Options", "nosniff");
    return hc__reply(rq, 200, resp);
}
