/* hertzchain — where the client finds its server and token.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Server: --server URL, then HERTZCHAIN_URL, then http://127.0.0.1:8080.
 * Token: --token T, then HERTZCHAIN_TOKEN, then the file the daemon wrote
 * for the server's address ($XDG_CONFIG_HOME/hertzchain/tokens/HOST_PORT,
 * e.g. tokens/127.0.0.1_8080; for "localhost" also the loopback
 * addresses' files), then the single file of the account's first server
 * ($XDG_CONFIG_HOME/hertzchain/token).  Else ~/.config for
 * $XDG_CONFIG_HOME.  The first one present wins, so several servers on one
 * account each get their own token.
 */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "client.h"
#include "http.h"

/* A token is one line of printable ASCII; anything longer is not one. */
#define HC__TOKEN_MAX 512

/* The config folder's file rest ("/hertzchain/token"), malloc'ed; NULL
 * when neither XDG_CONFIG_HOME nor HOME is usable. */
static char *config_file(const char *rest)
{
    const char *xdg = getenv("XDG_CONFIG_HOME");
    const char *home = getenv("HOME");
    const char *base, *tail;
    /* The XDG spec says a relative XDG_CONFIG_HOME is invalid and ignored. */
    if (xdg && xdg[0] == '/') {
        base = xdg;
        tail = "";
    } else if (home && home[0]) {
        base = home;
        tail = "/.config";
    } else {
        return NULL;
    }
    size_t n = strlen(base) + strlen(tail) + strlen(rest) + 1;
    char *p = malloc(n);
    if (p)
        snprintf(p, n, "%s%s%s", base, tail, rest);
    return p;
}

char *hc__config_token_path(void)
{
    return config_file("/hertzchain/token");
}

char *hc__config_server_token_path(const char *url, const char *as_host)
{
    const char *p = strstr(url, "://");
    if (!p)
        return NULL;
    bool https = strncmp(url, "https", 5) == 0;
    p += 3;
    const char *end = p + strcspn(p, "/?#");
    const char *at = memchr(p, '@', (size_t)(end - p));
    if (at)
        p = at + 1;   /* user:password@ is not part of the address */
    char host[128];
    const char *port = NULL;
    size_t hl;
    if (*p == '[') {
        const char *close = memchr(p, ']', (size_t)(end - p));
        if (!close)
            return NULL;
        hl = (size_t)(close - p - 1);
        if (hl >= sizeof host)
            return NULL;
        memcpy(host, p + 1, hl);
        if (close + 1 < end && close[1] == ':')
            port = close + 2;
    } else {
        const char *colon = memchr(p, ':', (size_t)(end - p));
        hl = (size_t)((colon ? colon : end) - p);
        if (hl >= sizeof host)
            return NULL;
        memcpy(host, p, hl);
        if (colon)
            port = colon + 1;
    }
    host[hl] = '\0';
    char portbuf[8];
    size_t pl = port ? (size_t)(end - port) : 0;
    if (!port || pl == 0)
        snprintf(portbuf, sizeof portbuf, "%s", https ? "443" : "80");
    else if (pl < sizeof portbuf)
        snprintf(portbuf, sizeof portbuf, "%.*s", (int)pl, port);
    else
        return NULL;
    if (strspn(portbuf, "0123456789") != strlen(portbuf))
        return NULL;
    if (as_host)
        snprintf(host, sizeof host, "%s", as_host);
    for (char *c = host; *c; c++)
        *c = (char)tolower((unsigned char)*c);
    /* A file name, never a path: no '/', no leading '.'. */
    if (!host[0] || host[0] == '.' ||
        strspn(host, "abcdefghijklmnopqrstuvwxyz0123456789.-:") != strlen(host))
        return NULL;
    char rest[200];
    snprintf(rest, sizeof rest, "/hertzchain/tokens/%s_%s", host, portbuf);
    return config_file(rest);
}

