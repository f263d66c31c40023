"""The exact feasible-speed region under wheel speed limits (omnikin.kinematics.feasibility)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import reals, robots

import omnikin
from omnikin import GeometryError, SimulationError, feasible_region, presets

R = 0.05
L = 60.0


def _closed_form(robot, limits, d):
    """min_i L_i / |g_i·d| with g_i the rows of G(0), from the public inverse Jacobian."""
    g = robot.inverse_jacobian(0.0)
    return min(li / abs(gi @ d) for li, gi in zip(limits, g) if abs(gi @ d) > 0)


# ------------------------------------------------------------------ max_speed
@settings(max_examples=200)
@given(robots(), st.tuples(reals(-1, 1), reals(-1, 1), reals(-1, 1)), st.floats(1.0, 500.0))
def test_max_speed_equals_the_closed_form_on_random_robots(robot, d, limit):
    d = np.array(d)
    d = d / np.linalg.norm(d) if np.linalg.norm(d) >= 1e-3 else np.array([1.0, 0.0, 0.0])
    s = robot.max_speed(d, limit)
    ref = _closed_form(robot, [limit] * robot.n_wheels, d)
    assert abs(s - ref) <= 1e-12 * ref
    # on the boundary: the busiest wheel exactly at its limit, none beyond
    u = np.abs(robot.body_wheel_speeds(s * d))
    assert abs(u.max() / limit - 1.0) <= 1e-12
    # and the same at any heading, through the world-frame G(θ)
    theta = 0.7
    world = np.array(
        [
            math.cos(theta) * d[0] - math.sin(theta) * d[1],
            math.sin(theta) * d[0] + math.cos(theta) * d[1],
            d[2],
        ]
    )
    assert abs(np.abs(robot.wheel_speeds(s * world, theta)).max() / limit - 1.0) <= 1e-12


@settings(max_examples=60)
@given(robots(), st.lists(st.floats(5.0, 100.0), min_size=8, max_size=8))
def test_per_wheel_limits(robot, lims):
    lim = np.array(lims[: robot.n_wheels])
    region = feasible_region(robot, lim)
    d = np.array([0.3, -0.8, 0.5])
    s = region.max_speed(d)
    assert abs(s - _closed_form(robot, lim, d)) <= 1e-12 * s
    assert abs(np.max(np.abs(robot.body_wheel_speeds(s * d)) / lim) - 1.0) <= 1e-12


def test_max_speed_scales_with_the_direction_length_and_broadcasts():
    robot = presets.three_omni()
    d = np.array([[1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    s = robot.max_speed(d, L)
    assert s.shape == (3,)
    assert s[0] == pytest.approx(2.0 * s[1], rel=1e-15)


def test_max_speed_agrees_with_a_linear_programme():
    from scipy.optimize import linprog

    rng = np.random.default_rng(5)
    robot = omnikin.load_robot("examples/robots/five_omni_irregular.yaml")
    gb = robot.body_jacobian
    for _ in range(20):
        d = rng.normal(size=3)
        # maximise s subject to -L <= G_b d s <= L
        col = (gb @ d)[:, None]
        res = linprog(
            [-1.0],
            A_ub=np.vstack([col, -col]),
            b_ub=np.full(2 * gb.shape[0], L),
            bounds=[(0, None)],
            method="highs",
        )
        assert robot.max_speed(d, L) == pytest.approx(res.x[0], rel=1e-9)


def test_max_speed_matches_wpilib_desaturate_on_mecanum():
    """WPILib scales a too-fast mecanum command by max/max|u| (direction kept): the same s."""
    pytest.importorskip("wpimath")
    from wpimath.geometry import Translation2d
    from wpimath.kinematics import ChassisSpeeds, MecanumDriveKinematics

    l1, l2 = 0.25, 0.1
    robot = presets.four_mecanum(l1=l1, l2=l2, radius=R)
    kin = MecanumDriveKinematics(
        Translation2d(l1, l2),
        Translation2d(l1, -l2),
        Translation2d(-l1, l2),
        Translation2d(-l1, -l2),
    )
    rng = np.random.default_rng(1)
    for _ in range(50):
        d = rng.normal(size=3)
        ws = kin.toWheelSpeeds(ChassisSpeeds(*(100.0 * d)))
        out = ws.desaturate(R * L)  # mutates (2026) or returns a copy (newer)
        got = kin.toChassisSpeeds(ws if out is None else out)
        scale = np.array([got.vx, got.vy, got.omega]) / d
        assert scale == pytest.approx(np.full(3, robot.max_speed(d, L)), rel=1e-9)


# ------------------------------------------------------------------ the paper's robots, exactly
@pytest.mark.parametrize(
    "robot, forward, sideways, spin",
    [
        (presets.three_omni(l=0.5, radius=R), 2.0 * R * L / math.sqrt(3.0), R * L, R * L / 0.5),
        (presets.four_mecanum(l1=0.25, l2=0.1, radius=R), R * L, R * L, R * L / 0.35),
        (presets.six_omni(l=0.5, radius=R), R * L, R * L, R * L / 0.5),
    ],
    ids=["three_omni", "four_mecanum", "six_omni"],
)
def test_paper_robots_exact(robot, forward, sideways, spin):
    region = feasible_region(robot, L)
    assert region.top_speed(0.0) == pytest.approx(forward, rel=1e-14)
    assert region.top_speed(math.pi) == pytest.approx(forward, rel=1e-14)
    assert region.top_speed(math.pi / 2) == pytest.approx(sideways, rel=1e-14)
    assert region.max_rotation_rate == pytest.approx(spin, rel=1e-14)
    assert robot.max_speed([0, 0, -1], L) == pytest.approx(spin, rel=1e-14)


def test_four_mecanum_region_is_an_octahedron():
    region = feasible_region(presets.four_mecanum(l1=0.25, l2=0.1, radius=R), L)
    v = region.vertices
    expected = np.array(
        [[3, 0, 0], [-3, 0, 0], [0, 3, 0], [0, -3, 0], [0, 0, L * R / 0.35], [0, 0, -L * R / 0.35]]
    )
    assert v.shape == (6, 3)
    for e in expected:
        assert np.min(np.linalg.norm(v - e, axis=1)) < 1e-12
    assert len(region.faces()) == 8
    poly = region.translation_polygon(0.0)
    assert poly.shape == (4, 2)
    slow = region.slowest_direction()
    assert slow.speed == pytest.approx(3.0 / math.sqrt(2.0), rel=1e-14)
    assert slow.angle_deg == pytest.approx(45.0, abs=1e-12)
    fast = region.fastest_direction()
    assert fast.speed == pytest.approx(3.0, rel=1e-14) and fast.angle == pytest.approx(0, abs=1e-12)


# ------------------------------------------------------------------ vertices and half-spaces
def _brute_vertices(a, b):
    out = []
    for idx in itertools.combinations(range(len(b)), 3):
        m = a[list(idx)]
        if abs(np.linalg.det(m)) < 1e-10 * np.prod(np.linalg.norm(m, axis=1)):
            continue
        x = np.linalg.solve(m, b[list(idx)])
        if np.all(a @ x <= b * (1 + 1e-9)):
            out.append(x)
    return np.array(out)


@settings(max_examples=40)
@given(robots(max_wheels=6))
def test_vertices_are_every_corner_and_only_corners(robot):
    region = feasible_region(robot, L)
    a, b = region.halfspaces
    assert a.shape == (2 * robot.n_wheels, 3) and b.shape == (2 * robot.n_wheels,)
    v = region.vertices
    util = (v @ a.T) / b
    assert np.all(util <= 1 + 1e-12)
    for row in util:  # each vertex: >= 3 active, independent constraints
        active = np.nonzero(row >= 1 - 1e-9)[0]
        assert np.linalg.matrix_rank(a[active]) == 3
    brute = _brute_vertices(a, b)
    scale = np.max(np.abs(v))
    for x in brute:
        assert np.min(np.linalg.norm(v - x, axis=1)) <= 1e-9 * scale
    for x in v:
        assert np.min(np.linalg.norm(brute - x, axis=1)) <= 1e-9 * scale
        assert np.min(np.linalg.norm(v + x, axis=1)) <= 1e-9 * scale  # central symmetry


# ------------------------------------------------------------------ translation polygon
def _ray_hit(poly, phi):
    """Distance along the unit ray at angle phi to the polygon's boundary (independent)."""
    d = np.array([math.cos(phi), math.sin(phi)])
    best = math.inf
    for p, q in zip(poly, np.roll(poly, -1, axis=0)):
        e = q - p
        m = np.array([[d[0], -e[0]], [d[1], -e[1]]])
        if abs(np.linalg.det(m)) < 1e-15:
            continue
        t, u = np.linalg.solve(m, p)
        if t > 0 and -1e-12 <= u <= 1 + 1e-12:
            best = min(best, t)
    return best


