# hertzchain — the Python client: Client, HertzchainError.
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
"""One Client per server.  Each call is one HTTP request (or, while
waiting, a poll every 0.2 s of the job, as the C client does: a dropped
connection is just the next poll), on a fresh connection, so a Client may
be shared by threads.

Streams (series, ke_density, grain_velocities) come whole by default
(max_points=0: every recorded point; give max_points=K for a decimation
that keeps each bin's extremes).  With NumPy they are fetched as .npy
(format=npy) and read straight from the socket into a structured array
whose fields are the API's column names (t_us, kinetic_j, …), the same
doubles bit for bit as the CSV's; memory is the array itself.  Without
NumPy (or with Client(numpy=False)) they are fetched as CSV and returned
as a dict {column: [float, …]} in column order.
"""
import ast
import csv
import http.client
import io
import json
import os
import ssl
import sys
import tempfile
import time
import urllib.parse

from . import config

try:  # NumPy when present; everything works without it.
    import numpy as _np
except ImportError:  # pragma: no cover - exercised by the no-NumPy test run
    _np = None

FINAL_JOB_STATES = ("succeeded", "failed", "cancelled")
FINAL_SWEEP_STATES = ("succeeded", "partial", "failed", "cancelled")
POLL_S = 0.2
SWEEP_POLL_S = 0.5
# Transport errors tolerated in a row while waiting (a daemon restart),
# about 10 s at the poll interval, as the C client.
WAIT_RETRIES = 50
ERROR_BODY_MAX = 64 << 10


def have_numpy():
    """Whether NumPy could be imported (streams are then NumPy arrays)."""
    return _np is not None


class HertzchainError(Exception):
    """An error reply of the server, or a failure to reach it.

    status  the HTTP status (None when no reply came: code "unreachable",
            or a download cut short: code "truncated")
    code    the API's error code ("invalid_spec", "not_found", …)
    path    the JSON pointer of the offending field ("/chain/n"), or the
            query parameter ("max_points"); None when no one field is at
            fault
    message the server's message, which names the field, limit or figure
    """

    def __init__(self, message, status=None, code=None, path=None,
                 request=None):
        super().__init__(message)
        self.message = message
        self.status = status
        self.code = code
        self.path = path
        self.request = request

    def __str__(self):
        head = " ".join(str(x) for x in (self.status, self.code) if x)
        return "%s: %s" % (head, self.message) if head else self.message


class JobFailed(HertzchainError):
    """A job waited for ended failed or cancelled; .job is its final job
    object and .message its error."""

    def __init__(self, job):
        msg = "job %s %s" % (job.get("id"), job.get("state"))
        if job.get("error"):
            msg += ": %s" % job["error"]
        super().__init__(msg, code="job_" + str(job.get("state")))
        self.job = job


