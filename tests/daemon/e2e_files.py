#!/usr/bin/env python3
# hertzchain — end-to-end: the database lock by identity, token files,
# what may be served as a database, the start-up check, file modes.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
# Requirements (issue 12, items 2 and 3; README "The daemon"):
# - a second daemon on a symlink, a hard link or a bind mount of a served
#   database is refused, naming the first one's pid;
# - a second daemon on a new database leaves the first one's token files
#   and the CLI's access to the first server intact, and the CLI finds
#   each server's token by the URL it talks to;
# - a 0-byte, a non-SQLite and another program's SQLite file are refused
#   and left byte for byte as they were; --init makes a new database only
#   where there is none (or 0 bytes); a missing --db is an error, the
#   default path is made on first use;
# - a damaged database is refused at start with the way to repair it;
#   `hertzchaind check` runs the full integrity_check;
# - every file the daemon creates is 0600, every folder 0700, whatever
#   the umask it was started with.
import os
import sqlite3
import stat
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_util import Daemon, check, run_tests  # noqa: E402

CLIENT = None


def serve_once(exe, tmp, args, timeout=30):
    """Run `hertzchaind serve` expecting it to refuse: (rc, stderr)."""
    d = Daemon(exe, tmp)
    out = subprocess.run([exe, "serve", "--listen", "127.0.0.1:0"] + args,
                         capture_output=True, text=True, env=d.env(),
                         timeout=timeout)
    check("listening" not in out.stdout,
          "it started: %s %s" % (out.stdout, out.stderr))
    return out.returncode, out.stderr


def test_lock_follows_the_file_not_the_path(exe, tmp):
    d = Daemon(exe, tmp).start()
    sym = os.path.join(tmp, "sym.db")
    os.symlink(d.db, sym)
    hard = os.path.join(tmp, "hard.db")
    os.link(d.db, hard)
    for path, what in ((sym, "symlink"), (hard, "hard link")):
        rc, err = serve_once(exe, tmp, ["--db", path])
        check(rc == 3, "%s: exit %d, want 3: %s" % (what, rc, err))
        check("in use by another hertzchaind" in err and
              ("pid %d" % d.proc.pid) in err,
              "%s: the message names the holder: %r" % (what, err))
    # A bind mount of the database's folder, in a mount namespace of the
    # second daemon's own (root only; CI runs as root).
    if os.geteuid() == 0:
        mnt = os.path.join(tmp, "mnt")
        os.mkdir(mnt)
        script = ('mount --bind "$1" "$2" && exec "$3" serve --listen '
                  '127.0.0.1:0 --db "$2/test.db"')
        out = subprocess.run(["unshare", "-m", "sh", "-c", script, "sh", tmp,
                              mnt, exe], capture_output=True, text=True,
                             env=d.env(), timeout=30)
        check(out.returncode == 3 and "in use by another hertzchaind" in
              out.stderr, "bind mount: exit %d: %s %s"
              % (out.returncode, out.stdout, out.stderr))
        print("# bind mount refused: %s" % out.stderr.strip()[:160])
    else:
        print("# not root: the bind-mount case is not run here (CI runs it)")
    check(d.api("GET", "/v1/health", token="")["status"] == "ok",
          "the first daemon is unaffected")
    check(d.stop() == 0, "daemon exit")


def client(env, *args):
    return subprocess.run([CLIENT] + list(args), capture_output=True,
                          text=True, env=env, timeout=60)


