"""`hertzchain completion bash` driven as bash drives it (issue 16, item 7).

The script is sourced into a real bash and its function called with
COMP_WORDS/COMP_CWORD set as readline sets them.  Checked against the
stated requirement:
- the first word completes to every command `hertzchain help` lists;
- a command's options complete to exactly the --options its help text
  (`hertzchain help CMD`) shows;
- an ID argument completes to the ids of the user's jobs, asked from a
  real daemon with the --server and --token given on the line; another
  user's jobs are not offered; an unreachable server completes nothing
  and prints nothing.

usage: test_completion.py HERTZCHAIN HERTZCHAIND
"""
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
from e2e_util import Daemon, check, run_tests, spec  # noqa: E402

CLIENT = os.path.abspath(sys.argv[1])


def complete(words, env=None):
    """COMPREPLY for the command line words (the last one is being
    completed), as a sorted list."""
    script = subprocess.run([CLIENT, "completion", "bash"],
                            capture_output=True, text=True, timeout=30)
    check(script.returncode == 0, "completion bash: %s" % script.stderr)
    e = dict(env or os.environ)
    e["PATH"] = os.path.dirname(CLIENT) + ":" + e["PATH"]
    quoted = " ".join("'%s'" % w.replace("'", "'\\''") for w in words)
    prog = ("%s\nCOMP_WORDS=(%s)\nCOMP_CWORD=%d\n_hertzchain\n"
            "printf '%%s\\n' \"${COMPREPLY[@]}\"\n"
            % (script.stdout, quoted, len(words) - 1))
    out = subprocess.run(["bash", "--norc", "--noprofile", "-c", prog],
                         capture_output=True, text=True, timeout=60, env=e)
    check(out.returncode == 0, "bash: %s" % out.stderr)
    return sorted(x for x in out.stdout.split("\n") if x), out.stderr


def help_of(*args):
    out = subprocess.run([CLIENT, "help"] + list(args), capture_output=True,
                         text=True, timeout=30)
    check(out.returncode == 0, "help %s" % (args,))
    return out.stdout


def test_commands_and_options(exe, tmp):
    general = help_of()
    listed = re.findall(r"^  ([a-z][a-z-]+)\s", general, re.M)
    got, _ = complete(["hertzchain", ""])
    check(set(listed) <= set(got), "commands: help lists %s, completion "
          "offers %s" % (listed, got))
    got, _ = complete(["hertzchain", "su"])
    check(got == ["submit"], "su -> %s" % got)
    global_opts = set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*",
                                 general.split("Global options", 1)[1]))
    for cmd in ("list", "series", "submit", "cancel"):
        own = set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*",
                             help_of(cmd).split("Global options", 1)[0]))
        got, _ = complete(["hertzchain", cmd, "--"])
        check(set(got) == own | global_opts,
              "%s --: completion %s, help %s" % (cmd, sorted(got),
                                                 sorted(own | global_opts)))
    print("# %d commands; options of list, series, submit, cancel as their "
          "help lists them" % len(listed))


def test_subcommands(exe, tmp):
    """The word after a command with subcommands completes to the ones its
    help's usage lines name ("hertzchain sweep show ID" -> show), and only
    there: after a subcommand, files again."""
    for cmd in ("sweep", "user"):
        usage = help_of(cmd)
        named = sorted(set(re.findall(r"hertzchain %s ([a-z]+)(?=[ \n])"
                                      % cmd, usage)))
        check(len(named) >= 3, "%s help names %s" % (cmd, named))
        got, _ = complete(["hertzchain", cmd, ""], env=dict(os.environ))
        check(set(named) <= set(got), "%s <TAB>: help names %s, completion "
              "offers %s" % (cmd, named, got))
        got, _ = complete(["hertzchain", cmd, named[0][:2]])
        check(named[0] in got and all(g.startswith(named[0][:2])
                                      for g in got),
              "%s %s<TAB>: %s" % (cmd, named[0][:2], got))
    os.mkdir(os.path.join(tmp, "specdir"))
    got, _ = complete(["hertzchain", "sweep", "show",
                       os.path.join(tmp, "spe")])
    check(got == [os.path.join(tmp, "specdir")],
          "sweep show <TAB> after the subcommand: %s" % got)
    print("# sweep and user complete their subcommands")


def test_job_ids_from_the_server(exe, tmp):
    d = Daemon(exe, tmp, workers=1).start()
    url = "http://127.0.0.1:%d" % d.port
    ids = []
    for i in range(3):
        ids.append(d.api("POST", "/v1/jobs", spec(name="c%d" % i),
                         expect=201)["id"])
    bob = d.api("POST", "/v1/users", {"name": "bob"}, expect=201)["token"]
    bobs = d.api("POST", "/v1/jobs", spec(name="bob's"), token=bob,
                 expect=201)["id"]
    env = dict(d.env())
    got, _ = complete(["hertzchain", "--server", url, "--token", bob,
                       "show", ""], env)
    check(got == [str(bobs)], "bob's ids: %s" % got)
    got, _ = complete(["hertzchain", "--server", url, "--token",
                       d.admin_token, "cancel", str(ids[0])[:1]], env)
    want = sorted(str(i) for i in ids + [bobs]
                  if str(i).startswith(str(ids[0])[:1]))
    check(got == want, "the admin's ids with prefix: %s vs %s" % (got, want))
    d.stop()
    got, err = complete(["hertzchain", "--server", url, "--token", bob,
                         "show", ""], env)
    check(got == [] and err == "", "a stopped server completes nothing, "
          "silently: %s %r" % (got, err))
    print("# ids completed from the server: %s (bob: %d)" % (ids, bobs))


if __name__ == "__main__":
    run_tests([test_commands_and_options, test_subcommands,
               test_job_ids_from_the_server],
              sys.argv[2])
