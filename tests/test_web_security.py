"""The designer server against the attacks of issue 25 (items 4-9): one test per class, each
failing on the server before the fix.  docs/web.md ("Threat model") says what each defends.

Servers bind loopback addresses (127.0.0.1, 127.0.0.2, ::1) and are shut down by the test that
started them; `omnikin serve` itself runs as a subprocess for the signal tests."""

from __future__ import annotations

import base64
import contextlib
import http.client
import json
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from unittest import mock

import numpy as np
import pytest

import omnikin
from omnikin.control.work import step_work
from omnikin.formats.scenario import controller_from_mapping
from omnikin.formats.schema import Field
from omnikin.planning.recorded import RecordedTarget
from omnikin.web import api

pytest.importorskip("starlette", reason="the web extra (pip install \"omnikin[web]\") is missing")
pytest.importorskip("uvicorn", reason="the web extra (pip install \"omnikin[web]\") is missing")

from omnikin.web.app import create_app
from omnikin.web.hosts import allowed_hosts
from omnikin.web.server import build_server

ROOT = Path(__file__).resolve().parents[1]
DRIVE = {
    "robot": {"preset": "four_mecanum"},
    "controller": {"type": "exponential", "gain": 0.8},
    "target": {"type": "static", "x": 1, "y": 0},
    "initial_pose": {"x": 0, "y": 0},
    "duration": 4,
    "dt": 0.01,
}
#: the attack of item 8: 200 steps of an MPC at 10^6 iterations over a 500-step horizon
MPC_ATTACK = {
    **DRIVE,
    "controller": {"type": "mpc", "horizon": 500, "max_iter": 1_000_000, "tolerance": 1e-12},
    "duration": 2,
}
SECURITY = {
    "x-content-type-options": "nosniff",
    "x-frame-options": "DENY",
    "referrer-policy": "no-referrer",
}


# ----------------------------------------------------------------------------- helpers
class Answer:
    def __init__(self, status, headers, body):
        self.status, self.headers, self.body = status, headers, body

    def json(self):
        return json.loads(self.body)

    @property
    def message(self):
        return self.json()["error"]["message"]


def request(port, method, path, body=None, headers=None, *, host="127.0.0.1", timeout=60):
    """One HTTP request with exactly the headers given (Host included: default the server's
    own address), through http.client (no header of its own but Content-Length)."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    conn = http.client.HTTPConnection(host, port, timeout=timeout)
    conn.sock = (
        socket.create_connection((host, port), timeout=timeout)
        if family == socket.AF_INET
        else _v6(host, port, timeout)
    )
    try:
        conn.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
        sent = {"Host": f"[{host}]:{port}" if ":" in host else f"{host}:{port}", **(headers or {})}
        for k, v in sent.items():
            if v is not None:
                conn.putheader(k, v)
        if body is not None:
            conn.putheader("Content-Length", str(len(body)))
        conn.endheaders(body)
        resp = conn.getresponse()
        return Answer(resp.status, {k.lower(): v for k, v in resp.getheaders()}, resp.read())
    finally:
        conn.close()


def _v6(host, port, timeout):
    s = socket.socket(socket.AF_INET6, socket.SOCK_STREAM)
    s.settimeout(timeout)
    s.connect((host, port, 0, 0))
    return s


@contextlib.contextmanager
def serving(host="127.0.0.1", **kw):
    """:func:`omnikin.web.server.build_server` (the deadlines and the Host list of `omnikin
    serve`) run in a thread; yields (port, app); always shut down."""
    server, sock, app = build_server(None, host, 0, **kw)
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    try:
        deadline = time.monotonic() + 20
        while not server.started:
            assert time.monotonic() < deadline and thread.is_alive(), "the server did not start"
            time.sleep(0.01)
        yield sock.getsockname()[1], app
    finally:
        server.should_exit = True
        thread.join(10)
        sock.close()


@pytest.fixture(scope="module")
def site():
    with serving() as (port, app):
        yield port, app


def page_post(site, path, body, **headers):
    """A POST as the page sends it: JSON with the page's token (``headers`` override)."""
    port, app = site
    raw = body if isinstance(body, bytes) else json.dumps(body).encode()
    sent = {"Content-Type": "application/json", "X-Omnikin-Token": app.token, **headers}
    return request(port, "POST", path, raw, sent)