class Client:
    """A hertzchaind server.

    url      http(s)://host:port (default: HERTZCHAIN_URL, then
             http://127.0.0.1:8080)
    token    the Bearer token (default: HERTZCHAIN_TOKEN, then the token
             files the daemon writes, as the hertzchain CLI finds them)
    cacert   a CA file for a self-signed https server (default:
             HERTZCHAIN_CACERT)
    numpy    None: use NumPy when present; False: lists even with NumPy
    timeout  seconds without progress on one request before giving up
    """

    def __init__(self, url=None, token=None, cacert=None, numpy=None,
                 timeout=60.0):
        self.url = config.server_url(url)
        self.token, self.token_source = config.resolve_token(self.url, token)
        self.cacert = config.resolve_cacert(cacert)
        if numpy and _np is None:
            raise ValueError("numpy=True, but NumPy cannot be imported")
        self.numpy = _np is not None if numpy is None else bool(numpy)
        self.timeout = timeout
        u = urllib.parse.urlsplit(self.url)
        self._https = u.scheme == "https"
        self._host = u.hostname
        self._port = u.port or (443 if self._https else 80)
        self._prefix = u.path.rstrip("/")
        self._ssl = None
        if self._https:
            self._ssl = ssl.create_default_context(cafile=self.cacert)

    def __repr__(self):
        return "hertzchain.Client(%r)" % self.url

    # -- HTTP ------------------------------------------------------------

    def _open(self, method, path, body=None, accept="application/json",
              query=None):
        """Send one request; the response (status < 400) and its
        connection, which the caller closes.  Raises HertzchainError."""
        if query:
            q = urllib.parse.urlencode(
                [(k, _qvalue(v)) for k, v in query.items() if v is not None])
            if q:
                path += "?" + q
        what = "%s %s" % (method, path)
        headers = {"Accept": accept}
        if self.token:
            headers["Authorization"] = "Bearer " + self.token
        data = None
        if body is not None:
            data = body if isinstance(body, bytes) else \
                json.dumps(body).encode("utf-8")
            headers["Content-Type"] = "application/json"
        if self._https:
            conn = http.client.HTTPSConnection(
                self._host, self._port, timeout=self.timeout,
                context=self._ssl)
        else:
            conn = http.client.HTTPConnection(self._host, self._port,
                                              timeout=self.timeout)
        try:
            conn.request(method, self._prefix + path, body=data,
                         headers=headers)
            resp = conn.getresponse()
        except (OSError, http.client.HTTPException) as e:
            conn.close()
            raise HertzchainError("%s: cannot reach %s: %s"
                                  % (what, self.url, e),
                                  code="unreachable", request=what) from None
        if resp.status >= 400:
            try:
                raw = resp.read(ERROR_BODY_MAX)
            except (OSError, http.client.HTTPException):
                raw = b""
            conn.close()
            raise _error_from_reply(resp, raw, what)
        return resp, conn

    def _json(self, method, path, body=None, query=None):
        resp, conn = self._open(method, path, body, query=query)
        try:
            raw = resp.read()
        except (OSError, http.client.HTTPException) as e:
            raise HertzchainError("%s %s: the reply was cut: %s"
                                  % (method, path, e), status=resp.status,
                                  code="truncated") from None
        finally:
            conn.close()
        return json.loads(raw.decode("utf-8")) if raw else None

    # -- jobs --------------------------------------------------------------

    def health(self):
        """GET /v1/health (no token needed)."""
        return self._json("GET", "/v1/health")

    def me(self):
        """The token's user, storage usage and limits."""
        return self._json("GET", "/v1/me")

    def job(self, job_id):
        """The job object: state, progress, spec, error."""
        return self._json("GET", "/v1/jobs/%d" % _id(job_id))

    def jobs(self, state=None, limit=None):
        """The jobs visible to the token, newest first (every page, or the
        first limit of them)."""
        out, cursor = [], None
        while True:
            page = min(200, limit - len(out)) if limit else 200
            doc = self._json("GET", "/v1/jobs", query={
                "state": state, "limit": page, "cursor": cursor})
            out += doc["jobs"]
            cursor = doc.get("next_cursor")
            if not cursor or (limit and len(out) >= limit):
                return out[:limit] if limit else out

    def submit(self, spec=None, wait=True, progress=None, scene=None,
               timeout=None):
        """Submit a job and (wait=True) wait until it has finished.

        spec      a v1 spec: a dict, JSON text, or the path of a JSON file
        scene     instead of spec: a single-run scene's name (GET
                  /v1/scenes/NAME; a sweep scene is for sweep())
        progress  True: a progress line on stderr; or a callable given
                  the job object at every poll
        Returns the job object (the final one when waiting); a job that
        ends failed or cancelled raises JobFailed."""
        if (spec is None) == (scene is None):
            raise ValueError("submit: give a spec or a scene, not both")
        if scene is not None:
            sc = self.scene(scene)
            if sc.get("kind") != "spec":
                raise ValueError("submit: scene %r is a sweep of %s runs: use"
                                 " sweep(scene=%r)" % (scene, sc.get("runs"),
                                                       scene))
            spec = sc["body"]
        job = self._json("POST", "/v1/jobs", _load_spec(spec))
        if not wait:
            return job
        return self.wait(job["id"], progress=progress, timeout=timeout)

    def _poll(self, get, what, final_states, interval, report, timeout):
        """get() every interval seconds until its "state" is final; that
        object.  A daemon out of reach is retried WAIT_RETRIES times in a
        row (a restart); past timeout seconds, HertzchainError "timeout"."""
        deadline = None if timeout is None else time.monotonic() + timeout
        misses = 0
        while True:
            try:
                obj = get()
                misses = 0
            except HertzchainError as e:
                misses += 1
                if e.code != "unreachable" or misses > WAIT_RETRIES:
                    raise
                time.sleep(interval)
                continue
            if report:
                report(obj)
            if obj["state"] in final_states:
                return obj
            if deadline is not None and time.monotonic() > deadline:
                raise HertzchainError("%s is still %s after %g s"
                                      % (what, obj["state"], timeout),
                                      code="timeout")
            time.sleep(interval)

    def wait(self, job_id, progress=None, timeout=None, check=True):
        """Poll the job until it has finished; its final job object.
        check: raise JobFailed unless it succeeded."""
        job_id = _id(job_id)
        report = _progress_printer() if progress is True else progress
        job = self._poll(lambda: self.job(job_id), "job %d" % job_id,
                         FINAL_JOB_STATES, POLL_S, report, timeout)
        if check and job["state"] != "succeeded":
            raise JobFailed(job)
        return job

    def results(self, job_id):
        """The job's results.json as a dict (409 conflict until it
        succeeded)."""
        return self._json("GET", "/v1/jobs/%d/results" % _id(job_id))

    def cancel(self, job_id):
        """Cancel a queued or running job; the job object (a finished job
        comes back unchanged)."""
        return self._json("POST", "/v1/jobs/%d/cancel" % _id(job_id))

    def delete(self, job_id):
        """Delete the job and everything it stored: {"id", "deleted"}."""
        return self._json("DELETE", "/v1/jobs/%d" % _id(job_id))

    # -- streams -----------------------------------------------------------

    def series(self, job_id, from_us=None, to_us=None, max_points=0,
               numpy=None):
        """The series (t_us, kinetic_j, potential_j, total_j, vmax_mm_us,
        …) of the window [from_us, to_us] (default: the whole run), every
        point unless max_points = K asks for a decimation to K points.
        A NumPy structured array with NumPy, else {column: [values]}."""
        return self._stream(job_id, "series", from_us, to_us, max_points,
                            numpy)

    def ke_density(self, job_id, from_us=None, to_us=None, max_points=0,
                   numpy=None):
        """The kinetic-energy density matrix: t_us, then g<i>_ke_fraction
        (grain i's kinetic energy over the total energy).  As series()."""
        return self._stream(job_id, "ke_density", from_us, to_us, max_points,
                            numpy)

    def grain_velocities(self, job_id, from_us=None, to_us=None,
                         max_points=0, numpy=None):
        """The listed grains' velocities: t_us, v<i>_mm_us.  As series()."""
        return self._stream(job_id, "grain_velocities", from_us, to_us,
                            max_points, numpy)

    def _stream(self, job_id, stream, from_us, to_us, max_points, numpy):
        use_np = self.numpy if numpy is None else bool(numpy)
        if use_np and _np is None:
            raise ValueError("numpy=True, but NumPy cannot be imported")
        query = {"from_us": from_us, "to_us": to_us,
                 "max_points": max_points,
                 "format": "npy" if use_np else "csv"}
        path = "/v1/jobs/%d/%s" % (_id(job_id), stream)
        resp, conn = self._open("GET", path, query=query,
                                accept="application/octet-stream"
                                if use_np else "text/csv")
        try:
            if use_np:
                return _read_npy(resp, path)
            return _read_csv_columns(resp, path)
        except (OSError, http.client.HTTPException) as e:
            raise HertzchainError("GET %s: the download was cut: %s"
                                  % (path, e), status=resp.status,
                                  code="truncated") from None
        finally:
            conn.close()

    def download(self, job_id, stream, path, format="npy", from_us=None,
                 to_us=None, max_points=0):
        """Save a stream (series, ke_density, grain_velocities) to the file
        path as .npy (numpy.load reads it) or csv, copied from the socket
        in pieces of 1 MiB, never held whole — for streams larger than
        memory.  Written to a temporary file beside path that replaces it
        only once the download is complete, so a failed download leaves
        an earlier file as it was.  Returns path."""
        if stream not in ("series", "ke_density", "grain_velocities"):
            raise ValueError("download: stream %r is not series, ke_density"
                             " or grain_velocities" % (stream,))
        if format not in ("npy", "csv"):
            raise ValueError("download: format %r is not npy or csv"
                             % (format,))
        query = {"from_us": from_us, "to_us": to_us,
                 "max_points": max_points, "format": format}
        url_path = "/v1/jobs/%d/%s" % (_id(job_id), stream)
        resp, conn = self._open("GET", url_path, query=query,
                                accept="application/octet-stream"
                                if format == "npy" else "text/csv")
        path = os.fspath(path)
        fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".part",
                                   dir=os.path.dirname(path) or ".")
        try:
            length = resp.getheader("Content-Length")
            got = 0
            with os.fdopen(fd, "wb") as f:
                while True:
                    b = resp.read(1 << 20)
                    if not b:
                        break
                    f.write(b)
                    got += len(b)
            if length is not None and got != int(length):
                raise HertzchainError("GET %s: the download was cut (%d of %s"
                                      " bytes)" % (url_path, got, length),
                                      status=resp.status, code="truncated")
            # The mode open() would have given: 0666 less the umask.
            mask = os.umask(0)
            os.umask(mask)
            os.chmod(tmp, 0o666 & ~mask)
            os.replace(tmp, path)
        except (OSError, http.client.HTTPException) as e:
            os.unlink(tmp)
            raise HertzchainError("GET %s: the download was cut: %s"
                                  % (url_path, e), status=resp.status,
                                  code="truncated") from None
        except BaseException:
            os.unlink(tmp)
            raise
        finally:
            conn.close()
        return path

    def curves(self, job_id):
        """Names of the job's analysis curves."""
        return self._json("GET", "/v1/jobs/%d/curves" % _id(job_id))["curves"]

    def curve(self, job_id, name):
        """One curve, as {column: values} (NumPy arrays with NumPy)."""
        doc = self._json("GET", "/v1/jobs/%d/curves/%s"
                         % (_id(job_id), urllib.parse.quote(name, safe="")))
        return self._columns(doc["columns"], doc["data"])

    def _columns(self, names, data):
        if self.numpy:
            return {n: _np.array([_np.nan if v is None else v for v in col],
                                 dtype=float) for n, col in zip(names, data)}
        return {n: [float("nan") if v is None else v for v in col]
                for n, col in zip(names, data)}

    # -- sweeps and scenes ------------------------------------------------

    def scenes(self):
        """The built-in scenes (name, title, figure, kind, points, runs)."""
        return self._json("GET", "/v1/scenes")["scenes"]

    def scene(self, name):
        """One scene with its body (a spec or a sweep request)."""
        return self._json("GET", "/v1/scenes/%s"
                          % urllib.parse.quote(name, safe=""))

    def sweep(self, request=None, scene=None, wait=True, progress=None,
              timeout=None, **fields):
        """Submit a sweep and (wait=True) wait for all its runs.

        request  a sweep request dict ({"base", "axes"} or {"specs"}), or a
                 list of specs (sent as {"specs": [...]})
        scene    instead: a scene's name ({"scene": NAME}); fields may then
                 be name, replicas, replica_perturbation, replica_mode
        fields   added to the request (name="…", replicas=3, …)
        Returns the sweep object; when waited for, with "table": the
        sweep's table (GET /v1/sweeps/{id}?format=csv) as sweep_table()
        gives it.  The sweep's own state (succeeded, partial, failed,
        cancelled) is for the caller to judge: a partial sweep is data."""
        if (request is None) == (scene is None):
            raise ValueError("sweep: give a request or a scene, not both")
        if scene is not None:
            body = {"scene": scene}
        elif isinstance(request, (list, tuple)):
            body = {"specs": [_load_spec(s) for s in request]}
        else:
            body = dict(_load_spec(request))
        body.update(fields)
        sw = self._json("POST", "/v1/sweeps", body)
        if not wait:
            return sw
        return self.sweep_wait(sw["id"], progress=progress, timeout=timeout)

    def sweep_get(self, sweep_id):
        return self._json("GET", "/v1/sweeps/%d" % _id(sweep_id))

    def sweep_wait(self, sweep_id, progress=None, timeout=None):
        """Poll the sweep until it has finished; the sweep object with its
        "table"."""
        sweep_id = _id(sweep_id)
        report = _progress_printer("sweep") if progress is True else progress
        sw = self._poll(lambda: self.sweep_get(sweep_id), "sweep %d" % sweep_id,
                        FINAL_SWEEP_STATES, SWEEP_POLL_S, report, timeout)
        sw["table"] = self.sweep_table(sweep_id)
        return sw

    def sweep_table(self, sweep_id):
        """The sweep's table, one row per run: {column: values}.  A column
        whose every cell is a number (or empty: NaN) is floats (a NumPy
        array with NumPy); any other is its text cells (empty: None)."""
        resp, conn = self._open("GET", "/v1/sweeps/%d" % _id(sweep_id),
                                query={"format": "csv"}, accept="text/csv")
        try:
            text = resp.read().decode("utf-8")
        finally:
            conn.close()
        rows = list(csv.reader(io.StringIO(text)))
        if not rows:
            return {}
        out = {}
        for i, name in enumerate(rows[0]):
            cells = [r[i] if i < len(r) else "" for r in rows[1:]]
            nums = [_number(c) for c in cells]
            if all(x is not None for x in nums):
                out[name] = _np.array(nums, dtype=float) if self.numpy \
                    else nums
            else:
                out[name] = [c if c != "" else None for c in cells]
        return out

    def sweep_cancel(self, sweep_id):
        return self._json("POST", "/v1/sweeps/%d/cancel" % _id(sweep_id))

    def sweep_delete(self, sweep_id):
        return self._json("DELETE", "/v1/sweeps/%d" % _id(sweep_id))


