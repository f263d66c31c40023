"""The designer's server without a browser: its numbers are the library's, and bad input gets the
same refusals as robot and scenario files (docs/web.md).  The browser test is tests/test_web.py."""

from __future__ import annotations

import base64
import contextlib
import doctest
import json
import math
import re
import socket
import threading
import time
import urllib.error
import urllib.request

import warnings

import numpy as np
import pytest
import strategies
from hypothesis import given, settings

import omnikin
from omnikin import presets
from omnikin.formats.robot_file import robot_from_mapping
from omnikin.errors import ConfigError
from omnikin.files import parse_yaml, read_yaml
from omnikin.formats.scenario import load_scenario
from omnikin.web import api

pytest.importorskip("starlette", reason="the web extra (pip install \"omnikin[web]\") is missing")
pytest.importorskip("uvicorn", reason="the web extra (pip install \"omnikin[web]\") is missing")

from omnikin.web.app import create_app


class Response:
    def __init__(self, status_code, headers, body):
        self.status_code, self.headers, self.content = status_code, headers, body
        self.text = body.decode("utf-8", "replace")

    def json(self):
        return json.loads(self.content)


class Client:
    """A tiny HTTP client for the server under test (urllib; 127.0.0.1 only)."""

    def __init__(self, port, token=""):
        self.base = f"http://127.0.0.1:{port}"
        self.token = token

    def request(self, method, path, content=None, headers=None):
        req = urllib.request.Request(
            self.base + path, data=content, method=method, headers=headers or {}
        )
        try:
            with urllib.request.urlopen(req, timeout=60) as resp:
                return Response(
                    resp.status, {k.lower(): v for k, v in resp.headers.items()}, resp.read()
                )
        except urllib.error.HTTPError as exc:
            return Response(exc.code, {k.lower(): v for k, v in exc.headers.items()}, exc.read())

    def get(self, path, headers=None):
        return self.request("GET", path, headers=headers)

    def post(self, path, content, headers=None):
        """A POST as the page sends it (JSON, the page's token), unless ``headers`` say other."""
        sent = {
            "Content-Type": "application/json",
            "X-Omnikin-Token": self.token,
            **(headers or {}),
        }
        return self.request(
            "POST", path, content.encode() if isinstance(content, str) else content, headers=sent
        )


@contextlib.contextmanager
def running(app):
    """``app`` served by uvicorn on a free 127.0.0.1 port in a thread; always shut down."""
    import uvicorn

    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    sock.bind(("127.0.0.1", 0))
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    try:
        deadline = time.monotonic() + 10
        while not server.started:
            assert time.monotonic() < deadline, "the server did not start"
            time.sleep(0.01)
        yield Client(sock.getsockname()[1], getattr(app, "token", ""))
    finally:
        server.should_exit = True
        thread.join(10)
        sock.close()


@pytest.fixture(scope="module")
def client():
    with running(create_app()) as c:
        yield c


def wheel(x, y, alpha_deg, beta_deg=0.0, radius=0.05):
    return {"x": x, "y": y, "alpha_deg": alpha_deg, "beta_deg": beta_deg, "radius": radius}


def ring(n, size=0.5):
    """n omni wheels on a circle, driving tangentially (omnidirectional for n >= 3)."""
    return {
        "wheels": [
            wheel(
                size * math.cos(2 * math.pi * i / n),
                size * math.sin(2 * math.pi * i / n),
                math.degrees(2 * math.pi * i / n) + 90,
            )
            for i in range(n)
        ]
    }


#: three omni wheels all driving along x: nothing senses a sideways motion (rank 2)
DEGENERATE = {"wheels": [wheel(0.5, 0.1, 0), wheel(-0.5, 0.2, 0), wheel(0.0, 0.5, 0)]}


def post(client, path, body):
    return client.post(path, body if isinstance(body, (bytes, str)) else json.dumps(body))


def upload(client, raw):
    """An upload as the page sends it: the file's contents in base64, in JSON."""
    if isinstance(raw, str):
        raw = raw.encode()
    return post(client, "/api/upload", {"content_base64": base64.b64encode(raw).decode()})


