"""The paper's control laws (Sec IV): the model-based law of Eq.35–36 (erratum 4: ẋ = λ(x*−x) + ẋ*,
so ė = −λe), the P-I law of Eq.37–38 (erratum 5: k_i is the integral gain, the integral runs over
[0, t]), the heading wrap, anti-windup and the direction-keeping wheel-speed limit.

Closed-loop facts checked here on the paper's static cases (Figs. 7–9, Sec V.A):

* model-based, forward Euler (the paper's step): e_k = e₀(1 − λ·dt)^k exactly (to rounding);
* P-I: per axis e″ + k_p e′ + k_i e = 0 with e(0) = e₀, e′(0) = −k_p e₀ — the simulated error
  follows the analytic solution within the O(dt) discretisation error, and the documented discrete
  recursion (forward-rectangle integral) to rounding.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given

from omnikin import SimulationError, presets, wrap_angle
from omnikin.control import (
    ExponentialController,
    PIController,
    desaturate,
    saturation_scale,
    tracking_error,
)
from omnikin.simulation import simulate
from omnikin.targets import StaticTarget
from strategies import headings, reals, robots, velocities

TOL = 1e-12
DEG = math.pi / 180.0

ROBOTS = {
    "three-omni": presets.three_omni,
    "four-mecanum": presets.four_mecanum,
    "six-omni": presets.six_omni,
}

# Sec V.A: initial pose x₀ and static target x* of Figs. 7, 8, 9 (erratum 6: Fig. 8's "x₀" target
# is x*).  Fig. 7's heading error is −90° − 170° = −260° literally, +100° wrapped.
STATIC = {
    "fig7": ((0.2, 0.2, -90 * DEG), (7.5, 8.0, 170 * DEG)),
    "fig8": ((0.2, 0.2, -30 * DEG), (-5.0, -8.0, 90 * DEG)),
    "fig9": ((0.0, 0.0, 0.0), (5.0, 3.0, 135 * DEG)),
}
X0_FIG7, XS_FIG7 = STATIC["fig7"]

# ------------------------------------------------------------------ tracking error (Eq.31)


@pytest.mark.parametrize(
    "theta, theta_ref, wrapped, literal",
    [
        (-90 * DEG, 170 * DEG, 100 * DEG, -260 * DEG),
        (170 * DEG, -170 * DEG, -20 * DEG, 340 * DEG),
        (0.0, math.pi, math.pi, -math.pi),  # exactly half a turn: wrapped to +π, not −π
        (3 * math.pi, 0.0, math.pi, 3 * math.pi),
        (0.25, 0.25, 0.0, 0.0),
    ],
    ids=["fig7", "across-180", "half-turn", "one-and-a-half-turns", "none"],
)
def test_tracking_error_heading(theta, theta_ref, wrapped, literal):
    pose, ref = (1.0, -2.0, theta), (0.5, 0.5, theta_ref)
    e = tracking_error(pose, ref)
    np.testing.assert_allclose(e, [0.5, -2.5, wrapped], rtol=0, atol=TOL)
    e_lit = tracking_error(pose, ref, wrap_heading=False)
    np.testing.assert_allclose(e_lit, [0.5, -2.5, literal], rtol=0, atol=TOL)


@given(theta=headings(), theta_ref=headings())
def test_tracking_error_wrap_is_in_half_open_interval_and_congruent(theta, theta_ref):
    e = tracking_error([0.0, 0.0, theta], [0.0, 0.0, theta_ref])
    assert -math.pi < e[2] <= math.pi
    turns = (theta - theta_ref - e[2]) / (2 * math.pi)
    assert abs(turns - round(turns)) < 1e-12 * max(1.0, abs(theta) + abs(theta_ref))


def test_tracking_error_is_vectorised_and_does_not_modify_inputs():
    pose = np.array([[0.0, 0.0, 3.0], [1.0, 1.0, -3.0]])
    ref = np.array([[1.0, 0.0, -3.0], [0.0, 0.0, 3.0]])
    keep = pose.copy(), ref.copy()
    e = tracking_error(pose, ref)
    assert e.shape == (2, 3)
    np.testing.assert_allclose(e[:, 2], [6.0 - 2 * math.pi, 2 * math.pi - 6.0], atol=TOL)
    np.testing.assert_array_equal(pose, keep[0])
    np.testing.assert_array_equal(ref, keep[1])


# ------------------------------------------------------------------ laws as functions


def test_exponential_law_is_eq35():
    c = ExponentialController(gain=0.8)
    e, ref_vel = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.1, -0.2])
    np.testing.assert_allclose(
        c.velocity(e, ref_vel, c.initial_state()), ref_vel - 0.8 * e, rtol=0, atol=TOL
    )
    state = c.initial_state()
    assert c.update_state(state, e, 0.01, saturated=True) is state  # no memory
    assert c.name == "model-based"


def test_pi_law_is_eq37_with_forward_rectangle_integral():
    c = PIController(kp=0.8, ki=0.4)
    e0, e1 = np.array([1.0, -2.0, 0.5]), np.array([0.9, -1.8, 0.4])
    ref_vel = np.array([0.3, 0.1, -0.2])
    i0 = c.initial_state()
    np.testing.assert_array_equal(i0, np.zeros(3))
    # at t_0 the integral over [0, 0) is zero: pure proportional action
    np.testing.assert_allclose(c.velocity(e0, ref_vel, i0), ref_vel - 0.8 * e0, atol=TOL)
    i1 = c.update_state(i0, e0, 0.01)
    np.testing.assert_allclose(i1, -0.01 * e0, atol=TOL)  # I = ∫(x* − x) = −∫e
    i2 = c.update_state(i1, e1, 0.01)
    np.testing.assert_allclose(i2, -0.01 * (e0 + e1), atol=TOL)
    np.testing.assert_allclose(c.velocity(e1, ref_vel, i2), ref_vel - 0.8 * e1 + 0.4 * i2, atol=TOL)
    assert c.name == "P-I"


@pytest.mark.parametrize(
    "anti_windup, held",
    [(True, True), (False, False)],
    ids=["anti-windup-holds", "no-anti-windup-integrates"],
)
def test_pi_integral_while_saturated(anti_windup, held):
    c = PIController(kp=1.0, ki=0.5, anti_windup=anti_windup)
    state = np.array([0.1, 0.2, 0.3])
    e = np.array([1.0, 1.0, 1.0])
    new = c.update_state(state, e, 0.1, saturated=True)
    np.testing.assert_allclose(new, state if held else state - 0.1 * e, atol=TOL)
    # not saturated: always integrates
    np.testing.assert_allclose(
        c.update_state(state, e, 0.1, saturated=False), state - 0.1 * e, atol=TOL
    )


def test_pi_update_is_vectorised_with_per_run_saturation():
    c = PIController(kp=1.0, ki=0.5)
    state = np.zeros((3, 3))
    e = np.ones((3, 3))
    new = c.update_state(state, e, 0.1, saturated=np.array([False, True, False]))
    np.testing.assert_allclose(new, [[-0.1] * 3, [0.0] * 3, [-0.1] * 3], atol=TOL)


def test_reset_clears_the_integral_without_touching_the_old_state():
    c = PIController(kp=0.8, ki=0.4)
    state = c.update_state(c.initial_state((2,)), np.ones((2, 3)), 0.5)
    kept = state.copy()
    cleared = c.reset(state)
    assert cleared.shape == (2, 3)
    np.testing.assert_array_equal(cleared, 0.0)
    np.testing.assert_array_equal(state, kept)
    e, v_ref = np.array([0.3, -0.2, 0.1]), np.zeros(3)
    np.testing.assert_array_equal(
        c.velocity(e, v_ref, c.reset(kept[0])), c.velocity(e, v_ref, c.initial_state())
    )


LAWS = [lambda: ExponentialController(0.8), lambda: PIController(0.8, 0.4)]


@pytest.mark.parametrize("make", LAWS, ids=["model-based", "P-I"])
def test_command_is_eq36_eq38_through_g_theta(make):
    c = make()
    robot = presets.four_mecanum()
    pose, ref, v_ref = (0.2, 0.2, -30 * DEG), (-5.0, -8.0, 90 * DEG), (0.1, 0.0, 0.2)
    e = tracking_error(pose, ref)
    expected = robot.inverse_jacobian(pose[2]) @ c.velocity(e, v_ref, c.initial_state())
    np.testing.assert_allclose(
        c.command(robot, pose, ref, v_ref), expected, rtol=0, atol=TOL * np.abs(expected).max()
    )


@pytest.mark.parametrize("make", LAWS, ids=["model-based", "P-I"])
def test_laws_are_frozen(make):
    c = make()
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.wrap_heading = False


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda: ExponentialController(0.0), r"gain = 0\.0: must be > 0"),
        (lambda: ExponentialController(-0.8), r"gain = -0\.8: must be > 0"),
        (lambda: ExponentialController(math.nan), r"gain = nan: must be a finite number"),
        (lambda: ExponentialController(math.inf), r"gain = inf: must be a finite number"),
        (lambda: ExponentialController(True), r"gain = True: must be a number"),
        (lambda: ExponentialController("fast"), r"gain = 'fast': must be a number"),
        (lambda: ExponentialController(None), r"gain = None: must be a number"),
        (lambda: PIController(0.0, 0.4), r"kp = 0\.0: must be > 0"),
        (lambda: PIController(math.nan, 0.4), r"kp = nan: must be a finite number"),
        (lambda: PIController(0.8, -0.1), r"ki = -0\.1: must be >= 0"),
        (lambda: PIController(0.8, math.inf), r"ki = inf: must be a finite number"),
        (lambda: PIController(0.8, "0.4"), r"ki = '0\.4': must be a number"),
    ],
    ids=[
        "gain-zero",
        "gain-negative",
        "gain-nan",
        "gain-inf",
        "gain-bool",
        "gain-word",
        "gain-none",
        "kp-zero",
        "kp-nan",
        "ki-negative",
        "ki-inf",
        "ki-string",
    ],
)
def test_bad_gains_are_refused(build, match):
    with pytest.raises(SimulationError, match=match):
        build()


def test_pi_accepts_a_zero_integral_gain():
    assert PIController(0.8, 0).ki == 0.0


@pytest.mark.parametrize(
    "gain, dt, rho",
    [(0.8, 0.01, 0.992), (150.0, 0.01, 0.5), (200.0, 0.01, 1.0), (250.0, 0.01, 1.5)],
    ids=["paper", "overshooting-step", "lambda-dt-2", "lambda-dt-2.5"],
)
def test_exponential_spectral_radius_is_abs_one_minus_lambda_dt(gain, dt, rho):
    assert ExponentialController(gain).spectral_radius(dt) == pytest.approx(rho, rel=0, abs=TOL)


@given(kp=reals(0.01, 50.0), ki=reals(1e-6, 50.0), dt=reals(1e-4, 0.1))
def test_pi_discrete_loop_is_the_euler_step_of_the_second_order_loop(kp, ki, dt):
    """(e, J) ↦ (e + dt(−k_p e − k_i J), J + dt·e): characteristic z² − (2 − k_p dt)z +
    (1 − k_p dt + k_i dt²), so the spectral radius is the largest root's magnitude."""
    c = PIController(kp, ki)
    b, q = 2.0 - kp * dt, 1.0 - kp * dt + ki * dt * dt
    roots = np.roots([1.0, -b, q])
    # np.roots is off by ~√eps at a double root (critical damping, e.g. kp = ki = 4): there the
    # exact answer is |b|/2
    disc = b * b - 4.0 * q
    tol = 1e-9 if abs(disc) > 1e-6 else 1e-7
    assert c.spectral_radius(dt) == pytest.approx(float(np.max(np.abs(roots))), rel=tol)