def b64(data: bytes | str) -> str:
    return base64.b64encode(data.encode() if isinstance(data, str) else data).decode()


# ------------------------------------------------------------------- 4. no file is read
def test_no_endpoint_reads_a_file_the_request_names(site, tmp_path):
    """`target: {type: recorded, file: ...}` is refused, asking for the contents; a path in any
    field of any endpoint is never opened nor even looked at (an existence oracle); a recorded
    path sent as its contents drives like the file would."""
    canary = tmp_path / "secret.csv"
    canary.write_text("t,x,y,theta\n0,0,0,0\n1,1,0,0\n")
    name = str(canary)
    r = page_post(site, "/api/drive", {**DRIVE, "target": {"type": "recorded", "file": name}})
    assert r.status == 422
    assert r.json()["error"]["field"] == "target.file"
    assert "the page cannot name files: upload the recorded path's contents" in r.message
    assert name not in r.body.decode()

    touched = []
    real_stat = os.stat

    def stat(path, *a, **k):
        if "secret.csv" in str(path):
            touched.append(("stat", str(path)))
        return real_stat(path, *a, **k)

    def hook(event, args):
        if event in ("open", "os.listdir", "os.scandir") and args and "secret.csv" in str(args[0]):
            touched.append((event, str(args[0])))

    sys.addaudithook(hook)  # (audit hooks stay; this one only records)
    probes = {
        "/api/analyse": [
            {"robot": name},
            {"robot": {"preset": name}},
            {"robot": {"wheels": name}},
            {"robot": {"preset": "three_omni", "name": name}},
            {"robot": {"preset": "three_omni"}, "theta_deg": name, "twist": name},
        ],
        "/api/robot": [
            name,
            {"preset": name},
            {"preset": "three_omni", "name": name},
            {"file": name},
            {"include": name},
        ],
        "/api/swerve": [  # the swerve panel (issue 22 item 5)
            {"robot": name},
            {"robot": {"preset": name}},
            {"robot": {"wheels": name}},
            {"robot": {"wheels": [{"type": "swerve", "x": name, "y": 0, "radius": 0.05}]}},
            {"robot": {"file": name}, "twist": name, "wheel_speed_limit": name},
        ],
        "/api/upload": [
            {"content_base64": name},
            {"content_base64": b64(name)},
            {"file": name},
            {"path": name},
            name,
        ],
    }
    scenario_probes = [
        {**DRIVE, "robot": name},
        {**DRIVE, "name": name},
        {**DRIVE, "controller": {"type": name}},
        {**DRIVE, "integrator": name},
        {**DRIVE, "initial_pose": name},
        {**DRIVE, "duration": name},
        {**DRIVE, "target": {"type": "recorded", "file": name}},
        {**DRIVE, "target": {"type": "recorded", "file": "secret.csv"}},
        {**DRIVE, "target": {"type": "recorded", "content_base64": name}},
        {**DRIVE, "target": {"type": "paper", "name": name}},
        {**DRIVE, "target": {"type": "trajectory", "x": name, "y": "0"}},
        {**DRIVE, "target": {"type": name}},
        {**DRIVE, "sensors": name},
        {**DRIVE, "estimator": {"file": name}},
    ]
    probes["/api/drive"] = probes["/api/scenario"] = scenario_probes
    answers = []
    with mock.patch("os.stat", stat):
        for path, bodies in probes.items():
            for body in bodies:
                answers.append((path, body, page_post(site, path, body)))
    assert touched == []
    assert all(a.status < 500 for _, _, a in answers), [(p, a.status) for p, _, a in answers]
    assert all(
        a.status == 422
        for p, b, a in answers
        if p in ("/api/drive", "/api/upload") and b != {**DRIVE, "name": name}
    )

    # the contents drive exactly as the same file read by the library
    csv = "t,x,y,theta\n" + "".join(
        f"{t:.2f},{0.3 * t:.6f},{0.1 * t * t:.6f},{0.2 * t:.6f}\n" for t in np.arange(0, 4.01, 0.25)
    )
    canary.write_text(csv)
    out = page_post(
        site, "/api/drive", {**DRIVE, "target": {"type": "recorded", "content_base64": b64(csv)}}
    )
    assert out.status == 200, out.body
    run = omnikin.simulate(
        omnikin.presets.four_mecanum(),
        omnikin.ExponentialController(0.8),
        RecordedTarget.from_csv(canary),
        (0, 0, 0),
        duration=4,
        dt=0.01,
    )
    idx = np.searchsorted(run.t, out.json()["t"])
    np.testing.assert_allclose(out.json()["reference"], run.reference[idx], atol=1e-12)
    np.testing.assert_allclose(out.json()["pose"], run.pose[idx], atol=1e-12)
    # the scenario file names a CSV beside it, never a path the page sent
    text = page_post(
        site, "/api/scenario", {**DRIVE, "target": {"type": "recorded", "content_base64": b64(csv)}}
    ).body.decode()
    assert "file: recorded.csv" in text and "save it as recorded.csv" in text


