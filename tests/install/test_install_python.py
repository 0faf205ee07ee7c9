#!/usr/bin/python3
"""The installed Python client (issue 16, first "Done when", its Python
part): `meson install --destdir` into a temporary directory, then, from the
installed location only, `python3 -c 'import hertzchain; …'` fetches a
job's series from the installed daemon as a NumPy array equal to the CSV
the daemon serves.

The interpreter is the one meson installs for (Debian's python3, the one
meson runs on); PYTHONPATH holds only the installed dist-packages folder
and the working directory is outside the source tree, so the source copy
cannot be the one imported (the script checks hertzchain.__file__).

Usage: test_install_python.py BUILD_ROOT PREFIX PYTHON_INSTALL_DIR PYTHON
"""
import csv
import io
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
from e2e_util import Daemon, check, run_tests  # noqa: E402

BUILD, PREFIX, PYDIR, PYTHON = sys.argv[1:5]

SCRIPT = r"""
import sys, numpy as np, hertzchain
url, token, job, out, want_dir = sys.argv[1:6]
assert hertzchain.__file__.startswith(want_dir), hertzchain.__file__
a = hertzchain.Client(url, token=token).series(int(job))
assert isinstance(a, np.ndarray), type(a)
np.save(out, a)
print(hertzchain.__file__)
"""


def test_installed_python_fetches_series_equal_to_csv(exe, tmp):
    dest = os.path.join(tmp, "dest")
    # Without --no-rebuild: libhertzchain and the man pages may not be
    # built yet when this test runs before tests/install's other test.
    r = subprocess.run(["meson", "install", "-C", BUILD,
                        "--destdir", dest], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    check(r.returncode == 0, "meson install: %s" % r.stdout[-2000:])
    root = lambda p: os.path.join(dest, os.path.relpath(p, "/"))  # noqa
    site = root(PYDIR)
    pkg = os.path.join(site, "hertzchain")
    for f in ("__init__.py", "client.py", "config.py"):
        check(os.path.isfile(os.path.join(pkg, f)), "installed %s/%s"
              % (pkg, f))
    daemon = root(os.path.join(PREFIX, "bin", "hertzchaind"))
    check(os.access(daemon, os.X_OK), "installed daemon %s" % daemon)
    d = Daemon(daemon, tmp).start()
    job = d.api("POST", "/v1/jobs", {"chain": {"n": 8}, "t_end_us": 2500.0,
                                     "record": {"every_us": 1.0}},
                expect=201)["id"]
    check(d.wait_state(job, ("succeeded", "failed"))["state"] == "succeeded",
          "the job succeeded")
    out = os.path.join(tmp, "series.npy")
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("PYTHON")}
    env["PYTHONPATH"] = site
    run = subprocess.run([PYTHON, "-s", "-c", SCRIPT,
                          "http://127.0.0.1:%d" % d.port, d.admin_token,
                          str(job), out, pkg], cwd=tmp, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    check(run.returncode == 0, "python3 -c 'import hertzchain …' from %s: %s"
          % (site, run.stderr[-2000:]))
    import numpy as np
    a = np.load(out)
    st, _, text = d.request("GET", "/v1/jobs/%d/series?format=csv&"
                            "max_points=0" % job, token=d.admin_token)
    check(st == 200, st)
    rows = list(csv.reader(io.StringIO(text)))
    check(list(a.dtype.names) == rows[0], (a.dtype.names, rows[0]))
    check(a.shape == (len(rows) - 1,) and a.shape[0] == 2501,
          (a.shape, len(rows)))
    want = np.array([[float(x) if x else np.nan for x in r]
                     for r in rows[1:]])
    for i, n in enumerate(rows[0]):
        check(np.array_equal(a[n], want[:, i], equal_nan=True),
              "column %s equals the CSV" % n)
    check(d.stop() == 0, "clean stop")


if __name__ == "__main__":
    try:
        import numpy  # noqa: F401
    except ImportError:
        print("1..0 # SKIP python3-numpy is not installed")
        sys.exit(77)
    if not shutil.which("meson"):
        print("1..0 # SKIP meson is not on PATH")
        sys.exit(77)
    run_tests([test_installed_python_fetches_series_equal_to_csv], None)
