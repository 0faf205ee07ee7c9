"""The README's main job: `hertzchaind serve --example` on an empty database
leaves one finished example job that the API (and so the web UI) shows, with
the physics of the paper's steel-grain / rubber-wall chain; a second start
on the same database submits nothing more."""
import sys

from e2e_util import Daemon, check, run_tests


def test_example_job_is_finished_and_visible(exe, tmp):
    d = Daemon(exe, tmp, workers=2, extra=["--example"])
    d.start()
    # serve prints the example's figures after "listening on"; read on.
    lines = []
    for _ in range(20):
        line = d.proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if "succeeded: open http://127.0.0.1:" in line:
            break
    text = "".join(lines)
    check("example job 1 succeeded: open http://127.0.0.1:%d/#/job/1"
          % d.port in text, "no success line in:\n" + text + d.log())
    jobs = d.api("GET", "/v1/jobs")["jobs"]
    check(len(jobs) == 1 and jobs[0]["state"] == "succeeded", jobs)
    r = d.api("GET", "/v1/jobs/1/results")
    e0 = r["energy"]["initial_j"]
    # 1/2 m v0^2 of a 6 mm steel sphere at the paper's kick.
    m = 4.0 / 3.0 * 3.141592653589793 * 6.0 ** 3 * 7.82
    check(abs(e0 - 0.5 * m * 9.899e-5 ** 2) / e0 < 1e-12, e0)
    check(r["energy"]["max_rel_error"] < 1e-6, r["energy"])
    check(r["steps"] == 10000000 and r["t_end_us"] == 100000, r["steps"])
    check("erfc_fit" in r and "dct" in r, sorted(r))
    check("dt 0.01 us" in text and "steps 10000000" in text, text)
    check(d.stop() == 0, "serve did not exit 0 on SIGTERM")

    d2 = Daemon(exe, tmp, workers=1, extra=["--example"])
    d2.start()
    line = d2.proc.stdout.readline()
    check(line.startswith("example: the database already holds 1 job"), line)
    check(len(d2.api("GET", "/v1/jobs")["jobs"]) == 1, "a second example")
    d2.stop()


if __name__ == "__main__":
    run_tests([test_example_job_is_finished_and_visible], sys.argv[1])
