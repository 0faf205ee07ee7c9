/* hertzchain — default locations of the database and the token file.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cmd_paths.h"

/* "$VAR/rest" when VAR is set and absolute, else "$HOME/fallback/rest". */
static bool xdg_path(const char *var, const char *fallback, const char *rest,
                     char *buf, size_t len)
{
    const char *base = getenv(var);
    int k;
    if (base && base[0] == '/') {
        k = snprintf(buf, len, "%s/%s", base, rest);
    } else {
        const char *home = getenv("HOME");
        if (!home || !home[0]) {
            fprintf(stderr, "hertzchaind: neither %s nor HOME is set; give "
                            "the path explicitly\n",
                    var);
            return false;
        }
        k = snprintf(buf, len, "%s/%s/%s", home, fallback, rest);
    }
    if (k < 0 || (size_t)k >= len) {
        fprintf(stderr, "hertzchaind: the default path under %s is too "
                        "long\n",
                var);
        return false;
    }
    return true;
}

bool hc__default_db_path(char *buf, size_t len)
{
    return xdg_path("XDG_DATA_HOME", ".local/share",
                    "hertzchain/hertzchain.db", buf, len);
}

bool hc__token_file_path(char *buf, size_t len)
{
    return xdg_path("XDG_CONFIG_HOME", ".config", "hertzchain/token", buf,
                    len);
}

bool hc__make_parent_dirs(const char *path)
{
    char dir[4096];
    size_t n = strlen(path);
    if (n >= sizeof dir) {
        fprintf(stderr, "hertzchaind: path too long: %s\n", path);
        return false;
    }
    memcpy(dir, path, n + 1);
    char *slash = strrchr(dir, '/');
    if (!slash || slash == dir)
        return true;
    *slash = '\0';
    for (char *p = dir + 1; ; p++) {
        if (*p == '/' || *p == '\0') {
            char c = *p;
            *p = '\0';
            if (mkdir(dir, 0700) != 0 && errno != EEXIST) {
                fprintf(stderr, "hertzchaind: cannot create %s: %s\n", dir,
                        strerror(errno));
                return false;
            }
            *p = c;
            if (c == '\0')
                break;
        }
    }
    return true;
}

bool hc__write_token_file(const char *path, const char *token)
{
    if (!hc__make_parent_dirs(path))
        return false;
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd < 0) {
        fprintf(stderr, "hertzchaind: cannot write %s: %s\n", tmp,
                strerror(errno));
        return false;
    }
    size_t n = strlen(token);
    bool ok = write(fd, token, n) == (ssize_t)n && write(fd, "\n", 1) == 1 &&
              fsync(fd) == 0;
    ok = close(fd) == 0 && ok;
    if (!ok || rename(tmp, path) != 0) {
        fprintf(stderr, "hertzchaind: cannot write %s: %s\n", path,
                strerror(errno));
        unlink(tmp);
        return false;
    }
    return true;
}
