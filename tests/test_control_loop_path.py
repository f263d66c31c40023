"""The control-loop entry points ``Robot.wheel_speeds_tuple`` / ``world_velocity_tuple``: the
arithmetic of ``wheel_speeds`` / ``world_velocity`` to a few ulps, the same refusals, and robots
that pickle after use (the generated code is rebuilt)."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import omnikin
from omnikin import GeometryError, presets

ROBOTS = [
    presets.three_omni(),
    presets.four_mecanum(),
    presets.six_omni(),
    omnikin.load_robot(omnikin.data.example_path("robots") / "mixed_hybrid.yaml"),
]
finite = st.floats(-1e3, 1e3, allow_nan=False)


@given(
    robot=st.sampled_from(ROBOTS),
    vx=finite,
    vy=finite,
    w=finite,
    theta=st.floats(-20, 20, allow_nan=False),
)
def test_tuple_ik_is_wheel_speeds(robot, vx, vy, w, theta):
    got = robot.wheel_speeds_tuple(vx, vy, w, theta)
    assert type(got) is tuple and all(type(x) is float for x in got)
    want = robot.wheel_speeds(np.array([vx, vy, w]), theta)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * max(1.0, np.abs(want).max()))


@given(robot=st.sampled_from(ROBOTS), data=st.data(), theta=st.floats(-20, 20, allow_nan=False))
def test_tuple_fk_is_world_velocity(robot, data, theta):
    u = data.draw(st.lists(finite, min_size=robot.n_wheels, max_size=robot.n_wheels))
    got = robot.world_velocity_tuple(u, theta)
    assert type(got) is tuple and len(got) == 3
    want = robot.world_velocity(np.array(u), theta)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * max(1.0, np.abs(want).max()))


@pytest.mark.parametrize(
    "args, match",
    [
        ((math.nan, 0.0, 0.0, 0.0), "must be finite"),
        ((1.0, math.inf, 0.0, 0.0), "must be finite"),
        ((1.0, 0.0, 0.0, math.nan), "theta"),
        (("1", 0.0, 0.0, 0.0), "velocity"),
        ((1j, 0.0, 0.0, 0.0), "velocity"),
    ],
)
def test_tuple_ik_refuses_like_wheel_speeds(args, match):
    with pytest.raises(GeometryError, match=match):
        presets.four_mecanum().wheel_speeds_tuple(*args)


@pytest.mark.parametrize(
    "u, theta, match",
    [
        ([1.0, 2.0, 3.0], 0.0, "one entry per wheel"),
        ([1.0, 2.0, 3.0, math.nan], 0.0, "must be finite"),
        ([1.0, 2.0, 3.0, 4.0], math.inf, "theta"),
    ],
)
def test_tuple_fk_refuses_like_world_velocity(u, theta, match):
    with pytest.raises(GeometryError, match=match):
        presets.four_mecanum().world_velocity_tuple(u, theta)


def test_a_used_robot_pickles_and_its_copy_computes_the_same():
    robot = presets.four_mecanum()
    robot.wheel_speeds([1.0, 0.0, 0.0], 0.0)
    robot.world_velocity([1.0] * 4, 0.0)
    robot.wheel_speeds_tuple(1.0, 0.0, 0.0, 0.0)
    robot.world_velocity_tuple([1.0] * 4, 0.0)
    copy = pickle.loads(pickle.dumps(robot))
    assert copy == robot
    assert copy.wheel_speeds_tuple(0.3, -0.2, 0.5, 0.7) == robot.wheel_speeds_tuple(
        0.3, -0.2, 0.5, 0.7
    )
