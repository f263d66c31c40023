"""The command line on swerve robots: check, ik, fk, limits, export wpilib; bad robot files and a
swerve robot given to a mecanum-only export (one line naming file, field and value, exit 2,
nothing written)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from omnikin.cli import main
from omnikin.formats.robot_file import load_robot
from omnikin.kinematics.swerve_limits import swerve_feasible_region

ROBOTS = Path(__file__).resolve().parents[1] / "examples" / "robots"
SQUARE = ROBOTS / "swerve_square.yaml"
SWERVE_FILES = sorted(ROBOTS.glob("swerve_*.yaml"))


def _run(capsys, *args):
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize("path", SWERVE_FILES, ids=[p.stem for p in SWERVE_FILES])
def test_check_reports_the_modules_and_the_mobility(capsys, path):
    robot = load_robot(path, swerve=True)
    status, out, err = _run(capsys, "check", path)
    assert status == 0 and err == ""
    assert out.startswith(f"robot: {robot.name} ({robot.n_modules} swerve modules)\n")
    for i, m in enumerate(robot.modules):
        assert f"M{i + 1}  swerve {m.x:9.4f} {m.y:9.4f} {m.radius:7.4f}" in out
    assert (
        "mobility: Campion type (1, 2): degree of mobility 1, steerability 2, "
        "manoeuvrability 3: omnidirectional once the modules are steered"
    ) in out
    status, out, _ = _run(capsys, "check", path, "--json")
    rep = json.loads(out)
    assert rep["kind"] == "swerve" and rep["mobility"]["degree_of_mobility"] == 1
    assert rep["mobility"]["degree_of_steerability"] == 2 and rep["rank"] == 3


def test_ik_json_prints_the_modules_beside_todays_fields(capsys):
    status, out, _ = _run(
        capsys, "ik", SQUARE, "--body", "--vx", "1", "--vy", "0.5", "--omega", "2", "--json"
    )
    rep = json.loads(out)
    robot = load_robot(SQUARE, swerve=True)
    states = robot.module_states([1.0, 0.5, 2.0])
    assert status == 0
    assert {
        "name",
        "frame",
        "theta_deg",
        "velocity",
        "body_twist",
        "wheel_speeds",
        "wheel_rpm",
        "wheel_surface_speeds",
        "modules",
    } <= set(rep)
    assert [m["speed"] for m in rep["modules"]] == states.speeds.tolist()
    assert [m["angle_deg"] for m in rep["modules"]] == np.degrees(states.angles).tolist()
    assert all(-180 < m["angle_deg"] <= 180 for m in rep["modules"])


def test_ik_backwards_is_180_and_at_rest_is_0(capsys):
    _, out, _ = _run(capsys, "ik", SQUARE, "--body", "--vx", "-1", "--json")
    assert [m["angle_deg"] for m in json.loads(out)["modules"]] == [180.0] * 4
    _, out, _ = _run(capsys, "ik", SQUARE, "--body", "--json")
    assert json.loads(out)["modules"] == [{"speed": 0.0, "angle_deg": 0.0}] * 4


def test_ik_world_rates_and_text(capsys):
    """World +x while facing +90°: every module points to the body's right."""
    status, out, _ = _run(capsys, "ik", SQUARE, "--vx", "1", "--theta-deg", "90", "--json")
    assert status == 0
    assert [round(m["angle_deg"], 9) for m in json.loads(out)["modules"]] == [-90.0] * 4
    status, out, _ = _run(capsys, "ik", SQUARE, "--vx", "1", "--theta-deg", "90")
    lines = out.splitlines()
    assert status == 0 and lines[1].split() == [
        "module",
        "u",
        "[rad/s]",
        "angle",
        "[deg]",
        "[rpm]",
        "r·u",
        "[m/s]",
    ]
    assert [float(line.split()[2]) for line in lines[2:]] == [-90.0] * 4