# ---------------------------------------------------------------------------- 5. CSRF
def test_cross_site_requests_are_refused(site):
    """What any web page can send — text/plain, form and multipart POSTs, other Origins,
    cross-site fetch metadata, no token — is refused before anything runs."""
    port, app = site
    body = json.dumps({"robot": {"preset": "three_omni"}}).encode()
    page = request(port, "GET", "/")
    token = re.search(rb'<meta name="omnikin-token" content="([A-Za-z0-9_-]{40,})">', page.body)
    assert token and token.group(1).decode() == app.token
    assert create_app().token != create_app().token  # a new one per start
    ok = {"Content-Type": "application/json", "X-Omnikin-Token": app.token}
    assert page_post(site, "/api/analyse", body).status == 200
    with mock.patch.object(api, "analyse", side_effect=AssertionError("must not run")):
        for kind in (
            "text/plain",
            "application/x-www-form-urlencoded",
            "multipart/form-data; boundary=x",
            "application/json; charset=latin-1",
            "application/jsonp",
            None,
        ):
            r = request(port, "POST", "/api/analyse", body, {**ok, "Content-Type": kind})
            assert r.status == 415 and "Content-Type: application/json" in r.message, kind
        for extra in (
            {"Origin": "http://evil.example"},
            {"Origin": "null"},
            {"Origin": f"http://127.0.0.1:{port + 1}"},
            {"Origin": f"https://127.0.0.1:{port}"},
            {"Sec-Fetch-Site": "cross-site"},
            {"Sec-Fetch-Site": "same-site"},
            {"X-Omnikin-Token": None},
            {"X-Omnikin-Token": "guess"},
            {"X-Omnikin-Token": app.token[:-1]},
        ):
            r = request(port, "POST", "/api/analyse", body, {**ok, **extra})
            assert r.status == 403, extra
        r = request(
            port,
            "POST",
            "/api/drive",
            json.dumps(MPC_ATTACK).encode(),
            {"Content-Type": "text/plain", "Origin": "http://evil.example"},
        )
        assert r.status in (403, 415)
    same = {**ok, "Origin": f"http://127.0.0.1:{port}", "Sec-Fetch-Site": "same-origin"}
    assert request(port, "POST", "/api/analyse", body, same).status == 200
    # reads: another site's page gets nothing, a link to the page still opens it
    assert (
        request(
            port,
            "GET",
            "/api/initial",
            None,
            {"Sec-Fetch-Site": "cross-site", "Sec-Fetch-Mode": "cors"},
        ).status
        == 403
    )
    assert (
        request(
            port,
            "GET",
            "/static/app.js",
            None,
            {"Sec-Fetch-Site": "cross-site", "Sec-Fetch-Mode": "no-cors"},
        ).status
        == 403
    )
    assert (
        request(
            port, "GET", "/", None, {"Sec-Fetch-Site": "cross-site", "Sec-Fetch-Mode": "navigate"}
        ).status
        == 200
    )
    plain = request(port, "GET", "/api/initial")
    assert plain.status == 200  # same-origin and tools: no token needed to read
    assert not [h for h in plain.headers if h.startswith("access-control-")]
    assert plain.headers["cross-origin-resource-policy"] == "same-origin"


