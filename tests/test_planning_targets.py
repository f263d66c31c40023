"""Waypoint and recorded-path targets, in Python and in scenario files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import omnikin
from omnikin import ConfigError, RecordedTarget, SimulationError
from omnikin.planning import recorded as recorded_module
from omnikin.planning import target_from_planning_mapping
from omnikin.formats.schema import Field

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "examples" / "scenarios"


def _csv(tmp_path, text, name="path.csv"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


# ------------------------------------------------------------------ recorded target
def test_recorded_cubic_is_reproduced_with_its_derivative(tmp_path):
    t = np.linspace(0.0, 2.0, 9)
    x, y, th = t**3 - t, 0.5 * t**2, 0.3 * t
    p = _csv(
        tmp_path,
        "t,x,y,theta\n"
        + "".join(
            f"{float(a)!r},{float(b)!r},{float(c)!r},{float(d)!r}\n"
            for a, b, c, d in zip(t, x, y, th)
        ),
    )
    target = RecordedTarget.from_csv(p)
    q = np.linspace(0.0, 2.0, 57)
    pose, vel = target.evaluate(q)
    # a not-a-knot cubic spline reproduces a cubic exactly
    assert np.allclose(pose[:, 0], q**3 - q, atol=1e-12)
    assert np.allclose(vel[:, 0], 3 * q**2 - 1, atol=1e-11)
    assert np.allclose(vel[:, 1], q, atol=1e-12)
    assert np.allclose(vel[:, 2], 0.3, atol=1e-12)
    before, after = target.evaluate([-1.0, 5.0])
    assert np.allclose(before[0], [0, 0, 0]) and np.allclose(after, 0.0)


def test_recorded_heading_is_unwrapped(tmp_path):
    t = np.arange(0, 40) * 0.1
    th = np.arctan2(np.sin(2 * t), np.cos(2 * t))  # wrapped, as logged
    p = _csv(
        tmp_path,
        "t,x,y,theta\n" + "".join(f"{float(a)!r},0,0,{float(b)!r}\n" for a, b in zip(t, th)),
    )
    pose, vel = RecordedTarget.from_csv(p).evaluate(t)
    assert np.allclose(pose[:, 2], 2 * t, atol=1e-9)
    assert np.allclose(vel[5:-5, 2], 2.0, atol=1e-3)


@pytest.mark.parametrize(
    "text, match",
    [
        ("time,x,y,theta\n0,0,0,0\n1,1,0,0\n", r"line 1: expected the header t,x,y,theta"),
        ("t,x,y,theta\n0,0,0,0\n", r"1 sample\(s\): a recorded path needs at least 2"),
        ("t,x,y,theta\n0,0,0,0\n1,1,0\n", r"line 3: expected 4 values \(t,x,y,theta\), found 3"),
        (
            "t,x,y,theta\n0,0,0,0\n1,__import__('os'),0,0\n",
            r"line 3, column x: not a decimal number",
        ),
        ("t,x,y,theta\n0,0,0,0\n1,nan,0,0\n", r"line 3, column x: not a decimal number"),
        ("t,x,y,theta\n0,0,0,0\n1,1e999,0,0\n", r"line 3, column x: must be a finite number"),
        ("t,x,y,theta\n0,0,0,0\n1,1,0,0\n\n1,2,0,0\n", r"line 5: t = 1.0 s does not increase"),
        ("t,x,y,theta\n0,0,0,0\n2,1,0,0\n1,2,0,0\n", r"line 4: t = 1.0 s does not increase"),
    ],
    ids=["header", "one-sample", "short-row", "code", "nan", "huge", "repeated-t", "decreasing-t"],
)
def test_recorded_bad_files(tmp_path, text, match):
    p = _csv(tmp_path, text)
    with pytest.raises(ConfigError, match=match) as err:
        RecordedTarget.from_csv(p)
    assert "__import__" not in str(err.value)  # never echoed
    assert str(p) in str(err.value)


def test_recorded_refuses_non_files_big_files_and_binary(tmp_path, monkeypatch):
    with pytest.raises(ConfigError, match=r"not a regular file"):
        RecordedTarget.from_csv(tmp_path)
    with pytest.raises(ConfigError, match=r"no such file"):
        RecordedTarget.from_csv(tmp_path / "missing.csv")
    big = _csv(tmp_path, "t,x,y,theta\n" + "0,0,0,0\n" * 100)
    monkeypatch.setattr(recorded_module, "MAX_CSV_BYTES", 100)
    with pytest.raises(ConfigError, match=r"file is \d+ bytes; the limit is 100 bytes"):
        RecordedTarget.from_csv(big)
    monkeypatch.undo()
    raw = tmp_path / "bin.csv"
    raw.write_bytes(b"t,x,y,theta\n\xff\xfe\n")
    with pytest.raises(ConfigError, match=r"not UTF-8 text"):
        RecordedTarget.from_csv(raw)


def test_recorded_from_arrays_checks_times():
    with pytest.raises(SimulationError, match=r"t\[2\] = 1.0: times must increase strictly"):
        RecordedTarget([0.0, 1.0, 1.0], np.zeros((3, 3)))
    with pytest.raises(SimulationError, match=r"expected \(K,\) and \(K, 3\)"):
        RecordedTarget([0.0, 1.0], np.zeros((2, 2)))


# ------------------------------------------------------------------ scenario files
def test_example_waypoint_scenario_runs_within_the_wheel_limit():
    sc = omnikin.load_scenario(SCENARIOS / "waypoints_four_mecanum.yaml")
    assert isinstance(sc.target, omnikin.Trajectory)
    assert sc.target.duration < sc.duration
    res = sc.run()
    assert np.abs(res.wheel_speeds).max() <= 60.0 * (1 + 1e-9)
    assert np.linalg.norm(res.pose[-1, :2] - [0.5, 2.0]) < 1e-3


def test_example_recorded_scenario_runs():
    sc = omnikin.load_scenario(SCENARIOS / "recorded_three_omni.yaml")
    assert isinstance(sc.target, RecordedTarget)
    res = sc.run()
    assert np.linalg.norm(res.pose[-1, :2] - res.reference[-1, :2]) < 1e-3


def _scenario(tmp_path, target_yaml, extra="wheel_speed_limit: 60\n"):
    p = tmp_path / "s.yaml"
    p.write_text(
        f"robot: {ROOT / 'examples/robots/four_mecanum.yaml'}\n"
        f"controller: {{type: exponential, gain: 1.0}}\n"
        f"target: {target_yaml}\n"
        f"initial_pose: {{x: 0, y: 0}}\nduration: 5\ndt: 0.01\n{extra}",
        encoding="utf-8",
    )
    return p


@pytest.mark.parametrize(
    "target, extra, match",
    [
        (
            "{type: waypoints, points: [{x: 0, y: 0}, {x: 1, y: 0}]}",
            "",
            r"s.yaml: target: type waypoints is timed by the wheel limits: the scenario needs "
            r"wheel_speed_limit",
        ),
        (
            "{type: waypoints, points: [{x: 0, y: 0}]}",
            None,
            r"target.points = .*at least 2 entries",
        ),
        (
            "{type: waypoints, points: [{x: 0, y: 0, theta_deg: 0}, {x: 1, y: 0}]}",
            None,
            r"target.points\[1\]: give a heading \(theta_deg or theta_rad\) for every point or for none",
        ),
        (
            "{type: waypoints, points: [{x: 0, y: 0}, {x: 1, y: 0}, {x: 1, y: 0}]}",
            None,
            r"target: points\[2\] repeats points\[1\]",
        ),
        (
            "{type: waypoints, points: [{x: 0, y: 0}, {x: 1, y: 0}], speed: 3}",
            None,
            r"target.speed: unknown key",
        ),
        (
            "{type: waypoints, points: [{x: 0, y: 0}, {x: 1, y: 0}], wheel_acceleration_limit: -1}",
            None,
            r"target.wheel_acceleration_limit = -1: must be > 0",
        ),
        (
            "{type: waypoints, points: [{x: 0, y: .nan}, {x: 1, y: 0}]}",
            None,
            r"target.points\[0\].y = nan: must be a finite number",
        ),
        ("{type: recorded, file: missing.csv}", None, r"target.file: .*missing.csv: no such file"),
        ("{type: recorded}", None, r"target: missing required key 'file'"),
    ],
    ids=[
        "no-limit",
        "one-point",
        "mixed-headings",
        "repeated",
        "unknown-key",
        "bad-accel",
        "nan",
        "missing-file",
        "no-file",
    ],
)
def test_scenario_planning_target_errors(tmp_path, target, extra, match):
    p = _scenario(tmp_path, target, "wheel_speed_limit: 60\n" if extra is None else extra)
    with pytest.raises(ConfigError, match=match):
        omnikin.load_scenario(p)


def test_scenario_recorded_path_is_relative_to_the_scenario(tmp_path):
    (tmp_path / "paths").mkdir()
    _csv(tmp_path / "paths", "t,x,y,theta\n0,0,0,0\n1,1,0,0\n2,2,0,0\n", "lap.csv")
    sc = omnikin.load_scenario(_scenario(tmp_path, "{type: recorded, file: paths/lap.csv}"))
    assert sc.target.evaluate([1.0])[0][0, 0] == pytest.approx(1.0, abs=1e-12)
    _csv(tmp_path / "paths", "t,x,y,theta\n0,0,0,0\n1,1,0,0\n1,2,0,0\n", "bad.csv")
    with pytest.raises(ConfigError, match=r"s.yaml: target.file: .*bad.csv: line 4: t = 1.0 s"):
        omnikin.load_scenario(_scenario(tmp_path, "{type: recorded, file: paths/bad.csv}"))


def test_waypoints_mapping_with_headings_and_tangent():
    robot = omnikin.presets.four_mecanum()
    f = Field("s.yaml", "target")
    poses = target_from_planning_mapping(
        {
            "type": "waypoints",
            "points": [{"x": 0, "y": 0, "theta_deg": 0}, {"x": 0, "y": 0, "theta_deg": 90}],
        },
        f,
        robot,
        60.0,
        None,
    )
    assert poses.path.heading == "poses"
    assert poses.pose[-1, 2] == pytest.approx(math.pi / 2, abs=1e-9)
    tangent = target_from_planning_mapping(
        {
            "type": "waypoints",
            "heading": "tangent",
            "points": [{"x": 0, "y": 0, "theta_deg": 0}, {"x": 1, "y": 1, "theta_deg": 0}],
        },
        f,
        robot,
        60.0,
        200.0,
    )
    assert tangent.path.heading == "tangent"
    assert tangent.pose[0, 2] == pytest.approx(math.pi / 4, abs=1e-9)
    with pytest.raises(ConfigError, match=r"target.type = 'static': must be one of: waypoints"):
        target_from_planning_mapping({"type": "static"}, f, robot, 60.0)


def test_waypoints_take_the_scenario_acceleration_limit_unless_the_target_gives_one(tmp_path):
    pts = "points: [{x: 0, y: 0}, {x: 2, y: 0}]"
    sc = omnikin.load_scenario(
        _scenario(
            tmp_path,
            f"{{type: waypoints, {pts}}}",
            "wheel_speed_limit: 60\nwheel_acceleration_limit: 300\n",
        )
    )
    assert sc.target.wheel_acceleration_limit.tolist() == [300.0] * 4
    # 2 m forward at 3 m/s with 15 m/s²: 2/3 + 3/15 s
    assert sc.target.duration == pytest.approx(2 / 3 + 0.2, rel=1e-3)
    sc = omnikin.load_scenario(
        _scenario(
            tmp_path,
            f"{{type: waypoints, {pts}, wheel_acceleration_limit: 100}}",
            "wheel_speed_limit: 60\nwheel_acceleration_limit: 300\n",
        )
    )
    assert sc.target.wheel_acceleration_limit.tolist() == [100.0] * 4
    res = omnikin.load_scenario(SCENARIOS / "waypoints_four_mecanum.yaml").run()
    du = np.diff(res.wheel_speeds, axis=0) / np.diff(res.t)[:, None]
    assert np.abs(du).max() <= 300.0 * (1 + 1e-6)