@settings(max_examples=80)
@given(robots(), reals(-math.pi, math.pi), reals(-0.9, 0.9))
def test_polygon_is_convex_ccw_exact_and_gives_the_top_speed(robot, phi, frac):
    region = feasible_region(robot, L)
    omega = frac * region.max_yaw_rate
    poly = region.translation_polygon(omega)
    assert poly.ndim == 2 and poly.shape[1] == 2 and len(poly) >= 3
    e = np.roll(poly, -1, axis=0) - poly
    cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    assert np.all(cross > 0)  # convex, counter-clockwise
    pts3 = np.column_stack([poly, np.full(len(poly), omega)])
    util = region.utilisation(pts3)
    assert np.all(np.abs(util - 1.0) <= 1e-12)  # every corner on the boundary
    if omega == 0.0:
        assert _ray_hit(poly, phi) == pytest.approx(region.top_speed(phi), rel=1e-12)
    d = np.array([math.cos(phi), math.sin(phi), 0.0])
    assert region.contains(np.append(poly.mean(axis=0), omega))
    assert region.contains((2.0 * region.max_speed(d)) * d) is False


def test_polygon_shrinks_with_the_yaw_rate_and_vanishes_beyond_its_top():
    region = feasible_region(omnikin.load_robot("examples/robots/mixed_hybrid.yaml"), L)
    wmax = region.max_yaw_rate
    # this robot turns fastest about a point behind its origin: faster than in place
    assert wmax > 1.05 * region.max_rotation_rate
    assert len(region.translation_polygon(1.01 * region.max_rotation_rate)) >= 3

    def area(p):
        return 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - p[:, 1] * np.roll(p[:, 0], -1)))

    areas = [area(region.translation_polygon(f * wmax)) for f in (0.0, 0.3, 0.6, 0.9)]
    assert all(x > y for x, y in zip(areas, areas[1:]))
    assert region.translation_polygon(1.01 * wmax).shape == (0, 2)
    assert region.translation_polygon(-1.01 * wmax).shape == (0, 2)


