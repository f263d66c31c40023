"""The paper's three robots (Tables I–II, Sec V text) and their closed forms Eq.39, Eq.40, Eq.47,
with errata 1 (Eq.39 row 1) and 7 (the wheel radius the paper never gives)."""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest
from hypothesis import given

from omnikin import GeometryError, Robot, presets
from omnikin.kinematics.presets import DEFAULT_RADIUS, PRESETS, four_mecanum, six_omni, three_omni
from strategies import headings, reals

PI = math.pi
THETAS = np.linspace(-2 * PI, 2 * PI, 49)


def _close(actual, expected, rel=1e-12):
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=rel * scale)


# ------------------------------------------------------------------ Tables I–II, Sec V
TABLES = {
    # name: (robot, α_i [deg] W1 first, β_i [deg], (x_i, y_i) from the text)
    "three-omni": (
        three_omni(l=0.5),
        (150.0, -90.0, 30.0),
        (0.0, 0.0, 0.0),
        [
            (0.5 * math.cos(PI / 3), 0.5 * math.sin(PI / 3)),
            (0.5 * math.cos(PI), 0.5 * math.sin(PI)),
            (0.5 * math.cos(-PI / 3), 0.5 * math.sin(-PI / 3)),
        ],
    ),
    "four-mecanum": (
        four_mecanum(l1=0.25, l2=0.1),
        (0.0, 0.0, 0.0, 0.0),
        (-45.0, 45.0, -45.0, 45.0),
        [(0.25, 0.1), (-0.25, 0.1), (-0.25, -0.1), (0.25, -0.1)],
    ),
    "six-omni": (
        six_omni(l=0.5),
        (90.0, 180.0, -135.0, -90.0, -45.0, 0.0),
        (0.0,) * 6,
        [
            (0.5 * math.cos(a), 0.5 * math.sin(a))
            for a in (0.0, PI / 2, 3 * PI / 4, PI, -3 * PI / 4, -PI / 2)
        ],
    ),  # Eq.41–46
}


@pytest.mark.parametrize(
    "robot, alpha_deg, beta_deg, positions", TABLES.values(), ids=TABLES.keys()
)
def test_preset_matches_tables_and_text(robot, alpha_deg, beta_deg, positions):
    assert robot.n_wheels == len(alpha_deg)
    for i, w in enumerate(robot.wheels):
        assert w.alpha_deg == pytest.approx(alpha_deg[i], abs=1e-12), f"W{i + 1} alpha"
        assert w.beta_deg == pytest.approx(beta_deg[i], abs=1e-12), f"W{i + 1} beta"
        assert (w.x, w.y) == pytest.approx(positions[i], abs=1e-15), f"W{i + 1} position"
        assert w.radius == DEFAULT_RADIUS


def test_four_mecanum_positions_are_exact_and_w1_is_front_left():
    robot = four_mecanum(l1=0.3, l2=0.2)
    assert [(w.x, w.y) for w in robot.wheels] == [
        (0.3, 0.2),
        (-0.3, 0.2),
        (-0.3, -0.2),
        (0.3, -0.2),
    ]
    assert [w.beta for w in robot.wheels] == [-PI / 4, PI / 4, -PI / 4, PI / 4]
    assert {w.kind for w in robot.wheels} == {"mecanum"}


@pytest.mark.parametrize("factory", [three_omni, six_omni], ids=["three-omni", "six-omni"])
def test_omni_presets_drive_tangentially(factory):
    # α_i = placement + 90°: each wheel drives along the circle, so spinning at ω turns every
    # wheel at l·ω/r (the constant third column l of Eq.39 and Eq.47).
    robot = factory(l=0.4, radius=0.08)
    for w in robot.wheels:
        placement = math.atan2(w.y, w.x)
        assert math.remainder(w.alpha - placement - PI / 2, 2 * PI) == pytest.approx(0, abs=1e-12)
        assert w.kind == "omni"
    _close(robot.body_wheel_speeds([0.0, 0.0, 1.0]), np.full(robot.n_wheels, 0.4 / 0.08))


