#!/usr/bin/env python3
# hertzchain — the Pareto benchmark (issue 15): runs pareto_bench into
# OUT_DIR, then plots OUT_DIR/pareto.csv as OUT_DIR/pareto.png: for every
# scene, cost (ns per simulated us) against (a) the maximum relative energy
# error and (b) the K(t) deviation from the converged run, one line per
# integrator and precision, the tolerance rule's choices as stars.
# Usage: pareto_plot.py PARETO_BENCH OUT_DIR [quick]  (or --plot-only OUT_DIR)
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
import csv
import math
import os
import subprocess
import sys


def plot(out_dir):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("pareto_plot: python3-matplotlib is not installed (README's first command installs it)")
    rows = list(csv.DictReader(open(os.path.join(out_dir, "pareto.csv"))))
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    fig, axes = plt.subplots(len(scenes), 2, figsize=(11, 3.1 * len(scenes)), squeeze=False)
    styles = {("verlet", "double"): ("tab:blue", "o-"), ("verlet", "compensated"): ("tab:cyan", "s--"),
              ("blanes_moan4", "double"): ("tab:red", "o-"), ("blanes_moan4", "compensated"): ("tab:orange", "s--")}
    for si, sc in enumerate(scenes):
        for col, (key, label) in enumerate((("max_rel_energy_error", "max |E - E0|/E0"),
                                            ("k_deviation", "max |K - K_conv|/E0, pre-chaos"))):
            ax = axes[si][col]
            for (ig, pr), (colour, fmt) in styles.items():
                pts = [(float(r[key]), float(r["ns_per_us"])) for r in rows
                       if r["scene"] == sc and r["kind"] == "sweep" and r["integrator"] == ig
                       and r["precision"] == pr and r["status"] == "ok"
                       and float(r[key]) > 0 and math.isfinite(float(r[key]))]
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], fmt, color=colour, ms=3, lw=1,
                            label=f"{ig}, {pr}")
            rule = [(float(r[key]), float(r["ns_per_us"])) for r in rows
                    if r["scene"] == sc and r["kind"] == "rule" and r["status"] != "failed"
                    and float(r[key]) > 0]
            if rule:
                ax.plot([p[0] for p in rule], [p[1] for p in rule], "k*", ms=9, label="tolerance rule")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel(label)
            ax.set_ylabel("ns per simulated µs")
            ax.set_title(sc, fontsize=9)
            ax.grid(True, which="major", lw=0.3)
            if si == 0 and col == 0:
                ax.legend(fontsize=7)
    fig.tight_layout()
    out = os.path.join(out_dir, "pareto.png")
    fig.savefig(out, dpi=80)
    print(f"wrote {out}")


def main():
    if sys.argv[1] == "--plot-only":
        plot(sys.argv[2])
        return
    exe, out_dir = sys.argv[1], sys.argv[2]
    os.makedirs(out_dir, exist_ok=True)
    subprocess.run([exe, out_dir] + sys.argv[3:], check=True)
    plot(out_dir)


if __name__ == "__main__":
    main()