def test_fk_from_module_states_with_the_residual(capsys):
    r = 0.0508
    status, out, _ = _run(
        capsys,
        "fk",
        SQUARE,
        "--wheel-speeds",
        ",".join([str(1 / r)] * 4),
        "--angles-deg",
        "0,0,0,0",
        "--json",
    )
    rep = json.loads(out)
    assert status == 0 and np.allclose(rep["body_twist"], [1, 0, 0], atol=1e-12)
    assert rep["residual_norm"] < 1e-12
    status, out, _ = _run(
        capsys, "fk", SQUARE, "--wheel-speeds", "20,20,20,20", "--angles-deg", "0,0,0,30"
    )
    assert status == 0 and "least-squares residual" in out and "M4 (" in out


def test_fk_needs_the_angles(capsys):
    status, _, err = _run(capsys, "fk", SQUARE, "--wheel-speeds", "1,1,1,1")
    assert status == 2 and "--angles-deg" in err and "swerve robot" in err
    status, _, err = _run(capsys, "fk", SQUARE, "--wheel-speeds", "1,1,1", "--angles-deg", "0,0,0")
    assert status == 2 and "--wheel-speeds has 3 values" in err and "4 modules" in err


def test_limits_prints_the_exact_region(capsys, tmp_path):
    out_json = tmp_path / "lim.json"
    status, out, _ = _run(capsys, "limits", SQUARE, "--wheel-speed-limit", "90", "--json", out_json)
    region = swerve_feasible_region(load_robot(SQUARE, swerve=True), 90.0)
    assert status == 0
    assert f"top speed, every direction  {region.top_speed(0.0):.6g} m/s" in out
    assert f"top rotation rate           {region.max_rotation_rate:.6g} rad/s" in out
    rep = json.loads(out_json.read_text())
    assert rep["top_rotation_rate"] == region.max_rotation_rate
    assert rep["top_forward_speed"] == pytest.approx(90 * 0.0508, rel=1e-15)


def test_export_wpilib_python_builds_the_same_kinematics(capsys):
    pytest.importorskip("wpimath")
    from wpimath.kinematics import ChassisSpeeds

    status, out, _ = _run(capsys, "export", "wpilib", SQUARE, "--format", "python")
    assert status == 0
    ns: dict = {}
    exec(compile(out, "snippet", "exec"), ns)
    robot = load_robot(SQUARE, swerve=True)
    ref = ns["KINEMATICS"].toSwerveModuleStates(ChassisSpeeds(1.0, -0.5, 2.0))
    ours = robot.module_states([1.0, -0.5, 2.0])
    assert np.allclose(
        [s.speed for s in ref], ours.speeds * np.array(ns["WHEEL_RADIUS_M"]), atol=1e-12
    )
    status, out, _ = _run(capsys, "export", "wpilib", SQUARE, "--format", "json")
    assert json.loads(out)["module_translations_m"][1] == [0.29, -0.29]


def test_six_modules_export_to_python_and_java(capsys):
    six = ROBOTS / "swerve_six_long.yaml"
    assert _run(capsys, "export", "wpilib", six, "--format", "python")[0] == 0
    status, out, _ = _run(capsys, "export", "wpilib", six, "--format", "java")
    assert status == 0 and "kModule6Location" in out