# -- helpers ---------------------------------------------------------------

def _id(x):
    """A job or sweep id (an int, a numeric string, or a job object)."""
    if isinstance(x, dict):
        x = x["id"]
    if isinstance(x, bool) or not isinstance(x, (int, str)):
        raise TypeError("an id is an int, not %r" % (x,))
    n = int(x)
    if n < 1:
        raise ValueError("an id is a positive integer, not %r" % (x,))
    return n


def _qvalue(v):
    if isinstance(v, float):
        return repr(v)   # the shortest text that round-trips
    return str(v)


def _load_spec(spec):
    """A dict from a dict, JSON text or the path of a JSON file."""
    if isinstance(spec, dict):
        return spec
    if isinstance(spec, (str, os.PathLike)):
        s = os.fspath(spec)
        if s.lstrip().startswith("{"):
            return json.loads(s)
        with open(s, encoding="utf-8") as f:
            return json.load(f)
    raise TypeError("a spec is a dict, JSON text or a file path, not %s"
                    % type(spec).__name__)


def _error_from_reply(resp, raw, what):
    """The HertzchainError of an error reply {"error": {code, message,
    field}}."""
    code = path = None
    message = raw.decode("utf-8", "replace").strip()[:2000]
    ctype = resp.getheader("Content-Type", "")
    if ctype.startswith("application/json"):
        try:
            e = json.loads(raw.decode("utf-8"))["error"]
            code, path = e.get("code"), e.get("field")
            message = e.get("message", message)
        except (ValueError, KeyError, TypeError, AttributeError):
            pass
    if not message:
        message = resp.reason or "HTTP %d" % resp.status
    return HertzchainError(message, status=resp.status, code=code, path=path,
                           request=what)