# ---------------------------------------------------------------------------- the numbers
@pytest.mark.parametrize("name", ["three_omni", "four_mecanum", "six_omni"])
def test_analysis_is_the_librarys(client, name):
    robot = presets.PRESETS[name]()
    twist = [0.4, -0.3, 0.7]
    r = post(
        client,
        "/api/analyse",
        {
            "robot": {"preset": name},
            "theta_deg": 30,
            "twist": dict(zip(("vx", "vy", "omega"), twist)),
            "wheel_speed_limit": 40,
        },
    )
    assert r.status_code == 200
    out = r.json()
    assert out["rank"] == 3 and out["controllable"] is True
    assert out["condition_number"] == pytest.approx(robot.condition_number, rel=1e-12)
    np.testing.assert_allclose(out["G"], robot.inverse_jacobian(math.radians(30)), atol=1e-12)
    u = robot.body_wheel_speeds(twist)
    np.testing.assert_allclose(out["wheel_speeds"]["u"], u, atol=1e-12)
    assert out["wheel_speeds"]["peak"] == pytest.approx(np.max(np.abs(u)), abs=1e-12)
    assert out["wheel_speeds"]["scale"] == pytest.approx(min(1.0, 40 / np.max(np.abs(u))))
    region = omnikin.feasible_region(robot, 40.0)
    np.testing.assert_allclose(
        out["feasible"]["polygon"], region.translation_polygon(0.7), atol=1e-12
    )
    angles = np.radians(out["feasible"]["directions_deg"])
    np.testing.assert_allclose(out["feasible"]["top_speed"], region.top_speed(angles), atol=1e-12)
    assert out["feasible"]["top_spin"] == pytest.approx(region.max_rotation_rate, abs=1e-12)
    assert out["wheel_speeds"]["twist_scale_to_limit"] == pytest.approx(
        robot.max_speed(twist, 40.0), rel=1e-12
    )


