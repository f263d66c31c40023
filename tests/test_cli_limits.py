"""``omnikin limits``, ``omnikin ik`` and ``omnikin fk``: printed numbers, JSON, figures, errors."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from omnikin import feasible_region, load_robot
from omnikin.cli import main

ROBOTS = Path(__file__).resolve().parents[1] / "examples" / "robots"
MECANUM = ROBOTS / "four_mecanum.yaml"
THREE = ROBOTS / "three_omni.yaml"


def _run(capsys, *args):
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def _number(out: str, label: str) -> float:
    return float(re.search(rf"{label}\s+([-0-9.e+]+)", out).group(1))


# ------------------------------------------------------------------ limits
@pytest.mark.parametrize(
    "robot, forward, sideways, spin, slow",
    [
        (MECANUM, 3.0, 3.0, 3.0 / 0.35, 3.0 / math.sqrt(2.0)),
        (THREE, 6.0 / math.sqrt(3.0), 3.0, 6.0, 3.0),
    ],
    ids=["four_mecanum", "three_omni"],
)
def test_limits_prints_the_exact_top_speeds(capsys, robot, forward, sideways, spin, slow):
    status, out, err = _run(capsys, "limits", robot, "--wheel-speed-limit", "60")
    assert status == 0 and err == ""
    assert _number(out, "top forward speed") == pytest.approx(forward, rel=1e-5)
    assert _number(out, "top sideways speed") == pytest.approx(sideways, rel=1e-5)
    assert _number(out, "top rotation rate") == pytest.approx(spin, rel=1e-5)
    assert _number(out, "slowest direction") == pytest.approx(slow, rel=1e-5)


def test_limits_json_and_figure(capsys, tmp_path):
    js, png = tmp_path / "sub" / "l.json", tmp_path / "l.png"
    status, out, _ = _run(
        capsys,
        "limits",
        ROBOTS / "mixed_hybrid.yaml",
        "--wheel-speed-limit",
        "60,50,50,60",
        "--json",
        js,
        "--out",
        png,
    )
    assert status == 0 and f"wrote {js}" in out and f"wrote {png}" in out
    rep = json.loads(js.read_text())
    region = feasible_region(load_robot(ROBOTS / "mixed_hybrid.yaml"), [60, 50, 50, 60])
    assert rep["wheel_speed_limit"] == [60.0, 50.0, 50.0, 60.0]
    assert rep["top_forward_speed"] == pytest.approx(region.top_speed(0.0), rel=1e-15)
    assert np.allclose(rep["vertices"], region.vertices)
    assert np.array(rep["halfspaces"]["A"]).shape == (8, 3)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "limit, match",
    [
        ("0", r"wheel_speed_limit = 0.0: must be a finite number > 0"),
        ("60,60", r"wheel_speed_limit has shape \(2,\): expected a scalar or \(4,\)"),
        (
            "sixty",
            r"--wheel-speed-limit.*entry 1 \('sixty'\) is not a wheel speed: give a number in rad/s, rpm",
        ),
        ("inf", r"--wheel-speed-limit.*must be finite"),
    ],
    ids=["zero", "count", "text", "inf"],
)
def test_limits_bad_limit_is_one_line_and_writes_nothing(capsys, tmp_path, limit, match):
    js = tmp_path / "l.json"
    status, out, err = _run(capsys, "limits", MECANUM, "--wheel-speed-limit", limit, "--json", js)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and re.search(match, err)
    assert not js.exists()


def test_limits_figure_formats(capsys, tmp_path):
    status, _, _ = _run(
        capsys, "limits", THREE, "--wheel-speed-limit", "60", "--out", tmp_path / "l.svg"
    )
    assert status == 0 and (tmp_path / "l.svg").read_text().lstrip().startswith("<?xml")
    status, out, err = _run(
        capsys,
        "limits",
        THREE,
        "--wheel-speed-limit",
        "60",
        "--out",
        tmp_path / "l.gif",
        "--json",
        tmp_path / "l.json",
    )
    assert status == 2 and out == "" and "must end in .png, .svg or .pdf" in err
    assert not (tmp_path / "l.json").exists()


def test_limits_bad_robot_file(capsys, tmp_path):
    status, _, err = _run(capsys, "limits", tmp_path / "none.yaml", "--wheel-speed-limit", "60")
    assert status == 2 and "none.yaml" in err and len(err.strip().splitlines()) == 1


# ------------------------------------------------------------------ ik / fk
def test_ik_world_and_body_frames(capsys):
    robot = load_robot(MECANUM)
    status, out, _ = _run(
        capsys,
        "ik",
        MECANUM,
        "--vx",
        "1",
        "--vy",
        "0.5",
        "--omega",
        "0.2",
        "--theta-deg",
        "30",
        "--json",
    )
    assert status == 0
    rep = json.loads(out)
    expected = robot.wheel_speeds([1, 0.5, 0.2], math.radians(30))
    assert np.allclose(rep["wheel_speeds"], expected, rtol=1e-14, atol=1e-14)
    assert np.allclose(rep["wheel_rpm"], expected * 60 / (2 * math.pi))
    status, out, _ = _run(
        capsys, "ik", MECANUM, "--vx", "1", "--theta-deg", "30", "--body", "--json"
    )
    assert np.allclose(json.loads(out)["wheel_speeds"], robot.body_wheel_speeds([1, 0, 0]))
    status, out, _ = _run(capsys, "ik", MECANUM, "--vx", "1")
    assert status == 0 and re.search(r"W1\s+20\s", out)


def test_fk_inverts_ik_and_reports_the_residual(capsys):
    robot = load_robot(MECANUM)
    u = robot.body_wheel_speeds([0.4, -0.3, 0.7])
    text = ",".join(repr(float(v)) for v in u)
    status, out, _ = _run(capsys, "fk", MECANUM, "--wheel-speeds", text, "--json")
    rep = json.loads(out)
    assert status == 0
    assert np.allclose(rep["body_twist"], [0.4, -0.3, 0.7], atol=1e-13)
    assert rep["residual_norm"] < 1e-12
    slip = u + np.array([1.0, 0, 0, 0])
    status, out, _ = _run(
        capsys, "fk", MECANUM, "--wheel-speeds", ",".join(repr(float(v)) for v in slip)
    )
    assert status == 0
    # W1 off by 1 rad/s: the residual is (0.25, -0.25, -0.25, 0.25), of norm 0.5
    assert "residual |u − G·G⁺·u| = 0.5 rad/s" in out
    status, out, _ = _run(capsys, "fk", THREE, "--wheel-speeds", "1,2,3")
    assert "always 0 (no redundancy)" in out


@pytest.mark.parametrize(
    "args, match",
    [
        (
            ["fk", MECANUM, "--wheel-speeds", "1,2,3"],
            r"--wheel-speeds has 3 values: .* has 4 wheels",
        ),
        (["fk", MECANUM, "--wheel-speeds", "1,2,x,4"], r"entry 3 \('x'\) is not a number"),
        (["ik", MECANUM, "--vx", "nan"], r"--vx.*must be finite"),
        (["fk", MECANUM], r"Missing option '--wheel-speeds'"),
    ],
    ids=["count", "text", "nan", "missing"],
)
def test_ik_fk_errors_are_one_line(capsys, args, match):
    status, out, err = _run(capsys, *args)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and re.search(match, err)


def test_simulate_refuses_a_waypoint_path_that_turns_back(capsys, tmp_path):
    """A tangent heading that would jump (the path reverses at a point): exit 2, one line, the
    point named, nothing written."""
    sc = tmp_path / "s.yaml"
    sc.write_text(
        f"robot: {MECANUM}\ncontroller: {{type: exponential, gain: 1.0}}\n"
        "target: {type: waypoints, points: [{x: 0, y: 0}, {x: 1, y: 0}, {x: 0, y: 0}]}\n"
        "initial_pose: {x: 0, y: 0}\nduration: 5\ndt: 0.01\nwheel_speed_limit: 60\n",
        encoding="utf-8",
    )
    out_dir = tmp_path / "out"
    status, out, err = _run(capsys, "simulate", sc, "--out", out_dir)
    assert status == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert re.search(r"s.yaml: target: points\[1\]: the path stops or turns back on itself", err)
    assert not out_dir.exists()
