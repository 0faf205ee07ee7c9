"""`meson install` into a prefix, then every check against the installed
tree (issue 16, "Done when": the unit verifies, the installed daemon serves
its installed web UI, `man hertzchain` works; a program builds against the
installed libhertzchain).

The build is a fresh `meson setup --prefix TMP/prefix -Dtests=false` of
the source tree, so the binaries carry the prefix's paths as an installed
copy does.  Each check prints what it measured.  Exit 0 when all pass, 77
(skipped) only when systemd-analyze is missing and everything else passed
(.ci/run installs systemd, so it runs there), 1 on any failure.

usage: test_install.py SOURCE_ROOT
Other checks (python's `import hertzchain`) append to CHECKS below.
"""
import glob
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

SRC = os.path.abspath(sys.argv[1])
TMP = tempfile.mkdtemp(prefix="hc-install-")
PREFIX = os.path.join(TMP, "prefix")
BUILD = os.path.join(TMP, "build")
skipped = []


class Failure(Exception):
    pass


def check(cond, what):
    if not cond:
        raise Failure(what)


def run(cmd, env=None, timeout=1200, **kw):
    out = subprocess.run(cmd, capture_output=True, text=True, env=env,
                         timeout=timeout, **kw)
    return out


def must(cmd, env=None, timeout=1200, **kw):
    out = run(cmd, env=env, timeout=timeout, **kw)
    check(out.returncode == 0, "%s: rc %d\n%s\n%s" % (
        " ".join(cmd), out.returncode, out.stdout[-3000:],
        out.stderr[-3000:]))
    return out


def env_clean():
    """An environment for the installed programs: HOME and XDG folders in
    TMP, no build tree in sight."""
    env = dict(os.environ)
    env.update(HOME=TMP, XDG_CONFIG_HOME=os.path.join(TMP, "config"),
               XDG_DATA_HOME=os.path.join(TMP, "data"),
               MANPATH=os.path.join(PREFIX, "share", "man"),
               PATH=os.path.join(PREFIX, "bin") + ":" + os.environ["PATH"])
    env.pop("STATE_DIRECTORY", None)
    return env


def installed(*parts):
    return os.path.join(PREFIX, *parts)


def lib_dir():
    """The installed libdir (lib or lib/<multiarch>, as meson chose)."""
    hits = glob.glob(installed("lib*", "**", "libhertzchain.so"),
                     recursive=True)
    check(hits, "libhertzchain.so is installed under %s" % PREFIX)
    return os.path.dirname(hits[0])


def test_install_tree():
    t0 = time.time()
    must(["nice", "-n", "10", "meson", "setup", "--prefix", PREFIX,
          "-Dtests=false", "-Dweb_tests=disabled", BUILD, SRC])
    must(["nice", "-n", "10", "meson", "compile", "-C", BUILD])
    must(["meson", "install", "-C", BUILD, "--quiet"])
    print("# built and installed into %s in %.0f s" % (PREFIX,
                                                     time.time() - t0))
    want = [("bin", "hertzchaind"), ("bin", "hertzchain"),
            ("share", "hertzchain", "web", "index.html"),
            ("share", "man", "man8", "hertzchaind.8"),
            ("share", "man", "man1", "hertzchain.1"),
            ("lib", "systemd", "system", "hertzchaind.service"),
            ("etc", "hertzchain", "serve.conf"),
            ("include", "hertzchain", "sim.h")]
    for w in want:
        check(os.path.exists(installed(*w)), "installed: %s" % "/".join(w))


def test_unit_verifies():
    unit = installed("lib", "systemd", "system", "hertzchaind.service")
    text = open(unit).read()
    exec_start = re.search(r"^ExecStart=(\S+)", text, re.M).group(1)
    check(exec_start == installed("bin", "hertzchaind"),
          "ExecStart is the installed daemon: %s" % exec_start)
    for opt in ("DynamicUser=yes", "StateDirectory=hertzchain",
                "ProtectSystem=strict", "NoNewPrivileges=yes",
                "PrivateTmp=yes"):
        check(opt in text, "the unit has %s" % opt)
    if not shutil.which("systemd-analyze"):
        skipped.append("systemd-analyze verify (systemd-analyze missing)")
        return
    out = run(["systemd-analyze", "verify", unit], env=env_clean(),
              timeout=120)
    check(out.returncode == 0 and not out.stderr.strip(),
          "systemd-analyze verify: rc %d: %s%s" % (out.returncode,
                                                   out.stdout, out.stderr))
    print("# systemd-analyze verify %s: clean" % unit)
    sec = run(["systemd-analyze", "security", "--offline=yes", unit],
              env=env_clean(), timeout=120)
    m = re.search(r"Overall exposure level for \S+: ([\d.]+) (\w+)",
                  sec.stdout)
    if m:
        print("# systemd-analyze security: exposure %s (%s; 0 is the most "
              "restricted, 10 none)" % (m.group(1), m.group(2)))


