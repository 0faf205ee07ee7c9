# hertzchain — the Slurm cluster the Slurm executor's tests run against.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
# A cluster is reachable when SLURM_CONF names one that answers (.ci/run
# starts one around the suite: tests/slurm/cluster.sh), or, failing that,
# when this machine can start its own one-node cluster (root, slurm-wlm and
# munge installed): then the test starts it in a temporary directory and
# stops it at the end.  Otherwise the test is skipped (exit 77, the reason
# on stdout) — unless HC_REQUIRE_SLURM=1 (set by .ci/run), where no cluster
# is a failure.
import atexit
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
CLUSTER_SH = os.path.join(HERE, "cluster.sh")


def _answers():
    try:
        r = subprocess.run(["sinfo", "-h", "-o", "%t"], capture_output=True,
                           text=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired) as e:
        return False, str(e)
    return r.returncode == 0 and r.stdout.strip() != "", (r.stderr.strip()
                                                          or r.stdout.strip())


def _skip(why):
    if os.environ.get("HC_REQUIRE_SLURM") == "1":
        print("FAIL: HC_REQUIRE_SLURM=1 but no Slurm cluster: %s" % why)
        sys.exit(1)
    print("SKIP: no Slurm cluster reachable: %s (tests/slurm/cluster.sh "
          "starts one as root; set SLURM_CONF to use another)" % why)
    sys.exit(77)


def ensure_cluster():
    """Make sure SLURM_CONF names a cluster that answers; returns its
    directory when this process started it (stopped at exit), else None."""
    if os.environ.get("SLURM_CONF"):
        ok, why = _answers()
        if ok:
            return None
        _skip("SLURM_CONF=%s does not answer: %s"
              % (os.environ["SLURM_CONF"], why))
    chk = subprocess.run(["sh", CLUSTER_SH, "check"], capture_output=True,
                         text=True)
    if chk.returncode != 0:
        _skip(chk.stderr.strip() or "cluster.sh check failed")
    d = tempfile.mkdtemp(prefix="hc-slurm-cluster-")
    r = subprocess.run(["sh", CLUSTER_SH, "start", d], capture_output=True,
                       text=True, timeout=120)
    if r.returncode != 0:
        subprocess.run(["sh", CLUSTER_SH, "stop", d])
        _skip("cannot start a one-node cluster: %s" % r.stderr.strip())
    os.environ["SLURM_CONF"] = os.path.join(d, "slurm.conf")
    atexit.register(lambda: subprocess.run(["sh", CLUSTER_SH, "stop", d]))
    return d


def squeue(name_prefix):
    """Every job of ours whose name starts with name_prefix, as
    {job_id: (state, name)}, array tasks one each (--array)."""
    r = subprocess.run(["squeue", "-h", "-r", "-t", "all", "-u",
                        str(os.geteuid()), "-o", "%i|%T|%j"],
                       capture_output=True, text=True, timeout=60)
    if r.returncode != 0:
        raise RuntimeError("squeue: " + r.stderr)
    out = {}
    for line in r.stdout.splitlines():
        jid, state, name = line.split("|", 2)
        if name.startswith(name_prefix):
            out[jid] = (state, name)
    return out