# -------------------------------------------------------------------- 6. Host allow-list
def test_host_allow_list_holds_for_every_bind():
    """Every bind answers only to its own names (never '*'), with the port it listens on; a
    rebound name is refused on 0.0.0.0-like binds too, and ::1 works."""
    machine = socket.gethostname().lower()
    assert allowed_hosts("127.0.0.1") == {"127.0.0.1", "localhost"}
    for bind in ("0.0.0.0", "127.0.0.2", "::1", "::", "192.168.1.20"):
        names = allowed_hosts(bind, ["robot.lan"])
        assert "*" not in names and "evil.example" not in names
        assert {"localhost", machine, "robot.lan"} <= names
        assert (bind if bind != "::" else "::1") in names
    with pytest.raises(omnikin.ConfigError, match="wildcards are never accepted"):
        allowed_hosts("0.0.0.0", ["*"])
    from omnikin.cli import main

    assert main(["serve", "--host", "0.0.0.0", "--port", "0", "--allow-host", "*"]) == 2

    with serving("127.0.0.2") as (port, _):

        def status(host):
            return request(
                port, "GET", "/api/initial", None, {"Host": host}, host="127.0.0.2"
            ).status

        assert status(f"127.0.0.2:{port}") == 200
        assert status(f"localhost:{port}") == 200
        assert status(f"{machine}:{port}") == 200
        assert status(f"evil.example:{port}") == 400  # a DNS-rebound name
        assert status(f"127.0.0.2:{port + 1}") == 400  # another port
        assert status("127.0.0.2") == 400  # (port 80)
        assert status(f"127.0.0.2:{port}:1") == 400
    try:
        probe = socket.socket(socket.AF_INET6)
        probe.bind(("::1", 0))
        probe.close()
    except OSError as exc:
        pytest.skip(f"no IPv6 loopback on this machine ({exc}): ::1 not tested")
    with serving("::1") as (port, _):

        def status6(host):
            return request(port, "GET", "/api/initial", None, {"Host": host}, host="::1").status

        assert status6(f"[::1]:{port}") == 200
        assert status6(f"[0:0:0:0:0:0:0:1]:{port}") == 200
        assert status6(f"localhost:{port}") == 200
        assert status6(f"[::2]:{port}") == 400
        assert status6(f"::1:{port}") == 400  # unbracketed: malformed
        assert status6(f"evil.example:{port}") == 400


# --------------------------------------------------------- 7. limits out of range → 4xx
@pytest.mark.parametrize("limit", [1e-300, 1e-200, 1e-100, 1e-4, 2e5, 1e200, 1e300])
def test_absurd_wheel_speed_limits_are_refused_not_crashed(site, limit):
    """Limits that segfaulted qhull or raised QhullError (answered 500) are a 422 naming the
    field, and the server keeps serving."""
    r = page_post(
        site, "/api/analyse", {"robot": {"preset": "four_mecanum"}, "wheel_speed_limit": limit}
    )
    assert r.status == 422
    err = r.json()["error"]
    assert err["field"] == "wheel_speed_limit"
    assert re.search(r"must be (between 0.001 and 100000 rad/s|at most 1e\+06)", err["message"])
    r = page_post(site, "/api/drive", {**DRIVE, "wheel_speed_limit": limit})
    assert r.status in (200, 422)
    assert page_post(site, "/api/analyse", {"robot": {"preset": "four_mecanum"}}).status == 200