def test_pi_spectral_radius_is_exact_at_critical_damping():
    # kp² = 4ki: a double root z = 1 − kp·dt/2 (a Jordan block; eigvals would be off by ~1e-8)
    assert PIController(4.0, 4.0).spectral_radius(0.015625) == 0.96875


@pytest.mark.parametrize("kp, dt", [(0.8, 0.01), (150.0, 0.01)], ids=["paper", "overshooting-step"])
def test_pi_without_integral_gain_is_as_stable_as_the_proportional_law(kp, dt):
    """k_i = 0: the integral's mode at z = 1 never reaches e, so it must not make the loop count as
    marginally stable."""
    assert PIController(kp, 0.0).spectral_radius(dt) == pytest.approx(
        ExponentialController(kp).spectral_radius(dt), rel=0, abs=TOL
    )


# ------------------------------------------------------------------ wheel-speed limit


@pytest.mark.parametrize(
    "u, limit, scale",
    [
        ([10.0, -20.0, 5.0], 40.0, 1.0),
        ([10.0, -80.0, 5.0], 40.0, 0.5),
        ([40.0, -40.0, 40.0], 40.0, 1.0),  # exactly at the limit: untouched
        ([0.0, 0.0, 0.0, 0.0], 1.0, 1.0),  # standing still
    ],
    ids=["within", "twice-over", "at-limit", "zero"],
)
def test_saturation_scale(u, limit, scale):
    assert saturation_scale(u, limit) == scale
    out = desaturate(u, limit)
    np.testing.assert_allclose(out, np.asarray(u) * scale, rtol=0, atol=TOL)


