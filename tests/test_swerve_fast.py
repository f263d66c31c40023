"""The control-loop tuple path ``SwerveRobot.module_states_tuple`` against the general path
``module_states`` (same inputs: equal to 1e-15 relative, angles to the last bit where atan2 is
the same call), its fallbacks (numpy scalars, arrays, bad input → the general path's errors), and
the keep-angle-at-rest rule."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import omnikin
from omnikin.errors import GeometryError
from omnikin.kinematics.swerve import SwerveModule, SwerveRobot

EXAMPLES = omnikin.data.example_path("robots")
ROBOTS = {
    "square": omnikin.load_robot(EXAMPLES / "swerve_square.yaml", swerve=True),
    "three": omnikin.load_robot(EXAMPLES / "swerve_three.yaml", swerve=True),
    "six": omnikin.load_robot(EXAMPLES / "swerve_six_long.yaml", swerve=True),
    "odd": SwerveRobot(
        [
            SwerveModule(0.31, -0.07, 0.041),
            SwerveModule(-0.2, 0.33, 0.063),
            SwerveModule(0, 0, 0.05),
        ]
    ),
}


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_the_tuple_path_is_the_general_path(name):
    robot = ROBOTS[name]
    rng = np.random.default_rng(5)
    for k in range(1000):
        vx, vy, w = (float(x) for x in rng.uniform(-4, 4, 3))
        if k % 10 == 0:
            vx = vy = w = 0.0
        prev = (
            None
            if k % 2
            else tuple(float(a) for a in rng.uniform(-math.pi, math.pi, robot.n_modules))
        )
        speeds, angles = robot.module_states_tuple(vx, vy, w, prev)
        ref = robot.module_states([vx, vy, w], previous_angles=prev)
        assert type(speeds) is tuple and type(angles) is tuple
        assert all(type(x) is float for x in speeds + angles)
        np.testing.assert_allclose(speeds, ref.speeds, rtol=1e-15, atol=0)
        np.testing.assert_array_equal(angles, ref.angles)


def test_a_module_at_rest_keeps_its_previous_angle_and_others_turn():
    robot = SwerveRobot(
        [SwerveModule(0.0, 0.0, 0.05), SwerveModule(0.4, 0.0, 0.05), SwerveModule(0, 0.4, 0.05)]
    )
    # a pure spin about the first module: it is at rest, the others move
    speeds, angles = robot.module_states_tuple(0.0, 0.0, 1.0, (0.7, 0.7, 0.7))
    assert speeds[0] == 0.0 and angles[0] == 0.7
    assert speeds[1] == pytest.approx(8.0, rel=1e-15) and angles[1] == math.pi / 2
    assert angles[2] == math.pi  # (−0.4, 0): atan2 gives π
    # atan2(−0.0, x < 0) = −π is returned as π, as the general path does
    s, a = robot.module_states_tuple(-1.0, -0.0, 0.0)
    assert a == (math.pi,) * 3 and robot.module_states([-1.0, -0.0, 0.0]).angles.tolist() == list(a)


@pytest.mark.parametrize(
    "args",
    [
        (np.float64(1.0), 0.5, 2.0, None),
        (1, 0, 2, None),
        (1.0, 0.5, 2.0, [0.1, 0.2, 0.3, 0.4]),
        (1.0, 0.5, 2.0, (4.0, 0.2, 0.3, -5.0)),  # outside (−π, π]: wrapped by the general path
        (0.0, 0.0, 0.0, np.array([0.1, 0.2, 0.3, 0.4])),  # an array: the general path
    ],
    ids=["numpy-scalar", "ints", "list-previous", "unwrapped-previous", "array-previous"],
)
def test_other_inputs_give_the_general_paths_result(args):
    robot = ROBOTS["square"]
    vx, vy, w, prev = args
    speeds, angles = robot.module_states_tuple(*args)
    ref = robot.module_states([vx, vy, w], previous_angles=prev)
    np.testing.assert_allclose(speeds, ref.speeds, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(angles, ref.angles)


@pytest.mark.parametrize(
    "args, message",
    [
        ((float("nan"), 0.0, 0.0), r"twist"),
        ((1.0, float("inf"), 0.0), r"twist"),
        ((1.0, "fast", 0.0), r"twist"),
        ((True, 0.0, 0.0), r"twist"),
        ((1.0, 0.0, 0.0, (0.0, 0.0)), r"previous_angles"),
        ((1.0, 0.0, 0.0, (0.0, 0.0, float("nan"), 0.0)), r"previous_angles"),
    ],
    ids=["nan", "inf", "text", "bool", "short-previous", "nan-previous"],
)
def test_bad_input_raises_the_general_paths_error(args, message):
    with pytest.raises(GeometryError, match=message):
        ROBOTS["square"].module_states_tuple(*args)


_REAL = st.floats(-50.0, 50.0, allow_nan=False, allow_infinity=False)


@given(_REAL, _REAL, _REAL, st.lists(st.floats(-math.pi, math.pi), min_size=4, max_size=4))
def test_property_the_tuple_path_is_the_general_path(vx, vy, w, prev):
    robot = ROBOTS["square"]
    prev = tuple(math.pi if a == -math.pi else a for a in prev)
    speeds, angles = robot.module_states_tuple(vx, vy, w, prev)
    ref = robot.module_states([vx, vy, w], previous_angles=prev)
    np.testing.assert_allclose(speeds, ref.speeds, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(angles, ref.angles)
    assert all(-math.pi < a <= math.pi for a in angles)
