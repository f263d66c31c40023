"""A robot of n wheels: G(θ) (Eq.24–27), least-squares forward kinematics (Eq.28, erratum 2),
the residual, controllability (Eq.29–30, erratum 3) and the refusal of degenerate layouts."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnikin import GeometryError, IllConditionedWarning, Robot, Wheel, presets
from omnikin.errors import RollerPatternWarning
from omnikin.kinematics.robot import (
    CONDITION_WARNING_THRESHOLD,
    COINCIDENT_TOLERANCE,
    RANK_TOLERANCE,
)
from strategies import headings, reals, robots, velocities

PI = math.pi
Q = PI / 4
R = 0.05
TOL = 1e-12


def _rel_close(actual, expected, rel=TOL, scale=None):
    """‖actual − expected‖∞ ≤ rel·scale, elementwise; scale defaults to max(1, ‖expected‖∞)."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape
    if scale is None:
        scale = max(1.0, float(np.abs(expected).max(initial=0.0)))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=rel * scale)


def _rot3(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _mecanum(l1, l2, betas, radius=R):
    """Four α = 0 wheels at front-left, rear-left, rear-right, front-right (the preset's order)."""
    pos = ((l1, l2), (-l1, l2), (-l1, -l2), (l1, -l2))
    return [Wheel(x, y, 0.0, b, radius) for (x, y), b in zip(pos, betas)]


def _eq25_row(w: Wheel, theta: float) -> np.ndarray:
    """g_i(θ) of Eq.25, typed in from the printed formula (with this wheel's radius)."""
    a, t = w.alpha, math.tan(w.beta)
    return (
        np.array(
            [
                -math.sin(a + theta) * t + math.cos(a + theta),
                math.sin(a + theta) + math.cos(a + theta) * t,
                w.x * (math.sin(a) + math.cos(a) * t) + w.y * (math.sin(a) * t - math.cos(a)),
            ]
        )
        / w.radius
    )


# ------------------------------------------------------------------ physical scenarios
# World-frame rates (ẋ, ẏ, θ̇) at heading θ → expected wheel spin [rad/s].
L1, L2 = 0.25, 0.1
S3 = math.sqrt(3.0) / 2.0
SCENARIOS = {
    "mecanum-straight": (presets.four_mecanum(), 0.0, (1.0, 0.0, 0.0), [20.0, 20.0, 20.0, 20.0]),
    "mecanum-reverse": (presets.four_mecanum(), 0.0, (-0.5, 0.0, 0.0), [-10.0] * 4),
    "mecanum-strafe-left": (
        presets.four_mecanum(),
        0.0,
        (0.0, 1.0, 0.0),
        [-20.0, 20.0, -20.0, 20.0],
    ),
    "mecanum-spin-ccw": (
        presets.four_mecanum(),
        0.0,
        (0.0, 0.0, 1.0),
        [-(L1 + L2) / R, -(L1 + L2) / R, (L1 + L2) / R, (L1 + L2) / R],
    ),
    "mecanum-diagonal": (presets.four_mecanum(), 0.0, (1.0, 1.0, 0.0), [0.0, 40.0, 0.0, 40.0]),
    # heading 90°: world +y is body forward
    "mecanum-heading-90-straight": (presets.four_mecanum(), PI / 2, (0.0, 1.0, 0.0), [20.0] * 4),
    "mecanum-heading-90-world-x": (
        presets.four_mecanum(),
        PI / 2,
        (1.0, 0.0, 0.0),
        [20.0, -20.0, 20.0, -20.0],
    ),
    "three-omni-spin": (presets.three_omni(), 0.0, (0.0, 0.0, 1.0), [10.0, 10.0, 10.0]),
    "three-omni-straight": (presets.three_omni(), 0.0, (1.0, 0.0, 0.0), [-S3 / R, 0.0, S3 / R]),
    "three-omni-strafe": (presets.three_omni(), 0.0, (0.0, 1.0, 0.0), [0.5 / R, -1.0 / R, 0.5 / R]),
    "three-omni-heading-180-straight": (
        presets.three_omni(),
        PI,
        (-1.0, 0.0, 0.0),
        [-S3 / R, 0.0, S3 / R],
    ),
    "six-omni-spin": (presets.six_omni(), 0.0, (0.0, 0.0, 2.0), [20.0] * 6),
    "six-omni-straight": (
        presets.six_omni(),
        0.0,
        (1.0, 0.0, 0.0),
        [0.0, -20.0, -math.sqrt(0.5) * 20, 0.0, math.sqrt(0.5) * 20, 20.0],
    ),
    "standing-still": (presets.six_omni(), 1.234, (0.0, 0.0, 0.0), [0.0] * 6),
}


@pytest.mark.parametrize(
    "robot, theta, velocity, expected", SCENARIOS.values(), ids=SCENARIOS.keys()
)
def test_wheel_speeds_physical_scenarios(robot, theta, velocity, expected):
    u = robot.wheel_speeds(velocity, theta)
    _rel_close(u, np.array(expected))
    _rel_close(robot.inverse_jacobian(theta) @ velocity, np.array(expected))
    _rel_close(robot.world_velocity(u, theta), np.array(velocity, dtype=float))


@pytest.mark.parametrize(
    "robot",
    [presets.four_mecanum(), presets.three_omni(), presets.six_omni()],
    ids=["four-mecanum", "three-omni", "six-omni"],
)
def test_off_centre_rotation_about_a_wheel_leaves_it_still(robot):
    # Rotating about the centre of W1 at ω: the body origin moves with v = ω × (0 − p).
    px, py = robot.wheels[0].x, robot.wheels[0].y
    w = 1.5
    twist = np.array([w * py, -w * px, w])
    u = robot.body_wheel_speeds(twist)
    assert abs(u[0]) <= TOL * np.abs(u).max()
    # ... which is spinning in place for the same robot with its origin moved to W1.
    _rel_close(robot.shifted((px, py)).body_wheel_speeds([0.0, 0.0, w]), u)
    _rel_close(robot.body_twist(u), twist)


def test_shifted_moves_positions_only():
    robot = presets.four_mecanum()
    moved = robot.shifted((0.1, -0.2))
    _rel_close(moved.positions, robot.positions - [0.1, -0.2])
    assert [w.alpha for w in moved.wheels] == [w.alpha for w in robot.wheels]
    assert [w.beta for w in moved.wheels] == [w.beta for w in robot.wheels]
    assert moved.name == robot.name
    _rel_close(robot.positions, presets.four_mecanum().positions)  # original untouched


def test_body_and_world_wheel_speeds_agree_at_heading():
    robot = presets.four_mecanum()
    theta = 0.7
    world = np.array([0.3, -1.1, 0.4])
    body = _rot3(theta).T @ world
    _rel_close(robot.wheel_speeds(world, theta), robot.body_wheel_speeds(body))
    _rel_close(robot.body_twist(robot.body_wheel_speeds(body)), body)


# ----------------------------------------------------------------------- properties
@given(robots(), velocities(), headings())
def test_world_velocity_inverts_wheel_speeds(robot, v, theta):
    back = robot.world_velocity(robot.wheel_speeds(v, theta), theta)
    assert np.linalg.norm(back - v) <= TOL * np.linalg.norm(v)


@given(robots(), headings())
def test_inverse_jacobian_is_2pi_periodic(robot, theta):
    _rel_close(robot.inverse_jacobian(theta + 2 * PI), robot.inverse_jacobian(theta))


@given(robots(), headings())
def test_inverse_jacobian_is_body_jacobian_times_rotation(robot, theta):
    expected = robot.inverse_jacobian(0.0) @ _rot3(theta).T
    _rel_close(robot.inverse_jacobian(theta), expected)
    np.testing.assert_array_equal(robot.inverse_jacobian(0.0), robot.body_jacobian)


@given(robots(), headings())
def test_each_row_is_eq25(robot, theta):
    g = robot.inverse_jacobian(theta)
    expected = np.stack([_eq25_row(w, theta) for w in robot.wheels])
    _rel_close(g, expected)


@given(robots(), headings())
def test_forward_jacobian_is_left_inverse_and_least_squares(robot, theta):
    g = robot.inverse_jacobian(theta)
    f = robot.forward_jacobian(theta)
    assert f.shape == (3, robot.n_wheels)
    _rel_close(f @ g, np.eye(3))
    _rel_close(f, np.linalg.solve(g.T @ g, g.T), rel=1e-10)  # (GᵀG)⁻¹Gᵀ, erratum 2
    _rel_close(f, np.linalg.pinv(g), rel=1e-10)


@given(robots(), velocities(), headings())
def test_residual_is_zero_for_consistent_wheel_speeds(robot, v, theta):
    u = robot.wheel_speeds(v, theta)
    res = robot.residual(u)
    assert res.shape == u.shape
    assert np.linalg.norm(res) <= TOL * np.linalg.norm(u)


@given(robots(min_wheels=4), velocities(), headings(), st.data())
def test_residual_measures_inconsistent_wheel_speeds(robot, v, theta, data):
    u = robot.wheel_speeds(v, theta)
    # a wheel-speed error no rigid motion explains: orthogonal to range(G)
    basis = np.linalg.svd(robot.inverse_jacobian(theta), full_matrices=True)[0][:, 3:]
    coef = np.array(
        data.draw(st.lists(reals(-1, 1), min_size=basis.shape[1], max_size=basis.shape[1]))
    )
    if np.linalg.norm(coef) < 1e-3:
        coef = np.ones(basis.shape[1])
    slip = basis @ coef * np.linalg.norm(u) / np.linalg.norm(coef)
    res = robot.residual(u + slip)
    assert np.linalg.norm(res) > 0.5 * np.linalg.norm(slip) > 0
    _rel_close(res, slip, rel=1e-11)
    # least squares ignores the part no rigid motion explains
    back = robot.world_velocity(u + slip, theta)
    assert np.linalg.norm(back - v) <= 1e-11 * np.linalg.norm(v)


@given(robots(), headings())
def test_residual_is_independent_of_heading_and_orthogonal_to_range(robot, theta):
    rng = np.random.default_rng(0)
    u = rng.normal(size=robot.n_wheels)
    res = robot.residual(u)
    g = robot.inverse_jacobian(theta)
    # rounding in the residual is ~eps·cond(G)·‖u‖, and Gᵀ multiplies it by up to ‖G‖
    _rel_close(
        g.T @ res, np.zeros(3), rel=1e-11, scale=float(np.linalg.norm(g, 2) * np.linalg.norm(u))
    )


@given(robots(), st.lists(headings(), min_size=1, max_size=6), st.data())
def test_vectorised_calls_equal_loops(robot, thetas, data):
    th = np.array(thetas)
    n, N = robot.n_wheels, len(thetas)
    vel = np.array([data.draw(velocities()) for _ in range(N)])
    g = robot.inverse_jacobian(th)
    f = robot.forward_jacobian(th)
    u = robot.wheel_speeds(vel, th)
    back = robot.world_velocity(u, th)
    assert g.shape == (N, n, 3) and f.shape == (N, 3, n)
    assert u.shape == (N, n) and back.shape == (N, 3)
    assert robot.residual(u).shape == (N, n)
    # Equal to rounding: batched matrix products may sum in another order than single ones.
    su = np.abs(u).max()
    for k in range(N):
        _rel_close(g[k], robot.inverse_jacobian(thetas[k]), rel=1e-14)
        _rel_close(f[k], robot.forward_jacobian(thetas[k]), rel=1e-14)
        _rel_close(u[k], robot.wheel_speeds(vel[k], thetas[k]), rel=1e-14, scale=su)
        _rel_close(
            back[k], robot.world_velocity(u[k], thetas[k]), rel=1e-14, scale=su * np.abs(f).max()
        )
        _rel_close(robot.residual(u)[k], robot.residual(u[k]), rel=1e-14, scale=su)


def test_heading_arrays_of_any_shape():
    robot = presets.four_mecanum()
    th = np.linspace(-4, 4, 6).reshape(2, 3)
    g = robot.inverse_jacobian(th)
    assert g.shape == (2, 3, 4, 3)
    assert robot.forward_jacobian(th).shape == (2, 3, 3, 4)
    _rel_close(g[1, 2], robot.inverse_jacobian(th[1, 2]))
    # one velocity, many headings
    u = robot.wheel_speeds([1.0, 0.0, 0.2], th.ravel())
    assert u.shape == (6, 4)
    _rel_close(u[4], robot.wheel_speeds([1.0, 0.0, 0.2], th.ravel()[4]))


@given(robots(), headings())
def test_singular_values_and_condition_do_not_depend_on_heading(robot, theta):
    sv = np.linalg.svd(robot.inverse_jacobian(theta), compute_uv=False)
    _rel_close(sv, robot.singular_values, rel=1e-11)
    assert robot.rank == 3
    assert robot.condition_number == pytest.approx(sv[0] / sv[-1], rel=1e-10)


# ------------------------------------------------------- erratum 2: Eq.28 as printed
@pytest.mark.parametrize(
    "factory, n",
    [(presets.four_mecanum, 4), (presets.six_omni, 6)],
    ids=["four-mecanum", "six-omni"],
)
def test_printed_eq28_is_singular_for_more_than_three_wheels(factory, n):
    robot = factory()
    for theta in np.linspace(-PI, PI, 7):
        g = robot.inverse_jacobian(theta)
        ggt = g @ g.T  # n × n, rank 3
        assert ggt.shape == (n, n)
        assert np.linalg.matrix_rank(ggt) == 3 < n
        assert np.linalg.cond(ggt) > 1e14
        # the printed Gᵀ(GGᵀ)⁻¹ (taken as best numpy can) is no left inverse of G ...
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                printed = g.T @ np.linalg.inv(ggt)
            except np.linalg.LinAlgError:
                printed = None
        if printed is not None:
            assert not np.allclose(printed @ g, np.eye(3), atol=1e-6)
        # ... while the library's least-squares (GᵀG)⁻¹Gᵀ is.
        _rel_close(robot.forward_jacobian(theta) @ g, np.eye(3))
        _rel_close(robot.forward_jacobian(theta), np.linalg.inv(g.T @ g) @ g.T, rel=1e-11)


@given(robots(min_wheels=3, max_wheels=3), headings())
def test_printed_eq28_coincides_with_least_squares_for_three_wheels(robot, theta):
    g = robot.inverse_jacobian(theta)
    printed = g.T @ np.linalg.inv(g @ g.T)
    _rel_close(printed, robot.forward_jacobian(theta), rel=1e-9)
    _rel_close(robot.forward_jacobian(theta), np.linalg.inv(g), rel=1e-10)


# ------------------------------------------------------- erratum 3: Eq.29–30
ALL_PRESETS = [(presets.three_omni, 3), (presets.four_mecanum, 4), (presets.six_omni, 6)]
PRESET_IDS = ["three-omni", "four-mecanum", "six-omni"]


@pytest.mark.parametrize("factory, n", ALL_PRESETS, ids=PRESET_IDS)
@pytest.mark.parametrize("theta", [0.0, 1.0, -2.5], ids=["theta0", "theta1", "theta-2.5"])
def test_state_space_is_a_zero_and_b_pseudo_inverse(factory, n, theta):
    robot = factory()
    a, b = robot.state_space(theta)
    np.testing.assert_array_equal(a, np.zeros((3, 3)))
    assert b.shape == (3, n)  # B = G†, not the n × n identity
    _rel_close(b, robot.forward_jacobian(theta))
    if n == 3:
        assert not np.allclose(b, np.eye(3), atol=1e-3)


@pytest.mark.parametrize("factory, n", ALL_PRESETS, ids=PRESET_IDS)
def test_controllability_rank_is_dim_x_not_n(factory, n):
    robot = factory()
    for theta in (0.0, 0.4, -3.0):
        c = robot.controllability_matrix(theta)
        assert c.shape == (3, 3 * n)  # [B, AB, A²B]
        _rel_close(c[:, :n], robot.forward_jacobian(theta))
        np.testing.assert_array_equal(c[:, n:], 0.0)  # A = 0
        rank = np.linalg.matrix_rank(c)
        assert rank == 3  # = dim(x)
        if n > 3:
            assert rank != n  # the printed "rank = n" is wrong
        assert robot.is_controllable(theta) is True


@given(robots(), headings())
def test_every_valid_robot_is_controllable(robot, theta):
    assert robot.is_controllable(theta)


# ------------------------------------------------------------------ degenerate layouts
DEGENERATE = {
    # every roller of one hand: all wheels blind to translation along (1, −1)
    "same-handed-mecanum": (
        _mecanum(0.25, 0.1, [Q, Q, Q, Q]),
        r"rank G = 2 < 3\): it cannot translate along the body direction "
        r"\(-?0\.7071, -?0\.7071\) \[(-45|135) deg\]",
    ),
    "same-handed-mecanum-other-hand": (
        _mecanum(0.25, 0.1, [-Q, -Q, -Q, -Q]),
        r"cannot translate along the body direction "
        r"\(-?0\.7071, -?0\.7071\) \[(45|-135) deg\]",
    ),
    # inverted X pattern on a square chassis: every moment arm is zero
    "swapped-rollers-square": (_mecanum(0.2, 0.2, [Q, -Q, Q, -Q]), r"cannot rotate in place"),
    "all-drives-parallel": (
        [Wheel(0.1 * i, 0.3 * i - 0.2, 0.3, 0.0, R) for i in range(4)],
        r"cannot translate along the body direction .*\[(107\.2|-72\.81) "
        r"deg\]",
    ),
    "all-drives-along-x": (
        [Wheel(0.3, 0.2, 0.0, 0.0, R), Wheel(-0.3, 0.0, 0.0, 0.0, R), Wheel(0.0, -0.2, PI, 0.0, R)],
        r"cannot translate along the body direction \(-?0, -?1\)",
    ),
    "omni-driving-radially": (
        [Wheel(0.5 * math.cos(p), 0.5 * math.sin(p), p, 0.0, R) for p in (0.0, 2.0, 4.0)],
        r"cannot rotate in place",
    ),
    # a mecanum wheel senses motion along (cos(α+β), sin(α+β)); pointing that radially
    # (α = φ − β) leaves no moment arm either
    "mecanum-sensitive-lines-through-centre": (
        [Wheel(0.5 * math.cos(p), 0.5 * math.sin(p), p - 0.5, 0.5, R) for p in (0.0, 2.0, 4.0)],
        r"cannot rotate in place",
    ),
}


@pytest.mark.parametrize("wheels, match", DEGENERATE.values(), ids=DEGENERATE.keys())
def test_degenerate_layouts_name_the_lost_motion(wheels, match):
    with pytest.raises(GeometryError, match=r"robot is not omnidirectional") as info:
        Robot(wheels)
    assert info.match(match)
    assert info.match(r"W1, W2, W3")


def test_all_drive_lines_through_a_point_off_centre():
    # Three omni wheels whose drive lines all meet at (0.2, 0.1): rotation about it is lost.
    p = np.array([0.2, 0.1])
    wheels = []
    for phi in (0.3, 2.2, 4.4):
        pos = p + 0.4 * np.array([math.cos(phi), math.sin(phi)])
        wheels.append(Wheel(pos[0], pos[1], phi, 0.0, R))
    with pytest.raises(
        GeometryError,
        match=r"cannot rotate about the body point "
        r"\(0\.2, 0\.1\) m",
    ):
        Robot(wheels)


@pytest.mark.parametrize("n", [0, 1, 2], ids=["none", "one", "two"])
def test_fewer_than_three_wheels(n):
    wheels = [Wheel(math.cos(k), math.sin(k), k, 0.0, R) for k in range(n)]
    with pytest.raises(GeometryError, match=rf"at least 3 wheels .*; got {n}$"):
        Robot(wheels)


@pytest.mark.parametrize(
    "offset", [0.0, 0.5 * COINCIDENT_TOLERANCE], ids=["same-position", "within-tolerance"]
)
def test_two_wheels_at_the_same_position(offset):
    wheels = [
        Wheel(0.3, 0.2, 0.0, 0.0, R),
        Wheel(-0.3, 0.0, 1.0, 0.0, R),
        Wheel(0.3 + offset, 0.2, PI / 2, 0.0, R),
        Wheel(0.0, -0.3, 2.0, 0.0, R),
    ]
    with pytest.raises(GeometryError, match=r"wheels W1 and W3 are both at \(0\.3, 0\.2\) m"):
        Robot(wheels)


@pytest.mark.parametrize(
    "bad", [(0.0, 0.0, 0.0, 0.0, R), None, "W3", {"x": 0}], ids=["tuple", "none", "str", "dict"]
)
def test_a_non_wheel_in_the_list(bad):
    wheels = [Wheel(0.3, 0.0, PI / 2, 0.0, R), Wheel(-0.3, 0.0, -PI / 2, 0.0, R), bad]
    with pytest.raises(GeometryError, match=r"^wheels\[2\] = .*: must be an omnikin\.Wheel"):
        Robot(wheels)


def test_wheels_may_be_any_iterable():
    robot = presets.three_omni()
    assert Robot(w for w in robot.wheels) == robot


def test_near_singular_robot_warns_but_works():
    # The inverted-X pattern is degenerate on a square chassis; slightly off square, the yaw
    # authority is tiny: condition number ≈ 1e7 > 1e6, rank still 3.
    wheels = _mecanum(0.2, 0.2 + 1e-7, [Q, -Q, Q, -Q])
    with (
        pytest.warns(
            IllConditionedWarning,
            match=r"nearly singular: condition number of G "
            r"is 1e\+07",
        ),
        pytest.warns(RollerPatternWarning, match=r"with every roller mirrored"),
    ):
        robot = Robot(wheels, name="almost-square")
    assert robot.rank == 3
    assert CONDITION_WARNING_THRESHOLD < robot.condition_number < 1 / RANK_TOLERANCE
    v = np.array([0.3, 0.2, 0.1])
    _rel_close(robot.world_velocity(robot.wheel_speeds(v, 0.5), 0.5), v, rel=1e-7)


def test_well_conditioned_robots_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for factory, _ in ALL_PRESETS:
            factory()


# ------------------------------------------------------------------- description
def test_description_properties():
    robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
    assert robot.n_wheels == 4
    assert robot.name == "four-mecanum"
    np.testing.assert_array_equal(robot.radii, [0.05] * 4)
    np.testing.assert_array_equal(
        robot.positions, [[0.25, 0.1], [-0.25, 0.1], [-0.25, -0.1], [0.25, -0.1]]
    )
    assert robot.characteristic_length == pytest.approx(math.hypot(0.25, 0.1), rel=1e-15)
    assert robot.body_pseudo_inverse.shape == (3, 4)
    assert robot.singular_values.shape == (3,)
    assert list(robot.singular_values) == sorted(robot.singular_values, reverse=True)


@pytest.mark.parametrize("attr", ["body_jacobian", "body_pseudo_inverse", "singular_values"])
def test_cached_matrices_are_read_only(attr):
    arr = getattr(presets.six_omni(), attr)
    with pytest.raises(ValueError, match="read-only"):
        arr[0] = 1.0


def test_equality_hash_and_repr():
    a, b = presets.three_omni(), presets.three_omni()
    assert a == b and hash(a) == hash(b)
    assert a != presets.three_omni(l=0.4)
    assert a != "three-omni"
    assert repr(a) == "Robot('three-omni', 3 wheels: omni)"
    assert repr(Robot(a.wheels)) == "Robot(3 wheels: omni)"
    mixed = Robot(
        [
            Wheel(0.2, 0.1, 0.0, -Q, R),
            Wheel(-0.2, 0.1, PI / 2, 0.0, R),
            Wheel(-0.2, -0.1, PI / 2, 0.0, R),
            Wheel(0.2, -0.1, 0.0, Q, R),
        ]
    )
    assert repr(mixed) == "Robot(4 wheels: mecanum/omni)"


@pytest.mark.parametrize(
    "center",
    [(1.0,), (1.0, 2.0, 3.0), ("a", 1.0), "ab", (float("nan"), 0.0)],
    ids=["short", "long", "string-entry", "string", "nan"],
)
def test_shifted_refuses_a_bad_center(center):
    with pytest.raises(
        GeometryError,
        match=r"^center (= .*: (must be an array of real numbers|entries must be finite)|has shape .*: expected)",
    ):
        presets.four_mecanum().shifted(center)


@pytest.mark.parametrize(
    "call, match",
    [
        (
            lambda r: r.wheel_speeds("abc", 0.0),
            r"velocity = 'abc': must be an array of real numbers",
        ),
        (
            lambda r: r.wheel_speeds([1.0, 2.0], 0.0),
            r"velocity has shape \(2,\): expected \(\.\.\., 3\), one entry per world rate",
        ),
        (
            lambda r: r.wheel_speeds([float("nan"), 0.0, 0.0], 0.0),
            r"velocity = \[nan, 0\.0, 0\.0\]: entries must be finite",
        ),
        (
            lambda r: r.wheel_speeds([1.0, 2.0, 3.0], None),
            r"theta = None: must be finite \(radians\)",
        ),
        (
            lambda r: r.wheel_speeds([1.0, 2.0, 3.0], "x"),
            r"theta = 'x': must be an angle in radians",
        ),
        (
            lambda r: r.wheel_speeds([1.0, 2.0, 3.0], True),
            r"theta = True: must be an angle in radians",
        ),
        (
            lambda r: r.wheel_speeds([1.0, 2.0, 3.0], float("inf")),
            r"theta = inf: must be finite \(radians\)",
        ),
        (
            lambda r: r.world_velocity([1.0, 2.0, 3.0], 0.0),
            r"wheel_speeds has shape \(3,\): expected \(\.\.\., 4\), one entry per wheel",
        ),
        (
            lambda r: r.residual([1.0, 2.0, 3.0, float("nan")]),
            r"wheel_speeds = .*: entries must be finite",
        ),
        (lambda r: r.inverse_jacobian("a"), r"theta = 'a': must be an angle in radians"),
        (lambda r: r.state_space("a"), r"theta = 'a': must be an angle in radians"),
    ],
    ids=[
        "text",
        "short",
        "nan",
        "theta-none",
        "theta-text",
        "theta-bool",
        "theta-inf",
        "fk-short",
        "residual-nan",
        "jacobian-text",
        "state-space-text",
    ],
)
def test_bad_arguments_raise_geometry_errors(call, match):
    with pytest.raises(GeometryError, match=match):
        call(presets.four_mecanum())


@pytest.mark.parametrize(
    "radius, match",
    [
        (1e-320, r"radius = 1e-320: must lie between 1e-06"),
        (1e-300, r"radius = 1e-300: must lie between"),
        (1e308, r"radius = 1e\+308: must lie between"),
    ],
    ids=["denormal", "tiny", "huge"],
)
def test_radii_outside_the_physical_range_are_refused(radius, match):
    with pytest.raises(GeometryError, match=match):
        Wheel(0.3, 0.0, 1.0, 0.0, radius)


def test_too_many_wheels_are_refused_before_any_quadratic_work():
    from omnikin.kinematics.robot import MAX_ROBOT_WHEELS

    wheels = [Wheel(0.1 * i, 0.0, 1.0, 0.0, 0.05) for i in range(MAX_ROBOT_WHEELS + 1)]
    with pytest.raises(GeometryError, match=rf"a robot of {MAX_ROBOT_WHEELS + 1} wheels: at most"):
        Robot(wheels)


def test_name_must_be_text():
    with pytest.raises(GeometryError, match=r"name = 5: must be a string"):
        Robot(presets.three_omni().wheels, name=5)
