"""The ros2-style twist limiter (jerk → acceleration → velocity, sign-of-previous bands, NaN =
off, ros2's reverse-deceleration default) and the command timeout."""

from __future__ import annotations

import math

import numpy as np
import pytest

import omnikin
from omnikin import SimulationError
from omnikin.control.twist_limiter import AxisLimits, LimitedController, TwistLimiter, limit_axis

NAN = math.nan


def test_nan_everywhere_is_no_limit():
    assert limit_axis(123.0, -4.0, 7.0, 0.1, AxisLimits()) == 123.0


@pytest.mark.parametrize(
    "v, v0, expected",
    [
        (5.0, 0.0, 0.2),  # from rest: [−max_acceleration, max_acceleration]
        (-5.0, 0.0, -0.2),
        (0.0, 1.0, 1.0 - 0.1),  # v0 > 0, slowing: max_deceleration = −1 m/s²
        (3.0, 1.0, 1.2),  # v0 > 0, speeding up: max_acceleration = 2 m/s²
        (-3.0, -1.0, -1.0 - 0.05),  # v0 < 0, speeding up backwards: max_acceleration_reverse = −0.5
    ],
    ids=["rest+", "rest-", "decel", "accel", "reverse-accel"],
)
def test_acceleration_band_follows_the_sign_of_the_previous_value(v, v0, expected):
    lim = AxisLimits(
        max_acceleration=2.0,
        max_deceleration=-1.0,
        max_acceleration_reverse=-2.0 if v0 >= 0 else -0.5,
        max_deceleration_reverse=3.0,
    )
    assert limit_axis(v, v0, v0, 0.1, lim) == pytest.approx(expected, abs=1e-15)


def test_ros2_reverse_deceleration_default_is_plus_max_acceleration():
    """Unset max_deceleration_reverse: ros2 uses +max_acceleration (2), not −max_deceleration."""
    lim = AxisLimits(max_acceleration=2.0, max_deceleration=-0.5)
    ros2 = limit_axis(0.0, -1.0, -1.0, 0.1, lim)  # braking while reversing
    documented = limit_axis(0.0, -1.0, -1.0, 0.1, lim, ros2_reverse_default=False)
    assert ros2 == pytest.approx(-1.0 + 0.2) and documented == pytest.approx(-1.0 + 0.05)


def test_order_is_jerk_then_acceleration_then_velocity():
    lim = AxisLimits(max_velocity=0.5, max_acceleration=10.0, max_jerk=20.0)
    # jerk: Δv − Δv0 ≤ 20·0.01 = 0.2 → v = 0.4 + 0.1 + 0.2 = 0.7; accel: Δv ≤ 1 → 0.7; velocity → 0.5
    assert limit_axis(5.0, 0.4, 0.3, 0.1, lim) == 0.5
    assert limit_axis(
        5.0, 0.0, 0.0, 0.1, AxisLimits(max_acceleration=10.0, max_jerk=20.0)
    ) == pytest.approx(0.2)


def test_jerk_only_limits_a_growing_acceleration():
    lim = AxisLimits(max_jerk=1.0)
    # accelerating at 1 (Δv0 = 0.1) and asked to stop accelerating: |a| falls, no jerk limit
    assert limit_axis(0.5, 0.5, 0.4, 0.1, lim) == 0.5
    assert limit_axis(0.7, 0.5, 0.4, 0.1, lim) == pytest.approx(0.5 + 0.1 + 0.01)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"max_velocity": -1.0}, r"max_velocity = -1\.0: must be >= 0 or NaN"),
        ({"min_velocity": 1.0}, r"min_velocity = 1\.0: must be <= 0 or NaN"),
        ({"max_deceleration": 1.0}, r"max_deceleration = 1\.0: must be <= 0"),
        ({"max_jerk": math.inf}, r"max_jerk = inf: must be >= 0"),
        ({"max_acceleration": "fast"}, r"max_acceleration = 'fast': must be a number or NaN"),
    ],
    ids=["max-vel", "min-vel", "decel", "inf", "text"],
)
def test_bad_limits_are_refused(kwargs, match):
    with pytest.raises(SimulationError, match=match):
        AxisLimits(**kwargs)


def test_limited_controller_bounds_each_body_axis():
    lim = TwistLimiter(
        linear_x=AxisLimits(max_velocity=0.3, max_acceleration=1.0),
        angular_z=AxisLimits(max_velocity=0.5),
    )
    c = LimitedController(omnikin.ExponentialController(3.0), lim)
    res = omnikin.simulate(
        omnikin.presets.four_mecanum(), c, (2.0, 0.0, 1.0), (0.0, 0.0, 0.0), duration=2.0, dt=0.01
    )
    twist = res.robot.body_twist(res.wheel_speeds)
    assert np.max(np.abs(twist[:, 0])) <= 0.3 + 1e-12
    assert np.max(np.abs(np.diff(np.vstack([np.zeros(3), twist])[:, 0]))) <= 0.01 + 1e-12
    assert np.max(np.abs(twist[:, 2])) <= 0.5 + 1e-12


def test_reference_timeout_brakes_to_zero_between_messages():
    lim = TwistLimiter(linear_x=AxisLimits(max_acceleration=5.0))
    c = LimitedController(
        omnikin.ExponentialController(1.0), lim, reference_timeout=0.05, message_period=0.2
    )
    res = omnikin.simulate(
        omnikin.presets.four_mecanum(), c, (5.0, 0.0, 0.0), (0.0, 0.0, 0.0), duration=0.6, dt=0.01
    )
    vx = res.robot.body_twist(res.wheel_speeds)[:, 0]
    # messages at t = 0, 0.2, 0.4; dropped after 0.05 s → the reference is 0 → braking at 5 m/s²
    assert vx[5] == pytest.approx(0.3, abs=1e-9)  # still accelerating on the message
    assert vx[19] == pytest.approx(0.0, abs=1e-12)  # braked to zero before the next one
    assert vx[21] > 0.0


def test_timeout_zero_uses_each_message_for_one_cycle():
    c = LimitedController(
        omnikin.ExponentialController(1.0), reference_timeout=0.0, message_period=0.05
    )
    res = omnikin.simulate(
        omnikin.presets.four_mecanum(), c, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), duration=0.2, dt=0.01
    )
    moving = np.any(res.wheel_speeds != 0.0, axis=1)
    assert moving.tolist() == [k % 5 == 0 for k in range(20)]


def test_bad_wrapper_arguments():
    with pytest.raises(SimulationError, match="reference_timeout = -1: must be >= 0"):
        LimitedController(omnikin.ExponentialController(1.0), reference_timeout=-1)
    with pytest.raises(SimulationError, match="limiter = 3: must be a TwistLimiter"):
        LimitedController(omnikin.ExponentialController(1.0), 3)
    with pytest.raises(SimulationError, match="must implement the omnikin.control.Controller"):
        LimitedController(object())