# ------------------------------------------------------------------------ bad input
M2 = "{type: swerve, x: -0.3, y: 0.3, radius: 0.05}"
BAD = {
    "no-radius": (
        ["{type: swerve, x: 0.3, y: 0.3}", M2],
        r"wheels\[0\]: missing required key 'radius'$",
    ),
    "one-place": (
        [
            "{type: swerve, x: 0.3, y: 0.3, radius: 0.05}",
            "{type: swerve, x: 0.3, y: 0.3, radius: 0.05}",
        ],
        (
            r"wheels\[1\]: at \(0.3, 0.3\) m, the place of wheels\[0\]: two modules "
            r"cannot occupy one place$"
        ),
    ),
    "steer-zero": (
        ["{type: swerve, x: 0.3, y: 0.3, radius: 0.05, steering_rate_limit: 0}", M2],
        r"wheels\[0\]\.steering_rate_limit = 0: must be > 0$",
    ),
    "steer-negative": (
        ["{type: swerve, x: 0.3, y: 0.3, radius: 0.05, steering_rate_limit: -2}", M2],
        r"wheels\[0\]\.steering_rate_limit = -2: must be > 0$",
    ),
    "mixed": (
        [
            "{type: swerve, x: 0.3, y: 0.3, radius: 0.05}",
            "{x: -0.3, y: 0.3, radius: 0.05, alpha_deg: 0, beta_deg: 0}",
            "{x: -0.3, y: -0.3, radius: 0.05, alpha_deg: 0, beta_deg: 0}",
        ],
        (
            r"wheels\[1\]: an omni/mecanum wheel on a robot of swerve modules \(wheels\[0\] "
            r"is type: swerve\): mixing them is not supported"
        ),
    ),
    "one-module": (
        ["{type: swerve, x: 0.3, y: 0.3, radius: 0.05}"],
        r"wheels: a swerve robot needs at least 2 modules; has 1$",
    ),
    "castor": (
        ["{type: swerve, x: 0.3, y: 0.3, radius: 0.05, castor_offset: 0.02}", M2],
        (
            r"wheels\[0\]\.castor_offset: unknown key; expected one of: radius, "
            r"steering_rate_limit, type, x, y$"
        ),
    ),
    "type-typo": (
        ["{type: swerv, x: 0.3, y: 0.3, radius: 0.05}", M2],
        r"wheels\[0\]\.type = 'swerv': must be one of: swerve \(did you mean swerve\?\)$",
    ),
}


@pytest.mark.parametrize("case", list(BAD))
@pytest.mark.parametrize(
    "command",
    [["check"], ["ik", "--body", "--vx", "1"], ["limits", "--wheel-speed-limit", "60"]],
    ids=["check", "ik", "limits"],
)
def test_bad_swerve_files_are_one_line_and_exit_2(capsys, tmp_path, case, command):
    lines, message = BAD[case]
    path = tmp_path / "bad.yaml"
    path.write_text("wheels:\n" + "".join(f"  - {line}\n" for line in lines))
    status, out, err = _run(capsys, command[0], path, *command[1:])
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith(f"omnikin: error: {path}: ")
    assert re.search(message, err.strip()), err


@pytest.mark.parametrize("extra", [[], ["--out", "OUT"]], ids=["stdout", "file"])
def test_ros2_export_refuses_a_swerve_robot_and_writes_nothing(capsys, tmp_path, extra):
    out_file = tmp_path / "params.yaml"
    args = [str(out_file) if a == "OUT" else a for a in extra]
    status, out, err = _run(capsys, "export", "ros2", SQUARE, *args)
    assert status == 2 and out == "" and not out_file.exists()
    assert err == (
        f"omnikin: error: {SQUARE}: wheels[0].type = 'swerve': a swerve robot; this "
        f"takes omni/mecanum robots only (swerve robots work with omnikin check, ik, "
        f"fk, limits, physics, simulate, compare, study, animate, odometry, calibrate and export wpilib and c)\n"
    )


def test_physics_validates_a_swerve_robot(capsys, tmp_path):
    pytest.importorskip("mujoco")
    out_json = tmp_path / "phys.json"
    status, out, _ = _run(capsys, "physics", ROBOTS / "swerve_three.yaml", "--json", out_json)
    assert status == 0 and "steer and a drive hinge per module" in out
    assert re.search(r"max error: 0\.\d+ % \(within the 2 % bound\)", out)
    rep = json.loads(out_json.read_text())
    assert len(rep["cases"]) == 12 and rep["max_error"] <= 0.02
    status, _, err = _run(capsys, "physics", SQUARE, "--rollers", "8")
    assert status == 2 and "--rollers, --corrected and --out are for omni/mecanum" in err


@pytest.mark.parametrize(
    "command", [["check"], ["limits", "--wheel-speed-limit", "90"]], ids=["check", "limits"]
)
def test_swerve_figures_are_drawn(capsys, tmp_path, command):
    png = tmp_path / "r.png"
    status, out, _ = _run(capsys, command[0], SQUARE, *command[1:], "--out", png)
    assert status == 0 and f"wrote {png}" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
