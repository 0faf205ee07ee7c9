"""`hertzchaind serve`'s one option table: --help, --config FILE and the
flags come from the same rows (server/serve_options.c).

Checked against the stated requirement (issue 16, item 2):
- every flag --help lists (but --config and --help) is a key of the config
  file: a bad value under that key is refused naming the file, the line
  and the key, with the same reason the flag gives;
- the file's values are used, and a flag overrides the file's key;
- an unknown key, a line without '=', a key given twice are refused naming
  file and line, and nothing is created at --db;
- --listen takes a host name (localhost) and [::1]:PORT (when the machine
  has IPv6 loopback), resolved with getaddrinfo; a name that does not
  resolve is refused naming --listen.

usage: e2e_config.py PATH/TO/hertzchaind
"""
import os
import re
import socket
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_util import Daemon, Failure, check, run_tests  # noqa: E402


def serve(exe, tmp, args, timeout=30):
    """Run serve expecting it to refuse: (rc, stderr)."""
    env = dict(os.environ, XDG_CONFIG_HOME=os.path.join(tmp, "config"),
               XDG_DATA_HOME=os.path.join(tmp, "data"), HOME=tmp)
    try:
        out = subprocess.run([exe, "serve"] + args, capture_output=True,
                             text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        raise Failure("serve %s started instead of refusing" % args)
    return out.returncode, out.stderr


def help_flags(exe):
    """The flags --help lists: [(name, takes_argument)]."""
    out = subprocess.run([exe, "serve", "--help"], capture_output=True,
                         text=True, timeout=30)
    check(out.returncode == 0, "serve --help: rc %d" % out.returncode)
    flags = []
    for line in out.stdout.splitlines():
        m = re.match(r"^  --([a-z-]+)( \S+)?(\s|$)", line)
        if m:
            flags.append((m.group(1), m.group(2) is not None))
    check(len(flags) >= 19, "serve --help lists %d flags: %s"
          % (len(flags), out.stdout))
    return flags


# The options whose value is any text (checked where it is used).
TEXT = ("listen", "db", "web", "tls-cert", "tls-key", "slurm-spool",
        "slurm-partition", "slurm-sbatch-arg")


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


def test_every_flag_is_a_key(exe, tmp):
    db = os.path.join(tmp, "never.db")
    keys = 0
    for name, has_arg in help_flags(exe):
        if name in ("config", "help"):
            continue
        # A value no parser takes: text options refuse an empty value,
        # numbers "x", switches "maybe".
        bad = "maybe" if not has_arg else "x"
        numeric = has_arg and name not in TEXT
        conf = os.path.join(tmp, "bad.conf")
        if not has_arg or numeric:
            write(conf, "# a comment\n\n  %s =  %s \n" % (name, bad))
            rc, err = serve(exe, tmp, ["--config", conf, "--db", db,
                                       "--init", "--listen", "127.0.0.1:0"])
            check(rc == 2 and ("%s:3: %s: " % (conf, name)) in err,
                  "key %s = %s: rc %d, %r" % (name, bad, rc, err))
            # The flag gives the same reason for the same value.
            if has_arg:
                rc2, err2 = serve(exe, tmp, ["--" + name, bad, "--db", db])
                reason = err.split("%s:3: %s: " % (conf, name), 1)[1]
                check(rc2 == 2 and err2.endswith(reason),
                      "--%s %s: %r vs the file's %r" % (name, bad, err2, err))
        else:
            # Text keys take any text: an empty one is refused.
            write(conf, "%s =\n" % name)
            rc, err = serve(exe, tmp, ["--config", conf, "--db", db])
            check(rc == 2 and ("%s:1: %s: needs a value" % (conf, name))
                  in err, "empty key %s: rc %d, %r" % (name, rc, err))
        keys += 1
        check(not os.path.exists(db), "a refused start created %s" % db)
    print("# %d keys refuse a bad value naming file, line and key" % keys)


def test_counts_are_whole(exe, tmp):
    """Every option that counts something (metavar N or K: workers, queued
    jobs, connections, jobs in flight) refuses a fraction rather than cut
    it short, and names the option."""
    out = subprocess.run([exe, "serve", "--help"], capture_output=True,
                         text=True, timeout=30)
    counts = re.findall(r"^  --([a-z-]+) [NK](?:\s|$)", out.stdout, re.M)
    check(len(counts) >= 5, "count options in --help: %s" % counts)
    db = os.path.join(tmp, "never.db")
    for name in counts:
        rc, err = serve(exe, tmp, ["--" + name, "2.5", "--db", db, "--init",
                                   "--listen", "127.0.0.1:0"])
        check(rc == 2 and ("--%s" % name) in err
              and "'2.5' is not a whole number" in err,
              "--%s 2.5: rc %d, %r" % (name, rc, err))
        check(not os.path.exists(db), "a refused start created %s" % db)
    print("# %d count options refuse 2.5: %s" % (len(counts), counts))


def banner(exe, env, args):
    """The start-up banner line ("hertzchaind VERSION: database ...") of
    serve with args; stops the daemon."""
    p = subprocess.Popen([exe, "serve"] + args, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    try:
        for line in p.stdout:
            if line.startswith("hertzchaind "):
                return line
        raise Failure("no banner: %s" % p.stderr.read())
    finally:
        p.terminate()
        p.wait(30)
        p.stdout.close()
        p.stderr.close()


def test_file_values_and_flag_override(exe, tmp):
    web = os.path.join(tmp, "site")
    os.mkdir(web)
    conf = write(os.path.join(tmp, "serve.conf"),
                 "# hertzchaind serve --config\n"
                 "workers = 3\n"
                 "web = %s\n"
                 "listen = 127.0.0.1:0\n" % web)
    db = os.path.join(tmp, "f.db")
    env = dict(os.environ, XDG_CONFIG_HOME=os.path.join(tmp, "config"),
               XDG_DATA_HOME=os.path.join(tmp, "data"), HOME=tmp)
    line = banner(exe, env, ["--config", conf, "--db", db, "--init"])
    check(", 3 workers, web %s" % web in line, "the file's workers = 3 and "
          "web: %s" % line)
    line = banner(exe, env, ["--workers", "1", "--config", conf, "--db", db])
    check(", 1 worker, web %s" % web in line, "--workers 1 overrides the "
          "file's 3 (and the file's web stays): %s" % line)


def test_file_errors(exe, tmp):
    db = os.path.join(tmp, "x.db")
    cases = [("listen = 127.0.0.1:0\nbogus-key = 1\n", ":2: unknown key "
              "'bogus-key'"),
             ("workers = 2\nworkers 3\n", ":2: expected key = value"),
             ("workers = 2\n\nworkers = 3\n", ":3: key 'workers' was already "
              "set on line 1"),
             ("config = other.conf\n", ":1: unknown key 'config'")]
    for text, want in cases:
        conf = write(os.path.join(tmp, "e.conf"), text)
        rc, err = serve(exe, tmp, ["--config", conf, "--db", db, "--init"])
        check(rc == 2 and (conf + want) in err, "%r: rc %d, %r"
              % (text, rc, err))
        check(not os.path.exists(db), "refused file created the database")
    rc, err = serve(exe, tmp, ["--config", os.path.join(tmp, "none.conf")])
    check(rc == 2 and "--config %s: No such file" % os.path.join(
        tmp, "none.conf") in err, "missing file: %d %r" % (rc, err))


def listen_line(proc):
    for line in proc.stdout:
        if line.startswith("listening on "):
            return line.split(" ", 2)[2].strip()
    raise Failure("no listening line: %s" % proc.stderr.read())


def test_listen_host_names(exe, tmp):
    db = os.path.join(tmp, "l.db")
    env = dict(os.environ, XDG_CONFIG_HOME=os.path.join(tmp, "config"),
               XDG_DATA_HOME=os.path.join(tmp, "data"), HOME=tmp)
    addrs = ["localhost:0"]
    try:
        s = socket.socket(socket.AF_INET6)
        s.bind(("::1", 0))
        s.close()
        addrs.append("[::1]:0")
    except OSError:
        print("# no IPv6 loopback here: [::1] not tried")
    for i, addr in enumerate(addrs):
        args = [exe, "serve", "--listen", addr, "--db", db, "--workers", "1"]
        if i == 0:
            args.append("--init")
        p = subprocess.Popen(args, env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        try:
            url = listen_line(p)
            m = re.match(r"^http://(.+):(\d+)$", url)
            check(m is not None, "%s: URL %s" % (addr, url))
            host, port = m.group(1), int(m.group(2))
            check(host == addr.rsplit(":", 1)[0], "%s: URL %s names another "
                  "host" % (addr, url))
            # Every address of the name is tried, as a client would.
            c = socket.create_connection((host.strip("[]"), port), 10)
            c.sendall(b"GET /v1/health HTTP/1.0\r\n\r\n")
            reply = c.recv(4096).decode("latin-1")
            c.close()
            check(reply.startswith("HTTP/1.") and " 200 " in reply.split(
                "\r\n")[0], "%s: health: %r" % (addr, reply[:200]))
            print("# --listen %s serves at %s" % (addr, url))
        finally:
            p.terminate()
            p.wait(30)
            p.stdout.close()
            p.stderr.close()
    rc, err = serve(exe, tmp, ["--listen", "no-such-host.invalid:0", "--db",
                               db])
    check(rc == 2 and "--listen no-such-host.invalid:0" in err,
          "unresolvable: rc %d %r" % (rc, err))


if __name__ == "__main__":
    run_tests([test_every_flag_is_a_key, test_file_values_and_flag_override,
               test_file_errors, test_listen_host_names,
               test_counts_are_whole], sys.argv[1])