@settings(max_examples=60)
@given(robots())
def test_fastest_and_slowest_directions_bound_every_direction(robot):
    region = feasible_region(robot, L)
    phi = np.linspace(-math.pi, math.pi, 2001)
    s = region.top_speed(phi)
    fast, slow = region.fastest_direction(), region.slowest_direction()
    assert fast.speed >= s.max() * (1 - 1e-12)
    assert slow.speed <= s.min() * (1 + 1e-12)
    assert region.top_speed(fast.angle) == pytest.approx(fast.speed, rel=1e-9)
    assert region.top_speed(slow.angle) == pytest.approx(slow.speed, rel=1e-12)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    "limit, match",
    [
        (0.0, r"wheel_speed_limit = 0.0: must be a finite number > 0"),
        (-3.0, r"wheel_speed_limit = -3.0: must be a finite number > 0"),
        (float("nan"), r"wheel_speed_limit = nan"),
        ([60, 60, 0], r"wheel_speed_limit\[2\] = 0.0"),
        ([60, 60], r"wheel_speed_limit has shape \(2,\): expected a scalar or \(3,\)"),
        ("60", r"wheel_speed_limit = '60': must be a number"),
        (True, r"must be a number"),
    ],
    ids=["zero", "negative", "nan", "one-wheel-zero", "wrong-length", "text", "bool"],
)
def test_bad_limits(limit, match):
    robot = presets.three_omni()
    with pytest.raises(SimulationError, match=match):
        robot.max_speed([1, 0, 0], limit)
    with pytest.raises(SimulationError, match=match):
        feasible_region(robot, limit)


@pytest.mark.parametrize(
    "direction, match",
    [
        ([0, 0, 0], r"direction is \(0, 0, 0\)"),
        ([1, float("nan"), 0], r"entries must be finite"),
        ([1, 0], r"expected a body twist"),
        ("forward", r"expected a body twist"),
        ([[1, 0, 0], [0, 0, 0]], r"direction\[1\] is \(0, 0, 0\)"),
    ],
    ids=["zero", "nan", "short", "text", "zero-row"],
)
def test_bad_directions(direction, match):
    with pytest.raises(GeometryError, match=match):
        presets.three_omni().max_speed(direction, L)


def test_bad_omega_and_angle():
    region = feasible_region(presets.three_omni(), L)
    with pytest.raises(GeometryError, match=r"omega = inf: must be a finite number"):
        region.translation_polygon(float("inf"))
    with pytest.raises(GeometryError, match=r"direction_angle = nan"):
        region.top_speed(float("nan"))


def test_region_arrays_are_read_only():
    region = feasible_region(presets.three_omni(), L)
    with pytest.raises(ValueError):
        region.vertices[0, 0] = 1.0
