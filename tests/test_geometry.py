"""Planar rotations, angle wrapping and the SE(2) exponential (omnikin.geometry)."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnikin.geometry import (
    body_to_world,
    integrate_body_twist,
    rotation,
    se2_exp,
    unwrap_angles,
    wrap_angle,
    world_to_body,
)
from strategies import reals

PI = math.pi


# --------------------------------------------------------------------------------- rotation
@pytest.mark.parametrize(
    "theta",
    [0.0, 0.3, PI / 2, PI, -2.5, 10.0],
    ids=["zero", "small", "quarter", "half", "negative", "many-turns"],
)
def test_rotation_is_proper_orthogonal(theta):
    r = rotation(theta)
    np.testing.assert_allclose(r.T @ r, np.eye(2), rtol=0, atol=1e-15)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-15)


def test_rotation_is_counter_clockwise():
    # REP-103: a quarter turn takes body x (forward) to world y (left).
    np.testing.assert_allclose(rotation(PI / 2) @ [1.0, 0.0], [0.0, 1.0], atol=1e-16)
    np.testing.assert_allclose(rotation(PI / 2) @ [0.0, 1.0], [-1.0, 0.0], atol=1e-16)


# ------------------------------------------------------------------------------- wrap_angle
@pytest.mark.parametrize(
    "angle, expected",
    [
        (0.0, 0.0),
        (1.0, 1.0),
        (-1.0, -1.0),
        (PI, PI),
        (-PI, PI),
        (3 * PI, PI),
        (-3 * PI, PI),
        (2 * PI, 0.0),
        (7.0, 7.0 - 2 * PI),
        (-7.0, -7.0 + 2 * PI),
        (100.0, 100.0 - 32 * PI),
    ],
    ids=[
        "zero",
        "one",
        "minus-one",
        "pi",
        "minus-pi-maps-to-pi",
        "three-pi",
        "minus-three-pi",
        "two-pi",
        "seven",
        "minus-seven",
        "hundred",
    ],
)
def test_wrap_angle_values(angle, expected):
    assert wrap_angle(angle) == pytest.approx(expected, abs=1e-13)


def test_wrap_minus_pi_is_exactly_pi():
    assert wrap_angle(-PI) == PI
    assert wrap_angle(PI) == PI


@pytest.mark.parametrize("ulps", [1, 2, 3], ids=["1ulp", "2ulp", "3ulp"])
def test_wrap_angle_just_above_pi_stays_in_half_open_interval(ulps):
    # π + a few ulps wraps to just above −π; in floating point that may round onto −π itself,
    # which the half-open interval (−π, π] excludes.
    a = PI
    for _ in range(ulps):
        a = math.nextafter(a, math.inf)
    w = wrap_angle(a)
    assert -PI < w <= PI
    assert abs(math.remainder(w - a, 2 * PI)) < 1e-15


@given(reals(-1e4, 1e4))
def test_wrap_angle_range_and_equivalence(a):
    w = wrap_angle(a)
    assert isinstance(w, float)
    assert -PI < w <= PI
    assert abs(math.remainder(w - a, 2 * PI)) <= 1e-12 * max(1.0, abs(a))


def test_wrap_angle_on_arrays_keeps_shape():
    a = np.array([[-PI, 0.0, 4.0], [7.0, -7.0, PI]])
    w = wrap_angle(a)
    assert isinstance(w, np.ndarray) and w.shape == (2, 3)
    np.testing.assert_allclose(
        w, [[PI, 0.0, 4.0 - 2 * PI], [7.0 - 2 * PI, 2 * PI - 7.0, PI]], atol=1e-15
    )


def test_unwrap_angles_removes_jumps():
    true = np.linspace(0.0, 6 * PI, 200)
    np.testing.assert_allclose(unwrap_angles(wrap_angle(true)), true, atol=1e-12)


def test_unwrap_angles_works_along_last_axis():
    true = np.stack([np.linspace(0, 5 * PI, 50), np.linspace(0, -5 * PI, 50)])
    out = unwrap_angles(wrap_angle(true))
    assert out.shape == (2, 50)
    np.testing.assert_allclose(out, true, atol=1e-12)


# ------------------------------------------------------------------------- frame rotations
@given(reals(-10, 10), reals(-10, 10), reals(-10, 10), reals(-20, 20))
def test_world_and_body_rates_are_inverse(vx, vy, w, theta):
    v = np.array([vx, vy, w])
    back = body_to_world(world_to_body(v, theta), theta)
    np.testing.assert_allclose(back, v, rtol=0, atol=1e-13 * (1 + np.abs(v).max()))
    np.testing.assert_array_equal(world_to_body(v, theta)[2], w)  # yaw rate is frame-free


def test_world_to_body_at_quarter_turn():
    # Heading 90°: moving along world +y is moving forward in the body.
    np.testing.assert_allclose(world_to_body([0.0, 1.0, 0.5], PI / 2), [1.0, 0.0, 0.5], atol=1e-16)


def test_frame_rotations_broadcast_headings():
    theta = np.linspace(-3, 3, 7)
    v = np.array([1.0, -2.0, 0.3])
    out = world_to_body(v, theta)
    assert out.shape == (7, 3)
    for k, th in enumerate(theta):
        np.testing.assert_allclose(out[k], world_to_body(v, float(th)), rtol=0, atol=1e-15)


# ------------------------------------------------------------------------ SE(2) exponential
def _rk4_pose(pose, twist, t_end, steps=4000):
    """Fine RK4 integration of ẋ = R(θ)(v_x, v_y), θ̇ = ω for a constant body twist."""
    vx, vy, w = twist

    def f(p):
        c, s = math.cos(p[2]), math.sin(p[2])
        return np.array([c * vx - s * vy, s * vx + c * vy, w])

    p = np.array(pose, dtype=float)
    h = t_end / steps
    for _ in range(steps):
        k1 = f(p)
        k2 = f(p + 0.5 * h * k1)
        k3 = f(p + 0.5 * h * k2)
        k4 = f(p + h * k3)
        p = p + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return p


SCENARIOS = {
    "straight": ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 2.0),
    "strafe": ((0.5, -0.2, 0.4), (0.0, 0.7, 0.0), 1.5),
    "spin-in-place": ((1.0, 2.0, -1.0), (0.0, 0.0, 2.0), 1.0),
    "arc": ((0.2, 0.2, -0.5), (1.0, 0.3, 0.8), 2.0),
    "full-circle": ((0.0, 0.0, 0.0), (1.0, 0.0, 2 * PI), 1.0),
    "clockwise-arc": ((-1.0, 0.5, 3.0), (0.4, -0.9, -1.7), 1.2),
    "tiny-yaw-rate": ((0.0, 0.0, 0.0), (1.0, 0.5, 2e-5), 3.0),
}


@pytest.mark.parametrize("pose, twist, t_end", SCENARIOS.values(), ids=SCENARIOS.keys())
def test_integrate_body_twist_matches_fine_numerical_integration(pose, twist, t_end):
    exact = integrate_body_twist(pose, twist, t_end)
    np.testing.assert_allclose(exact, _rk4_pose(pose, twist, t_end), rtol=0, atol=1e-11)


def test_full_circle_returns_to_start():
    pose = np.array([0.3, -0.1, 0.7])
    end = integrate_body_twist(pose, [1.0, 0.5, 2 * PI], 1.0)
    np.testing.assert_allclose(end[:2], pose[:2], atol=1e-15)
    assert end[2] == pytest.approx(pose[2] + 2 * PI, abs=1e-15)  # heading is not wrapped


def test_spin_in_place_does_not_move():
    np.testing.assert_array_equal(se2_exp([0.0, 0.0, 3.0], 2.0), [0.0, 0.0, 6.0])


def test_zero_yaw_rate_is_a_straight_line():
    np.testing.assert_array_equal(se2_exp([1.5, -0.5, 0.0], 2.0), [3.0, -1.0, 0.0])


def _se2_exp_reference(twist, dt):
    """se(2) exponential in 50-digit arithmetic."""
    with mpmath.workdps(50):
        vx, vy, w = (mpmath.mpf(float(c)) for c in twist)
        dt = mpmath.mpf(float(dt))
        phi = w * dt
        if phi == 0:
            return np.array([float(vx * dt), float(vy * dt), 0.0])
        a = mpmath.sin(phi) / phi
        b = (1 - mpmath.cos(phi)) / phi
        return np.array([float((a * vx - b * vy) * dt), float((b * vx + a * vy) * dt), float(phi)])


def _around(x, k):
    out = [x]
    for _ in range(k):
        out.append(math.nextafter(out[-1], math.inf))
        out.insert(0, math.nextafter(out[0], -math.inf))
    return out


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["ccw", "cw"])
def test_se2_exp_small_angle_branch_is_continuous_at_switch(sign):
    # The series branch serves |ωdt| < 1e-4; on both sides of the switch the result must be the
    # exact exponential to a few ulps, so there is no step at the switch.
    twist_xy = (1.0, 1.0)
    values = []
    for phi in _around(1e-4, 3):
        twist = (*twist_xy, sign * phi)
        got = se2_exp(twist, 1.0)
        np.testing.assert_allclose(got, _se2_exp_reference(twist, 1.0), rtol=0, atol=5e-16)
        values.append(got)
    steps = np.abs(np.diff(np.array(values)[:, :2], axis=0))
    assert steps.max() <= 1e-15


@given(
    st.floats(1e-9, 1.0).map(lambda x: x * x),
    st.sampled_from([1.0, -1.0]),
    reals(-5, 5),
    reals(-5, 5),
)
def test_se2_exp_accurate_to_rounding_for_small_and_moderate_angles(phi, sign, vx, vy):
    twist = (vx, vy, sign * phi)
    scale = abs(vx) + abs(vy)
    np.testing.assert_allclose(
        se2_exp(twist, 1.0), _se2_exp_reference(twist, 1.0), rtol=0, atol=1e-15 * max(scale, 1e-300)
    )


@given(reals(-3, 3), reals(-3, 3), reals(-4, 4), reals(0.0, 2.0), reals(0.0, 2.0))
def test_se2_exp_composes_for_a_constant_twist(vx, vy, w, t1, t2):
    pose = np.array([0.1, -0.3, 0.25])
    twist = (vx, vy, w)
    two_steps = integrate_body_twist(integrate_body_twist(pose, twist, t1), twist, t2)
    one_step = integrate_body_twist(pose, twist, t1 + t2)
    np.testing.assert_allclose(
        two_steps, one_step, rtol=0, atol=1e-12 * (1 + abs(vx) + abs(vy) + abs(w))
    )


def test_se2_exp_vectorised_equals_loop():
    rng = np.random.default_rng(3)
    twists = rng.uniform(-2, 2, size=(20, 3))
    twists[:5, 2] = rng.uniform(-1e-5, 1e-5, size=5)  # some on the series branch
    batch = se2_exp(twists, 0.1)
    assert batch.shape == (20, 3)
    for k in range(20):
        np.testing.assert_allclose(batch[k], se2_exp(twists[k], 0.1), rtol=0, atol=1e-16)
    poses = rng.uniform(-1, 1, size=(20, 3))
    out = integrate_body_twist(poses, twists, 0.1)
    for k in range(20):
        np.testing.assert_allclose(
            out[k], integrate_body_twist(poses[k], twists[k], 0.1), rtol=0, atol=1e-15
        )
