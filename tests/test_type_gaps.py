"""Booleans where numbers or flags belong: refused on the fast single-command path as on the
general one, and a text "False" is not a true flag."""

from __future__ import annotations

import numpy as np
import pytest

from omnikin import (
    DecoupledController,
    ExponentialController,
    GeometryError,
    PIController,
    SimulationError,
    presets,
)


@pytest.mark.parametrize(
    "velocity",
    [[True, 0, 0], (0.0, np.True_, 0.0), np.array([True, False, True])],
    ids=["python-bool", "numpy-bool", "bool-array"],
)
def test_booleans_are_not_velocities_on_the_fast_path(velocity):
    robot = presets.four_mecanum()
    with pytest.raises(GeometryError, match=r"^velocity = .*: must be an array of real numbers$"):
        robot.wheel_speeds(velocity, 0.0)


def test_booleans_are_not_wheel_speeds_on_the_fast_path():
    with pytest.raises(
        GeometryError, match=r"^wheel_speeds = .*: must be an array of real numbers$"
    ):
        presets.four_mecanum().world_velocity([1.0, True, 0.0, 0.0], 0.0)


def test_the_fast_path_still_takes_numbers():
    robot = presets.four_mecanum()
    np.testing.assert_allclose(
        robot.wheel_speeds((0.1, 0.2, 0.3), 0.4),
        robot.inverse_jacobian(0.4) @ [0.1, 0.2, 0.3],
        rtol=0,
        atol=1e-13,
    )


@pytest.mark.parametrize(
    "build, name",
    [
        (lambda: PIController(0.8, 0.4, anti_windup="False"), "anti_windup"),
        (lambda: PIController(0.8, 0.4, wrap_heading=0), "wrap_heading"),
        (lambda: ExponentialController(0.8, wrap_heading="yes"), "wrap_heading"),
        (lambda: DecoupledController(wrap_heading=None), "wrap_heading"),
    ],
    ids=["text-false", "zero", "text-yes", "none"],
)
def test_flags_must_be_true_or_false(build, name):
    with pytest.raises(SimulationError, match=rf"^{name} = .*: must be True or False$"):
        build()


def test_single_precision_commands_are_computed_in_double():
    robot = presets.four_mecanum()
    v32 = [np.float32(0.1), np.float32(0.2), np.float32(0.3)]
    u = robot.wheel_speeds(v32, 0.4)
    assert u.dtype == np.float64
    np.testing.assert_allclose(
        u, robot.inverse_jacobian(0.4) @ np.array(v32, dtype=float), rtol=0, atol=1e-13
    )


@pytest.mark.parametrize("velocity", [[1j, 0, 0], (np.complex128(1), 0.0, 0.0)], ids=["py", "np"])
def test_complex_commands_are_refused_on_the_fast_path(velocity):
    with pytest.raises(GeometryError, match=r"must be an array of real numbers$"):
        presets.four_mecanum().wheel_speeds(velocity, 0.0)
