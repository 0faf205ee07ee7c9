"""The first-start admin token as a service hands it over (issue 16, item 1).

Checked against the stated requirement:
- under systemd (StateDirectory= sets $STATE_DIRECTORY) with stdout not a
  terminal: the database is made in the state directory, the token is
  written only to STATE_DIRECTORY/admin-token, mode 0600, named on stdout
  and never printed; no file is written under the (absent) home; the token
  in the file is the admin's (GET /v1/me answers 200 "admin");
- on a terminal (a pty) the token is printed once, and is the one written
  to the client's token file;
- on a pipe without systemd the token goes to the client's token file and
  is not printed.

usage: e2e_service.py PATH/TO/hertzchaind
"""
import json
import os
import pty
import stat
import subprocess
import sys
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_util import Failure, check, run_tests  # noqa: E402


def start(exe, env, args, stdout):
    return subprocess.Popen([exe, "serve", "--listen", "127.0.0.1:0",
                             "--workers", "1"] + args, env=env,
                            stdout=stdout, stderr=subprocess.PIPE)


def read_until_listening(readline):
    lines = []
    while True:
        line = readline()
        if not line:
            raise Failure("daemon exited before listening: %s" % lines)
        lines.append(line.rstrip("\r\n"))
        if lines[-1].startswith("listening on "):
            return lines


def me(url, token):
    req = urllib.request.Request(url + "/v1/me",
                                 headers={"Authorization": "Bearer " + token})
    with urllib.request.urlopen(req, timeout=30) as r:
        return r.status, json.loads(r.read())


def stop(p):
    p.terminate()
    rc = p.wait(60)
    p.stderr.close()
    return rc


def test_service_writes_token_only_to_state_directory(exe, tmp):
    state = os.path.join(tmp, "state")
    os.mkdir(state, 0o700)
    home = os.path.join(tmp, "home")   # must stay empty
    os.mkdir(home)
    env = dict(os.environ, STATE_DIRECTORY=state, HOME=home)
    env.pop("XDG_CONFIG_HOME", None)
    env.pop("XDG_DATA_HOME", None)
    p = start(exe, env, [], subprocess.PIPE)
    try:
        lines = read_until_listening(lambda: p.stdout.readline().decode())
        path = os.path.join(state, "admin-token")
        check(os.path.exists(os.path.join(state, "hertzchain.db")),
              "the database is in the state directory: %s" % lines)
        check(os.path.exists(path), "token file %s: %s" % (path, lines))
        mode = stat.S_IMODE(os.stat(path).st_mode)
        check(mode == 0o600, "token file mode %o" % mode)
        token = open(path).read().strip()
        check(len(token) == 64, "a 256-bit token: %r" % token)
        out = "\n".join(lines)
        check(token not in out, "the token is not printed: %s" % out)
        check(("token written to %s (mode 0600)" % path) in out,
              "the file is named: %s" % out)
        check(os.listdir(home) == [], "nothing under HOME: %s"
              % os.listdir(home))
        url = lines[-1].split(" ", 2)[2]
        st, doc = me(url, token)
        check(st == 200 and doc["name"] == "admin" and doc["admin"] is True,
              "the file's token is the admin's: %s" % doc)
        print("# %s" % "\n# ".join(lines))
    finally:
        check(stop(p) == 0, "clean exit")
        p.stdout.close()


def test_terminal_prints_token(exe, tmp):
    env = dict(os.environ, HOME=tmp,
               XDG_CONFIG_HOME=os.path.join(tmp, "config"),
               XDG_DATA_HOME=os.path.join(tmp, "data"))
    env.pop("STATE_DIRECTORY", None)
    master, slave = pty.openpty()
    p = start(exe, env, ["--db", os.path.join(tmp, "t.db"), "--init"], slave)
    os.close(slave)
    f = os.fdopen(master, "r", errors="replace")
    try:
        lines = read_until_listening(f.readline)
        printed = [x.split(": ", 1)[1] for x in lines
                   if x.startswith("admin token: ")]
        check(len(printed) == 1, "printed once on a terminal: %s" % lines)
        path = os.path.join(tmp, "config", "hertzchain", "token")
        check(open(path).read().strip() == printed[0],
              "the printed token is the file's")
    finally:
        check(stop(p) == 0, "clean exit")
        f.close()


def test_pipe_writes_client_file_without_printing(exe, tmp):
    env = dict(os.environ, HOME=tmp,
               XDG_CONFIG_HOME=os.path.join(tmp, "config"),
               XDG_DATA_HOME=os.path.join(tmp, "data"))
    env.pop("STATE_DIRECTORY", None)
    p = start(exe, env, ["--db", os.path.join(tmp, "p.db"), "--init"],
              subprocess.PIPE)
    try:
        lines = read_until_listening(lambda: p.stdout.readline().decode())
        path = os.path.join(tmp, "config", "hertzchain", "token")
        token = open(path).read().strip()
        check(not any(token in x for x in lines), "not printed: %s" % lines)
        check(any(x == "token written to %s (mode 0600)" % path
                  for x in lines), "named: %s" % lines)
        check(not os.path.exists(os.path.join(tmp, "p.db.admin-token")),
              "no fallback file when the client's file was written")
    finally:
        check(stop(p) == 0, "clean exit")
        p.stdout.close()


if __name__ == "__main__":
    run_tests([test_service_writes_token_only_to_state_directory,
               test_terminal_prints_token,
               test_pipe_writes_client_file_without_printing], sys.argv[1])
