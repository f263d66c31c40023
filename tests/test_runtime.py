"""DriveLoop, the on-robot control loop: driven by a simulated robot's encoders it gives the same
commands and poses as ``omnikin.simulate`` (the same law, target and limit), counts and gyro are
read as documented, and slip is flagged on the residual."""

from __future__ import annotations

import math

import numpy as np
import pytest

import omnikin
from omnikin import presets
from omnikin.control.runtime import DriveLoop
from omnikin.geometry import integrate_body_twist

DT = 0.02


def _plant_run(robot, loop, steps, *, counts_per_revolution=None, gyro=False, slip=None):
    """Move the ideal plant with each command (the exact SE(2) step of simulate) and feed the
    loop the wheel angles (and the true heading as the gyro)."""
    pose = np.array(loop.pose, dtype=float)
    angles = np.zeros(robot.n_wheels)
    commands, poses, flags = [], [], []
    for k in range(steps):
        reading = (
            angles / (2 * math.pi) * counts_per_revolution if counts_per_revolution else angles
        )
        u = np.array(loop.step(k * DT, reading.tolist(), gyro_heading=pose[2] if gyro else None))
        commands.append(u)
        poses.append(np.array(loop.pose))
        flags.append(loop.slipping)
        pose = integrate_body_twist(pose, robot.body_twist(u), DT)
        angles = angles + u * DT
        if slip is not None and k == slip:
            angles[0] += 0.5  # wheel 1 spins 0.5 rad without moving us
    return np.array(commands), np.array(poses), flags


@pytest.mark.parametrize(
    "controller, limit",
    [
        (omnikin.ExponentialController(2.0), None),
        (omnikin.ExponentialController(2.0), 30.0),
        (omnikin.PIController(2.0, 0.5), 30.0),
    ],
)
@pytest.mark.parametrize(
    "target",
    [
        omnikin.StaticTarget((1.0, -0.5, 0.7)),
        omnikin.TrajectoryTarget.from_expressions(x="cos(t)", y="sin(t)"),
    ],
)
def test_the_loop_is_simulate(controller, limit, target):
    robot = presets.four_mecanum()
    steps = 150
    loop = DriveLoop(
        robot,
        controller,
        target,
        dt=DT,
        duration=steps * DT,
        initial_pose=(0.2, 0.1, -0.3),
        wheel_speed_limit=limit,
    )
    u, poses, _ = _plant_run(robot, loop, steps)
    ref = omnikin.simulate(
        robot,
        controller,
        target,
        (0.2, 0.1, -0.3),
        duration=steps * DT,
        dt=DT,
        wheel_speed_limit=limit,
    )
    np.testing.assert_allclose(poses, ref.pose[:steps], rtol=0, atol=1e-10)
    np.testing.assert_allclose(u, ref.wheel_speeds[:steps], rtol=0, atol=1e-8)


def test_counts_and_a_gyro_give_the_same_loop():
    robot = presets.three_omni()
    target = omnikin.StaticTarget((0.5, 0.5, 1.0))
    make = lambda **kw: DriveLoop(
        robot, omnikin.ExponentialController(1.5), target, dt=DT, duration=2.0, **kw
    )
    u_rad, p_rad, _ = _plant_run(robot, make(), 80)
    u_cnt, p_cnt, _ = _plant_run(
        robot, make(counts_per_revolution=2048), 80, counts_per_revolution=2048
    )
    u_gyr, p_gyr, _ = _plant_run(robot, make(), 80, gyro=True)
    np.testing.assert_allclose(u_cnt, u_rad, rtol=0, atol=1e-9)
    np.testing.assert_allclose(p_gyr, p_rad, rtol=0, atol=1e-9)


def test_slip_is_flagged_on_the_step_it_happens():
    robot = presets.four_mecanum()
    loop = DriveLoop(
        robot,
        omnikin.ExponentialController(1.0),
        (1.0, 0.0, 0.0),
        dt=DT,
        duration=2.0,
        wheel_speed_limit=40.0,
    )
    _, _, flags = _plant_run(robot, loop, 40, slip=20)
    assert [k for k, f in enumerate(flags) if f] == [21]
    assert loop.residual < 1e-9


def test_after_the_duration_the_last_pose_is_held():
    target = omnikin.TrajectoryTarget.from_expressions(x="t", y="0")
    loop = DriveLoop(
        presets.four_mecanum(), omnikin.ExponentialController(1.0), target, dt=0.1, duration=1.0
    )
    assert loop.reference(5.0) == (1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert loop.reference(0.55) == pytest.approx((0.55, 0.0, 0.0, 1.0, 0.0, 0.0), abs=1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(controller=omnikin.DecoupledController()), "DriveLoop runs ExponentialController"),
        (dict(dt=0.0), "dt"),
        (dict(duration=1e6, dt=1e-3), "at most"),
        (dict(counts_per_revolution=0), "counts_per_revolution"),
        (dict(initial_pose=(0.0, math.nan, 0.0)), "initial_pose"),
        (dict(controller=omnikin.ExponentialController(300.0)), "lambda\\*dt must be < 2"),
    ],
)
def test_bad_construction(kwargs, match):
    args = dict(
        robot=presets.four_mecanum(),
        controller=omnikin.ExponentialController(1.0),
        target=(1.0, 0.0, 0.0),
        dt=0.01,
        duration=1.0,
    )
    args.update(kwargs)
    with pytest.raises(omnikin.SimulationError, match=match):
        DriveLoop(**args)


def test_bad_steps():
    loop = DriveLoop(
        presets.four_mecanum(), omnikin.ExponentialController(1.0), (1, 0, 0), dt=0.01, duration=1.0
    )
    with pytest.raises(omnikin.SimulationError, match="expected 4"):
        loop.step(0.0, [0.0] * 3)
    with pytest.raises(omnikin.SimulationError, match="must be finite"):
        loop.step(0.0, [0.0, math.nan, 0.0, 0.0])
    loop.step(0.0, [0.0] * 4)
    with pytest.raises(omnikin.SimulationError, match="must increase"):
        loop.step(0.0, [0.0] * 4)
    with pytest.raises(omnikin.SimulationError, match="must be finite"):
        loop.step(0.01, [0.0, math.inf, 0.0, 0.0])
