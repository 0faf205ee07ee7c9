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
#include "common/exit_codes.h"
#include "store/store.h"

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

bool hc__server_token_file_path(const char *url, char *buf, size_t len)
{
    const char *p = strstr(url, "://");
    if (!p)
        return false;
    p += 3;
    char host[128];
    const char *port;
    if (*p == '[') {
        const char *close = strchr(p, ']');
        if (!close || close[1] != ':' || (size_t)(close - p - 1) >= sizeof host)
            return false;
        memcpy(host, p + 1, (size_t)(close - p - 1));
        host[close - p - 1] = '\0';
        port = close + 2;
    } else {
        const char *colon = strrchr(p, ':');
        if (!colon || (size_t)(colon - p) >= sizeof host)
            return false;
        memcpy(host, p, (size_t)(colon - p));
        host[colon - p] = '\0';
        port = colon + 1;
    }
    if (strcmp(host, "0.0.0.0") == 0)
        snprintf(host, sizeof host, "127.0.0.1");
    else if (strcmp(host, "::") == 0)
        snprintf(host, sizeof host, "::1");
    if (!host[0] || strspn(host, "0123456789abcdefABCDEF.:") != strlen(host))
        return false;
    if (!port[0] || strspn(port, "0123456789") != strlen(port))
        return false;
    char rest[200];
    snprintf(rest, sizeof rest, "hertzchain/tokens/%s_%s", host, port);
    return xdg_path("XDG_CONFIG_HOME", ".config", rest, buf, len);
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

int hc__write_token_file(const char *path, const char *token)
{
    if (!hc__make_parent_dirs(path))
        return -1;
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) {
        fprintf(stderr, "hertzchaind: cannot write %s: %s\n", tmp,
                strerror(errno));
        return -1;
    }
    size_t n = strlen(token);
    bool ok = write(fd, token, n) == (ssize_t)n && write(fd, "\n", 1) == 1 &&
              fsync(fd) == 0;
    ok = close(fd) == 0 && ok;
    /* link(2), unlike rename(2), fails when the name exists: a token file
     * already there (another server's) is never replaced, and a reader
     * never sees a half-written one. */
    int rc = -1;
    if (ok && link(tmp, path) == 0)
        rc = 1;
    else if (ok && errno == EEXIST)
        rc = 0;
    else
        fprintf(stderr, "hertzchaind: cannot write %s: %s\n", path,
                strerror(errno));
    unlink(tmp);
    return rc;
}

bool hc__command_db_path(const char *cmd, const char *db_arg, char *path,
                         size_t len)
{
    if (!db_arg)
        return hc__default_db_path(path, len);
    if ((size_t)snprintf(path, len, "%s", db_arg) >= len) {
        fprintf(stderr, "hertzchaind %s: --db: path too long\n", cmd);
        return false;
    }
    return true;
}

hc_store *hc__open_command_db(const char *cmd, const char *db_arg, bool init,
                              char *path, size_t len, int *exit_code)
{
    *exit_code = HC_EXIT_USAGE;
    if (!hc__command_db_path(cmd, db_arg, path, len))
        return NULL;
    hc_error err;
    hc_error_clear(&err);
    bool is_new = false;
    if (hc_store_check_file(path,
                            init ? HC_STORE_FILE_INIT
                                 : db_arg ? HC_STORE_FILE_EXISTING
                                          : HC_STORE_FILE_OR_NEW,
                            &is_new, &err) != HC_OK) {
        fprintf(stderr, "hertzchaind %s: %s\n", cmd, err.message);
        *exit_code = err.code == HC_EINVAL ? HC_EXIT_USAGE : HC_EXIT_IO;
        return NULL;
    }
    *exit_code = HC_EXIT_IO;
    if (is_new && !hc__make_parent_dirs(path))
        return NULL;
    hc_store *db = hc_store_open(path, &err);
    if (!db)
        fprintf(stderr, "hertzchaind %s: %s: %s\n", cmd, path, err.message);
    return db;
}
