"""What a target asks of the wheels (omnikin.targets.wheel_demand): against Robot.wheel_speeds and
closed forms, the limits it is compared with, the one-line warning of ``simulate`` and
``compare``, and refusals."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import omnikin
from omnikin import SimulationError, wheel_demand
from omnikin.cli import main
from omnikin.paper.comparison import compare
from omnikin.formats.scenario import load_scenario


@settings(max_examples=30, deadline=None)
@given(
    robot=st.sampled_from(["three_omni", "four_mecanum", "six_omni"]),
    ax=st.floats(0.1, 3.0),
    ay=st.floats(0.1, 3.0),
    w=st.floats(0.5, 6.0),
    spin=st.floats(-4.0, 4.0),
)
def test_demand_is_the_inverse_kinematics_along_the_target(robot, ax, ay, w, spin):
    """u*(t) = G(θ*)·ẋ*: peak speed and per-step change against Robot.wheel_speeds (Eq.27)."""
    r = getattr(omnikin.kinematics.presets, robot)()
    target = omnikin.TrajectoryTarget.from_expressions(
        f"{ax}*sin({w}*t)", f"{ay}*cos({w}*t)", theta=f"{spin}*t"
    )
    t = np.arange(200) * 0.01
    pose, vel = target.evaluate(t)
    u = np.array([r.wheel_speeds(v, th) for v, th in zip(vel, pose[:, 2])])
    d = wheel_demand(r, target, t)
    assert d.peak_speed == pytest.approx(np.abs(u).max(), rel=1e-12)
    assert d.peak_acceleration == pytest.approx(np.abs(np.diff(u, axis=0)).max() / 0.01, rel=1e-9)
    assert d.start_speed == pytest.approx(np.abs(u[0]).max(), rel=1e-12)
    assert d.over_speed_fraction == 0.0 and d.within_limits and d.message() == ""


def test_a_straight_line_at_constant_speed_in_closed_form():
    """Four mecanum (r = 5 cm): v along x turns every wheel at v/r = 20·v; no acceleration."""
    line = omnikin.TrajectoryTarget.from_expressions("3*t", "0")
    t = np.arange(100) * 0.02
    d = wheel_demand(
        omnikin.presets.four_mecanum(),
        line,
        t,
        wheel_speed_limit=70.0,
        wheel_acceleration_limit=1.0,
    )
    assert d.peak_speed == pytest.approx(60.0, rel=1e-12)
    assert d.peak_acceleration == pytest.approx(0.0, abs=1e-9)
    assert d.within_limits and d.start_speed == pytest.approx(60.0, rel=1e-12)
    over = wheel_demand(omnikin.presets.four_mecanum(), line, t, wheel_speed_limit=59.0)
    assert over.over_speed_fraction == 1.0 and not over.within_limits
    assert over.message().startswith("the target needs wheel speeds up to 60 rad/s")


def test_holding_still_needs_nothing():
    d = wheel_demand(
        omnikin.presets.three_omni(),
        omnikin.StaticTarget((1.0, 2.0, 0.3)),
        np.arange(50) * 0.01,
        wheel_speed_limit=1e-6,
        wheel_acceleration_limit=1e-6,
    )
    assert (d.peak_speed, d.peak_acceleration, d.start_speed) == (0.0, 0.0, 0.0)
    assert d.within_limits


def test_the_fig11_figure8_asks_for_318_rad_s():
    """The tangent heading of the figure-8 turns at up to 36.6 rad/s; with the translation the
    four-mecanum robot's wheels need up to ~318 rad/s to follow it exactly."""
    sc = load_scenario("examples/scenarios/fig11_four_mecanum_eight_model.yaml")
    d = wheel_demand(sc.robot, sc.target, np.arange(1200) * 0.01, wheel_speed_limit=200.0)
    assert 310.0 < d.peak_speed < 320.0
    assert 0.2 < d.over_speed_fraction < 0.4


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"wheel_speed_limit": 0.0}, r"wheel_speed_limit = 0\.0: must be > 0"),
        ({"wheel_acceleration_limit": -1.0}, r"wheel_acceleration_limit = -1\.0: must be > 0"),
        ({"wheel_speed_limit": math.nan}, r"wheel_speed_limit = nan: must be a finite number"),
    ],
    ids=["zero-speed", "negative-acceleration", "nan"],
)
def test_bad_limits_are_refused(kwargs, match):
    with pytest.raises(SimulationError, match=match):
        wheel_demand(
            omnikin.presets.four_mecanum(), omnikin.StaticTarget((0, 0, 0)), [0.0], **kwargs
        )


def test_no_samples_are_refused():
    with pytest.raises(SimulationError, match="at least one sample time"):
        wheel_demand(omnikin.presets.four_mecanum(), omnikin.StaticTarget((0, 0, 0)), [])


def _scenario(tmp_path, limit) -> str:
    data = {
        "robot": {"preset": "four_mecanum"},
        "controller": {"type": "decoupled"},
        "target": {"type": "trajectory", "x": "2*t", "y": "0"},
        "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 0},
        "duration": 0.3,
        "dt": 0.01,
        "wheel_speed_limit": limit,
    }
    path = tmp_path / "line.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def test_simulate_and_compare_warn_in_one_line_and_still_run(tmp_path, capsys):
    path = _scenario(tmp_path, 30.0)  # 2 m/s needs 40 rad/s
    assert main(["simulate", path, "--out", str(tmp_path / "a")]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("omnikin: warning: ") and "line.yaml" in err[0]
    assert "wheel speeds up to 40 rad/s" in err[0] and "beyond it at 100% of the samples" in err[0]
    assert (
        main(
            [
                "compare",
                path,
                "--controllers",
                "model,decoupled",
                "--no-figure",
                "--out",
                str(tmp_path / "b"),
            ]
        )
        == 0
    )
    captured = capsys.readouterr()
    assert "wheel speeds up to 40 rad/s" in captured.err
    data = json.loads((tmp_path / "b" / "line.compare.json").read_text())
    assert data["target_demand"]["peak_speed"] == pytest.approx(40.0, rel=1e-12)
    assert data["target_demand"]["over_speed_fraction"] == 1.0
    # within the limits: no warning
    assert main(["simulate", _scenario(tmp_path, 45.0), "--out", str(tmp_path / "c")]) == 0
    assert capsys.readouterr().err == ""


def test_the_comparison_carries_the_demand_only_with_limits(tmp_path):
    sc = load_scenario(_scenario(tmp_path, 30.0))
    assert compare(sc, ["exponential"]).demand.peak_speed == pytest.approx(40.0, rel=1e-12)
    from dataclasses import replace

    assert compare(replace(sc, wheel_speed_limit=None), ["exponential"]).demand is None