def test_saturation_is_vectorised_over_leading_axes():
    u = np.array([[10.0, -80.0, 5.0], [1.0, 2.0, 3.0]])
    np.testing.assert_allclose(saturation_scale(u, 40.0), [0.5, 1.0], atol=TOL)
    np.testing.assert_allclose(saturation_scale(u, np.array([40.0, 1.5])), [0.5, 0.5], atol=TOL)


def test_desaturate_keeps_the_direction_where_clipping_would_not():
    """Four mecanum wheels, forward + spin: clipping wheels one by one changes the realised twist's
    direction; scaling the whole vector (WPILib's desaturate) only slows the robot down."""
    robot = presets.four_mecanum()
    twist = np.array([1.0, 0.0, 2.0])  # 1 m/s forward, 2 rad/s CCW
    u = robot.body_wheel_speeds(twist)
    limit = 0.5 * float(np.max(np.abs(u)))
    scaled = robot.body_twist(desaturate(u, limit))
    np.testing.assert_allclose(np.cross(scaled, twist), 0.0, atol=TOL)
    np.testing.assert_allclose(scaled, 0.5 * twist, atol=TOL)
    clipped = robot.body_twist(np.clip(u, -limit, limit))
    assert np.linalg.norm(np.cross(clipped, twist)) > 0.1