# ------------------------------------------------------------- 8. a drive's work bounded
def test_controller_work_is_bounded_before_and_during_the_run():
    """The MPC attack is refused at once naming its fields; so is a decoupled window of 60 s
    at dt = 1 ms; a drive still running at the wall-clock limit is stopped and the lock
    released."""
    with serving() as (port, served):
        site = (port, served)
        t0 = time.monotonic()
        r = page_post(site, "/api/drive", MPC_ATTACK)
        assert time.monotonic() - t0 < 2.0
        assert r.status == 422 and r.json()["error"]["field"] == "controller"
        assert "controller.horizon = 500, controller.max_iter = 1e+06" in r.message
        assert "lower controller.horizon or controller.max_iter" in r.message
        wide = {
            **DRIVE,
            "dt": 0.001,
            "duration": 20,
            "controller": {"type": "decoupled", "heading_window": 60},
        }
        r = page_post(site, "/api/drive", wide)
        assert r.status == 422 and "controller.heading_window = 60" in r.message
        # timing waypoints happens before the run: their number is bounded first
        many = {
            **DRIVE,
            "wheel_speed_limit": 60,
            "target": {
                "type": "waypoints",
                "points": [{"x": 0.001 * i, "y": 0.0} for i in range(api.MAX_PAGE_WAYPOINTS + 1)],
            },
        }
        t0 = time.monotonic()
        r = page_post(site, "/api/drive", many)
        assert r.status == 422 and r.json()["error"]["field"] == "target.points"
        assert "at most 2000" in r.message and time.monotonic() - t0 < 2.0
        # the cap is the one the library's work model gives
        c = controller_from_mapping(MPC_ATTACK["controller"], Field("page", "controller"))
        assert step_work(c, 4, 0.01) == 300 + 70 + 1_000_000 * (500 * 7 + 500)
    # wall clock: a drive within the caps but slower than the limit (here 0.5 s) is stopped
    slow = {
        **DRIVE,
        "controller": {"type": "mpc", "horizon": 20, "max_iter": 500, "tolerance": 1e-12},
        "duration": 6,
        "target": {"type": "trajectory", "x": "cos(t)", "y": "sin(2*t)"},
        "wheel_speed_limit": 30,
    }
    with serving(drive_seconds=0.5) as site:
        # the same drive, short, first: the imports it needs (sympy, seconds on a loaded
        # machine) come before the clock that is checked only once the run has started
        assert page_post(site, "/api/drive", {**slow, "duration": 0.05}).status in (200, 422)
        t0 = time.monotonic()
        r = page_post(site, "/api/drive", slow)
        took = time.monotonic() - t0
        assert r.status == 422, r.body
        assert "ran longer than 0.5 s" in r.message
        assert took < 3.0, took
        assert page_post(site, "/api/drive", DRIVE).status == 200  # the lock was released