def _read_exact(fp, n, path):
    b = fp.read(n)
    if len(b) != n:
        raise HertzchainError("GET %s: the download was cut (%d of %d header"
                              " bytes)" % (path, len(b), n), code="truncated")
    return b


def _read_npy(resp, path):
    """Read a .npy reply straight into a new array (the header is parsed
    here, with ast.literal_eval: never a pickle)."""
    if _read_exact(resp, 6, path) != b"\x93NUMPY":
        raise HertzchainError("GET %s: the reply is not a .npy file" % path,
                              status=resp.status, code="bad_reply")
    major, _minor = _read_exact(resp, 2, path)
    if major == 1:
        hlen = int.from_bytes(_read_exact(resp, 2, path), "little")
    elif major in (2, 3):
        hlen = int.from_bytes(_read_exact(resp, 4, path), "little")
    else:
        raise HertzchainError("GET %s: .npy version %d is not known"
                              % (path, major), code="bad_reply")
    header = _read_exact(resp, hlen, path).decode(
        "utf-8" if major == 3 else "latin-1")
    d = ast.literal_eval(header)
    if not isinstance(d, dict) or set(d) != {"descr", "fortran_order",
                                              "shape"}:
        raise HertzchainError("GET %s: not a .npy header: %.200s"
                              % (path, header), code="bad_reply")
    arr = _np.empty(d["shape"], dtype=_np.dtype(d["descr"]),
                    order="F" if d["fortran_order"] else "C")
    view = memoryview(arr.reshape(-1, order="A").view(_np.uint8))
    got = 0
    while got < len(view):
        n = resp.readinto(view[got:])
        if not n:
            raise HertzchainError("GET %s: the download was cut (%d of %d"
                                  " data bytes)" % (path, got, len(view)),
                                  status=resp.status, code="truncated")
        got += n
    return arr