def test_default_parameters_are_the_papers():
    # Sec V.A: l = 0.5 m (omni robots), l1 = 0.25 m, l2 = 0.1 m (mecanum).
    assert three_omni() == three_omni(l=0.5, radius=DEFAULT_RADIUS)
    assert six_omni() == six_omni(l=0.5, radius=DEFAULT_RADIUS)
    assert four_mecanum() == four_mecanum(l1=0.25, l2=0.1, radius=DEFAULT_RADIUS)


def test_preset_registry():
    assert PRESETS == {"three_omni": three_omni, "four_mecanum": four_mecanum, "six_omni": six_omni}
    assert [f().name for f in PRESETS.values()] == ["three-omni", "four-mecanum", "six-omni"]


@pytest.mark.parametrize(
    "call",
    [lambda: three_omni(l=0.0), lambda: six_omni(l=0.0), lambda: four_mecanum(l1=0.0, l2=0.0)],
    ids=["three-omni-l0", "six-omni-l0", "four-mecanum-l0"],
)
def test_collapsed_presets_are_refused(call):
    with pytest.raises(GeometryError, match=r"wheels W1 and W2 are both at \(0, 0\) m"):
        call()


@pytest.mark.parametrize(
    "call",
    [lambda: three_omni(radius=0.0), lambda: four_mecanum(radius=-0.05)],
    ids=["zero", "negative"],
)
def test_preset_radius_must_be_positive(call):
    with pytest.raises(GeometryError, match=r"radius = .*: must be > 0"):
        call()


# ------------------------------------------------------------- Eq.39 and erratum 1
def _eq39(theta, l, r, row1_offset):
    return (
        np.array(
            [
                [math.cos(theta + row1_offset), math.sin(theta + row1_offset), l],
                [math.cos(theta - PI / 2), math.sin(theta - PI / 2), l],
                [math.cos(theta + PI / 6), math.sin(theta + PI / 6), l],
            ]
        )
        / r
    )


@pytest.mark.parametrize("l, r", [(0.5, DEFAULT_RADIUS), (0.2, 0.03)], ids=["paper", "small"])
def test_eq39_with_corrected_row_1_is_the_generic_g(l, r):
    robot = three_omni(l=l, radius=r)
    for theta in THETAS:
        _close(robot.inverse_jacobian(theta), _eq39(theta, l, r, 5 * PI / 6))  # erratum 1


def test_eq39_as_printed_is_wrong_in_row_1_only():
    robot = three_omni()
    r = DEFAULT_RADIUS
    for theta in THETAS:
        g = robot.inverse_jacobian(theta)
        printed = _eq39(theta, 0.5, r, 2 * PI / 3)
        # rows 2–3 as printed are right ...
        _close(g[1:], printed[1:])
        # ... row 1 as printed drives 30° off α1 = 150° at every heading: |Δ| = 2 sin 15° / r
        assert np.linalg.norm(g[0, :2] - printed[0, :2]) == pytest.approx(
            2 * math.sin(PI / 12) / r, rel=1e-12
        )
        assert not np.allclose(g, printed, atol=1e-3)


@given(headings())
def test_eq39_corrected_at_any_heading(theta):
    _close(three_omni().inverse_jacobian(theta), _eq39(theta, 0.5, DEFAULT_RADIUS, 5 * PI / 6))


# ------------------------------------------------------------------------------ Eq.40
def _eq40(theta, l1, l2, r):
    c, s, k = math.cos(theta), math.sin(theta), l1 + l2
    return (
        np.array(
            [
                [c + s, s - c, -k],
                [c - s, s + c, -k],
                [c + s, s - c, k],
                [c - s, s + c, k],
            ]
        )
        / r
    )