@given(robot=robots(), twist=velocities(), fraction=reals(0.01, 2.0))
def test_desaturated_twist_is_parallel_and_within_the_limit(robot, twist, fraction):
    u = robot.body_wheel_speeds(twist)
    peak = float(np.max(np.abs(u)))
    limit = fraction * peak
    out = desaturate(u, limit)
    s = saturation_scale(u, limit)
    assert 0.0 < s <= 1.0
    assert (s < 1.0) == (peak > limit)
    assert np.max(np.abs(out)) <= limit * (1 + 1e-15)
    realised = robot.body_twist(out)
    scale = float(np.linalg.norm(twist))
    np.testing.assert_allclose(np.cross(realised, twist), 0.0, atol=1e-10 * scale**2)
    assert float(realised @ twist) > 0.0


# ------------------------------------------------------------------ model-based law, closed loop


@pytest.mark.parametrize("wrap", [True, False], ids=["wrapped", "literal"])
@pytest.mark.parametrize("case", list(STATIC), ids=list(STATIC))
@pytest.mark.parametrize("make_robot", list(ROBOTS.values()), ids=list(ROBOTS))
def test_model_based_euler_error_is_geometric(make_robot, case, wrap):
    """Forward Euler on the ideal plant: e_{k+1} = e_k − λ·dt·e_k, so e_k = e₀(1 − λ·dt)^k."""
    x0, xs = STATIC[case]
    lam, dt = 0.8, 0.01
    res = simulate(
        make_robot(),
        ExponentialController(lam, wrap_heading=wrap),
        StaticTarget(xs),
        x0,
        12.0,
        dt,
        integrator="euler",
    )
    e0 = np.subtract(x0, xs)
    if wrap:
        e0[2] = wrap_angle(e0[2])
    np.testing.assert_allclose(res.error[0], e0, rtol=0, atol=TOL)
    k = np.arange(res.t.size)[:, None]
    expected = e0 * (1.0 - lam * dt) ** k
    np.testing.assert_allclose(res.error, expected, rtol=0, atol=TOL * np.linalg.norm(e0))


