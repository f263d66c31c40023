"""Robot-level module optimisation: no split turns (allwpilib #5313), modules at rest keep their
angle (#7175), cosine compensation, and what the transition does to the heading on the ideal
swerve plant (modules steer at their rate limit, pushing only the aligned component)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin.errors import GeometryError
from omnikin.kinematics.swerve import ModuleStates, SwerveRobot
from omnikin.kinematics.swerve_optimise import (
    optimise_modules,
    split_cost,
    steering_turns,
)
from omnikin.simulation.swerve_plant import transition_yaw

ROBOT = SwerveRobot.square(0.29, 0.0508, steering_rate_limit=12.0)
SPEED = 3.0 / 0.0508  # 3 m/s at the contact, in rad/s


def _turns(out, current):
    moving = out.speeds != 0
    return steering_turns(current, out.angles)[moving]


def _no_split(turns) -> bool:
    return bool(np.all(turns > 0) or np.all(turns < 0))


# ------------------------------------------------------------------------ allwpilib #5313
@pytest.mark.parametrize(
    "current_deg, target_deg",
    [
        ([0, 0, 0, 0], [88, 88, 88, 92]),  # strafe from forward: targets near 90°
        ([88, 88, 88, 92], [0, 0, 0, 0]),  # forward from a strafe: currents near 90°
    ],
    ids=["targets-near-90", "currents-near-90"],
)
def test_issue_5313_three_at_88_one_at_92_turn_together(current_deg, target_deg):
    current = np.radians(current_deg)
    target = ModuleStates([SPEED] * 4, np.radians(target_deg))
    ours = optimise_modules(ROBOT, target, current)
    wpi = optimise_modules(ROBOT, target, current, method="module")
    assert _no_split(_turns(ours, current))
    assert not _no_split(_turns(wpi, current))  # WPILib splits: +88° and −88°
    assert np.max(np.abs(_turns(ours, current))) <= math.radians(92) + 1e-12
    # flips never change what the modules ask of the floor: the twist is the command's
    assert np.allclose(ROBOT.body_twist(ours), ROBOT.body_twist(target), atol=1e-12, rtol=0)
    # on the plant, WPILib's split yaws the robot by degrees; the joint choice by far less
    yaw_ours = transition_yaw(ROBOT, target, current)
    yaw_wpi = transition_yaw(ROBOT, target, current, optimise="module")
    assert abs(yaw_wpi) > math.radians(5.0)
    assert abs(yaw_ours) < 0.15 * abs(yaw_wpi)


def test_a_rigid_strafe_from_a_parallel_start_does_not_yaw_at_all():
    """All modules start parallel, the command is a pure translation: they sweep together and
    push equal parallel vectors, so the plant's heading stays 0 to rounding."""
    target = ROBOT.module_states([0.0, 3.0, 0.0])
    current = np.full(4, math.radians(-1.0))  # 91° to go: WPILib would flip all
    assert transition_yaw(ROBOT, target, current) == pytest.approx(0.0, abs=1e-12)


def test_1000_random_near_90_degree_cases_never_split():
    """Modules near one angle (±3°, noise on a straight drive), a rigid command whose module
    angles are within ±4° of 90° from it (a strafe with a little rotation and forward speed)."""
    rng = np.random.default_rng(5313)
    splits_ours = splits_wpi = 0
    yaw_ours, yaw_wpi = [], []
    for k in range(1000):
        base = rng.uniform(-math.pi, math.pi)
        current = base + np.radians(rng.uniform(-3, 3, 4))
        vy = rng.uniform(1.0, 4.0) * rng.choice([-1, 1])
        twist = np.array([rng.uniform(-0.05, 0.05) * abs(vy), vy, rng.uniform(-0.1, 0.1) * vy])
        body = (
            np.array(
                [
                    [math.cos(base), -math.sin(base), 0],
                    [math.sin(base), math.cos(base), 0],
                    [0, 0, 1],
                ]
            )
            @ twist
        )  # the command, turned with the modules
        target = ROBOT.module_states(body)
        ours = optimise_modules(ROBOT, target, current)
        wpi = optimise_modules(ROBOT, target, current, method="module")
        t_ours = _turns(ours, current)
        assert _no_split(t_ours), k
        assert np.allclose(ROBOT.body_twist(ours), body, atol=1e-12, rtol=0)
        splits_ours += not _no_split(t_ours)
        splits_wpi += not _no_split(_turns(wpi, current))
        if k < 100:  # the plant runs are slower: the first 100 cases
            yaw_ours.append(abs(transition_yaw(ROBOT, target, current, dt=2e-3)))
            yaw_wpi.append(abs(transition_yaw(ROBOT, target, current, dt=2e-3, optimise="module")))
    assert splits_ours == 0
    assert splits_wpi > 300  # WPILib splits in a large share of them
    # measured (docs/swerve.md): omnikin median 0.46°, max 2.0°; WPILib median 3.0°, max 14°
    # (the remaining yaw is the modules' different targets, not a split)
    assert max(yaw_ours) < math.radians(2.5)
    assert np.median(yaw_wpi) > 4 * np.median(yaw_ours)
    assert max(yaw_wpi) > math.radians(10.0)


