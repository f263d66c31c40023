"""Slip detection (:mod:`omnikin.sensing.slip`): the residual of wheels that no rigid motion
explains, a threshold and a hold time, the wheel named when the geometry allows (six omni: yes;
four mecanum: the slip is seen, the wheel cannot be named), and three wheels refused because
their residual is identically zero."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import omnikin
from omnikin import presets
from omnikin.errors import SimulationError
from omnikin.sensing import Sensors, SlipDetector, WheelOdometry
from omnikin.simulation.plant import PlantImperfections, SlipEvent

DT = 0.01


@given(st.lists(st.floats(-100, 100), min_size=3, max_size=3))
def test_with_three_wheels_the_residual_is_identically_zero(u):
    for robot in (presets.three_omni(), presets.three_omni(l=0.2, radius=0.03)):
        assert np.max(np.abs(robot.residual(u))) <= 1e-12 * (1.0 + max(map(abs, u)))


def test_a_three_wheel_robot_is_refused_by_the_detector():
    with pytest.raises(
        SimulationError,
        match=r"the robot has 3 wheels, so the least-squares "
        r"residual is identically zero and slip cannot "
        r"be detected from the wheels alone",
    ):
        SlipDetector().start(presets.three_omni(), DT)


def _feed(robot, config, speeds, steps, slip_wheel=None, delta=0.0, start=0):
    """Encoder angles of wheels at ``speeds`` (rad/s), wheel ``slip_wheel`` spinning ``delta``
    faster from step ``start``; returns the flags."""
    mon = config.start(robot, DT)
    phi, flags = np.zeros(robot.n_wheels), []
    for k in range(steps):
        flags.append(mon.update(phi))
        u = speeds.copy()
        if slip_wheel is not None and k >= start:
            u[slip_wheel - 1] += delta
        phi = phi + u * DT
    return np.array(flags), mon


@pytest.mark.parametrize("wheel", range(1, 7), ids=[f"W{i}" for i in range(1, 7)])
def test_six_omni_names_the_slipping_wheel(wheel):
    robot = presets.six_omni()
    speeds = robot.body_wheel_speeds([0.5, 0.2, 0.3])
    flags, mon = _feed(
        robot,
        SlipDetector(threshold=0.2, hold_time=0.05, window=0.05),
        speeds,
        60,
        wheel,
        2.0,
        start=20,
    )
    assert mon.identifiable
    assert np.all(flags[:20] == 0)
    assert np.all(flags[40:] == wheel)


@pytest.mark.parametrize("wheel", range(1, 5), ids=[f"W{i}" for i in range(1, 5)])
def test_four_mecanum_sees_the_slip_but_cannot_name_the_wheel(wheel):
    robot = presets.four_mecanum()
    # I − P has rank 1: every wheel leaves the same signature (±(1, −1, 1, −1)/2)
    flags, mon = _feed(
        robot,
        SlipDetector(threshold=0.2),
        robot.body_wheel_speeds([0.5, 0.2, 0.3]),
        60,
        wheel,
        2.0,
        start=20,
    )
    assert not mon.identifiable
    assert np.all(flags[:20] == 0) and np.all(flags[45:] == -1)
    np.testing.assert_allclose(np.abs(mon.projector), 0.25, atol=1e-12)


def test_the_hold_time_delays_the_flag_and_a_small_residual_is_not_slip():
    robot = presets.six_omni()
    speeds = robot.body_wheel_speeds([0.5, 0.0, 0.0])
    cfg = SlipDetector(threshold=0.2, hold_time=0.1, window=0.01)
    flags, _ = _feed(robot, cfg, speeds, 60, 3, 2.0, start=20)
    first = int(np.argmax(flags != 0))
    # residual above threshold from step 21 (the first window holding the slip); held 10 steps
    assert first == 21 + 10
    # ‖r‖ = δ·√(I − P)_ii = 2 · √0.5 ≈ 1.41: a slip of 0.2 rad/s gives 0.14 < 0.2
    small, _ = _feed(robot, cfg, speeds, 60, 3, 0.2, start=20)
    assert np.all(small == 0)


def test_a_wheel_speed_explained_by_a_rigid_motion_is_never_slip():
    robot = presets.four_mecanum()
    flags, mon = _feed(
        robot,
        SlipDetector(threshold=1e-6, hold_time=0.0),
        robot.body_wheel_speeds([2.0, -1.0, 3.0]),
        50,
    )
    assert np.all(flags == 0) and np.max(np.abs(mon.residual)) < 1e-9


def test_an_injected_slip_in_the_loop_is_flagged_while_it_lasts():
    robot = presets.six_omni()
    target = omnikin.TrajectoryTarget.from_expressions(x="sin(t)", y="1-cos(t)")
    res = omnikin.simulate(
        robot,
        omnikin.ExponentialController(2.0),
        target,
        (0, 0, 0),
        2.0,
        DT,
        sensors=Sensors(),
        estimator=WheelOdometry(),
        slip_detector=SlipDetector(),
        imperfections=PlantImperfections(
            slip_events=(SlipEvent(wheel=4, start=1.0, duration=0.3, fraction=0.2),)
        ),
    )
    flagged = res.t[res.slip != 0]
    assert flagged.size and 1.0 < flagged.min() < 1.15 and flagged.max() < 1.45
    assert set(res.slip[res.slip != 0]) == {4}


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(threshold=-0.1), r"slip_detector.threshold = -0.1: must be > 0"),
        (dict(threshold=float("nan")), r"slip_detector.threshold = nan: must be a finite"),
        (dict(hold_time=-1.0), r"slip_detector.hold_time = -1.0: must be >= 0"),
        (dict(window=0.0), r"slip_detector.window = 0.0: must be > 0"),
    ],
    ids=["threshold", "threshold-nan", "hold", "window"],
)
def test_bad_detector_settings_are_refused(kwargs, match):
    with pytest.raises(SimulationError, match=match):
        SlipDetector(**kwargs)