@pytest.mark.parametrize(
    "wrap, final_heading_deg, turned_deg",
    [(True, -190.0, -100.0), (False, 170.0, 260.0)],
    ids=["wrapped-turns-100-cw", "literal-turns-260-ccw"],
)
def test_fig7_heading_goes_the_short_way_only_when_wrapped(wrap, final_heading_deg, turned_deg):
    """Fig. 7: from −90° to 170°.  Wrapped, the robot turns 100° clockwise (to −190° ≡ 170°);
    literally (paper), it turns 260° counter-clockwise."""
    res = simulate(
        presets.three_omni(),
        ExponentialController(0.8, wrap_heading=wrap),
        StaticTarget(XS_FIG7),
        X0_FIG7,
        30.0,
        0.01,
        integrator="euler",
    )
    theta = res.pose[:, 2]
    assert theta[-1] == pytest.approx(final_heading_deg * DEG, abs=1e-6)
    assert (theta[-1] - theta[0]) == pytest.approx(turned_deg * DEG, abs=1e-6)
    assert np.all(np.sign(np.diff(theta)) == np.sign(turned_deg))  # monotone, no reversal


def test_model_based_near_the_stability_limit_alternates():
    """λ·dt = 1.99 < 2 still converges, flipping sign every step: e_k = e₀(−0.99)^k."""
    x0, xs = STATIC["fig9"]
    res = simulate(
        presets.six_omni(),
        ExponentialController(199.0),
        StaticTarget(xs),
        x0,
        1.0,
        0.01,
        integrator="euler",
    )
    e0 = np.subtract(x0, xs)
    k = np.arange(res.t.size)[:, None]
    np.testing.assert_allclose(
        res.error, e0 * (1.0 - 1.99) ** k, rtol=0, atol=1e-11 * np.linalg.norm(e0)
    )


# ------------------------------------------------------------------ P-I law, closed loop


def _pi_analytic(t, e0, kp, ki):
    """Solution of e″ + k_p e′ + k_i e = 0 with e(0) = e₀, e′(0) = −k_p e₀ (I(0) = 0), shape
    (len(t), 3); roots r₁,₂ = (−k_p ± √(k_p² − 4k_i))/2 (complex when under-damped)."""
    d = np.sqrt(complex(kp * kp - 4.0 * ki))
    r1, r2 = (-kp + d) / 2.0, (-kp - d) / 2.0
    a = np.asarray(e0) * (d - kp) / (2.0 * d)  # A + B = e₀ and r₁A + r₂B = −k_p e₀
    b = np.asarray(e0) - a
    return (np.outer(np.exp(r1 * t), a) + np.outer(np.exp(r2 * t), b)).real


