"""Issue 27 item 8: ``omnikin compare --controllers`` runs every registered law — the twist
limiter law ``limited`` (refused as an unknown name before) and a user's law — with each law's
gains in the table and the JSON, and a scenario file can name ``limited`` with its limits."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import omnikin
from omnikin.cli import main
from omnikin.control import ControlOutput
from omnikin.control.registry import (
    CONTROLLERS,
    controller_names,
    default_controller,
    register_controller,
)
from omnikin.control.twist_limiter import AxisLimits, LimitedController, TwistLimiter
from omnikin.paper.comparison import compare, controller_for

SCENARIOS = omnikin.data.example_path("scenarios")
FIG07 = SCENARIOS / "fig07_three_omni_static_model.yaml"
FIG11 = SCENARIOS / "fig11_four_mecanum_eight_model.yaml"


def _compare(tmp_path, scenario, names, *extra):
    out = tmp_path / "cmp"
    args = ["compare", str(scenario), "--controllers", names, "--no-figure", "--out", str(out)]
    status = main([*args, *extra])
    return status, out / f"{scenario.stem}.compare.json"


def test_every_registered_law_is_accepted_by_compare(tmp_path, capsys):
    """Every name of the registry runs (mpc only where OSQP is installed)."""
    names = [n for n in controller_names() if n != "mpc"]
    assert "limited" in names
    status, path = _compare(tmp_path, FIG07, ",".join(names), "--transient", "1")
    out, err = capsys.readouterr()
    assert status == 0, err
    rows = json.loads(path.read_text())["rows"]
    assert [r["controller"] for r in rows] == names
    gains = {r["controller"]: r["gains"] for r in rows}
    assert gains["exponential"] == "gain=0.8" and gains["pi"] == "kp=0.8, ki=0.4"
    assert gains["decoupled"].startswith("kp=1.5, heading_gain=3")
    # fig07 has no wheel limits: the limiter has nothing to take its limits from, and says so
    assert gains["limited"] == "inner(gain=0.8), limiter(none set)"


def test_limited_in_compare_is_the_scenario_law_behind_the_axis_limits_of_its_wheels(
    tmp_path, capsys
):
    status, path = _compare(
        tmp_path,
        FIG11,
        "exponential,limited",
        "--wheel-speed-limit",
        "200",
        "--wheel-acceleration-limit",
        "3000",
    )
    out, err = capsys.readouterr()
    assert status == 0, err
    data = json.loads(path.read_text())
    robot = omnikin.load_scenario(FIG11).robot
    # per axis alone: the largest twist along the axis with every |u_i| <= L (exact)
    gb = robot.body_jacobian
    vx, wz = 200.0 / np.abs(gb[:, 0]).max(), 200.0 / np.abs(gb[:, 2]).max()
    ax, aw = 3000.0 / np.abs(gb[:, 0]).max(), 3000.0 / np.abs(gb[:, 2]).max()
    gains = data["rows"][1]["gains"]
    assert gains.startswith("inner(gain=0.8), limiter(linear_x(max_velocity=")
    assert f"linear_x(max_velocity={vx:.4g}, max_acceleration={ax:.4g})" in gains
    assert f"angular_z(max_velocity={wz:.4g}, max_acceleration={aw:.4g})" in gains
    line = [ln for ln in out.splitlines() if ln.startswith("limited ")]
    assert len(line) == 1 and line[0].endswith(gains)
    # the limiter acts: its run differs from the bare law's, and its body twist keeps the limits
    sc = omnikin.load_scenario(FIG11)
    sc = dataclasses.replace(sc, wheel_speed_limit=200.0, wheel_acceleration_limit=3000.0)
    table = compare(sc, ["exponential", "limited"])
    lim = table.results["limited"]
    twist = robot.body_twist(lim.wheel_speeds)
    assert np.abs(twist[:, 0]).max() <= vx * (1 + 1e-12)
    assert np.abs(twist[:, 2]).max() <= wz * (1 + 1e-12)
    assert np.abs(np.diff(twist[:, 0])).max() / sc.dt <= ax * (1 + 1e-9)
    assert table.row("limited").rms_position_error != table.row("exponential").rms_position_error


def test_limited_wraps_the_scenario_s_own_law_with_its_gains():
    sc = omnikin.load_scenario(SCENARIOS / "hybrid_limited.yaml")  # P-I, kp 1.5, ki 0.5
    law = controller_for("limited", sc)
    assert isinstance(law, LimitedController) and law.inner is sc.controller
    assert law.limiter.linear_x.max_velocity == pytest.approx(
        sc.robot.max_speed([1.0, 0.0, 0.0], 40.0), rel=1e-15
    )
    assert np.isnan(law.limiter.linear_x.max_acceleration)  # the scenario has no such limit
    # without a scenario: the paper's law behind a limiter with nothing set
    assert default_controller("limited") == LimitedController(omnikin.ExponentialController(0.8))


def test_a_scenario_file_names_limited_with_its_inner_law_and_limits(tmp_path, capsys):
    text = FIG07.read_text().replace(
        "{type: exponential, gain: 0.8}",
        "{type: limited, inner: {type: pi, kp: 1.2, ki: 0.3}, "
        "limiter: {linear_x: {max_velocity: 0.3, max_acceleration: 1.0}, "
        "angular_z: {max_velocity: 0.5}}, reference_timeout: 0.5}",
    )
    assert "type: limited" in text
    (tmp_path / "robots").symlink_to(omnikin.data.example_path("robots"))
    (tmp_path / "s").mkdir()
    path = tmp_path / "s" / "lim.yaml"
    path.write_text(text)
    sc = omnikin.load_scenario(path)
    assert sc.controller == LimitedController(
        omnikin.PIController(1.2, 0.3),
        TwistLimiter(
            linear_x=AxisLimits(max_velocity=0.3, max_acceleration=1.0),
            angular_z=AxisLimits(max_velocity=0.5),
        ),
        reference_timeout=0.5,
    )
    status, json_path = _compare(tmp_path, path, "limited,pi")
    assert status == 0, capsys.readouterr().err
    rows = json.loads(json_path.read_text())["rows"]
    assert rows[0]["gains"] == (
        "inner(kp=1.2, ki=0.3), limiter(linear_x(max_velocity=0.3, max_acceleration=1), "
        "angular_z(max_velocity=0.5)), reference_timeout=0.5"
    )
    assert rows[1]["gains"] == "kp=0.8, ki=0.4"


@pytest.mark.parametrize(
    "controller, match",
    [
        ("{type: limited}", r"controller: missing required key 'inner'"),
        (
            "{type: limited, inner: {type: lqr}}",
            r"controller\.inner\.type = 'lqr': must be one of: .*limited",
        ),
        (
            "{type: limited, inner: {type: pi, kp: 1, ki: 0}, limiter: {linear_x: "
            "{max_velocity: -1}}}",
            r"controller\.limiter\.linear_x\.max_velocity = -1: must be >= 0",
        ),
        (
            "{type: limited, inner: {type: pi, kp: 1, ki: 0}, limiter: {linear_z: {}}}",
            r"controller\.limiter.*linear_z",
        ),
    ],
    ids=["no-inner", "unknown-inner", "negative-limit", "unknown-axis"],
)
def test_a_bad_limited_controller_is_named_by_its_field(tmp_path, controller, match):
    text = FIG07.read_text().replace("{type: exponential, gain: 0.8}", controller)
    (tmp_path / "robots").symlink_to(omnikin.data.example_path("robots"))
    (tmp_path / "s").mkdir()
    path = tmp_path / "s" / "bad.yaml"
    path.write_text(text)
    with pytest.raises(omnikin.ConfigError, match=match):
        omnikin.load_scenario(path)


@dataclasses.dataclass(frozen=True)
class Slowed:
    """A user's law wrapping another with a gain factor: its gains shown nested."""

    inner: omnikin.control.Controller
    factor: float = 0.5

    def start(self, robot, dt):
        return self.inner.start(robot, dt)

    def step(self, s, state):
        out = self.inner.step(s, state)
        return ControlOutput(self.factor * np.asarray(out[0]), out[1])


def test_a_user_law_registered_with_a_scenario_default_runs_in_compare(tmp_path):
    register_controller(
        "slowed", Slowed, for_scenario=lambda sc: Slowed(sc.controller, factor=0.25)
    )
    try:
        sc = omnikin.load_scenario(FIG07)
        table = compare(sc, ["exponential", "slowed"], transient=1.0)
        assert table.row("slowed").gains == "inner(gain=0.8), factor=0.25"
        fast, slow = table.results["exponential"], table.results["slowed"]
        np.testing.assert_allclose(
            slow.wheel_speeds[0], 0.25 * fast.wheel_speeds[0], rtol=1e-12, atol=0
        )
        with pytest.raises(omnikin.SimulationError, match="'slowed' needs parameters"):
            default_controller("slowed")
    finally:
        del CONTROLLERS["slowed"]