@settings(max_examples=60)
@given(robot=strategies.robots(), twist=strategies.velocities(), theta=strategies.headings())
def test_any_robot_round_trips_through_the_page(robot, twist, theta):
    """For any valid robot: the page's table is the robot (to the 12 digits it shows), its
    analysis is the library's, and its robot file reads back as the same robot."""
    table = api.robot_table(robot)
    body = {
        "robot": table,
        "theta_deg": math.degrees(theta),
        "twist": dict(zip(("vx", "vy", "omega"), (float(v) for v in twist))),
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = api.analyse(body)
        again = robot_from_mapping(table)
        back = robot_from_mapping(parse_yaml(api.robot_yaml(table)))
    scale = np.max(np.abs(robot.body_jacobian))
    np.testing.assert_allclose(again.body_jacobian, robot.body_jacobian, atol=1e-9 * scale)
    np.testing.assert_allclose(
        out["G"], again.inverse_jacobian(math.radians(math.degrees(theta))), atol=1e-12 * scale
    )
    np.testing.assert_allclose(
        out["wheel_speeds"]["u"],
        again.body_wheel_speeds(twist),
        atol=1e-12 * scale * (1 + np.max(np.abs(twist))),
    )
    assert back == again
    assert out["rank"] == 3


def test_a_twist_over_the_limit_is_flagged(client):
    out = post(
        client,
        "/api/analyse",
        {"robot": {"preset": "four_mecanum"}, "twist": {"vx": 5.0}, "wheel_speed_limit": 60},
    ).json()
    ws = out["wheel_speeds"]
    assert ws["peak"] == pytest.approx(100.0) and ws["within_limit"] is False
    assert ws["scale"] == pytest.approx(0.6) and ws["twist_scale_to_limit"] == pytest.approx(0.6)


def test_drawing_is_to_scale(client):
    """Each wheel outline is 2r long along α; the rollers slide along α + 90° + β."""
    out = post(client, "/api/analyse", {"robot": {"preset": "four_mecanum"}}).json()
    for w, spec in zip(out["drawing"]["wheels"], out["robot"]["wheels"]):
        p = np.array(w["outline"])
        assert np.linalg.norm(p[0] - p[1]) == pytest.approx(2 * spec["radius"])
        assert np.mean(p, axis=0) == pytest.approx([spec["x"], spec["y"]])
        a, b = (np.array(end) for end in w["rollers"][0])
        slide = math.radians(spec["alpha_deg"] + 90 + spec["beta_deg"])
        d = (b - a) / np.linalg.norm(b - a)
        assert abs(d @ [math.cos(slide), math.sin(slide)]) == pytest.approx(1.0)


def test_degenerate_layout_is_refused_with_its_lost_motion_and_still_drawn(client):
    r = post(client, "/api/analyse", {"robot": DEGENERATE})
    assert r.status_code == 422
    out = r.json()
    assert "not omnidirectional (rank G = 2 < 3)" in out["error"]["message"]
    assert out["error"]["kind"] == "GeometryError" and out["error"]["wheels"] == [0, 1, 2]
    assert out["rank"] == 2 and out["condition_number"] is None
    assert out["lost_motions"] == ["cannot translate along the body direction (0, -1) [-90 deg]"]
    assert len(out["drawing"]["wheels"]) == 3


def test_drive_is_simulate(client):
    body = {
        "robot": {"preset": "four_mecanum"},
        "controller": {"type": "pi", "kp": 0.8, "ki": 0.4},
        "target": {"type": "static", "x": 1.0, "y": -2.0, "theta_deg": 90},
        "initial_pose": {"x": 0.2, "y": 0.2, "theta_deg": -30},
        "duration": 12,
        "dt": 0.01,
        "wheel_speed_limit": 60,
    }
    r = post(client, "/api/drive", body)
    assert r.status_code == 200
    out = r.json()
    ref = omnikin.simulate(
        presets.four_mecanum(),
        omnikin.PIController(0.8, 0.4),
        omnikin.StaticTarget((1.0, -2.0, math.radians(90))),
        (0.2, 0.2, math.radians(-30)),
        12,
        0.01,
        wheel_speed_limit=60,
    )
    assert out["steps"] == ref.t.size == 1200
    assert len(out["t"]) == api.MAX_FRAMES  # frames 0, 2, 4, ... of the run
    idx = np.round(np.array(out["t"]) / 0.01).astype(int)
    np.testing.assert_allclose(out["pose"], ref.pose[idx], atol=1e-12)
    np.testing.assert_allclose(out["t"], ref.t[idx], atol=1e-12)
    assert out["metrics"]["settling_time"] == pytest.approx(ref.metrics().settling_time)


DRIVES = {
    "moving, exponential, euler": (
        {"type": "trajectory", "x": "2*cos(0.5*t)", "y": "2*sin(0.5*t)"},
        {"type": "exponential", "gain": 1.5},
        "euler",
        None,
        lambda: omnikin.TrajectoryTarget.from_expressions(x="2*cos(0.5*t)", y="2*sin(0.5*t)"),
        lambda: omnikin.ExponentialController(1.5),
    ),
    "paper target, P-I, limited": (
        {"type": "paper", "name": "six_omni"},
        {"type": "pi", "kp": 0.8, "ki": 0.4},
        "exact",
        40.0,
        lambda: omnikin.paper_moving_target("six_omni"),
        lambda: omnikin.PIController(0.8, 0.4),
    ),
}


@pytest.mark.parametrize(
    "target,controller,integrator,limit,make_target,make_controller",
    DRIVES.values(),
    ids=DRIVES.keys(),
)
def test_moving_drives_are_simulate(
    client, target, controller, integrator, limit, make_target, make_controller
):
    body = {
        "robot": {"preset": "six_omni"},
        "controller": controller,
        "target": target,
        "initial_pose": {"x": 1, "y": 0, "theta_deg": 0},
        "duration": 5,
        "dt": 0.01,
        "integrator": integrator,
    }
    if limit is not None:
        body["wheel_speed_limit"] = limit
    out = post(client, "/api/drive", body).json()
    ref = omnikin.simulate(
        presets.six_omni(),
        make_controller(),
        make_target(),
        (1, 0, 0),
        5,
        0.01,
        integrator=integrator,
        wheel_speed_limit=limit,
    )
    idx = np.round(np.array(out["t"]) / 0.01).astype(int)
    np.testing.assert_allclose(out["pose"], ref.pose[idx], atol=1e-12)
    np.testing.assert_allclose(out["reference"], ref.reference[idx], atol=1e-12)
    np.testing.assert_allclose(
        out["peak_u"], np.max(np.abs(ref.wheel_speeds), axis=1)[idx], atol=1e-12
    )
    assert out["wheel_speed_limit"] == limit


def test_long_drive_is_sent_back_with_a_bounded_number_of_frames(client):
    body = {
        "robot": {"preset": "three_omni"},
        "controller": {"type": "exponential", "gain": 1},
        "target": {"type": "trajectory", "x": "cos(t)", "y": "sin(t)"},
        "initial_pose": {"x": 0, "y": 0},
        "duration": 20,
        "dt": 0.001,
    }
    out = post(client, "/api/drive", body).json()
    assert out["steps"] == 20_000 and len(out["t"]) == api.MAX_FRAMES
    assert out["t"][0] == 0 and out["t"][-1] == pytest.approx(19.999)


# ------------------------------------------------------------------------- files in and out
def test_robot_yaml_reads_back_as_the_same_robot(client, tmp_path):
    table = api.robot_table(presets.four_mecanum())
    r = post(client, "/api/robot", table)
    assert r.status_code == 200 and r.headers["content-type"].startswith("application/yaml")
    path = tmp_path / "robot.yaml"
    path.write_text(r.text, encoding="utf-8")
    assert omnikin.load_robot(path) == robot_from_mapping(table)


def test_scenario_yaml_runs_like_the_page(client, tmp_path):
    body = {
        "robot": ring(5),
        "controller": {"type": "exponential", "gain": 0.8},
        "target": {"type": "static", "x": 1, "y": 1, "theta_deg": 45},
        "initial_pose": {"x": 0, "y": 0, "theta_deg": 0},
        "duration": 4,
        "dt": 0.02,
    }
    path = tmp_path / "scenario.yaml"
    path.write_text(post(client, "/api/scenario", body).text, encoding="utf-8")
    run = load_scenario(path).run()
    assert run.t.size == 200 <= api.MAX_FRAMES
    np.testing.assert_allclose(
        post(client, "/api/drive", body).json()["pose"], run.pose, atol=1e-12
    )


def test_upload_reads_a_robot_file(client):
    from pathlib import Path

    raw = (Path(__file__).resolve().parents[1] / "examples/robots/mixed_hybrid.yaml").read_bytes()
    out = upload(client, raw).json()
    assert out["robot"]["name"] == "hybrid-mecanum-omni"
    assert [w["radius"] for w in out["robot"]["wheels"]] == [0.05, 0.04, 0.04, 0.05]


def test_upload_of_a_degenerate_robot_loads_its_table_with_the_error(client):
    text = "wheels:\n" + "".join(
        f"  - {{x: {w['x']}, y: {w['y']}, alpha_deg: 0, beta_deg: 0, radius: 0.05}}\n"
        for w in DEGENERATE["wheels"]
    )
    out = upload(client, text).json()
    assert len(out["robot"]["wheels"]) == 3 and "rank G = 2" in out["error"]


# ------------------------------------------------------------------------------ bad input
HOSTILE = {
    "alias bomb": "a: &a [1, 1]\nb: &b [*a, *a]\nc: [*b, *b]\n",
    "object tag": "wheels: !!python/object/apply:os.system ['echo hacked']\n",
    "duplicate key": "wheels: []\nwheels: []\n",
    "deep nesting": "a: " + "[" * 100 + "]" * 100 + "\n",
    "not utf-8": b"wheels: \xff\xfe\n",
    "not yaml": "wheels: [\n",
    "a list": "- 1\n- 2\n",
}


@pytest.mark.parametrize("text", HOSTILE.values(), ids=HOSTILE.keys())
def test_hostile_upload_gets_the_command_lines_refusal(client, tmp_path, text):
    path = tmp_path / "robot.yaml"
    (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
    try:
        robot_from_mapping(read_yaml(path), str(path))
    except ConfigError as exc:
        cli_message = str(exc).removeprefix(f"{path}: ")
    r = upload(client, text)
    assert r.status_code == 422
    assert r.json()["error"]["message"] == f"upload: {cli_message}"
    assert "hacked" not in r.text or "echo hacked" in cli_message


def test_a_10_mb_upload_is_refused_and_the_server_keeps_serving(client):
    body = json.dumps({"content_base64": base64.b64encode(b"a" * 10_000_000).decode()})
    r = post(client, "/api/upload", body)
    assert r.status_code == 413
    assert r.json()["error"]["message"] == (
        f"upload: the request is {len(body)} bytes; the limit is {api.MAX_BODY_BYTES} bytes"
    )
    assert client.get("/api/initial").status_code == 200
    # a file just over the limit fits in a request, and is refused as a file
    r = upload(client, b"a" * (api.MAX_UPLOAD_BYTES + 1))
    assert r.status_code == 422
    assert r.json()["error"]["message"] == (
        f"upload: file is {api.MAX_UPLOAD_BYTES + 1} bytes; the limit is {api.MAX_UPLOAD_BYTES} "
        f"bytes"
    )


def test_read_upload_refuses_a_large_file_before_parsing():
    with pytest.raises(ConfigError, match=r"^upload: file is 2000000 bytes; the limit is"):
        api.read_upload(b"[" * 10, size=2_000_000)


BAD_ROBOTS = {
    "1000 wheels": (
        {"wheels": [wheel(i, 0, 90) for i in range(1000)]},
        "wheels",
        r"wheels: has 1000 entries; at most 64 are accepted",
    ),
    "NaN position": (
        '{"wheels": [{"x": NaN, "y": 0, "alpha_deg": 0, "beta_deg": 0, "radius": 0.05}, {}, {}]}',
        "wheels[0].x",
        r"= nan: must be a finite number",
    ),
    "Infinity radius": (
        '{"wheels": [{"x": 0, "y": 0, "alpha_deg": 0, "beta_deg": 0, "radius": Infinity}, {}, {}]}',
        "wheels[0].radius",
        r"finite number",
    ),
    "text for a number": (
        {"wheels": [wheel("abc", 0, 0)] * 3},
        "wheels[0].x",
        r"wheels\[0\].x = a string of 3 characters: must be a number",
    ),
    "absurd size": ({"wheels": [wheel(1e9, 0, 0)] * 3}, "wheels[0].x", r"at most 1000"),
    "negative radius": (
        {"wheels": [wheel(0, 0, 0), wheel(1, 0, 0, radius=-0.05), wheel(0, 1, 90)]},
        "wheels[1].radius",
        r"must be > 0",
    ),
    "beta 90": (
        {"wheels": [wheel(0, 0, 0, 90), wheel(1, 0, 0), wheel(0, 1, 90)]},
        "wheels[0]",
        r"wheels\[0\]: .*beta",
    ),
    "wheels on top of each other": (
        {"wheels": [wheel(0, 0, 0), wheel(0, 0, 90), wheel(0, 1, 0)]},
        None,
        r"W1 and W2 are both at \(0, 0\) m",
    ),
    "unknown key": (
        {"wheels": [{**wheel(0, 0, 0), "path": "/etc/passwd"}] * 3},
        "wheels[0].path",
        r"unknown key",
    ),
    "two wheels": ({"wheels": [wheel(0, 0, 0), wheel(1, 0, 0)]}, "wheels", r"at least 3 entries"),
}


@pytest.mark.parametrize("robot,field,match", BAD_ROBOTS.values(), ids=BAD_ROBOTS.keys())
def test_bad_robot_is_refused_per_field(client, robot, field, match):
    body = ('{"robot": %s}' % robot) if isinstance(robot, str) else {"robot": robot}
    r = post(client, "/api/analyse", body)
    assert r.status_code == 422
    err = r.json()["error"]
    assert err["message"].startswith("page: ")
    assert err["field"] == field
    assert re.search(match, err["message"]), err["message"]
    assert client.get("/api/initial").status_code == 200


BAD_SETTINGS = {
    "twist text": ({"twist": {"vx": "fast"}}, "twist.vx", "must be a number"),
    "twist absurd": ({"twist": {"omega": 1e300}}, "twist.omega", "at most 1000"),
    "zero limit": ({"wheel_speed_limit": 0}, "wheel_speed_limit", "must be > 0"),
    "twist list": ({"twist": []}, "twist", "must be a mapping"),
    "theta NaN": (
        '{"robot": {"preset": "three_omni"}, "theta_deg": NaN}',
        "theta_deg",
        "finite number",
    ),
    "unknown key": ({"robot_file": "/etc/passwd"}, "robot_file", "unknown key"),
}


@pytest.mark.parametrize("extra,field,match", BAD_SETTINGS.values(), ids=BAD_SETTINGS.keys())
def test_bad_settings_are_refused_per_field(client, extra, field, match):
    body = extra if isinstance(extra, str) else {"robot": {"preset": "three_omni"}, **extra}
    err = post(client, "/api/analyse", body).json()["error"]
    assert err["field"] == field and match in err["message"]


BAD_DRIVES = {
    "too many steps": (
        {"duration": 1000, "dt": 0.001},
        "dt",
        r"1e\+06 steps; a drive on the page may have at most 20000",
    ),
    "too many wheel-steps": (
        {"robot": ring(64), "duration": 100, "dt": 0.01},
        "dt",
        r"10000 steps × 64 wheels = 640000 wheel-steps; .* at most 400000",
    ),
    "a file name": (
        {"robot": "../robots/three_omni.yaml"},
        "robot",
        r"must be an inline robot mapping \(the page cannot name files\)",
    ),
    "unstable gain": (
        {"controller": {"type": "exponential", "gain": 500}},
        "controller",
        r"diverges",
    ),
    "hostile expression": (
        {"target": {"type": "trajectory", "x": "__import__('os')", "y": "0"}},
        "target.x",
        r"not an allowed",
    ),
    "NaN duration": ('NaN', "duration", r"finite number"),
    "bad controller": ({"controller": {"type": "bang-bang"}}, "controller.type", r"one of"),
}


@pytest.mark.parametrize("change,field,match", BAD_DRIVES.values(), ids=BAD_DRIVES.keys())
def test_bad_drive_is_refused_before_it_runs(client, change, field, match):
    body = {
        "robot": {"preset": "three_omni"},
        "controller": {"type": "exponential", "gain": 0.8},
        "target": {"type": "static", "x": 1, "y": 0},
        "initial_pose": {"x": 0, "y": 0},
        "duration": 10,
        "dt": 0.01,
    }
    if change == "NaN":
        text = json.dumps(body).replace('"duration": 10', '"duration": NaN')
        r = post(client, "/api/drive", text)
    else:
        r = post(client, "/api/drive", {**body, **change})
    assert r.status_code == 422
    err = r.json()["error"]
    assert err["field"] == field and re.search(match, err["message"]), err["message"]


def test_a_drives_robot_errors_name_the_wheel(client):
    body = {
        "robot": {"wheels": [wheel(0, 0, 0), wheel(1, 0, 0, radius=0), wheel(0, 1, 90)]},
        "controller": {"type": "exponential", "gain": 0.8},
        "target": {"type": "static", "x": 1, "y": 0},
        "initial_pose": {"x": 0, "y": 0},
        "duration": 1,
        "dt": 0.01,
    }
    err = post(client, "/api/drive", body).json()["error"]
    assert err["field"] == "robot.wheels[1].radius" and err["wheels"] == [1]
    assert err["message"] == "page: robot.wheels[1].radius = 0: must be > 0"


def test_one_drive_at_a_time():
    """A second drive while one runs is answered 'busy' at once (the cost of the server is
    bounded by one drive), and the next one runs."""
    started, release = threading.Event(), threading.Event()

    def slow_drive(data, **limits):
        started.set()
        release.wait(10)
        return {"ok": True}

    body = json.dumps({"anything": 1})
    from unittest import mock

    with mock.patch.object(api, "drive", slow_drive), running(create_app()) as c:
        first = {}
        t = threading.Thread(target=lambda: first.update(r=c.post("/api/drive", body)))
        t.start()
        assert started.wait(10)
        busy = c.post("/api/drive", body)
        release.set()
        t.join(10)
        assert busy.status_code == 429 and "another drive is running" in busy.text
        assert first["r"].status_code == 200
        assert c.post("/api/drive", body).status_code == 200


def test_cli_serve_refuses_a_port_in_use(capsys):
    from omnikin.cli import main

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM, socket.IPPROTO_TCP) as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        assert main(["serve", "--port", str(busy.getsockname()[1])]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == "omnikin: error: Address already in use"


def test_requests_that_are_not_json_are_refused(client):
    for body, match in (
        (b"{", "not valid JSON"),
        (b"\xff", "not UTF-8"),
        (b"[" * 100_000 + b"]" * 100_000, "nested too deeply|not valid JSON"),
        (b"1" * 5000, "an integer of 5000 digits: numbers on the page have at most 30 digits"),
    ):
        r = post(client, "/api/analyse", body)
        assert r.status_code == 422
        assert re.search(match, r.json()["error"]["message"])


def test_other_host_names_are_refused(client):
    assert client.get("/api/initial", headers={"Host": "evil.example"}).status_code == 400
    assert client.get("/api/initial", headers={"Host": "localhost"}).status_code == 200
    with pytest.raises(ValueError, match="wildcards are never accepted"):
        create_app(allowed_hosts=["*"])


def test_page_and_assets_are_served_with_a_strict_policy(client):
    r = client.get("/")
    assert r.status_code == 200 and "omnikin designer" in r.text
    assert "default-src 'self'" in r.headers["content-security-policy"]
    assert client.get("/static/app.js").status_code == 200
    assert client.get("/static/../api.py").status_code == 404


@pytest.mark.parametrize(
    "message,field",
    [
        ("page: wheels[2].radius = -0.05: must be > 0", "wheels[2].radius"),
        ("page: wheels[0]: give alpha_deg or alpha_rad, not both", "wheels[0]"),
        ("page: controller.gain = 'a': must be a number", "controller.gain"),
        ("page: wheels W1 and W2 are both at (0, 0) m", None),
        ("page: robot is not omnidirectional (rank G = 2 < 3): ...", None),
        ("upload: line 2, column 4: aliases", None),
    ],
    ids=["wheel field", "wheel", "scenario field", "geometry", "rank", "other source"],
)
def test_field_of_error_messages(message, field):
    assert api.field_of(message) == field


def test_api_docstring_examples():
    assert doctest.testmod(api, optionflags=doctest.NORMALIZE_WHITESPACE).failed == 0


def test_cli_serve_needs_the_web_extra(monkeypatch, capsys):
    import sys

    from omnikin.cli import main

    monkeypatch.setitem(sys.modules, "starlette", None)
    assert main(["serve"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("omnikin: error: omnikin serve needs Starlette and uvicorn")
    assert err.endswith('install them with `pip install "omnikin[web]"`') and "\n" not in err


def test_cli_serve_refuses_a_missing_robot_file(tmp_path, capsys):
    from omnikin.cli import main

    assert main(["serve", str(tmp_path / "nope.yaml")]) == 2
    assert "nope.yaml: cannot read" in capsys.readouterr().err


def test_import_omnikin_does_not_import_the_web_stack():
    import subprocess
    import sys

    code = (
        "import sys, omnikin, omnikin.web, omnikin.web.api; "
        "print(sorted(m for m in ('starlette', 'uvicorn') if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env={**__import__("os").environ},
    )
    assert out.stdout.strip() == "[]"