def _pi_recursion(e0, kp, ki, dt, steps):
    """The documented discrete loop: e_{k+1} = e_k + dt(−k_p e_k + k_i I_k),
    I_{k+1} = I_k − dt·e_k (forward rectangle, I₀ = 0)."""
    e, i = np.array(e0, dtype=float), np.zeros(3)
    out = np.empty((steps, 3))
    for k in range(steps):
        out[k] = e
        e, i = e + dt * (-kp * e + ki * i), i - dt * e
    return out


PI_GAINS = {"paper": (0.8, 0.4), "over-damped": (3.0, 1.0), "lightly-damped": (0.4, 1.0)}


@pytest.mark.parametrize("kp, ki", list(PI_GAINS.values()), ids=list(PI_GAINS))
def test_pi_follows_the_second_order_ode_to_first_order_in_dt(kp, ki):
    """Per axis e″ + k_p e′ + k_i e = 0; Euler's global error is O(dt): halving dt halves it."""
    x0, xs = STATIC["fig7"]
    errors = []
    for dt in (0.01, 0.005, 0.0025):
        res = simulate(
            presets.three_omni(),
            PIController(kp, ki),
            StaticTarget(xs),
            x0,
            12.0,
            dt,
            integrator="euler",
        )
        e0 = res.error[0]
        gap = np.max(np.abs(res.error - _pi_analytic(res.t, e0, kp, ki)))
        errors.append(gap / np.linalg.norm(e0))
    assert errors[0] < 1e-2
    for coarse, fine in zip(errors, errors[1:]):
        assert coarse / fine == pytest.approx(2.0, rel=0.03)


@pytest.mark.parametrize("integrator", ["euler", "exact"])
def test_pi_paper_gains_match_the_analytic_solution(integrator):
    """Fig. 7 with k_p = 0.8, k_i = 0.4 at the paper's dt = 0.01 s: within 0.5 % of |e₀|."""
    x0, xs = STATIC["fig7"]
    res = simulate(
        presets.three_omni(),
        PIController(0.8, 0.4),
        StaticTarget(xs),
        x0,
        12.0,
        0.01,
        integrator=integrator,
    )
    e0 = res.error[0]
    gap = np.max(np.abs(res.error - _pi_analytic(res.t, e0, 0.8, 0.4)), axis=0)
    assert np.all(gap <= 5e-3 * np.linalg.norm(e0))


def test_pi_overshoot_and_decay_envelope():
    """Under-damped (k_p² < 4k_i): e = e^{−k_p t/2}(e₀cos ωt − (k_p e₀/2ω) sin ωt) with
    ω² = k_i − k_p²/4.  The error stays inside the envelope √(1 + (k_p/2ω)²)|e₀|e^{−k_p t/2},
    successive extremes of |e| shrink by e^{−k_p π/(2ω)}, and the overshoot matches the analytic
    one."""
    kp, ki, dt = 0.8, 0.4, 0.005
    sigma, omega = kp / 2.0, math.sqrt(ki - kp * kp / 4.0)
    x0, xs = STATIC["fig7"]
    res = simulate(
        presets.three_omni(),
        PIController(kp, ki),
        StaticTarget(xs),
        x0,
        30.0,
        dt,
        integrator="euler",
    )
    e0 = res.error[0]
    envelope = math.hypot(1.0, sigma / omega) * np.abs(e0) * np.exp(-sigma * res.t)[:, None]
    assert np.all(np.abs(res.error) <= envelope * (1 + 5e-3) + 1e-12)
    # overshoot: dense analytic solution vs the simulated samples
    t_fine = np.linspace(0.0, 30.0, 300_001)
    analytic = _pi_analytic(t_fine, e0, kp, ki)
    analytic_overshoot = np.max(-np.sign(e0) * analytic, axis=0) / np.abs(e0)
    simulated_overshoot = np.max(-np.sign(e0) * res.error, axis=0) / np.abs(e0)
    assert np.all(analytic_overshoot > 0.2)  # about 24 % for the paper's gains
    np.testing.assert_allclose(simulated_overshoot, analytic_overshoot, rtol=0, atol=2e-3)
    assert res.metrics().overshoot == pytest.approx(float(np.max(simulated_overshoot)), abs=1e-15)
    # successive extremes of |e_x| decay by e^{−σπ/ω} per half period
    ex = np.abs(res.error[:, 0])
    peaks = np.nonzero((ex[1:-1] > ex[:-2]) & (ex[1:-1] >= ex[2:]))[0] + 1
    assert peaks.size >= 3
    ratios = ex[peaks[1:4]] / ex[peaks[:3]]
    np.testing.assert_allclose(ratios, math.exp(-sigma * math.pi / omega), rtol=2e-2)