def test_installed_daemon_serves_installed_web():
    check(os.path.isdir(os.path.join(SRC, "web")),
          "the source tree's web/ exists (so the choice is real)")
    db = os.path.join(TMP, "inst.db")
    conf = installed("etc", "hertzchain", "serve.conf")
    p = subprocess.Popen([installed("bin", "hertzchaind"), "serve",
                          "--config", conf, "--listen", "127.0.0.1:0",
                          "--db", db, "--init", "--workers", "1"],
                         env=env_clean(), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, cwd=TMP)
    try:
        lines = []
        for line in p.stdout:
            lines.append(line)
            if line.startswith("listening on "):
                break
        check(lines and lines[-1].startswith("listening on http://"),
              "the installed daemon with the installed serve.conf: %s %s"
              % (lines, p.stderr.read() if p.poll() is not None else ""))
        web = installed("share", "hertzchain", "web")
        check(any(("web %s\n" % web) in x for x in lines),
              "banner names the installed web dir: %s" % lines)
        check(not any(x.startswith("admin token: ") for x in lines),
              "the token is not printed to a pipe: %s" % lines)
        url = lines[-1].split(" ", 2)[2].strip()
        for page in ("index.html",):
            with urllib.request.urlopen(url + "/", timeout=30) as r:
                body = r.read()
            with open(os.path.join(web, page), "rb") as f:
                check(body == f.read(), "GET / is the installed %s" % page)
        print("# the installed daemon serves %s (%d bytes of index.html)"
              % (web, len(body)))
    finally:
        p.terminate()
        p.wait(60)
        p.stdout.close()
        p.stderr.close()


def man_text(args):
    env = env_clean()
    env["MANWIDTH"] = "200"       # no hyphenation to undo
    out = must(["man", "-P", "cat"] + args, env=env, timeout=120)
    return re.sub(r".\x08", "", out.stdout)


def help_flags(args):
    out = must([installed("bin", args[0])] + args[1:], env=env_clean())
    return sorted(set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*",
                                 out.stdout)))


def test_man_pages():
    if not shutil.which("man"):
        raise Failure("man is not installed (man-db)")
    page = man_text(["hertzchain"])
    check("hertzchain" in page and "COMMANDS" in page, "man hertzchain")
    page8 = man_text(["8", "hertzchaind"])
    for path in (installed("share", "man", "man1", "hertzchain.1"),
                 installed("share", "man", "man8", "hertzchaind.8")):
        text = man_text(["-l", path])
        check(len(text) > 1000, "man -l %s renders" % path)
    # Generated from the help text: every flag of --help is in the page.
    missing = [f for f in help_flags(["hertzchaind", "serve", "--help"])
               if f not in page8]
    check(not missing, "hertzchaind(8) lacks serve's %s" % missing)
    for cmd in ("submit", "list", "series", "sweep"):
        missing = [f for f in help_flags(["hertzchain", "help", cmd])
                   if f not in page]
        check(not missing, "hertzchain(1) lacks %s's %s" % (cmd, missing))
    print("# man hertzchain: %d lines; man 8 hertzchaind: %d lines; every "
          "--help flag present" % (page.count("\n"), page8.count("\n")))


def test_library_with_pkg_config():
    libdir = lib_dir()
    env = env_clean()
    env["PKG_CONFIG_PATH"] = os.path.join(libdir, "pkgconfig")
    flags = must(["pkg-config", "--cflags", "--libs", "hertzchain"],
                 env=env).stdout.split()
    check(("-I" + installed("include")) in flags,
          "pkg-config --cflags points at the installed headers: %s" % flags)
    check(("-L" + libdir) in flags and "-lhertzchain" in flags,
          "pkg-config --libs: %s" % flags)
    exe = os.path.join(TMP, "example")
    cc = os.environ.get("CC", "cc")
    must([cc, "-std=c11", "-Wall", "-Wextra", "-Werror",
          os.path.join(SRC, "tests", "install", "example.c"), "-o", exe]
         + flags + ["-lm"], env=env)
    env["LD_LIBRARY_PATH"] = libdir
    ldd = must(["ldd", exe], env=env).stdout
    check(os.path.join(libdir, "libhertzchain.so.0") in ldd,
          "the example links the installed library: %s" % ldd)
    out = must([exe], env=env)
    check("velocities exchanged: ok" in out.stdout, out.stdout)
    print("# example against the installed libhertzchain:\n# " +
          out.stdout.strip().replace("\n", "\n# "))


def test_installed_completion():
    path = installed("share", "bash-completion", "completions", "hertzchain")
    check(os.path.exists(path), "installed: %s" % path)
    prog = ("source '%s'\nCOMP_WORDS=(hertzchain ser)\nCOMP_CWORD=1\n"
            "_hertzchain\nprintf '%%s\\n' \"${COMPREPLY[@]}\"\n" % path)
    out = must(["bash", "--norc", "--noprofile", "-c", prog], env=env_clean())
    check(out.stdout.split() == ["series"], "ser -> %s" % out.stdout)
    print("# the installed completion completes 'ser' to %s"
          % out.stdout.split())


CHECKS = [test_install_tree, test_unit_verifies,
          test_installed_daemon_serves_installed_web, test_man_pages,
          test_library_with_pkg_config, test_installed_completion]


def main():
    failed = 0
    for i, t in enumerate(CHECKS):
        t0 = time.time()
        try:
            t()
            print("ok %d - %s (%.1fs)" % (i + 1, t.__name__, time.time() - t0))
        except Exception as e:  # noqa: BLE001 - report every failure
            failed += 1
            print("not ok %d - %s: %s: %s" % (i + 1, t.__name__,
                                              type(e).__name__, e))
            if t is test_install_tree:
                break
        sys.stdout.flush()
    print("1..%d" % len(CHECKS))
    for s in skipped:
        print("# SKIP %s" % s)
    if failed:
        print("# files kept in %s" % TMP)
        sys.exit(1)
    shutil.rmtree(TMP, ignore_errors=True)
    sys.exit(77 if skipped else 0)


if __name__ == "__main__":
    main()