def test_second_server_keeps_first_token(exe, tmp):
    a = Daemon(exe, tmp).start()
    cfg = os.path.join(tmp, "config", "hertzchain")
    legacy = os.path.join(cfg, "token")
    with open(legacy) as f:
        check(f.read().strip() == a.admin_token, "first server's token file")
    # A second server, on a new database, same account.
    b_dir = os.path.join(tmp, "b")
    os.mkdir(b_dir)
    b = Daemon(exe, tmp)
    b.db = os.path.join(b_dir, "b.db")
    b.start()
    check(b.admin_token != a.admin_token, "a new database, a new admin")
    with open(legacy) as f:
        check(f.read().strip() == a.admin_token,
              "the second server overwrote the first one's token file")
    for srv in (a, b):
        path = os.path.join(cfg, "tokens", "127.0.0.1_%d" % srv.port)
        with open(path) as f:
            check(f.read().strip() == srv.admin_token, path)
        check(stat.S_IMODE(os.stat(path).st_mode) == 0o600, path)
    env = a.env()
    env.pop("HERTZCHAIN_TOKEN", None)
    for srv in (a, b):
        out = client(env, "--server", "http://127.0.0.1:%d" % srv.port,
                     "user", "list")
        check(out.returncode == 0 and "admin" in out.stdout,
              "the CLI reaches server %d with its own token: rc %d %s"
              % (srv.port, out.returncode, out.stderr))
    # localhost finds the loopback address's file.
    out = client(env, "--server", "http://localhost:%d" % b.port, "user",
                 "list")
    check(out.returncode == 0, "localhost: %s" % out.stderr)
    # A restart of the first one (no new admin) leaves everything as is.
    a.stop()
    a.start()
    check(a.api("GET", "/v1/me")["name"] == "admin", "same admin")
    with open(legacy) as f:
        check(f.read().strip() == a.admin_token, "token file kept")
    b.stop()
    a.stop()


def test_refuses_what_is_not_its_database(exe, tmp):
    cases = []
    empty = os.path.join(tmp, "empty.db")
    open(empty, "wb").close()
    cases.append((empty, "empty (0 bytes)"))
    text = os.path.join(tmp, "notes.db")
    with open(text, "w") as f:
        f.write("my notes, not a database\n" * 40)
    cases.append((text, "not an SQLite database"))
    foreign = os.path.join(tmp, "other.db")
    con = sqlite3.connect(foreign)
    con.execute("CREATE TABLE photos(id INTEGER PRIMARY KEY, name TEXT)")
    con.commit()
    con.close()
    cases.append((foreign, "another program"))
    for path, words in cases:
        before = open(path, "rb").read()
        rc, err = serve_once(exe, tmp, ["--db", path])
        check(rc == 3 and words in err, "%s: exit %d: %r" % (path, rc, err))
        check(open(path, "rb").read() == before, "%s was changed" % path)
        check(not os.path.exists(path + "-wal"), "%s got a -wal" % path)
    print("# refused: %s" % serve_once(exe, tmp, ["--db", empty])[1].strip())
    for path in (text, foreign):
        rc, err = serve_once(exe, tmp, ["--db", path, "--init"])
        check(rc == 3, "--init over %s: exit %d %s" % (path, rc, err))
    missing = os.path.join(tmp, "typo.db")
    rc, err = serve_once(exe, tmp, ["--db", missing])
    check(rc == 2 and "--init" in err and not os.path.exists(missing),
          "a missing --db: exit %d %r" % (rc, err))
    # --init makes a database of the 0-byte file; then it is one.
    d = Daemon(exe, tmp, extra=["--init"])
    d.db = empty
    d.start()
    check(d.admin_token, "--init created an admin")
    d.stop()
    rc, err = serve_once(exe, tmp, ["--db", empty, "--init"])
    check(rc == 2 and "already a database" in err, "--init twice: %r" % err)


