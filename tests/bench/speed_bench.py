#!/usr/bin/env python3
# hertzchain — engine speed against the plain C reference loop (issue 15,
# item 5): the reference scene (steel N = 38, D_w = 19, 100000 us, series
# every 1 us, at the default tolerance's dt = 1/455 us), each as a process
# of its own (start-up included), run alternately.  Prints wall and CPU
# (user + sys of the child) seconds of each run and the ratios engine /
# reference of the medians; goal <= 0.6.  The machine is shared: CPU time
# is the steadier figure under contention, and both are printed.
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
import os
import statistics
import subprocess
import sys
import time

DT = "0.002197802197802198"  # 1/455 us: the dt of tolerance 1e-8 here


def timed(argv):
    t0 = time.monotonic()
    with open(os.devnull, "wb") as null:
        p = subprocess.Popen(argv, stdout=null, stderr=subprocess.PIPE)
        _, status, ru = os.wait4(p.pid, 0)
        err = p.stderr.read().decode()
        p.stderr.close()
    wall = time.monotonic() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"{argv[0]} failed: {err}")
    return wall, ru.ru_utime + ru.ru_stime, err.strip()


def main():
    engine, reference = sys.argv[1], sys.argv[2]
    reps = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    rows = {"engine": [], "reference": []}
    for r in range(reps):
        for name, exe in (("reference", reference), ("engine", engine)):
            wall, cpu, info = timed([exe, DT])
            rows[name].append((wall, cpu))
            print(f"run {r + 1} {name:9s}: wall {wall:6.2f} s, cpu {cpu:6.2f} s ({info})")
    med = {k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v))
           for k, v in rows.items()}
    best = {k: (min(w for w, _ in v), min(c for _, c in v)) for k, v in rows.items()}
    print(f"median: engine wall {med['engine'][0]:.2f} s cpu {med['engine'][1]:.2f} s; "
          f"reference wall {med['reference'][0]:.2f} s cpu {med['reference'][1]:.2f} s")
    print(f"engine / reference: cpu {med['engine'][1] / med['reference'][1]:.3f} (median), "
          f"{best['engine'][1] / best['reference'][1]:.3f} (best); wall "
          f"{med['engine'][0] / med['reference'][0]:.3f} (median) — goal <= 0.6")
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
