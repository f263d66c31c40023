"""Targets (Sec V.B): static poses, moving targets with exact derivatives (errata 8–11), the
continuous tangent heading (erratum 14), the printed formulas for comparison, and file mappings."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import ConfigError, ExpressionError, SimulationError
from omnikin.formats.schema import Field
from omnikin.targets import (
    MAX_HEADING_TIME,
    PAPER_MOVING_TARGETS,
    PRINTED_DENOMINATOR_FLOOR,
    PrintedPaperTarget,
    StaticTarget,
    Target,
    TrajectoryTarget,
    paper_moving_target,
    printed_paper_derivatives,
)
from omnikin.formats.scenario import target_from_mapping

PI = math.pi
TOL = 1e-12
NAMES = ["three_omni", "four_mecanum", "six_omni"]


def _close(got, want, tol=TOL):
    want = np.asarray(want, dtype=float)
    np.testing.assert_allclose(got, want, rtol=tol, atol=tol * max(1.0, np.abs(want).max()))


def _fresh(name: str) -> TrajectoryTarget:
    """A paper target with its own (empty) heading grid, not the shared cached one."""
    x, y = PAPER_MOVING_TARGETS[name]
    return TrajectoryTarget.from_expressions(x, y, name=name)


# errata 9–11: the corrected closed forms, written out by hand (not by the library).
def _corrected(name, t):
    w = 2 * PI * t
    if name == "three_omni":
        return (
            -4 * PI * np.sin(w),
            4 * PI * np.cos(w),
            -8 * PI**2 * np.cos(w),
            -8 * PI**2 * np.sin(w),
        )
    if name == "four_mecanum":
        return (
            1.4 * PI * np.cos(w),
            2.8 * PI * np.cos(2 * w),
            -2.8 * PI**2 * np.sin(w),
            -11.2 * PI**2 * np.sin(2 * w),
        )
    return (np.ones_like(t), 8 * PI * np.cos(w), np.zeros_like(t), -16 * PI**2 * np.sin(w))


def _printed(name, t):
    """Eq.53–56 as printed in the paper."""
    w = 2 * PI * t
    if name == "three_omni":
        return (-4 * PI * np.sin(w), 4 * PI * np.cos(w), 8 * PI * np.cos(w), -8 * PI * np.sin(w))
    if name == "four_mecanum":
        return (
            1.4 * PI * np.cos(w),
            2.8 * np.cos(2 * w),
            -2.8 * PI * np.sin(w),
            -4.6 * np.sin(2 * w),
        )
    return (np.ones_like(t), 8 * PI * np.sin(w), np.zeros_like(t), -16 * PI * np.sin(w))


T_SAMPLE = np.linspace(0.0, 3.0, 601)


# ------------------------------------------------------------------------------ exact derivatives
@pytest.mark.parametrize("name", NAMES)
def test_paper_targets_match_eq51(name):
    pose, _ = paper_moving_target(name).evaluate(T_SAMPLE)
    w = 2 * PI * T_SAMPLE
    want = {
        "three_omni": (2 * np.cos(w), 2 * np.sin(w)),
        "four_mecanum": (1.2 + 0.7 * np.sin(w), 0.9 + 0.7 * np.sin(2 * w)),
        "six_omni": (T_SAMPLE, 4 * np.sin(w)),
    }[name]
    _close(pose[:, 0], want[0])
    _close(pose[:, 1], want[1])


@pytest.mark.parametrize("name", NAMES)
def test_derivatives_equal_the_corrected_closed_forms(name):
    d = paper_moving_target(name).derivatives(T_SAMPLE)
    for key, want in zip(("x_dot", "y_dot", "x_ddot", "y_ddot"), _corrected(name, T_SAMPLE)):
        _close(d[key], want)
    _, velocity = paper_moving_target(name).evaluate(T_SAMPLE)
    _close(velocity[:, 0], d["x_dot"])
    _close(velocity[:, 1], d["y_dot"])


@pytest.mark.parametrize("name", NAMES)
def test_heading_rate_is_eq50_with_squared_denominator(name):
    xd, yd, xdd, ydd = _corrected(name, T_SAMPLE)
    _, velocity = paper_moving_target(name).evaluate(T_SAMPLE)
    _close(velocity[:, 2], (xd * ydd - yd * xdd) / (xd**2 + yd**2))


@pytest.mark.parametrize("name", NAMES)
def test_heading_rate_is_the_derivative_of_the_heading(name):
    target = paper_moving_target(name)
    h = 1e-6
    t = np.linspace(0.013, 2.9, 400)
    plus, _ = target.evaluate(t + h)
    minus, _ = target.evaluate(t - h)
    _, velocity = target.evaluate(t)
    fd = (plus[:, 2] - minus[:, 2]) / (2 * h)
    np.testing.assert_allclose(fd, velocity[:, 2], rtol=1e-6, atol=1e-5)


def test_heading_is_the_tangent_direction():
    for name in NAMES:
        pose, velocity = paper_moving_target(name).evaluate(T_SAMPLE)
        _close(
            np.cos(pose[:, 2]) * velocity[:, 1] - np.sin(pose[:, 2]) * velocity[:, 0], 0 * T_SAMPLE
        )
        assert np.all(np.cos(pose[:, 2]) * velocity[:, 0] + np.sin(pose[:, 2]) * velocity[:, 1] > 0)


# ------------------------------------------------------------------------------ printed formulas
# Which printed quantities agree with the truth (errata 9–11 list the others).
PRINTED_AGREES = {
    "three_omni": {"x_dot": True, "y_dot": True, "x_ddot": False, "y_ddot": False},
    "four_mecanum": {"x_dot": True, "y_dot": False, "x_ddot": False, "y_ddot": False},
    "six_omni": {"x_dot": True, "y_dot": False, "x_ddot": True, "y_ddot": False},
}


@pytest.mark.parametrize("name", NAMES)
def test_printed_derivatives_are_literal_and_differ_where_the_errata_say(name):
    t = np.linspace(0.01, 1.99, 397)
    printed = printed_paper_derivatives(name, t)
    true = paper_moving_target(name).derivatives(t)
    for key, want in zip(("x_dot", "y_dot", "x_ddot", "y_ddot"), _printed(name, t)):
        _close(printed[key], want)
        same = np.allclose(printed[key], true[key], rtol=1e-9, atol=1e-9)
        assert same == PRINTED_AGREES[name][key], key
    # the printed Eq.50 (no squares) differs from the corrected one for every target
    assert not np.allclose(printed["theta_dot"], true["theta_dot"], rtol=1e-6, atol=1e-6)


def test_printed_spot_values():
    t = np.array([1 / 8])  # sin(4πt) = 1
    four = printed_paper_derivatives("four_mecanum", t)
    assert four["y_ddot"][0] == pytest.approx(-4.6, abs=1e-12)
    assert paper_moving_target("four_mecanum").derivatives(t)["y_ddot"][0] == pytest.approx(
        -11.2 * PI**2, rel=1e-12
    )
    t = np.array([0.0])
    three = printed_paper_derivatives("three_omni", t)
    assert three["x_ddot"][0] == pytest.approx(8 * PI, rel=1e-12)  # printed 8π cos
    assert paper_moving_target("three_omni").derivatives(t)["x_ddot"][0] == pytest.approx(
        -8 * PI**2, rel=1e-12
    )  # true −8π² cos
    six = printed_paper_derivatives("six_omni", np.array([0.0]))
    assert six["y_dot"][0] == pytest.approx(0.0, abs=1e-12)  # printed 8π sin
    assert paper_moving_target("six_omni").derivatives(np.array([0.0]))["y_dot"][
        0
    ] == pytest.approx(8 * PI, rel=1e-12)  # true 8π cos


@pytest.mark.parametrize("name", NAMES)
def test_printed_eq50_is_unsquared_with_its_poles_guarded(name):
    t = np.linspace(0.0, 2.0, 4001)
    d = printed_paper_derivatives(name, t)
    xd, yd, xdd, ydd = _printed(name, t)
    den = xd + yd
    ok = np.abs(den) > 1e-2
    _close(d["theta_dot"][ok], (xd * ydd - yd * xdd)[ok] / den[ok], tol=1e-9)
    _close(d["denominator"], den)
    assert np.all(np.isfinite(d["theta_dot"]))
    np.testing.assert_array_equal(d["guarded"], np.abs(den) < PRINTED_DENOMINATOR_FLOOR)


def test_printed_poles_are_finite():
    # six omni: ẋ* + ẏ* = 1 + 8π sin 2πt vanishes where sin 2πt = −1/(8π); the numerator
    # −16π sin 2πt = 2 does not: a true pole, where the guarded value is 2/floor
    t_pole = (PI + math.asin(1 / (8 * PI))) / (2 * PI)
    d = printed_paper_derivatives("six_omni", np.array([t_pole]))
    assert d["guarded"].all() and np.isfinite(d["theta_dot"]).all()
    assert abs(d["theta_dot"][0]) == pytest.approx(2 / PRINTED_DENOMINATOR_FLOOR, rel=1e-6)
    # three omni: −4π sin + 4π cos vanishes at t = 1/8 + k/2 together with the numerator
    # (−32π² cos 4πt): a removable singularity, where the guard gives a value near 0
    d = printed_paper_derivatives("three_omni", np.array([1 / 8, 5 / 8]))
    assert d["guarded"].all() and np.isfinite(d["theta_dot"]).all()
    assert np.abs(d["theta_dot"]).max() < 8 * PI * math.sqrt(2)
    with pytest.raises(SimulationError, match="floor"):
        printed_paper_derivatives("three_omni", np.array([0.0]), floor=0.0)


@pytest.mark.parametrize("name", NAMES)
def test_printed_target_follows_the_protocol(name):
    target = PrintedPaperTarget(name)
    assert isinstance(target, Target) and not target.is_static
    t = np.arange(0.0, 3.0, 0.01)
    pose, velocity = target.evaluate(t)
    assert pose.shape == velocity.shape == (t.size, 3)
    assert np.all(np.isfinite(pose)) and np.all(np.isfinite(velocity))
    d = printed_paper_derivatives(name, t)
    _close(velocity[:, 0], d["x_dot"])
    _close(velocity[:, 1], d["y_dot"])
    _close(velocity[:, 2], d["theta_dot"])
    _close(np.cos(pose[:, 2]) * d["y_dot"] - np.sin(pose[:, 2]) * d["x_dot"], 0 * t)
    assert np.abs(np.diff(pose[:, 2])).max() < PI
    assert target.to_mapping() == {"type": "paper", "name": name, "formulas": "printed"}
    with pytest.raises(ConfigError, match="unknown paper target 'five_omni'"):
        PrintedPaperTarget("five_omni")


# ------------------------------------------------------------------------------ continuity
@pytest.mark.parametrize("dt", [0.01, 0.3, 1.0, 0.77], ids=["fine", "coarse", "one-lap", "odd"])
def test_circle_heading_is_continuous_for_any_sampling(dt):
    target = _fresh("three_omni")
    t = np.arange(0.0, 12.0 + 1e-9, dt)
    pose, _ = target.evaluate(t)
    # the tangent of the counter-clockwise circle turns at exactly 2π rad/s
    _close(pose[:, 2], PI / 2 + 2 * PI * t, tol=1e-9)
    if dt < 0.5:
        assert np.abs(np.diff(pose[:, 2])).max() < PI


def test_circle_heading_grows_by_one_turn_per_second():
    pose, _ = _fresh("three_omni").evaluate(np.arange(13.0))
    _close(pose[:, 2], PI / 2 + 2 * PI * np.arange(13.0), tol=1e-12)
    # np.unwrap on the same samples would have kept θ* at π/2: sampling must not matter
    assert np.allclose(np.unwrap(np.arctan2(np.sin(pose[:, 2]), np.cos(pose[:, 2]))), PI / 2)


def test_heading_does_not_depend_on_query_order_or_batch():
    t = np.arange(0.0, 12.0, 0.3)
    a = _fresh("four_mecanum")
    late_first = a.evaluate([11.7])[0][0, 2]
    batch = a.evaluate(t)[0][:, 2]
    b = _fresh("four_mecanum")
    singles = np.array([b.evaluate(v)[0][0, 2] for v in t])
    fine = _fresh("four_mecanum").evaluate(np.concatenate([np.arange(0.0, 12.0, 0.01), t]))[0]
    np.testing.assert_array_equal(batch, singles)
    np.testing.assert_array_equal(batch, fine[-t.size :, 2])
    assert late_first == batch[np.argmin(np.abs(t - 11.7))]


def test_figure_eight_heading_is_continuous_and_returns_each_lap():
    target = _fresh("four_mecanum")
    t = np.arange(0.0, 12.0, 0.001)
    pose, velocity = target.evaluate(t)
    steps = np.abs(np.diff(pose[:, 2]))
    assert steps.max() < 0.01 * np.abs(velocity[:, 2]).max() + 1e-9  # no jumps, only turning
    assert np.abs(np.diff(pose[:, 2])).max() < 0.1
    # one lobe turns +2π, the other −2π: θ*(t + 1) = θ*(t)
    laps, _ = target.evaluate(np.arange(0.0, 12.0, 1.0) + 0.123)
    _close(laps[:, 2], np.full(12, laps[0, 2]), tol=1e-9)
    coarse, _ = _fresh("four_mecanum").evaluate(np.arange(0.0, 12.0, 0.3))
    _close(coarse[:, 2], target.evaluate(np.arange(0.0, 12.0, 0.3))[0][:, 2], tol=0)


_term = st.tuples(st.floats(-2, 2), st.integers(1, 6), st.floats(-3, 3)).map(
    lambda v: f"{v[0]:.3f}*sin({v[1]}*t + {v[2]:.3f})"
)


@settings(max_examples=max(40, settings.default.max_examples), deadline=None)
@given(
    st.lists(_term, min_size=1, max_size=3).map(" + ".join),
    st.lists(_term, min_size=1, max_size=3).map(" + ".join),
    st.floats(-1, 1),
    st.lists(st.floats(0, 4), min_size=1, max_size=8),
)
def test_random_trajectories_have_a_continuous_heading(x, y, drift, samples):
    target = TrajectoryTarget.from_expressions(f"{drift:.3f}*t + {x}", y)
    # an independent reference: np.unwrap of atan2 on a grid 100 times finer than the check
    fine = np.arange(0.0, 4.0, 1e-5)
    reference = np.unwrap(np.arctan2(target.y.callables[1](fine), target.x.callables[1](fine)))
    if np.abs(np.diff(reference)).max() > 1.0:
        return  # turns too fast even for the reference
    t = fine[::100]
    try:
        pose, _ = target.evaluate(t)
    except SimulationError:
        return  # the drawn trajectory stops somewhere
    np.testing.assert_allclose(pose[:, 2], reference[::100], atol=1e-9)
    # any other sampling gives the same values
    single = np.array([target.evaluate(v)[0][0, 2] for v in samples])
    fresh = TrajectoryTarget.from_expressions(f"{drift:.3f}*t + {x}", y)
    np.testing.assert_array_equal(single, fresh.evaluate(samples)[0][:, 2])
    mixed = target.evaluate(np.concatenate([t, samples]))[0][t.size :, 2]
    np.testing.assert_array_equal(single, mixed)


def test_six_omni_heading_stays_forward():
    pose, _ = paper_moving_target("six_omni").evaluate(np.arange(0.0, 12.0, 0.01))
    assert np.all(np.abs(pose[:, 2]) < PI / 2)


def test_negative_times():
    target = _fresh("three_omni")
    t = np.array([-2.0, -0.5, 0.0, 0.5])
    pose, velocity = target.evaluate(t)
    _close(pose[:, 2], PI / 2 + 2 * PI * t, tol=1e-9)
    _close(velocity[:, 2], np.full(4, 2 * PI))


def test_a_near_stop_turns_quickly_but_continuously():
    # x' = 1 − t, y' = 1e-3: never zero, the tangent swings through π/2 around t = 1
    target = TrajectoryTarget.from_expressions("t - t**2/2", "1e-3*t")
    t = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    pose, velocity = target.evaluate(t)
    _close(pose[:, 2], np.arctan2(1e-3, 1 - t), tol=1e-12)
    assert velocity[2, 2] == pytest.approx(1e3, rel=1e-9)  # (x'y'' − y'x'')/|v|² at t = 1
    h = 1e-7
    fd = (target.evaluate([1 + h])[0][0, 2] - target.evaluate([1 - h])[0][0, 2]) / (2 * h)
    assert fd == pytest.approx(1e3, rel=1e-4)


# ------------------------------------------------------------------------------ stops, explicit θ
@pytest.mark.parametrize(
    "x, y",
    [("t**2", "0"), ("cos(t)", "0"), ("0", "0"), ("t**3", "t**2")],
    ids=["accelerating", "cosine", "standing", "cusp"],
)
def test_a_trajectory_that_stops_at_t0_has_no_tangent_heading(x, y):
    target = TrajectoryTarget.from_expressions(x, y)
    for t in ([0.0], [0.5, 1.0], [-0.5]):
        with pytest.raises(
            SimulationError,
            match=r"tangent heading .* undefined at t = -?0 s"
            r".*give an explicit theta",
        ):
            target.evaluate(t)


def test_a_trajectory_that_stops_later():
    target = TrajectoryTarget.from_expressions("t - t**2/2", "0")
    pose, velocity = target.evaluate(np.array([0.0, 0.5, 0.99]))
    np.testing.assert_array_equal(pose[:, 2], 0.0)
    np.testing.assert_array_equal(velocity[:, 2], 0.0)
    for t in (1.0, 1.5, 30.0):
        with pytest.raises(SimulationError, match=r"undefined at t = 1 s"):
            target.evaluate([0.5, t])
    # before the stop nothing changed
    np.testing.assert_array_equal(target.evaluate([0.5])[0][:, 2], 0.0)


def test_an_explicit_heading_replaces_the_tangent():
    target = TrajectoryTarget.from_expressions("t**2", "0", theta="0.5*t")
    pose, velocity = target.evaluate(np.array([0.0, 1.0, 2.0]))
    np.testing.assert_array_equal(pose[:, 2], [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(velocity[:, 2], 0.5)
    np.testing.assert_array_equal(velocity[:, 0], [0.0, 2.0, 4.0])
    assert target.heading == "explicit" and target.expressions["theta"] == "0.5*t"
    constant = TrajectoryTarget.from_expressions("cos(t)", "0", theta="pi/2")
    pose, velocity = constant.evaluate(np.zeros(4))
    np.testing.assert_array_equal(pose[:, 2], PI / 2)
    np.testing.assert_array_equal(velocity[:, 2], 0.0)


@pytest.mark.parametrize(
    "x, y, t, pattern",
    [
        ("log(t)", "0", [0.0], r"x\* = -inf at t = 0 s: must be finite"),
        ("t", "sqrt(t)", [1.0, -1.0], r"y\* = nan at t = -1 s"),
        ("t", "t**1.5", [-1.0], r"y\* = nan at t = -1 s"),
        ("t", "1/(t - 1)", [0.0, 1.0], r"y\* = inf at t = 1 s"),
        ("t", "t**1.5", [0.5, 0.0], r"y\*'' = inf at t = 0 s"),
    ],
    ids=["log", "sqrt", "power", "pole", "second-derivative"],
)
def test_non_finite_values_raise(x, y, t, pattern):
    with pytest.raises(SimulationError, match=pattern):
        TrajectoryTarget.from_expressions(x, y).evaluate(t)


def test_bad_times():
    target = paper_moving_target("six_omni")
    with pytest.raises(SimulationError, match=r"1-D array of times \[s\], got shape \(2, 2\)"):
        target.evaluate(np.zeros((2, 2)))
    with pytest.raises(SimulationError, match=r"t\[1\] = nan: times must be finite"):
        target.evaluate([0.0, np.nan])
    with pytest.raises(SimulationError, match="array of times"):
        target.evaluate("soon")
    with pytest.raises(SimulationError, match=f"beyond the {MAX_HEADING_TIME:g} s"):
        target.evaluate([2 * MAX_HEADING_TIME])
    pose, velocity = target.evaluate(0.25)
    assert pose.shape == velocity.shape == (1, 3)


def test_no_warnings_from_evaluation():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in NAMES:
            paper_moving_target(name).evaluate(np.arange(0.0, 3.0, 0.01))
            PrintedPaperTarget(name).evaluate(np.arange(0.0, 3.0, 0.01))


# ------------------------------------------------------------------------------ constructors
def test_from_functions_matches_from_expressions():
    import sympy as sp

    a = TrajectoryTarget.from_functions(
        lambda t: 1.2 + 0.7 * sp.sin(2 * sp.pi * t),
        lambda t: sp.Rational(9, 10) + 0.7 * sp.sin(4 * sp.pi * t),
    )
    b = paper_moving_target("four_mecanum")
    t = np.linspace(0, 2, 101)
    for u, v in zip(a.evaluate(t), b.evaluate(t)):
        _close(u, v)
    s = sp.Symbol("t")
    c = TrajectoryTarget.from_functions(
        2 * sp.cos(2 * sp.pi * s), 2 * sp.sin(2 * sp.pi * s), theta=lambda t: t
    )
    assert c.expressions == {"x": "2*cos(2*pi*t)", "y": "2*sin(2*pi*t)", "theta": "t"}
    with pytest.raises(ExpressionError, match="x: expected a sympy expression"):
        TrajectoryTarget.from_functions(lambda t: "2*t", lambda t: t)
    with pytest.raises(ExpressionError, match="y: unknown symbols q"):
        TrajectoryTarget.from_functions(lambda t: t, lambda t: sp.Symbol("q") * t)


def test_from_expressions_names_the_argument():
    with pytest.raises(ExpressionError, match=r"^theta: name 'x' is not allowed \(column 1\)"):
        TrajectoryTarget.from_expressions("t", "0", theta="x")
    with pytest.raises(ExpressionError, match=r"^y: foo is not an allowed function"):
        TrajectoryTarget.from_expressions("t", "foo(t)")
    with pytest.raises(SimulationError, match="expected an omnikin Expression"):
        TrajectoryTarget("t", "0")


def test_trajectory_target_is_a_frozen_value_with_its_texts():
    target = paper_moving_target("three_omni")
    assert isinstance(target, Target) and not target.is_static and target.heading == "tangent"
    assert target.expressions == {"x": "2*cos(2*pi*t)", "y": "2*sin(2*pi*t)", "theta": None}
    assert target.name == "three_omni"
    with pytest.raises(dataclasses.FrozenInstanceError):
        target.x = target.y
    assert target == _fresh("three_omni")
    with pytest.raises(ConfigError, match="unknown paper target 'five_omni'; expected one of"):
        paper_moving_target("five_omni")


# ------------------------------------------------------------------------------ static
def test_static_target():
    target = StaticTarget((1.0, -2.0, 0.5))
    assert isinstance(target, Target) and target.is_static
    pose, velocity = target.evaluate(np.arange(4.0))
    np.testing.assert_array_equal(pose, np.tile([1.0, -2.0, 0.5], (4, 1)))
    np.testing.assert_array_equal(velocity, np.zeros((4, 3)))
    assert StaticTarget.from_degrees(-5, -8, 90).theta == pytest.approx(PI / 2, abs=1e-15)
    assert StaticTarget(np.array([1, 2, 3])).pose == (1.0, 2.0, 3.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        target.pose = (0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    "pose, pattern",
    [
        ((1.0, 2.0), r"StaticTarget\.pose has shape \(2,\): expected \(\.\.\., 3\)"),
        ((1.0, math.nan, 0.0), r"entries must be finite"),
        ((1.0, 2.0, math.inf), r"entries must be finite"),
        ("abc", r"StaticTarget\.pose = 'abc': must be an array of real numbers"),
        (((1, 2, 3),), r"shape \(1, 3\)"),
    ],
    ids=["short", "nan", "inf", "text", "nested"],
)
def test_static_target_validation(pose, pattern):
    with pytest.raises(SimulationError, match=pattern):
        StaticTarget(pose)


# ------------------------------------------------------------------------------ file mappings
F = Field("scenario.yaml", "target")


@pytest.mark.parametrize(
    "data, check",
    [
        (
            {"type": "static", "x": 1, "y": 2, "theta_deg": 90},
            lambda t: t == StaticTarget((1.0, 2.0, PI / 2)),
        ),
        ({"type": "static", "x": 1, "y": 2, "theta_rad": 0.5}, lambda t: t.pose == (1.0, 2.0, 0.5)),
        ({"type": "static", "x": 1, "y": 2}, lambda t: t.pose == (1.0, 2.0, 0.0)),
        (
            {"type": "trajectory", "x": "2*cos(2*pi*t)", "y": "2*sin(2*pi*t)"},
            lambda t: (
                t
                == paper_moving_target("three_omni").__class__(
                    paper_moving_target("three_omni").x, paper_moving_target("three_omni").y
                )
            ),
        ),
        (
            {"type": "trajectory", "x": "t", "y": 0, "theta": 0.25},
            lambda t: t.expressions == {"x": "t", "y": "0", "theta": "0.25"},
        ),
        ({"type": "paper", "name": "six_omni"}, lambda t: t is paper_moving_target("six_omni")),
        (
            {"type": "paper", "name": "four_mecanum", "formulas": "printed"},
            lambda t: t == PrintedPaperTarget("four_mecanum"),
        ),
    ],
    ids=["static-deg", "static-rad", "static-default", "trajectory", "numbers", "paper", "printed"],
)
def test_target_from_mapping(data, check):
    target = target_from_mapping(data, F)
    assert check(target)
    again = target_from_mapping(target.to_mapping(), F)
    t = np.linspace(0, 1, 11)
    for u, v in zip(again.evaluate(t), target.evaluate(t)):
        np.testing.assert_array_equal(u, v)


@pytest.mark.parametrize(
    "data, error, pattern",
    [
        (
            {"type": "trajectory", "x": "__import__('os').system('touch /tmp/pwned')", "y": "0"},
            ExpressionError,
            r"^scenario\.yaml: target\.x = \"__import__\('os'\).*\": __import__ is not an allowed "
            r"function \(column 1\)",
        ),
        (
            {"type": "trajectory", "x": "t", "y": "sin(t, t)"},
            ExpressionError,
            r"^scenario\.yaml: target\.y = 'sin\(t, t\)': sin takes 1 argument, got 2 \(column 1\)$",
        ),
        (
            {"type": "trajectory", "x": "t", "y": "0", "theta": "t.real"},
            ExpressionError,
            r"target\.theta = 't\.real': attribute access '\.real' is not allowed",
        ),
        (
            {"type": "trajectory", "x": ["t"], "y": "0"},
            ConfigError,
            r"target\.x = a list of 1 entry: must be an expression in t \(a string\) or a number",
        ),
        ({"type": "trajectory", "x": True, "y": "0"}, ConfigError, r"target\.x = True: must be"),
        ({"type": "trajectory", "x": "t"}, ConfigError, r"target: missing required key 'y'"),
        (
            {"type": "trajectory", "x": "t", "y": "0", "z": "1"},
            ConfigError,
            r"target\.z: unknown key; expected one of: theta, type, x, y",
        ),
        (
            {"type": "static", "x": 1, "y": 2, "theta_deg": 90, "theta_rad": 1},
            ConfigError,
            r"give theta_deg or theta_rad, not both",
        ),
        (
            {"type": "static", "x": 1, "y": "two"},
            ConfigError,
            r"target\.y = a string of 3 characters: must be a number",
        ),
        (
            {"type": "static", "x": 1e9, "y": 0},
            ConfigError,
            r"target\.x = 1000000000\.0: must be at",
        ),
        (
            {"type": "static", "x": 1, "y": 2, "theta": 3},
            ConfigError,
            r"target\.theta: unknown key",
        ),
        (
            {"type": "paper", "name": "five_omni"},
            ConfigError,
            r"target\.name = 'five_omni': must be one of: three_omni, four_mecanum, six_omni",
        ),
        (
            {"type": "paper", "name": "six_omni", "formulas": "scanned"},
            ConfigError,
            r"target\.formulas = 'scanned': must be one of: corrected, printed",
        ),
        ({"type": "spline"}, ConfigError, r"target\.type = 'spline': must be one of: static, "),
        ({"x": 1, "y": 2}, ConfigError, r"scenario\.yaml: target: missing required key 'type'"),
        (
            [1, 2, 3],
            ConfigError,
            r"scenario\.yaml: target = a list of 3 entries: must be a mapping",
        ),
    ],
    ids=[
        "import",
        "arity",
        "attribute",
        "list",
        "bool",
        "missing",
        "unknown-key",
        "two-angles",
        "not-number",
        "too-far",
        "static-theta",
        "paper-name",
        "formulas",
        "type",
        "no-type",
        "not-mapping",
    ],
)
def test_target_from_mapping_errors(data, error, pattern):
    with pytest.raises(error, match=pattern):
        target_from_mapping(data, F)


def test_static_target_from_degrees_refuses_text():
    from omnikin.errors import SimulationError
    from omnikin.targets import StaticTarget

    with pytest.raises(SimulationError, match=r"theta_deg = 'x': must be a number"):
        StaticTarget.from_degrees(1.0, 2.0, "x")
    assert StaticTarget.from_degrees(1.0, 2.0, 90).theta == pytest.approx(math.pi / 2, abs=0)