def _read_csv_columns(resp, path):
    """A CSV reply as {column: [floats]} (an empty cell, a value that is
    not finite, is NaN), read line by line."""
    text = io.TextIOWrapper(resp, encoding="utf-8", newline="")
    reader = csv.reader(text)
    try:
        header = next(reader)
    except StopIteration:
        raise HertzchainError("GET %s: an empty reply" % path,
                              code="bad_reply") from None
    cols = [[] for _ in header]
    nan = float("nan")
    for row in reader:
        if len(row) != len(header):
            raise HertzchainError("GET %s: a row of %d cells under %d columns"
                                  % (path, len(row), len(header)),
                                  code="bad_reply")
        for c, v in zip(cols, row):
            c.append(float(v) if v else nan)
    return dict(zip(header, cols))


def _number(cell):
    if cell == "":
        return float("nan")
    try:
        return float(cell)
    except ValueError:
        return None


def _progress_printer(kind="job"):
    """A progress reporter on stderr: one line redrawn on a terminal, a
    line per 10 % otherwise."""
    tty = sys.stderr.isatty()
    last = [-1]

    def report(obj):
        p = obj.get("progress") or {}
        frac = p.get("fraction")
        state = obj.get("state")
        if frac is None:
            frac = 1.0 if state in FINAL_JOB_STATES + FINAL_SWEEP_STATES \
                else 0.0
        line = "%s %s %-9s %5.1f%%" % (kind, obj.get("id"), state,
                                       100.0 * frac)
        if kind == "job" and p.get("t_us") is not None:
            line += "  t %.0f µs" % p["t_us"]
            if p.get("eta_s") is not None and state == "running":
                line += "  ETA %.0fs" % p["eta_s"]
        elif kind == "sweep" and p:
            line += "  %s/%s runs done" % (p.get("done"), p.get("runs"))
        final = state in FINAL_JOB_STATES + FINAL_SWEEP_STATES
        if tty:
            sys.stderr.write("\r" + line.ljust(60) + ("\n" if final else ""))
        else:
            step = int(frac * 10)
            if step == last[0] and not final:
                return
            last[0] = step
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    return report
