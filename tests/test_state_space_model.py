"""Robot.state_space_model: Eq.29 as a python-control StateSpace (issue 27 item 12)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from omnikin import GeometryError, presets


def test_continuous_model_is_eq29():
    robot = presets.four_mecanum()
    sys = robot.state_space_model(theta=0.3)
    a, b = robot.state_space(0.3)
    np.testing.assert_array_equal(sys.A, a)
    np.testing.assert_array_equal(sys.B, b)
    np.testing.assert_array_equal(sys.C, np.eye(3))
    assert sys.isctime() and sys.input_labels == ["u1", "u2", "u3", "u4"]
    assert sys.state_labels == ["x", "y", "theta"]
    # controllable (Eq.30): rank 3
    assert np.linalg.matrix_rank(control.ctrb(sys.A, sys.B)) == 3


def test_discrete_model_steps_like_the_euler_plant():
    robot = presets.three_omni()
    sys = robot.state_space_model(theta=0.0, dt=0.01)
    u = robot.wheel_speeds([1.0, -0.5, 0.2], 0.0)
    t, y = control.forced_response(
        sys, T=np.arange(3) * 0.01, U=np.tile(u, (3, 1)).T, X0=[0.0, 0.0, 0.0]
    )
    np.testing.assert_allclose(y[:, 2], [0.02, -0.01, 0.004], rtol=1e-12)


@pytest.mark.parametrize("dt", [0.0, -1.0, math.nan, "0.1"])
def test_bad_sample_time(dt):
    with pytest.raises(GeometryError, match="must be a finite sample time > 0"):
        presets.three_omni().state_space_model(dt=dt)
