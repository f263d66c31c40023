"""The single-command fast path (``omnikin.kinematics.fast``) equals the general path of
``Robot.wheel_speeds`` / ``Robot.world_velocity`` to 1e-12, and declines (returns ``None``)
everything that is not one command, so that the general path handles — and rejects — it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnikin import presets
from omnikin.kinematics.fast import FastKinematics, single_wheel_speeds, single_world_velocity
from strategies import headings, reals, robots, velocities

TOL = 1e-12
PRESETS = {
    "three-omni": presets.three_omni(),
    "four-mecanum": presets.four_mecanum(),
    "six-omni": presets.six_omni(),
}


def _close(actual, expected):
    assert isinstance(actual, np.ndarray) and actual.dtype == float
    assert actual.shape == expected.shape
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=TOL * scale)


@given(robot=robots(), velocity=velocities(), theta=headings())
def test_wheel_speeds_equal_the_general_path(robot, velocity, theta):
    fast = FastKinematics.from_robot(robot)
    _close(fast.wheel_speeds(velocity, theta), robot.wheel_speeds(velocity, theta))


@given(robot=robots(), u=st.lists(reals(-100.0, 100.0), min_size=8, max_size=8), theta=headings())
def test_world_velocity_equals_the_general_path(robot, u, theta):
    fast = FastKinematics.from_robot(robot)
    u = np.array(u[: robot.n_wheels])
    _close(fast.world_velocity(u, theta), robot.world_velocity(u, theta))


@pytest.mark.parametrize("name", list(PRESETS))
@pytest.mark.parametrize(
    "velocity, theta",
    [
        ((1.0, 0.0, 0.0), 0.0),  # straight ahead
        ([0.0, -0.5, 0.0], math.pi / 2),  # strafe, heading north
        (np.array([0.0, 0.0, 2.0]), 7.0),  # spin in place, several turns
        ([0.3, 0.4, -0.8], np.float64(-1.2)),  # everything, numpy scalar heading
        ([1, 2, 3], 1),  # integers
    ],
    ids=["straight", "strafe", "spin", "mixed", "ints"],
)
def test_scenarios_both_directions(name, velocity, theta):
    robot = PRESETS[name]
    fast = FastKinematics.from_robot(robot)
    u = fast.wheel_speeds(velocity, theta)
    _close(u, robot.wheel_speeds(velocity, theta))
    _close(fast.world_velocity(u, theta), np.asarray(velocity, dtype=float))  # G†G = I


@pytest.mark.parametrize(
    "velocity, theta",
    [
        (np.zeros((2, 3)), 0.0),  # a batch of commands
        (np.zeros((1, 3)), 0.0),
        ([[0.0, 0.0, 1.0]] * 3, 0.0),  # three rows that unpack
        ([0.0, 1.0], 0.0),  # wrong length
        ([0.0, 1.0, 2.0, 3.0], 0.0),
        ("abc", 0.0),
        ([0.0, 0.0, 1.0], np.array([0.0, 1.0])),  # a batch of headings
        ([0.0, 0.0, 1.0], np.array(0.5)),  # 0-d array heading
        ([0.0, 0.0, 1.0], "0.5"),
        ([0.0, "x", 1.0], 0.5),
    ],
    ids=[
        "batch",
        "batch-of-one",
        "nested",
        "short",
        "long",
        "text",
        "theta-array",
        "theta-0d",
        "theta-text",
        "text-entry",
    ],
)
def test_declines_what_is_not_one_command(velocity, theta):
    fast = FastKinematics.from_robot(presets.four_mecanum())
    assert fast.wheel_speeds(velocity, theta) is None


@pytest.mark.parametrize(
    "u",
    [np.zeros((3, 4)), np.zeros(3), [1.0] * 5, [1.0, "a", 2.0, 3.0]],
    ids=["batch", "short", "long", "text"],
)
def test_world_velocity_declines_what_is_not_one_command(u):
    fast = FastKinematics.from_robot(presets.four_mecanum())
    assert fast.world_velocity(u, 0.0) is None


def test_matrices_are_exact_in_the_generated_code():
    """The literals round-trip: the code holds G_b and G_b† bit for bit."""
    robot = presets.three_omni(l=0.37, radius=0.061)
    f = single_wheel_speeds(robot.body_jacobian)
    for row in robot.body_jacobian:
        for value in row:
            assert f"({float(value)!r})" in f.__source__
    g = single_world_velocity(robot.body_pseudo_inverse)
    assert g.__source__.count(" * u") == 3 * robot.n_wheels


@pytest.mark.parametrize(
    "bad, match",
    [(np.zeros((4, 2)), r"expected \(n, 3\)"), (np.full((3, 3), np.nan), "not a finite")],
)
def test_refuses_bad_matrices(bad, match):
    with pytest.raises(ValueError, match=match):
        single_wheel_speeds(bad)


def test_results_are_new_arrays():
    fast = FastKinematics.from_robot(presets.four_mecanum())
    a = fast.wheel_speeds([1.0, 0.0, 0.0], 0.0)
    b = fast.wheel_speeds([1.0, 0.0, 0.0], 0.0)
    assert a is not b
    a[0] = 99.0
    assert b[0] != 99.0