@pytest.mark.parametrize("kp, ki", list(PI_GAINS.values()), ids=list(PI_GAINS))
def test_pi_always_overshoots_a_static_target(kp, ki):
    """At rest the integral is zero again (v = k_i I = 0), so ∫₀^∞ e dt = 0: every component with
    e₀ ≠ 0 must cross zero, even when the loop is over-damped (the PI zero)."""
    x0, xs = STATIC["fig9"]
    res = simulate(
        presets.six_omni(),
        PIController(kp, ki),
        StaticTarget(xs),
        x0,
        80.0,
        0.01,
        integrator="euler",
    )
    e0 = res.error[0]
    assert np.all(np.max(-np.sign(e0) * res.error, axis=0) > 0.0)
    integral = 0.01 * np.sum(res.error, axis=0)  # J_K = Σ e_k dt → 0
    np.testing.assert_allclose(integral, 0.0, atol=1e-6 * np.linalg.norm(e0))


@pytest.mark.parametrize("integrator", ["euler", "exact"])
@pytest.mark.parametrize("make_robot", list(ROBOTS.values()), ids=list(ROBOTS))
def test_pi_discrete_recursion_is_exact(make_robot, integrator):
    """The documented forward-rectangle loop, to rounding: all axes for Euler; the heading (which
    the exact integrator also advances by dt·θ̇) for both."""
    x0, xs = STATIC["fig8"]
    kp, ki, dt = 0.8, 0.4, 0.01
    res = simulate(
        make_robot(), PIController(kp, ki), StaticTarget(xs), x0, 12.0, dt, integrator=integrator
    )
    expected = _pi_recursion(res.error[0], kp, ki, dt, res.t.size)
    scale = TOL * np.linalg.norm(res.error[0])
    axes = slice(None) if integrator == "euler" else slice(2, 3)
    np.testing.assert_allclose(res.error[:, axes], expected[:, axes], rtol=0, atol=scale)


def test_pi_wheel_commands_carry_the_integral_of_past_errors():
    """u_k = G(θ_k)(−k_p e_k + k_i I_k) with I_k = −dt·Σ_{j<k} e_j (the integral over [0, t_k))."""
    kp, ki, dt = 0.8, 0.4, 0.01
    robot = presets.three_omni()
    x0, xs = STATIC["fig7"]
    res = simulate(robot, PIController(kp, ki), StaticTarget(xs), x0, 12.0, dt)
    integral = -dt * np.vstack([np.zeros(3), np.cumsum(res.error, axis=0)[:-1]])
    v = -kp * res.error + ki * integral
    expected = np.einsum("kij,kj->ki", robot.inverse_jacobian(res.pose[:, 2]), v)
    np.testing.assert_allclose(
        res.wheel_speeds, expected, rtol=0, atol=TOL * np.abs(expected).max()
    )


