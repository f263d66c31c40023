"""The decoupled translation/heading law: exact loops without limits, the centred heading window,
translation-first allocation (against brute force), never beyond the wheel limits, better than the
paper's law on the Fig. 11 figure-8 across a range of limits, defaults from scenario files,
refusals."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import omnikin
from omnikin import ConfigError, SimulationError
from omnikin.control.capacity import largest_scale, line_interval, wheel_bounds
from omnikin.control.decoupled import DecoupledController, window_heading
from omnikin.formats.scenario import controller_from_mapping, load_scenario
from omnikin.formats.schema import Field

ROOT = Path(__file__).resolve().parents[1]
FIG11 = ROOT / "examples" / "scenarios" / "fig11_four_mecanum_eight_model.yaml"


def test_defaults_from_a_scenario_mapping():
    c = controller_from_mapping({"type": "decoupled"}, Field("s.yaml", "controller"))
    assert c == DecoupledController()
    c = controller_from_mapping(
        {"type": "decoupled", "kp": 2.0, "heading_window": 0}, Field("s.yaml", "controller")
    )
    assert (c.kp, c.heading_window) == (2.0, 0.0)


@pytest.mark.parametrize(
    "mapping, match",
    [
        ({"type": "decoupled", "kp": 0}, r"controller\.kp = 0: must be > 0"),
        (
            {"type": "decoupled", "heading_gain": -1.0},
            r"controller\.heading_gain = -1\.0: must be > 0",
        ),
        (
            {"type": "decoupled", "heading_window": -0.1},
            r"heading_window = -0\.1: must be >= 0 and <= 60",
        ),
        ({"type": "decoupled", "max_heading_rate": 0}, r"max_heading_rate = 0: must be > 0"),
        ({"type": "decoupled", "gain": 1.0}, r"gain"),
    ],
    ids=["kp", "heading-gain", "window", "rate", "unknown-key"],
)
def test_bad_fields_are_refused(mapping, match):
    with pytest.raises(ConfigError, match=match):
        controller_from_mapping(mapping, Field("s.yaml", "controller"))


def test_a_gain_that_makes_the_sampled_loop_diverge_is_refused_before_any_step():
    with pytest.raises(SimulationError, match=r"kp = 250: with dt = 0\.01 s the sampled loop"):
        omnikin.simulate(
            omnikin.presets.four_mecanum(),
            DecoupledController(kp=250.0),
            (1.0, 0.0, 0.0),
            (0.0, 0.0, 0.0),
            duration=0.1,
            dt=0.01,
        )


def test_pure_translation_without_limits_is_the_exact_exponential_loop():
    """Static target at the start heading: ω = 0, so e_{k+1} = (1 − k_p·dt)·e_k exactly."""
    c = DecoupledController(kp=3.0)
    res = omnikin.simulate(
        omnikin.presets.four_mecanum(), c, (1.0, -0.5, 0.3), (0.0, 0.0, 0.3), duration=1.0, dt=0.01
    )
    k = np.arange(res.t.size)
    expected = np.outer((1.0 - 3.0 * 0.01) ** k, [-1.0, 0.5])
    np.testing.assert_allclose(res.error[:, :2], expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.error[:, 2], 0.0, atol=1e-12)


def test_translation_keeps_priority_and_the_heading_gets_exactly_what_is_left():
    robot = omnikin.presets.four_mecanum()
    gb = robot.body_jacobian
    c = DecoupledController()
    a = gb[:, :2] @ np.array([9.0, 0.0])  # 180 rad/s on every wheel
    b = gb[:, 2]
    u, s = c.allocate(a, b, 10.0, np.zeros(4), 200.0, None, 0.01)
    assert s == 1.0  # translation untouched
    w = (u - a) / b  # the heading rate actually given
    assert np.allclose(w, w[0], atol=1e-9) and 0.0 < w[0] < 10.0
    assert np.max(np.abs(u)) == pytest.approx(200.0, rel=1e-9)  # on the limit: the largest ω
    # the paper's uniform scale would have slowed the translation
    assert omnikin.control.saturation_scale(a + 10.0 * b, 200.0) < 1.0


def test_line_interval_matches_a_brute_force_search():
    rng = np.random.default_rng(3)
    for _ in range(50):
        c, d = rng.normal(size=5), rng.normal(size=5)
        lo, hi = -rng.uniform(0.5, 2, 5), rng.uniform(0.5, 2, 5)
        x_lo, x_hi = line_interval(c, d, lo, hi)
        xs = np.linspace(-20, 20, 40001)
        ok = np.all((c + np.outer(xs, d) >= lo) & (c + np.outer(xs, d) <= hi), axis=1)
        assert ok.any() == (x_lo <= x_hi)
        if ok.any():
            assert xs[ok].min() == pytest.approx(x_lo, abs=2e-3)
            assert xs[ok].max() == pytest.approx(x_hi, abs=2e-3)


def test_wheel_bounds_hold_the_previous_command():
    p = np.array([10.0, -10.0, 3.0])
    lo, hi = wheel_bounds(p, 10.0, 100.0, 0.01)
    assert np.all(lo <= p) and np.all(p <= hi)
    assert hi[0] == 10.0 and lo[1] == -10.0 and hi[2] == pytest.approx(4.0)


def test_the_heading_window_has_no_lag_on_a_linear_heading_and_the_exact_mean_on_a_quadratic():
    line = omnikin.TrajectoryTarget.from_expressions("t", "0", theta="0.5 + 3*t")
    assert window_heading(line, 2.0, 6.5, 0.4, 0.01) == pytest.approx((6.5, 3.0), abs=1e-12)
    # θ* = c·t²: the mean over [t−h, t+h] is c·(t² + h²/3); the trapezoidal rule on m samples
    # Δ apart adds c·Δ²/6 exactly; the rate (θ*(t+h) − θ*(t−h))/(2h) = 2·c·t exactly
    square = omnikin.TrajectoryTarget.from_expressions("t", "0", theta="0.7*t**2")
    t, h, dt = 1.5, 0.2, 0.01
    mean, rate = window_heading(square, t, 0.7 * t * t, 2 * h, dt)
    m = 2 * math.ceil(h / dt) + 1
    delta = 2 * h / (m - 1)
    assert mean == pytest.approx(0.7 * (t * t + h * h / 3 + delta * delta / 6), abs=1e-12)
    assert rate == pytest.approx(2 * 0.7 * t, abs=1e-12)
    # near the start the window shrinks to [0, 2t]; at t = 0 it is θ* itself
    assert window_heading(square, 0.0, 0.0, 0.4, 0.01) == (0.0, None)
    assert window_heading(square, 0.05, 0.7 * 0.0025, 0.4, 0.01)[1] == pytest.approx(0.07)


def test_the_window_unwraps_a_heading_that_crosses_pi():
    spin = omnikin.TrajectoryTarget.from_expressions("t", "0", theta="3.1 + 2*t")
    th = math.atan2(math.sin(3.1 + 2.0), math.cos(3.1 + 2.0))  # the loop's wrapped θ*(1)
    mean, rate = window_heading(spin, 1.0, th, 0.2, 0.01)
    assert (mean, rate) == (pytest.approx(th, abs=1e-12), pytest.approx(2.0, abs=1e-12))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 6), stuck=st.booleans())
@example(seed=4033575, n=3, stuck=True)  # the stuck wheel an ulp past its bound (issue 27)
def test_largest_scale_matches_a_brute_force_search(seed, n, stuck):
    """The exact 2-D LP against a search over s: for each s of a fine grid, the heading rates
    that fit form an interval (:func:`line_interval`, itself checked by brute force above);
    ``stuck``: one wheel the heading does not reach (b_i = 0)."""
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=n) * 3, rng.normal(size=n)
    if stuck:
        b[0] = 0.0
    centre = rng.normal(size=n)
    lo, hi = centre - rng.uniform(0.2, 2, n), centre + rng.uniform(0.2, 2, n)

    def fits(x):
        w_lo, w_hi = line_interval(x * a, b, lo, hi)
        return w_lo <= w_hi + 1e-9

    s = largest_scale(a, b, lo, hi)
    grid = [x for x in np.linspace(0.0, 1.0, 2001) if fits(x)]
    if s is None:
        assert not grid
    else:
        assert fits(s)  # (a feasible interval of s may be thinner than the grid)
        assert not grid or max(grid) <= s + 1e-12 and s - max(grid) <= 5e-4 + 1e-12
        assert s == 1.0 or not fits(s + 1e-7)


@settings(max_examples=25, deadline=None)
@given(
    limit=st.floats(5.0, 300.0),
    accel=st.floats(50.0, 5000.0),
    x=st.floats(-3, 3),
    y=st.floats(-3, 3),
    th=st.floats(-3, 3),
    speed=st.floats(0.2, 6.0),
    robot=st.sampled_from(["four_mecanum", "three_omni"]),
)
def test_never_beyond_the_limits(limit, accel, x, y, th, speed, robot):
    r = getattr(omnikin.kinematics.presets, robot)()
    target = omnikin.TrajectoryTarget.from_expressions(
        f"{x} + {speed}*cos(3*t)", f"{y} + {speed}*sin(5*t)"
    )
    res = omnikin.simulate(
        r,
        DecoupledController(),
        target,
        (0.0, 0.0, th),
        duration=0.4,
        dt=0.01,
        wheel_speed_limit=limit,
        wheel_acceleration_limit=accel,
    )
    u = res.wheel_speeds
    assert np.max(np.abs(u)) <= limit * (1 + 1e-9)
    du = np.abs(np.diff(np.vstack([np.zeros(r.n_wheels), u]), axis=0))
    assert np.max(du) <= accel * 0.01 * (1 + 1e-6)
    assert np.all(res.saturation == 1.0)  # the law's own command already fitted


@pytest.mark.parametrize("limit", [150.0, 200.0, 230.0, 240.0, 250.0, 300.0, 350.0])
def test_fig11_figure8_beats_the_paper_law_across_the_range_of_limits(limit):
    """At 3000 rad/s², RMS position error after 2 s: the paper's law with saturation against the
    defaults (the benchmark sweeps every 5 rad/s; 230–240 rad/s is where a translation-first rule
    without the heading window lost)."""
    sc = replace(load_scenario(FIG11), wheel_speed_limit=limit, wheel_acceleration_limit=3000.0)

    def rms(res):
        m = res.t >= 2.0
        return float(np.sqrt(np.mean(res.error[m, 0] ** 2 + res.error[m, 1] ** 2)))

    paper, ours = rms(sc.run()), rms(sc.with_controller(DecoupledController()).run())
    assert ours < 0.8 * paper


def test_an_unreachable_target_is_reported_per_step():
    fast = omnikin.TrajectoryTarget.from_expressions("20*t", "0")  # 20 m/s: beyond 100 rad/s
    res = omnikin.simulate(
        omnikin.presets.four_mecanum(),
        DecoupledController(),
        fast,
        (0.0, 0.0, 0.0),
        duration=0.5,
        dt=0.01,
        wheel_speed_limit=100.0,
    )
    assert np.all(res.controller_flags[1:] == 3)
    slow = omnikin.TrajectoryTarget.from_expressions("0.2*t", "0")
    res = omnikin.simulate(
        omnikin.presets.four_mecanum(),
        DecoupledController(),
        slow,
        (0.0, 0.0, 0.0),
        duration=0.5,
        dt=0.01,
        wheel_speed_limit=100.0,
    )
    assert np.all(res.controller_flags == 0)


def test_the_block_read_ahead_equals_reading_the_target_at_every_step(monkeypatch):
    """The law keeps the target's headings of the next BLOCK steps in its state; reading them
    afresh at every step (BLOCK = 0) gives the same run."""
    from omnikin.control import read_ahead

    sc = replace(
        load_scenario(FIG11), duration=3.0, wheel_speed_limit=220.0, wheel_acceleration_limit=3000.0
    ).with_controller(DecoupledController())
    cached = sc.run()
    monkeypatch.setattr(read_ahead, "BLOCK", 0)
    fresh = sc.run()
    np.testing.assert_allclose(cached.wheel_speeds, fresh.wheel_speeds, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(cached.controller_flags, fresh.controller_flags)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), omega=st.floats(-30.0, 30.0))
def test_the_allocation_never_turns_the_heading_against_its_loop(seed, omega):
    """With limits binding, the heading rate sent lies between 0 and the loop's ω whenever some
    translation scale allows it; the command is always in the box."""
    rng = np.random.default_rng(seed)
    gb = omnikin.presets.four_mecanum().body_jacobian
    a = gb[:, :2] @ rng.normal(size=2) * 8.0
    b = gb[:, 2]
    prev = rng.uniform(-100.0, 100.0, 4)
    u, s = DecoupledController.allocate(a, b, omega, prev, 120.0, 3000.0, 0.01)
    lo, hi = wheel_bounds(prev, 120.0, 3000.0, 0.01)
    assert np.all(u >= lo) and np.all(u <= hi)
    band = largest_scale(
        np.append(a, 0.0),
        np.append(b, 1.0),
        np.append(lo, min(0.0, omega)),
        np.append(hi, max(0.0, omega)),
    )
    if band is not None:
        assert s == pytest.approx(band, abs=1e-12)
        w = float(np.dot(u - s * a, b) / np.dot(b, b))
        assert min(0.0, omega) - 1e-9 <= w <= max(0.0, omega) + 1e-9


def test_three_omni_circle_the_translation_never_spins_the_robot_up():
    """Fig. 10 at 180 rad/s, 3000 rad/s²: taking any heading rate that lets the translation
    through spun the robot up and lost it (5× the paper's error); with the heading kept between 0
    and its loop's command the decoupled law beats the paper's law there."""
    sc = replace(
        load_scenario(ROOT / "examples" / "scenarios" / "fig10_three_omni_circle_model.yaml"),
        wheel_speed_limit=180.0,
        wheel_acceleration_limit=3000.0,
    )

    def rms(res):
        m = res.t >= 2.0
        return float(np.sqrt(np.mean(res.error[m, 0] ** 2 + res.error[m, 1] ** 2)))

    assert rms(sc.with_controller(DecoupledController()).run()) < rms(sc.run())