def _serve(*args):
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join(
            [str(ROOT / "src")]
            + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
        ),
    }
    proc = subprocess.Popen(
        [sys.executable, "-m", "omnikin", "serve", "--port", "0", *args],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    line = proc.stderr.readline().decode()
    m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
    assert m, line
    port = int(m.group(1))
    page = request(port, "GET", "/")
    token = re.search(rb'name="omnikin-token" content="([^"]+)"', page.body).group(1).decode()
    # one short drive first: the imports a trajectory drive needs (sympy: seconds on a loaded
    # machine) are done before the signal tests' long drive
    warm = request(
        port,
        "POST",
        "/api/drive",
        json.dumps(
            {
                **DRIVE,
                "duration": 0.1,
                "controller": {"type": "mpc", "horizon": 5},
                "target": {"type": "trajectory", "x": "cos(t)", "y": "sin(t)"},
            }
        ).encode(),
        {"Content-Type": "application/json", "X-Omnikin-Token": token},
    )
    assert warm.status == 200, warm.body
    return proc, port, token


def _long_drive(port, token):
    """A drive of several seconds (MPC at its iteration limit, within the caps) in a thread."""
    body = json.dumps(
        {
            **DRIVE,
            "controller": {"type": "mpc", "horizon": 20, "max_iter": 500, "tolerance": 1e-12},
            "duration": 6,
            "target": {"type": "trajectory", "x": "cos(t)", "y": "sin(2*t)"},
            "wheel_speed_limit": 30,
        }
    ).encode()
    out = {}

    def go():
        with contextlib.suppress(OSError, http.client.HTTPException):
            out["r"] = request(
                port,
                "POST",
                "/api/drive",
                body,
                {"Content-Type": "application/json", "X-Omnikin-Token": token},
            )

    t = threading.Thread(target=go, daemon=True)
    t.start()
    time.sleep(1.0)  # the drive is running
    return out


@pytest.mark.parametrize(
    "signals,busy",
    [
        ((signal.SIGTERM,), False),
        ((signal.SIGINT,), False),
        ((signal.SIGTERM,), True),
        ((signal.SIGINT,), True),
        ((signal.SIGINT, signal.SIGINT), True),
    ],
    ids=[
        "SIGTERM idle",
        "SIGINT idle",
        "SIGTERM in a drive",
        "SIGINT in a drive",
        "SIGINT twice in a drive",
    ],
)
def test_serve_stops_on_signals(signals, busy):
    """`omnikin serve` exits within seconds of SIGTERM or Ctrl-C, even with a drive running (the
    drive is stopped); a second Ctrl-C exits at once."""
    proc, port, token = _serve()
    try:
        if busy:
            _long_drive(port, token)
        t0 = time.monotonic()
        for sig in signals:
            proc.send_signal(sig)
            time.sleep(0.1)
        try:
            code = proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            raise AssertionError(
                f"still running 10 s after {signals}: {proc.communicate()[1].decode()[-2000:]}"
            ) from None
        took = time.monotonic() - t0
        # graceful: at most 3 s for answers in flight, the watchdog at 5 s (+ a loaded machine)
        assert took < (2.0 if len(signals) == 2 else 8.0), took
        assert code in (130, 143, -signal.SIGTERM), code
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stderr.close()


# ----------------------------------------------------------- 9. headers, slow clients, JSON
def test_every_answer_carries_the_security_headers(site):
    port, app = site
    answers = {
        "page": request(port, "GET", "/"),
        "script": request(port, "GET", "/static/app.js"),
        "style": request(port, "GET", "/static/style.css"),
        "404": request(port, "GET", "/nothing"),
        "static 404": request(port, "GET", "/static/../api.py"),
        "405": request(port, "GET", "/api/analyse"),
        "400 host": request(port, "GET", "/", None, {"Host": "evil.example"}),
        "415": request(port, "POST", "/api/analyse", b"{}", {"Content-Type": "text/plain"}),
        "403": request(port, "POST", "/api/analyse", b"{}", {"Content-Type": "application/json"}),
        "422": page_post(site, "/api/analyse", b"{"),
        "413": page_post(site, "/api/analyse", b" " * (api.MAX_BODY_BYTES + 1)),
        "200": page_post(site, "/api/robot", {"preset": "three_omni"}),
    }
    assert [a.status for a in answers.values()] == [
        200,
        200,
        200,
        404,
        404,
        405,
        400,
        415,
        403,
        422,
        413,
        200,
    ]
    for what, a in answers.items():
        for name, value in SECURITY.items():
            assert a.headers.get(name) == value, (what, name)
        csp = a.headers["content-security-policy"]
        assert "default-src 'self'" in csp and "frame-ancestors 'none'" in csp, what
        assert "unsafe" not in csp
    # uvicorn's own answer to a malformed request too
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(b"NOT HTTP AT ALL\r\n\r\n")
        raw = b""
        while chunk := s.recv(65536):
            raw += chunk
    head = raw.split(b"\r\n\r\n")[0].decode().lower()
    assert head.startswith("http/1.1 400") and "x-content-type-options: nosniff" in head
    assert "content-security-policy: default-src 'self'" in head
    # the page needs no inline script or style, nor a handler attribute
    html = (ROOT / "src/omnikin/web/static/index.html").read_text()
    assert re.findall(r"<script\b[^>]*>", html) == ['<script src="/static/app.js" defer>']
    assert not re.search(r"<style|\sstyle=|\son[a-z]+=", html)


def _cut_within(port, first: bytes, drip: bytes, seconds: float) -> float:
    """Send ``first``, then ``drip`` one byte every 0.2 s; the time until the server closes
    the connection (an AssertionError if it has not after ``seconds``)."""
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    t0 = time.monotonic()
    try:
        if first:
            s.sendall(first)
        s.settimeout(0.2)
        i = 0
        while time.monotonic() - t0 < seconds:
            try:
                if s.recv(65536) == b"":
                    return time.monotonic() - t0
            except TimeoutError:
                pass
            except OSError:
                return time.monotonic() - t0
            if i < len(drip):
                try:
                    s.send(drip[i : i + 1])
                except OSError:
                    return time.monotonic() - t0
                i += 1
        raise AssertionError(f"the slow client was not cut within {seconds} s")
    finally:
        s.close()


def test_slow_clients_are_cut():
    """A client sending its request one byte at a time (headers or body), or nothing at all,
    is disconnected at the request deadline; others are still served."""
    with serving(request_seconds=1.0, keep_alive_seconds=1.0) as (port, app):
        host = f"Host: 127.0.0.1:{port}\r\n".encode()
        assert _cut_within(port, b"", b"", 3.0) < 2.5  # silent
        assert (
            _cut_within(port, b"GET / HTTP/1.1\r\n", host + b"X-Slow: " + b"a" * 50, 3.0) < 2.5
        )  # slowloris
        head = (
            b"POST /api/analyse HTTP/1.1\r\n"
            + host
            + b"Content-Type: application/json\r\nX-Omnikin-Token: "
            + app.token.encode()
            + b"\r\nContent-Length: 400\r\n\r\n"
        )
        assert _cut_within(port, head, b'{"robot": ' + b" " * 300, 3.0) < 2.5  # slow body
        # idle keep-alive connections are closed too
        with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
            s.sendall(b"GET /favicon.ico HTTP/1.1\r\n" + host + b"\r\n")
            t0 = time.monotonic()
            data = b""
            while chunk := s.recv(65536):
                data += chunk
            assert data.startswith(b"HTTP/1.1 204") and time.monotonic() - t0 < 3.0
        assert request(port, "GET", "/api/initial").status == 200


@pytest.mark.parametrize(
    "text,field,match",
    [
        (
            b'{"duration": ' + b"9" * 5000 + b"}",
            "duration",
            r"^page: duration = an integer of 5000 digits: numbers on the page have at most 30 digits$",
        ),
        (
            b'{"robot": {"wheels": [{"x": -' + b"1" * 4300 + b"}]}}",
            "robot.wheels[0].x",
            r"= an integer of 4300 digits",
        ),
        (b'{"duration": NaN}', "duration", r"^page: duration = nan: must be a finite number$"),
        (b'{"dt": Infinity}', "dt", r"^page: dt = inf: must be a finite number$"),
        (b'{"dt": -Infinity}', "dt", r"= -inf: must be a finite number$"),
        (
            b'{"initial_pose": {"x": 1e999}}',
            "initial_pose.x",
            r"overflows a float: must be a finite",
        ),
    ],
    ids=["5000 digits", "4300 digits", "NaN", "Infinity", "-Infinity", "1e999"],
)
def test_huge_and_non_finite_numbers_are_refused_by_field(site, text, field, match):
    t0 = time.monotonic()
    r = page_post(site, "/api/drive", text)
    assert r.status == 422 and time.monotonic() - t0 < 2.0
    err = r.json()["error"]
    assert err["field"] == field and re.search(match, err["message"]), err["message"]
    assert "set_int_max_str_digits" not in err["message"]


def test_ctrl_c_is_not_swallowed_by_an_mpc_solve():
    """OSQP catches SIGINT while it solves; a drive's MPC in a worker thread (as in `omnikin
    serve`) swallowed every Ctrl-C that arrived mid-solve.  The MPC gives it back."""
    pytest.importorskip("osqp", reason="the mpc extra (pip install \"omnikin[mpc]\") is missing")
    from omnikin.control.mpc import MPCController

    robot = omnikin.presets.four_mecanum()
    law = MPCController(horizon=20, max_iter=500, tolerance=1e-12)  # every step at max_iter
    target = omnikin.TrajectoryTarget.from_expressions("cos(t)", "sin(2*t)")

    def run(duration):
        omnikin.simulate(
            robot, law, target, (0.3, 0, 0), duration=duration, dt=0.01, wheel_speed_limit=30.0
        )

    run(0.05)
    delays = []
    for _ in range(3):
        worker = threading.Thread(target=run, args=(3.0,), daemon=True)
        worker.start()
        time.sleep(0.5)
        t0 = time.monotonic()
        try:
            os.kill(os.getpid(), signal.SIGINT)
            while worker.is_alive():
                time.sleep(0.01)
            delays.append(None)
        except KeyboardInterrupt:
            delays.append(time.monotonic() - t0)
        finally:
            worker.join()
    # before the fix every one was lost (5 of 5 measured); OSQP still swallows one that lands
    # after its last check of the solve (once in a full-suite run), hence 2 of 3
    got = [d for d in delays if d is not None]
    assert len(got) >= 2 and max(got) < 1.0, delays