/* Copy s without leading/trailing whitespace; NULL on allocation failure. */
static char *strip_dup(const char *s)
{
    while (*s && isspace((unsigned char)*s))
        s++;
    size_t n = strlen(s);
    while (n && isspace((unsigned char)s[n - 1]))
        n--;
    char *d = malloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

/* A token goes verbatim into an "Authorization: Bearer" header: it must be
 * one word of printable ASCII (no CR/LF that would start another header)
 * of at most HC__TOKEN_MAX bytes.  0, or HC__EXIT_AUTH naming source. */
static int check_token(hc__cli *cli, const char *token, const char *source)
{
    size_t n = strlen(token);
    if (n > HC__TOKEN_MAX)
        return hc__failf(cli, HC__EXIT_AUTH,
                         "%s: the token is longer than %d bytes: not a token",
                         source, HC__TOKEN_MAX);
    for (size_t i = 0; i < n; i++)
        if (token[i] < 0x21 || token[i] > 0x7e)
            return hc__failf(cli, HC__EXIT_AUTH,
                             "%s: the token must be one word of printable "
                             "ASCII (byte %zu is not)", source, i + 1);
    return 0;
}

/* Read the token file at path into *out (NULL when the file is absent).
 * Returns 0 or an exit code with cli->fail set. */
static int read_token_file(hc__cli *cli, const char *path, char **out)
{
    *out = NULL;
    FILE *f = fopen(path, "r");
    if (!f) {
        if (errno == ENOENT)
            return 0;
        return hc__failf(cli, HC__EXIT_AUTH, "cannot read the token file %s: %s",
                         path, strerror(errno));
    }
    char buf[HC__TOKEN_MAX + 2];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    int err = ferror(f);
    fclose(f);
    if (err)
        return hc__failf(cli, HC__EXIT_AUTH, "cannot read the token file %s",
                         path);
    if (n > HC__TOKEN_MAX)
        return hc__failf(cli, HC__EXIT_AUTH,
                         "the token file %s is longer than %d bytes: not a token",
                         path, HC__TOKEN_MAX);
    buf[n] = '\0';
    if (!(*out = strip_dup(buf)))
        return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
    if (!**out) {
        free(*out);
        *out = NULL;
    }
    return 0;
}

/* Whether s is a plausible base URL: http(s)://host… */
static bool looks_like_url(const char *s)
{
    return strncmp(s, "http://", 7) == 0 || strncmp(s, "https://", 8) == 0;
}

int hc__config_resolve(hc__cli *cli)
{
    const char *server = cli->server_arg;
    const char *server_from = "--server";
    if (!server || !*server) {
        server = getenv("HERTZCHAIN_URL");
        server_from = "HERTZCHAIN_URL";
    }
    if (!server || !*server) {
        server = HC__DEFAULT_SERVER;
        server_from = "the default";
    }
    if (!looks_like_url(server))
        return hc__usage(cli, "%s: '%s' is not an http:// or https:// URL",
                         server_from, server);
    free(cli->server);
    if (!(cli->server = strip_dup(server)))
        return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
    size_t n = strlen(cli->server);
    while (n > 0 && cli->server[n - 1] == '/')
        cli->server[--n] = '\0';

    free(cli->token);
    cli->token = NULL;
    cli->token_source = NULL;
    const char *tok = cli->token_arg;
    if (tok && *tok) {
        cli->token_source = "--token";
    } else if ((tok = getenv("HERTZCHAIN_TOKEN")) && *tok) {
        cli->token_source = "HERTZCHAIN_TOKEN";
    } else {
        tok = NULL;
    }
    if (tok) {
        if (!(cli->token = strip_dup(tok)))
            return hc__failf(cli, HC__EXIT_SERVER, "out of memory");
        return check_token(cli, cli->token, cli->token_source);
    }
    /* This server's own file first, then the account's first server's. */
    bool localhost = false;
    {
        char *h = hc__config_server_token_path(cli->server, NULL);
        char *l = hc__config_server_token_path(cli->server, "localhost");
        localhost = h && l && strcmp(h, l) == 0;
        free(h);
        free(l);
    }
    const char *const hosts[] = {NULL, localhost ? "127.0.0.1" : NULL,
                                 localhost ? "::1" : NULL};
    for (int i = 0; i < 4; i++) {
        if (i > 0 && i < 3 && !hosts[i])
            continue;
        char *path = i < 3 ? hc__config_server_token_path(cli->server,
                                                          hosts[i])
                           : hc__config_token_path();
        if (!path)
            continue;
        int rc = read_token_file(cli, path, &cli->token);
        if (!rc && cli->token) {
            cli->token_source = i < 3 ? "this server's token file"
                                      : "the token file";
            rc = check_token(cli, cli->token, path);
        }
        free(path);
        if (rc || cli->token)
            return rc;
    }
    return 0;
}

hc__http *hc__cli_http(hc__cli *cli)
{
    if (cli->http)
        return cli->http;
    if (hc__config_resolve(cli) != 0)
        return NULL;
    cli->http = hc__http_new(cli->server, cli->token);
    if (!cli->http) {
        hc__failf(cli, HC__EXIT_SERVER, "cannot start libcurl (out of memory?)");
        return NULL;
    }
    /* --cacert FILE, else HERTZCHAIN_CACERT: the CA of a server whose
     * certificate is self-signed (README, "TLS"). */
    const char *ca = cli->cacert_arg;
    if (!ca || !*ca)
        ca = getenv("HERTZCHAIN_CACERT");
    if (ca && *ca && !hc__http_set_cacert(cli->http, ca)) {
        hc__failf(cli, HC__EXIT_SERVER, "out of memory");
        return NULL;
    }
    return cli->http;
}