@pytest.mark.parametrize(
    "l1, l2, r",
    [(0.25, 0.1, DEFAULT_RADIUS), (0.3, 0.3, 0.1), (0.1, 0.4, 0.03)],
    ids=["paper", "square", "wide"],
)
def test_eq40_is_the_generic_g(l1, l2, r):
    robot = four_mecanum(l1=l1, l2=l2, radius=r)
    for theta in THETAS:
        _close(robot.inverse_jacobian(theta), _eq40(theta, l1, l2, r))


@given(headings(), reals(0.05, 1.0), reals(0.05, 1.0), reals(0.01, 0.2))
def test_eq40_at_any_heading_and_size(theta, l1, l2, r):
    _close(four_mecanum(l1=l1, l2=l2, radius=r).inverse_jacobian(theta), _eq40(theta, l1, l2, r))


# ------------------------------------------------------------------------------ Eq.47
def _eq47(theta, l, r):
    offsets = (PI / 2, PI, -3 * PI / 4, -PI / 2, -PI / 4, 0.0)
    return np.array([[math.cos(theta + o), math.sin(theta + o), l] for o in offsets]) / r


@pytest.mark.parametrize("l, r", [(0.5, DEFAULT_RADIUS), (0.3, 0.07)], ids=["paper", "small"])
def test_eq47_is_the_generic_g(l, r):
    robot = six_omni(l=l, radius=r)
    for theta in THETAS:
        _close(robot.inverse_jacobian(theta), _eq47(theta, l, r))


@given(headings())
def test_eq47_at_any_heading(theta):
    _close(six_omni().inverse_jacobian(theta), _eq47(theta, 0.5, DEFAULT_RADIUS))


# -------------------------------------------------------------------- erratum 7: r
def test_default_radius_is_stated():
    assert DEFAULT_RADIUS == 0.05
    for factory in PRESETS.values():
        assert inspect.signature(factory).parameters["radius"].default == DEFAULT_RADIUS
    doc = " ".join(presets.__doc__.split())
    assert "never states the wheel radius" in doc and "0.05 m" in doc
    assert "does not depend on r" in doc and "1/r" in doc


@pytest.mark.parametrize("factory", list(PRESETS.values()), ids=list(PRESETS))
def test_wheel_speeds_scale_as_one_over_radius(factory):
    small, big = factory(radius=0.05), factory(radius=0.2)
    v = np.array([0.4, -0.3, 0.7])
    for theta in (0.0, 1.1, -2.0):
        _close(big.wheel_speeds(v, theta) * 4.0, small.wheel_speeds(v, theta))
        _close(big.world_velocity(big.wheel_speeds(v, theta), theta), v)


def _closed_loop(robot: Robot, x0, target, lam=0.8, dt=0.01, steps=1200):
    """Eq.35–36 on the ideal plant: u = G(θ)·λ(x* − x), ẋ = G(θ)†u, explicit Euler."""
    x = np.array(x0, dtype=float)
    xs, us = [x.copy()], []
    for _ in range(steps):
        u = robot.wheel_speeds(lam * (np.asarray(target) - x), x[2])
        x = x + dt * robot.world_velocity(u, x[2])
        xs.append(x.copy())
        us.append(u)
    return np.array(xs), np.array(us)


@pytest.mark.parametrize(
    "factory, x0, target",
    [
        (three_omni, (0.2, 0.2, -PI / 2), (7.5, 8.0, math.radians(170))),
        (four_mecanum, (0.2, 0.2, -PI / 6), (-5.0, -8.0, PI / 2)),
        (six_omni, (0.0, 0.0, 0.0), (5.0, 3.0, math.radians(135))),
    ],
    ids=list(PRESETS),
)
def test_closed_loop_posture_does_not_depend_on_radius(factory, x0, target):
    xs_a, us_a = _closed_loop(factory(radius=0.05), x0, target)
    xs_b, us_b = _closed_loop(factory(radius=0.125), x0, target)
    _close(xs_b, xs_a)  # the same posture trajectory ...
    _close(us_b * 2.5, us_a)  # ... with wheel commands scaled by 1/r
    np.testing.assert_allclose(xs_a[-1], target, atol=1e-3)