def test_default_path_first_start_and_modes(exe, tmp):
    # The README's first command: no --db, nothing there yet, a careless
    # umask; the daemon makes the default database and nothing is readable
    # by others.
    d = Daemon(exe, tmp)
    env = d.env()
    proc = subprocess.Popen([exe, "serve", "--listen", "127.0.0.1:0",
                             "--workers", "1"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env,
                            preexec_fn=lambda: os.umask(0o022))
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if line.startswith("listening on"):
            break
    # stdout is a pipe: the token is written and named, never printed.
    check(any(x.startswith("created user \"admin\"") for x in lines),
          "first start makes an admin: %s" % lines)
    check(not any(x.startswith("admin token: ") for x in lines),
          "the token is not printed when stdout is not a terminal: %s"
          % lines)
    port = int(lines[-1].rsplit(":", 1)[1])
    d.port = port
    written = [x[len("token written to "):].rsplit(" (", 1)[0]
               for x in lines if x.startswith("token written to ")]
    check(written, "the token file is named: %s" % lines)
    with open(written[0]) as f:
        d.admin_token = f.read().strip()
    d.api("POST", "/v1/jobs", {"chain": {"n": 4}, "t_end_us": 100.0},
          expect=201)
    data = os.path.join(tmp, "data", "hertzchain")
    db = os.path.join(data, "hertzchain.db")
    files = [db, db + "-wal", db + "-shm"]
    cfg = os.path.join(tmp, "config", "hertzchain")
    files += [os.path.join(cfg, "token"),
              os.path.join(cfg, "tokens", "127.0.0.1_%d" % port)]
    for f in files:
        m = stat.S_IMODE(os.stat(f).st_mode)
        check(m == 0o600, "%s is %o, want 600" % (f, m))
    for folder in (data, os.path.join(tmp, "data"), cfg,
                   os.path.join(cfg, "tokens")):
        m = stat.S_IMODE(os.stat(folder).st_mode)
        check(m == 0o700, "%s is %o, want 700" % (folder, m))
    proc.terminate()
    check(proc.wait(30) == 0, "exit 0")
    # An old database left 0644 is tightened at the next start.
    os.chmod(db, 0o644)
    d2 = Daemon(exe, tmp)
    d2.db = db
    d2.start()
    check(stat.S_IMODE(os.stat(db).st_mode) == 0o600, "tightened to 0600")
    d2.stop()


def test_damaged_database_refused(exe, tmp):
    d = Daemon(exe, tmp).start()
    for i in range(30):
        d.api("POST", "/v1/jobs", {"name": "j%d" % i, "chain": {"n": 4},
                                   "t_end_us": 100.0, "cache": False},
              expect=201)
    d.wait_state(30, ("succeeded",), timeout=120)
    check(d.stop() == 0, "daemon exit")
    out = subprocess.run([exe, "check", "--db", d.db], capture_output=True,
                         text=True, timeout=60)
    check(out.returncode == 0 and "integrity_check ok" in out.stdout,
          "check on a sound database: %d %s %s"
          % (out.returncode, out.stdout, out.stderr))
    # Damage the cell pointers of the last pages (the header and
    # sqlite_master stay readable: it still looks like a database, only
    # the check can tell).
    con = sqlite3.connect(d.db)
    page = con.execute("PRAGMA page_size").fetchone()[0]
    npages = con.execute("PRAGMA page_count").fetchone()[0]
    con.close()
    check(npages > 3 and not os.path.exists(d.db + "-wal"),
          "a checkpointed database of %d pages" % npages)
    with open(d.db, "r+b") as f:
        for p in range(npages - 2, npages + 1):
            f.seek((p - 1) * page + 8)
            f.write(b"\xa5" * 64)
    rc, err = serve_once(exe, tmp, ["--db", d.db])
    check(rc == 3 and "damaged" in err and ".recover" in err,
          "a damaged database: exit %d %r" % (rc, err))
    print("# refused at start: %s" % err.strip()[:300])
    out = subprocess.run([exe, "check", "--db", d.db], capture_output=True,
                         text=True, timeout=60)
    check(out.returncode == 3 and "integrity_check" in out.stderr,
          "check on the damaged database: %d %s" % (out.returncode,
                                                   out.stderr))


if __name__ == "__main__":
    CLIENT = sys.argv[2]
    run_tests([test_lock_follows_the_file_not_the_path,
               test_second_server_keeps_first_token,
               test_refuses_what_is_not_its_database,
               test_default_path_first_start_and_modes,
               test_damaged_database_refused], sys.argv[1])