# ------------------------------------------------------------------------ allwpilib #7175
def test_a_module_at_rest_keeps_its_angle():
    current = np.radians([10, -20, 30, 170])
    target = ModuleStates([SPEED, 0.0, SPEED, 0.0], np.radians([10, 90, 45, 0]))
    for method in ("robot", "module"):
        out = optimise_modules(ROBOT, target, current, method=method)
        assert out.angles[1] == pytest.approx(current[1], abs=1e-15)
        assert out.angles[3] == pytest.approx(current[3], abs=1e-15)
        assert out.speeds[1] == 0.0 and out.speeds[3] == 0.0


def test_module_states_at_rest_keep_the_previous_angles():
    spin = ROBOT.module_states([0.0, 0.0, 1.0])
    rest = ROBOT.module_states([0.0, 0.0, 0.0], previous_angles=spin.angles)
    assert np.array_equal(rest.angles, spin.angles) and np.all(rest.speeds == 0.0)
    # rotating about module 1: that module is at rest and keeps its angle, the others move
    about = ROBOT.module_states(
        [0.0, 0.0, 1.0], center=ROBOT.positions[0], previous_angles=[0.3, 0.0, 0.0, 0.0]
    )
    assert about.angles[0] == 0.3 and about.speeds[0] == 0.0


# ------------------------------------------------------------------------ cosine compensation
def test_cosine_compensation_projects_the_command_on_the_module_axis():
    current = np.radians([0, 30, 60, 80])
    target = ModuleStates([SPEED] * 4, np.radians([0, 0, 0, 0]))
    out = optimise_modules(ROBOT, target, current, cosine_compensation=True)
    # pushing along the current axis, the module delivers speed·cos(error) of the command
    assert np.allclose(out.speeds, SPEED * np.cos(np.radians([0, 30, 60, 80])), atol=1e-12)


# ------------------------------------------------------------------------ properties
angles = st.floats(-math.pi, math.pi, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(angles, min_size=4, max_size=4),
    st.lists(angles, min_size=4, max_size=4),
    st.lists(st.floats(-80, 80, allow_nan=False), min_size=4, max_size=4),
)
def test_joint_choice_keeps_the_velocities_and_never_costs_more_than_wpilib(cur, tgt, speeds):
    current = np.array(cur)
    target = ModuleStates(speeds, tgt)
    ours = optimise_modules(ROBOT, target, current)
    wpi = optimise_modules(ROBOT, target, current, method="module")
    radii = ROBOT.radii
    moving = np.abs(np.array(speeds)) * radii > 1e-6
    assert np.allclose(ours.vectors(radii)[moving], target.vectors(radii)[moving], atol=1e-9)
    assert split_cost(_turns(ours, current)) <= split_cost(_turns(wpi, current)) + 1e-12
    assert np.all(np.abs(ours.angles) <= math.pi)


def test_bad_input_is_refused():
    target = ModuleStates([1.0] * 4, [0.0] * 4)
    with pytest.raises(GeometryError, match=r"method = 'best': must be one of robot, module"):
        optimise_modules(ROBOT, target, [0.0] * 4, method="best")
    with pytest.raises(GeometryError, match=r"current_angles has shape \(3,\)"):
        optimise_modules(ROBOT, target, [0.0] * 3)
    with pytest.raises(GeometryError, match=r"expected ModuleStates of shape \(4,\)"):
        optimise_modules(ROBOT, ModuleStates([1.0] * 3, [0.0] * 3), [0.0] * 4)