@pytest.mark.parametrize("limit", [None, 40.0], ids=["unlimited", "limited"])
@pytest.mark.parametrize("integrator", ["euler", "exact"])
def test_pi_with_zero_integral_gain_is_the_proportional_law(integrator, limit):
    x0, xs = STATIC["fig7"]
    kw = dict(integrator=integrator, wheel_speed_limit=limit)
    p = simulate(
        presets.three_omni(), ExponentialController(0.8), StaticTarget(xs), x0, 12.0, 0.01, **kw
    )
    pi = simulate(
        presets.three_omni(), PIController(0.8, 0.0), StaticTarget(xs), x0, 12.0, 0.01, **kw
    )
    for name in ("pose", "error", "wheel_speeds", "saturation"):
        np.testing.assert_array_equal(getattr(pi, name), getattr(p, name), err_msg=name)


# ------------------------------------------------------------------ anti-windup


def test_anti_windup_holds_the_integral_while_saturated_and_overshoots_less():
    """Fig. 7 with wheels limited to 40 rad/s (the unlimited peak is about 150 rad/s): the command
    is scaled for the first seconds.  With anti-windup the integral only accumulates the
    unsaturated samples; without it the wound-up integral drives a larger overshoot."""
    kp, ki, dt, limit = 0.8, 0.4, 0.01, 40.0
    robot = presets.three_omni()
    x0, xs = STATIC["fig7"]
    runs = {
        aw: simulate(
            robot,
            PIController(kp, ki, anti_windup=aw),
            StaticTarget(xs),
            x0,
            20.0,
            dt,
            wheel_speed_limit=limit,
        )
        for aw in (True, False)
    }
    for aw, res in runs.items():
        saturated = res.saturation < 1.0
        assert 50 < saturated.sum() < res.t.size // 2
        counted = np.where(saturated[:, None] & aw, 0.0, res.error)
        integral = -dt * np.vstack([np.zeros(3), np.cumsum(counted, axis=0)[:-1]])
        v = -kp * res.error + ki * integral
        u = np.einsum("kij,kj->ki", robot.inverse_jacobian(res.pose[:, 2]), v)
        expected = u * res.saturation[:, None]
        np.testing.assert_allclose(
            res.wheel_speeds,
            expected,
            rtol=0,
            atol=TOL * np.abs(u).max(),
            err_msg=f"anti_windup={aw}",
        )
        assert np.max(np.abs(res.wheel_speeds)) <= limit * (1 + 1e-15)
    held, wound = runs[True].metrics(), runs[False].metrics()
    assert wound.overshoot > held.overshoot + 0.1
    assert np.linalg.norm(runs[True].error[-1]) < 1e-2 * np.linalg.norm(runs[True].error[0])


@pytest.mark.parametrize(
    "limit", [0.0, -1.0, float("nan"), float("inf")], ids=["zero", "negative", "nan", "inf"]
)
def test_desaturate_refuses_a_limit_that_is_not_a_positive_speed(limit):
    from omnikin.control import desaturate
    from omnikin.errors import SimulationError

    with pytest.raises(SimulationError, match=r"limit = .*: must be a finite wheel speed > 0"):
        desaturate([1.0, -2.0, 0.5], limit)


def test_desaturate_refuses_non_finite_wheel_speeds():
    from omnikin.control import desaturate
    from omnikin.errors import SimulationError

    with pytest.raises(SimulationError, match=r"wheel_speeds = .*: entries must be finite"):
        desaturate([1.0, float("inf"), 0.5], 1.0)


@pytest.mark.parametrize(
    "u, limit, match",
    [
        ("abc", 1.0, r"wheel_speeds = .abc.: must be an array of real numbers"),
        ([], 1.0, r"wheel_speeds has shape \(0,\)"),
        ([1.0, 2.0], "2", r"limit = '2': must be a finite wheel speed"),
    ],
    ids=["text", "empty", "text-limit"],
)
def test_desaturate_refuses_what_is_not_a_wheel_vector(u, limit, match):
    from omnikin.control import desaturate
    from omnikin.errors import SimulationError

    with pytest.raises(SimulationError, match=match):
        desaturate(u, limit)
