"""Near-singular robots: one ill-conditioning warning in the library, in ``check`` and in
``simulate``, and finite outputs (docs/hardening.md)."""

from __future__ import annotations

import math
import re

import pytest
from hostile_cli import (
    assert_finite_outputs,
    cli,
    scenario_text,
    strict_json,
    write,
)

from omnikin import IllConditionedWarning, Robot, Wheel
from omnikin.kinematics.robot import CONDITION_WARNING_THRESHOLD

# ------------------------------------------------------------------ near-singular robots
NEARLY_RADIAL = """\
name: nearly-radial
wheels:
  - {x: 0.3, y: 0, alpha_deg: 0.00001, beta_deg: 0, radius: 0.05}
  - {x: 0, y: 0.3, alpha_deg: 90, beta_deg: 0, radius: 0.05}
  - {x: -0.3, y: 0, alpha_deg: 180, beta_deg: 0, radius: 0.05}
"""
WARNING = (
    r"omnikin: warning: robot 'nearly-radial' is nearly singular: condition number of G is "
    r"3\.82e\+07 \(> 1e\+06\); small wheel-speed errors become large motion errors$"
)


def test_near_singular_robot_warns_in_the_library():
    wheels = [
        Wheel(0.3, 0.0, math.radians(1e-5), 0.0, 0.05),
        Wheel(0.0, 0.3, math.pi / 2, 0.0, 0.05),
        Wheel(-0.3, 0.0, math.pi, 0.0, 0.05),
    ]
    with pytest.warns(
        IllConditionedWarning,
        match=r"condition number of G is 3\.82e\+07 "
        r"\(> 1e\+06\)",
    ):
        robot = Robot(wheels, name="nearly-radial")
    assert robot.condition_number > CONDITION_WARNING_THRESHOLD


@pytest.mark.parametrize("as_json", [False, True], ids=["text", "json"])
def test_near_singular_robot_check_reports_and_warns_in_one_line(tmp_path, capsys, as_json):
    path = write(tmp_path / "r.yaml", NEARLY_RADIAL)
    status, out, err = cli(capsys, "check", path, *(["--json"] if as_json else []))
    assert status == 0
    assert len(err.splitlines()) == 1 and re.match(WARNING, err), err
    if as_json:
        rep = strict_json(out)
        assert rep["condition_number"] == pytest.approx(3.81972e7, rel=1e-5)
    else:
        assert "condition number = 3.81972e+07" in out


def test_near_singular_robot_simulates_with_one_warning_line(tmp_path, capsys):
    write(tmp_path / "r.yaml", NEARLY_RADIAL)
    scenario = write(tmp_path / "s.yaml", scenario_text(robot="r.yaml"))
    status, _, err = cli(capsys, "simulate", scenario, "--out", tmp_path / "out")
    assert status == 0
    assert len(err.splitlines()) == 1 and re.match(WARNING, err), err
    assert_finite_outputs(tmp_path / "out", "s", steps=200)
