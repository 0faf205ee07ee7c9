# hertzchain — where the Python client finds its server, token and CA.
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
"""The same rules as the C client (client/config.c), so that a token the
daemon wrote for the CLI works here unchanged:

server: the url argument, then HERTZCHAIN_URL, then http://127.0.0.1:8080;
token:  the token argument, then HERTZCHAIN_TOKEN, then the file the daemon
        wrote for the server's address ($XDG_CONFIG_HOME/hertzchain/tokens/
        HOST_PORT, e.g. tokens/127.0.0.1_8080; for "localhost" also the
        loopback addresses' files), then the account's first server's file
        ($XDG_CONFIG_HOME/hertzchain/token); ~/.config when XDG_CONFIG_HOME
        is unset or relative;
CA:     the cacert argument, then HERTZCHAIN_CACERT.
"""
import os
import urllib.parse

DEFAULT_SERVER = "http://127.0.0.1:8080"
TOKEN_MAX = 512   # as the C client: a token is one short line


def config_dir():
    """$XDG_CONFIG_HOME (only if absolute, as the XDG spec says), else
    ~/.config; None when neither is usable."""
    xdg = os.environ.get("XDG_CONFIG_HOME", "")
    if xdg.startswith("/"):
        return xdg
    home = os.environ.get("HOME", "")
    return os.path.join(home, ".config") if home else None


def server_url(url=None):
    url = url or os.environ.get("HERTZCHAIN_URL") or DEFAULT_SERVER
    url = url.strip()
    if not url.startswith(("http://", "https://")):
        raise ValueError("server: %r is not an http:// or https:// URL" % url)
    return url.rstrip("/")


def server_token_path(url, as_host=None):
    """The daemon's token file for url's address (tokens/HOST_PORT), or
    None when the address makes no file name."""
    u = urllib.parse.urlsplit(url)
    host = as_host or u.hostname
    try:
        port = u.port
    except ValueError:
        return None
    if port is None:
        port = 443 if u.scheme == "https" else 80
    if not host:
        return None
    host = host.lower()
    allowed = set("abcdefghijklmnopqrstuvwxyz0123456789.-:")
    if host.startswith(".") or not set(host) <= allowed:
        return None
    base = config_dir()
    if base is None:
        return None
    return os.path.join(base, "hertzchain", "tokens", "%s_%d" % (host, port))


def _check(token, source):
    if len(token) > TOKEN_MAX:
        raise ValueError("%s: the token is longer than %d bytes: not a token"
                         % (source, TOKEN_MAX))
    if any(not 0x21 <= ord(ch) <= 0x7e for ch in token):
        raise ValueError("%s: the token must be one word of printable ASCII"
                         % source)
    return token


def resolve_token(url, token=None):
    """(token or None, where it came from)."""
    if token:
        return _check(token.strip(), "token argument"), "token argument"
    env = os.environ.get("HERTZCHAIN_TOKEN", "").strip()
    if env:
        return _check(env, "HERTZCHAIN_TOKEN"), "HERTZCHAIN_TOKEN"
    paths = [server_token_path(url)]
    if paths[0] and paths[0] == server_token_path(url, "localhost"):
        paths += [server_token_path(url, "127.0.0.1"),
                  server_token_path(url, "::1")]
    base = config_dir()
    if base:
        paths.append(os.path.join(base, "hertzchain", "token"))
    for p in paths:
        if not p:
            continue
        try:
            with open(p, "rb") as f:
                raw = f.read(TOKEN_MAX + 1)
        except FileNotFoundError:
            continue
        if len(raw) > TOKEN_MAX:
            raise ValueError("the token file %s is longer than %d bytes: not"
                             " a token" % (p, TOKEN_MAX))
        t = raw.decode("ascii", "replace").strip()
        if t:
            return _check(t, p), p
    return None, None


def resolve_cacert(cacert=None):
    return cacert or os.environ.get("HERTZCHAIN_CACERT") or None
