#!/usr/bin/python3
"""Cross-check of hc_erfc_fit against scipy.optimize.curve_fit on the very
points the C fit used (written by erfc_export).  TAP output.

Both fits minimise the same unweighted sum of squares; curve_fit (MINPACK
Levenberg-Marquardt) starts from the C code's data-derived start.  They
must agree within the reported standard errors (we require 0.1 stderr:
two correct optimisers land on the same minimum), and the standard errors
themselves (curve_fit's default absolute_sigma=False scaling: our stderr_iid,
the independent-residual figure) within 5 %.
"""
import json
import subprocess
import sys

import numpy as np
from scipy.optimize import curve_fit
from scipy.special import erfc


def model(t, va, tau, sig, vb):
    return va * erfc((t - tau) / sig) + vb


def check(exe, case, n):
    out = subprocess.run([exe, case], check=True, capture_output=True, text=True).stdout
    lines = [l for l in out.splitlines() if not l.startswith("#")]
    c = json.loads(lines[0])
    data = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
    t, y = data[:, 0], data[:, 1]
    problems = []
    if not c["converged"]:
        problems.append("C fit did not converge")
    else:
        p, cov = curve_fit(model, t, y, p0=c["start"], maxfev=20000)
        se = np.sqrt(np.diag(cov))
        names = ["v_a", "tau", "sigma", "v_b"]
        for k, name in enumerate(names):
            dev = abs(c[name] - p[k]) / c["se_" + name]
            print("# %s %s: C %.8g ± %.3g, scipy %.8g ± %.3g (%.3g stderr apart)"
                  % (case, name, c[name], c["se_" + name], p[k], se[k], dev))
            if dev > 0.1:
                problems.append("%s differs by %.3g stderr" % (name, dev))
            if abs(c["se_" + name] / se[k] - 1) > 0.05:
                problems.append("stderr of %s: %.4g vs %.4g" % (name, c["se_" + name], se[k]))
    status = "ok" if not problems else "not ok"
    print("%s %d - erfc fit of %s agrees with scipy curve_fit %s"
          % (status, n, case, "; ".join(problems)))
    return not problems


def main():
    exe = sys.argv[1]
    cases = ["synthetic", "steel", "softwall"]
    print("1..%d" % len(cases))
    ok = all([check(exe, case, i + 1) for i, case in enumerate(cases)])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
