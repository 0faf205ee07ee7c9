#!/usr/bin/env python3
"""End-to-end, table-driven over EVERY route of the daemon: an unknown query
parameter is a 400 naming it (and changes nothing), every parameter a route
declares is accepted, and strict bodies name their unknown fields.

  e2e_routes.py HERTZCHAIND ROUTE_TABLE_DUMP

The routes come from the daemon's own table (route_table_dump prints
server/http/router.c's rows), so a route added later is covered without
touching this file; a declared parameter without a sample value below
fails the test until one is given.
"""
import json
import subprocess
import sys

from e2e_util import Daemon, check, error_of, run_tests, spec

BOGUS = "hc_no_such_param"

# A valid value for every query parameter any route declares.
SAMPLES = {
    "state": "succeeded",
    "limit": "1",
    "cursor": "1",
    "format": "json",
    "from_us": "0",
    "to_us": "100",
    "max_points": "10",
}


def routes(dump):
    out = subprocess.run([dump], capture_output=True, text=True, check=True)
    table = json.loads(out.stdout)
    check(len(table) >= 20, "the route table has %d rows" % len(table))
    return table


def make_path(pattern, ids):
    """The pattern with its placeholders filled from ids (by the segment
    before the placeholder: jobs, sweeps, users, scenes, curves)."""
    segs = pattern.split("/")
    for i, s in enumerate(segs):
        if s in ("{id}", "{name}"):
            segs[i] = ids[segs[i - 1]]
    return "/".join(segs)


def test_every_route_checks_its_query(exe, tmp, dump):
    table = routes(dump)
    d = Daemon(exe, tmp).start()
    # A job that records every stream, so that each stream route answers.
    job = d.api("POST", "/v1/jobs", spec(n=5, t_end_us=500.0, record={
        "every_us": 1.0, "ke_density_every_us": 10.0,
        "grain_velocities": [1, 3]}), expect=201)
    d.wait_state(job["id"], ("succeeded",))
    curves = d.api("GET", "/v1/jobs/%d/curves" % job["id"])["curves"]
    sweep = d.api("POST", "/v1/sweeps", {"name": "s", "specs": [
        spec(n=5, t_end_us=400.0)]}, expect=201)
    d.api("POST", "/v1/users", {"name": "bob"}, expect=201)
    ids = {"jobs": str(job["id"]), "sweeps": str(sweep["id"]),
           "users": "bob", "scenes": "toy-n39",
           "curves": curves[0]["name"] if curves and isinstance(
               curves[0], dict) else (curves[0] if curves else "none")}
    rows = d.jobs_rows()

    for r in table:
        path = make_path(r["pattern"], ids)
        token = d.admin_token if r["auth"] else None
        body = {} if r["json_body"] else None
        what = "%s %s" % (r["method"], r["pattern"])
        # Unknown: 400 naming it, before anything is done.
        st, _, doc = d.request(r["method"], "%s?%s=1" % (path, BOGUS),
                               body=body, token=token)
        check(st == 400, "%s?%s: %d %s" % (what, BOGUS, st, doc))
        e = error_of(doc)
        check(e["code"] == "bad_request" and e.get("field") == BOGUS
              and BOGUS in e["message"], "%s: %s" % (what, e))
        # Declared: each accepted alone, and all together.
        for q in r["query"]:
            check(q in SAMPLES, "%s declares %s: add a sample value to "
                  "e2e_routes.py" % (what, q))
        queries = [[q] for q in r["query"]] + ([r["query"]] if len(
            r["query"]) > 1 else [])
        for qs in queries:
            qstr = "&".join("%s=%s" % (q, SAMPLES[q]) for q in qs)
            check(r["method"] == "GET", "%s: only GET routes take query "
                  "parameters here; extend this test" % what)
            st, _, doc = d.request("GET", "%s?%s" % (path, qstr),
                                   token=token)
            check(st == 200, "%s?%s: %d %s" % (what, qstr, st, doc))

    # Nothing the refused requests named was done.
    check(d.jobs_rows() == rows, "a refused POST /v1/jobs added no job")
    users = d.api("GET", "/v1/users")["users"]
    bob = [u for u in users if u["name"] == "bob"][0]
    check(not bob["revoked"], "a refused revoke revoked nobody")
    sw = d.api("GET", "/v1/sweeps/%s" % ids["sweeps"])
    check(sw["cancelled_at"] is None, "a refused cancel cancelled nothing")
    check(d.stop() == 0, "clean exit")


def test_strict_bodies_name_unknown_fields(exe, tmp, dump):
    d = Daemon(exe, tmp).start()
    cases = [
        ("/v1/sweeps", {"scene": "toy-n39", "replicas": 1, "colour": "red"},
         "/colour"),
        ("/v1/users", {"name": "carol", "nmae": "carol"}, "/nmae"),
        ("/v1/jobs", dict(spec(n=5), colour="red"), "/colour"),
    ]
    for path, body, field in cases:
        st, _, doc = d.request("POST", path, body=body, token=d.admin_token)
        e = error_of(doc)
        check(st == 400 and e.get("field") == field
              and e["message"].startswith(field), "%s: %d %s" % (path, st, e))
    check(d.jobs_rows() == 0, "no job from a refused body")
    check(d.api("GET", "/v1/sweeps")["sweeps"] == [], "no sweep either")
    check([u["name"] for u in d.api("GET", "/v1/users")["users"]
           ] == ["admin"], "nor a user")
    # A sweep request (not by scene) keeps welcoming notes of its own.
    d.api("POST", "/v1/sweeps", {"name": "n", "notes": "mine", "specs": [
        spec(n=5, t_end_us=300.0)]}, expect=201)
    check(d.stop() == 0, "clean exit")


if __name__ == "__main__":
    exe, dump = sys.argv[1], sys.argv[2]
    tests = []
    for t in (test_every_route_checks_its_query,
              test_strict_bodies_name_unknown_fields):
        def bound(e, tmp, t=t):
            t(e, tmp, dump)
        bound.__name__ = t.__name__
        tests.append(bound)
    run_tests(tests, exe)
