"""``simulate``: the paper's ideal plant (Sec IV: the wheels realise u, the body moves with the
least-squares twist G†u of Eq.28) under the two integrators, the wheel-speed limit, the motor
lag, moving targets (Sec V.B, erratum 14), the refusals before any step, and the CSV export.

Physical facts checked:

* the ideal plant realises the commanded twist whatever the wheels are, so the closed-loop pose
  trajectory does not depend on the robot (erratum 7: nor on r), while u(t) does;
* ``exact`` (zero-order hold + SE(2) exponential) and ``euler`` (the paper's step) agree for pure
  translation and differ by O(dt) when the robot turns while translating;
* a limited command keeps its direction (the whole wheel vector is scaled);
* with the exact feedforward ẋ* the tracking error of a moving target falls to the
  discretisation floor, O(dt) for Euler.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import Robot, SimulationError, Wheel, presets
from omnikin.control import ExponentialController, PIController
from omnikin.simulation import csv_header, simulate, time_grid
from omnikin.simulation.plant import MotorLag, step_pose
from omnikin.simulation.simulate import MAX_STEPS
from omnikin.targets import StaticTarget, TrajectoryTarget, paper_moving_target
from strategies import reals, robots

TOL = 1e-12
DEG = math.pi / 180.0
TWO_PI = 2.0 * math.pi
X0_FIG7, XS_FIG7 = (0.2, 0.2, -90 * DEG), (7.5, 8.0, 170 * DEG)


class CountingTarget:
    """A static target that counts its ``evaluate`` calls (to prove a refusal came first)."""

    def __init__(self, pose):
        self.target = StaticTarget(pose)
        self.calls = 0

    def evaluate(self, t):
        self.calls += 1
        return self.target.evaluate(t)


def CircleTarget():
    """Eq.51–52, three omni wheels: x* = 2cos 2πt, y* = 2sin 2πt with the continuous tangent
    heading of Eq.48, θ* = 2πt + π/2, and ẋ* = (−4π sin 2πt, 4π cos 2πt, 2π)."""
    return paper_moving_target("three_omni")


def _mixed() -> Robot:
    """Two mecanum wheels in front, two smaller omni wheels behind (examples/robots/mixed)."""
    return Robot(
        [
            Wheel(0.20, 0.15, 0.0, -math.pi / 4, 0.05),
            Wheel(-0.20, 0.15, math.pi / 2, 0.0, 0.04),
            Wheel(-0.20, -0.15, math.pi / 2, 0.0, 0.04),
            Wheel(0.20, -0.15, 0.0, math.pi / 4, 0.05),
        ],
        name="mixed",
    )


ROBOTS = {
    "three-omni": presets.three_omni,
    "four-mecanum": presets.four_mecanum,
    "six-omni": presets.six_omni,
    "mixed": _mixed,
}


def _run(robot=None, controller=None, target=None, x0=X0_FIG7, duration=12.0, dt=0.01, **kw):
    return simulate(
        robot or presets.three_omni(),
        controller or ExponentialController(0.8),
        target or StaticTarget(XS_FIG7),
        x0,
        duration,
        dt,
        **kw,
    )


# ------------------------------------------------------------------ result layout


def test_result_samples_and_shapes():
    res = _run(presets.four_mecanum(), dt=0.01, duration=12.0)
    assert res.t.shape == (1200,) and res.t[0] == 0.0 and res.t[-1] < 12.0
    np.testing.assert_allclose(np.diff(res.t), 0.01, atol=1e-15)
    assert res.pose.shape == res.reference.shape == res.error.shape == (1200, 3)
    assert res.wheel_speeds.shape == (1200, 4) and res.n_wheels == 4
    np.testing.assert_array_equal(res.pose[0], X0_FIG7)
    np.testing.assert_array_equal(res.saturation, 1.0)
    assert res.dt == 0.01 and res.integrator == "exact"


@pytest.mark.parametrize(
    "duration, dt, count",
    [(12.0, 0.01, 1200), (0.3, 0.1, 3), (1.0, 0.3, 4), (0.7, 0.1, 7), (1.0, 1.0, 1)],
    ids=["paper", "rounding-below", "not-a-multiple", "rounding-above", "one-step"],
)
def test_time_grid_stops_before_the_duration(duration, dt, count):
    t = time_grid(duration, dt)
    assert t.size == count
    assert t[-1] < duration
    np.testing.assert_allclose(t, np.arange(count) * dt, rtol=0, atol=1e-15)


def test_progress_is_reported_from_zero_to_done():
    calls = []
    res = _run(duration=5.0, dt=0.01, progress=lambda k, n: calls.append((k, n)))
    assert calls[0] == (0, res.t.size) and calls[-1] == (res.t.size, res.t.size)
    ks = [k for k, _ in calls]
    assert ks == sorted(ks) and 50 <= len(calls) <= 102


# ------------------------------------------------------------------ the exact integrator


@pytest.mark.parametrize("make_robot", list(ROBOTS.values()), ids=list(ROBOTS))
def test_exact_integrator_reaches_the_target(make_robot):
    res = _run(make_robot(), duration=30.0, integrator="exact")
    e0 = np.linalg.norm(res.error[0])
    # the heading error is geometric, θ_{k+1} − θ* = (1 − λdt)(θ_k − θ*); so is the whole error
    # once the turn is over: after 30 s it is at (1 − λdt)^3000 ≈ 3e−11 of e₀
    assert np.linalg.norm(res.error[-1]) <= 1e-10 * e0
    assert abs(res.pose[-1, 2] - (-190 * DEG)) < 1e-9  # short way round: −90° − 100°


@pytest.mark.parametrize("integrator", ["exact", "euler"])
def test_pose_trajectory_does_not_depend_on_the_robot(integrator):
    """Ideal plant: G†G = I, so the realised twist is the commanded one for any wheel layout; the
    wheel commands do depend on the layout."""
    runs = {name: _run(make(), integrator=integrator) for name, make in ROBOTS.items()}
    ref = runs["three-omni"]
    for name, res in runs.items():
        np.testing.assert_allclose(res.pose, ref.pose, rtol=0, atol=TOL * 10.0, err_msg=name)
        np.testing.assert_allclose(res.error, ref.error, rtol=0, atol=TOL * 10.0, err_msg=name)
    assert np.max(np.abs(runs["mixed"].wheel_speeds - runs["four-mecanum"].wheel_speeds)) > 10.0


def test_wheel_radius_scales_u_but_not_the_posture():
    """Erratum 7: r is not given; the posture does not depend on it and u scales as 1/r."""
    small = _run(presets.three_omni(radius=0.05))
    large = _run(presets.three_omni(radius=0.1))
    np.testing.assert_allclose(large.pose, small.pose, rtol=0, atol=TOL * 10.0)
    np.testing.assert_allclose(
        2.0 * large.wheel_speeds,
        small.wheel_speeds,
        rtol=0,
        atol=TOL * np.abs(small.wheel_speeds).max(),
    )


@settings(max_examples=15)
@given(robot=robots())
def test_random_robots_follow_the_same_poses(robot):
    kw = dict(duration=1.0, dt=0.01, integrator="exact")
    res = _run(robot, **kw)
    ref = _run(presets.three_omni(), **kw)
    np.testing.assert_allclose(res.pose, ref.pose, rtol=0, atol=1e-10 * 10.0)


@pytest.mark.parametrize("make_robot", list(ROBOTS.values()), ids=list(ROBOTS))
def test_euler_and_exact_agree_for_pure_translation(make_robot):
    """θ₀ = θ*: the robot never turns, the body twist has ω = 0 and both steps are x + dt·v."""
    x0, xs = (0.2, 0.2, 30 * DEG), (-5.0, -8.0, 30 * DEG)
    a = _run(make_robot(), x0=x0, target=StaticTarget(xs), integrator="euler")
    b = _run(make_robot(), x0=x0, target=StaticTarget(xs), integrator="exact")
    np.testing.assert_allclose(a.pose, b.pose, rtol=0, atol=TOL * 10.0)
    np.testing.assert_array_equal(a.pose[:, 2], 30 * DEG)


def test_euler_and_exact_differ_slightly_when_turning():
    """Fig. 7 (turning 100° while translating 10.7 m): the same heading history (both advance θ
    by dt·θ̇), positions apart by about a centimetre, and the gap is O(dt)."""
    gaps = []
    for dt in (0.01, 0.005):
        a = _run(dt=dt, integrator="euler")
        b = _run(dt=dt, integrator="exact")
        np.testing.assert_allclose(a.pose[:, 2], b.pose[:, 2], rtol=0, atol=TOL * 10.0)
        gaps.append(float(np.max(np.abs(a.pose[:, :2] - b.pose[:, :2]))))
    assert 1e-3 < gaps[0] < 3e-2
    assert gaps[0] / gaps[1] == pytest.approx(2.0, rel=0.02)


def test_step_pose_integrators():
    pose = np.array([1.0, 2.0, math.pi / 2])
    twist = np.array([1.0, 0.0, math.pi])  # half a turn per second, 1 m/s forward
    np.testing.assert_allclose(
        step_pose(pose, twist, 1.0, "euler"), [1.0, 3.0, 1.5 * math.pi], atol=TOL
    )
    # a half circle of radius 1/π: ends 2/π to the side of the start (left of the heading = −x)
    np.testing.assert_allclose(
        step_pose(pose, twist, 1.0, "exact"), [1.0 - 2.0 / math.pi, 2.0, 1.5 * math.pi], atol=TOL
    )
    with pytest.raises(SimulationError, match=r"integrator = 'rk4': must be one of exact, euler"):
        step_pose(pose, twist, 1.0, "rk4")


# ------------------------------------------------------------------ wheel-speed limit


@pytest.mark.parametrize("integrator", ["exact", "euler"])
@pytest.mark.parametrize("make_robot", list(ROBOTS.values()), ids=list(ROBOTS))
def test_saturated_twist_is_parallel_to_the_command(make_robot, integrator):
    """Model-based law, Fig. 7, wheels limited to 40 rad/s: v_k = −λe_k is commanded; the realised
    world twist G(θ_k)†u_k is s_k·v_k with 0 < s_k ≤ 1, and s_k < 1 exactly when max|G v_k| >
    limit."""
    robot, lam, limit = make_robot(), 0.8, 40.0
    res = _run(
        robot,
        ExponentialController(lam),
        duration=20.0,
        integrator=integrator,
        wheel_speed_limit=limit,
    )
    commanded = -lam * res.error
    realised = robot.world_velocity(res.wheel_speeds, res.pose[:, 2])
    scale = np.linalg.norm(commanded, axis=1)
    cross = np.linalg.norm(np.cross(realised, commanded), axis=1)
    assert np.all(cross <= 1e-12 * scale**2)
    assert np.all(np.einsum("ki,ki->k", realised, commanded) > 0.0)
    np.testing.assert_allclose(
        realised, res.saturation[:, None] * commanded, rtol=0, atol=1e-12 * scale.max()
    )
    assert np.all(np.max(np.abs(res.wheel_speeds), axis=1) <= limit * (1 + 1e-15))
    unlimited = np.max(np.abs(robot.wheel_speeds(commanded, res.pose[:, 2])), axis=1)
    limited = res.saturation < 1.0
    np.testing.assert_array_equal(limited, unlimited > limit)
    assert 0 < limited.sum() < res.t.size
    np.testing.assert_allclose(res.saturation[limited] * unlimited[limited], limit, rtol=1e-14)
    np.testing.assert_array_equal(res.saturation[~limited], 1.0)
    assert np.linalg.norm(res.error[-1]) < 1e-3  # still gets there, later


def test_limited_pure_translation_goes_in_a_straight_line():
    """θ₀ = θ*, wheels limited hard: the robot slows down but keeps to the line x₀ → x*."""
    x0, xs = (0.2, 0.2, 0.0), (-5.0, -8.0, 0.0)
    res = _run(presets.four_mecanum(), x0=x0, target=StaticTarget(xs), wheel_speed_limit=20.0)
    assert np.mean(res.saturation < 1.0) > 0.3
    d = np.subtract(xs, x0)[:2]
    p = res.pose[:, :2] - np.asarray(x0[:2])
    off_line = (p[:, 0] * d[1] - p[:, 1] * d[0]) / np.linalg.norm(d)
    np.testing.assert_allclose(off_line, 0.0, atol=TOL * 10.0)


# ------------------------------------------------------------------ moving target (Sec V.B)


def _floor(res, after):
    return np.max(np.abs(res.error[res.t >= after]), axis=0)


def test_circle_tracking_error_is_the_euler_discretisation_floor():
    """Three-omni circle, model-based law with the exact feedforward ẋ*, Euler: each step misses
    the target's dt²/2·ẍ*, so after the transient ė ≈ −λe − (dt/2)ẍ*, a floor of amplitude
    (dt/2)·Rω²/√(λ² + ω²) (R = 2 m, ω = 2π) per position axis that halves with dt; the heading
    target is linear in t and is tracked exactly."""
    lam, radius, omega = 0.8, 2.0, TWO_PI
    floors = {}
    for dt in (0.01, 0.005):
        res = simulate(
            presets.three_omni(),
            ExponentialController(lam),
            CircleTarget(),
            (0.2, 0.2, -30 * DEG),
            30.0,
            dt,
            integrator="euler",
        )
        floors[dt] = _floor(res, 20.0)
        predicted = 0.5 * dt * radius * omega**2 / math.hypot(lam, omega)
        np.testing.assert_allclose(floors[dt][:2], predicted, rtol=2e-2)
        assert floors[dt][2] < 1e-6  # (1 − λdt)^2000 of the initial 120°
    np.testing.assert_allclose(floors[0.01][:2] / floors[0.005][:2], 2.0, rtol=1e-2)


# (x, y, θ) components with a discretisation error: the circle's θ* = 2πt + π/2 is linear (both
# integrators hit it), the circle is one constant body twist (exact hits it), the six-omni x* = t
# is linear (Euler hits it; exact, turning, does not).
NONZERO_FLOOR = {
    ("three_omni", "euler"): [True, True, False],
    ("three_omni", "exact"): [False, False, False],
    ("four_mecanum", "euler"): [True, True, True],
    ("four_mecanum", "exact"): [True, True, True],
    ("six_omni", "euler"): [False, True, True],
    ("six_omni", "exact"): [True, True, True],
}


@pytest.mark.parametrize("integrator", ["euler", "exact"])
@pytest.mark.parametrize("name", ["three_omni", "four_mecanum", "six_omni"])
def test_starting_on_a_paper_target_leaves_only_the_discretisation_error(name, integrator):
    """Eq.51–52 targets, robot started on x*(0): with the exact feedforward every error is the
    integrator's, O(dt) — halving dt halves it — and zero where the motion is one the integrator
    reproduces (Euler: the six-omni x* = t; exact: the constant-twist three-omni circle)."""
    target = paper_moving_target(name)
    start = target.evaluate([0.0])[0][0]
    peaks = []
    for dt in (0.005, 0.0025):  # the six-omni tangent turns 1.6 rad per step at dt = 0.01
        res = simulate(
            getattr(presets, name)(),
            ExponentialController(0.8),
            target,
            start,
            5.0,
            dt,
            integrator=integrator,
        )
        peaks.append(np.max(np.abs(res.error), axis=0))
    moving = peaks[0] > 1e-9
    np.testing.assert_array_equal(moving, NONZERO_FLOOR[name, integrator])
    assert np.all(peaks[0][~moving] < 1e-9)
    np.testing.assert_allclose(peaks[0][moving] / peaks[1][moving], 2.0, rtol=0.05)


def test_exact_integrator_tracks_the_circle_without_floor():
    """The tangent-heading circle is a constant body twist (4π m/s forward, 2π rad/s), which the
    zero-order hold + SE(2) exponential reproduces exactly: only the decaying transient is left."""
    res = simulate(
        presets.three_omni(),
        ExponentialController(0.8),
        CircleTarget(),
        (0.2, 0.2, -30 * DEG),
        30.0,
        0.01,
        integrator="exact",
    )
    assert np.all(_floor(res, 20.0) < 1e-6)
    assert np.linalg.norm(res.error[-1]) < 1e-7


def test_literal_heading_error_jumps_by_two_pi_and_wrapping_removes_it():
    """Erratum 14: with θ* = atan2(ẏ*, ẋ*) (principal value) and an unwrapped e_θ the error jumps
    by 2π once per revolution (the paper's "big sudden control signals"); a continuous θ* with a
    wrapped e_θ has no jump at all."""

    def run(wrap):
        return simulate(
            presets.three_omni(),
            ExponentialController(0.8, wrap_heading=wrap),
            CircleTarget(),
            (0.2, 0.2, -30 * DEG),
            12.0,
            0.01,
            integrator="euler",
        )

    literal, wrapped = run(False), run(True)
    assert np.all((literal.reference[:, 2] > -math.pi) & (literal.reference[:, 2] <= math.pi))
    jumps = np.abs(np.diff(literal.error[:, 2]))
    assert np.sum(jumps > math.pi) == 12  # one per revolution, 12 s at 1 Hz
    np.testing.assert_allclose(jumps[jumps > math.pi], TWO_PI, atol=0.05)
    assert np.max(np.abs(np.diff(wrapped.error[:, 2]))) < 0.1

    # each jump steps θ̇ by λ·2π, every wheel by λ·2π·l/r ≈ 50 rad/s within one sample
    def spikes(res):
        return np.max(np.abs(np.diff(res.wheel_speeds, axis=0)), axis=1)

    assert np.sum(spikes(literal) > 0.8 * 0.8 * TWO_PI * 0.5 / 0.05) == 12
    assert np.max(spikes(wrapped)) < 5.0


# ------------------------------------------------------------------ motor lag


@pytest.mark.parametrize(
    "tau, dt",
    [(0.05, 0.01), (0.01, 0.01), (0.2, 0.001), (1e-3, 0.01)],
    ids=["tau-5dt", "tau-dt", "tau-200dt", "tau-0.1dt"],
)
def test_motor_lag_step_response_is_one_minus_exp(tau, dt):
    lag = MotorLag(tau, dt)
    u = np.zeros(3)
    command = np.array([1.0, -2.0, 0.5])
    for k in range(1, 400):
        u = lag(u, command)
        np.testing.assert_allclose(u, command * -math.expm1(-k * dt / tau), rtol=0, atol=TOL)


class ConstantCommand:
    """A test controller (the Controller interface) that always commands the world twist ``v``
    (ignores the error)."""

    def __init__(self, v):
        self.v = np.asarray(v, dtype=float)

    def start(self, robot, dt):
        return None

    def step(self, s, state):
        from omnikin.control import ControlOutput

        return ControlOutput(s.robot.wheel_speeds(self.v, s.pose[2]), state)


@pytest.mark.parametrize("integrator", ["euler", "exact"])
def test_motor_lag_in_the_loop_moves_the_robot_with_the_step_response(integrator):
    """A step of the command at t = 0 from rest: over step k the plant gets
    u·(1 − e^{−t_{k+1}/τ}), so the robot advances dt·v·(1 − e^{−t_{k+1}/τ})."""
    tau, dt, v = 0.05, 0.01, np.array([1.0, 0.5, 0.0])
    res = simulate(
        presets.four_mecanum(),
        ConstantCommand(v),
        StaticTarget((0, 0, 0)),
        (0.0, 0.0, 0.0),
        1.0,
        dt,
        integrator=integrator,
        motor_time_constant=tau,
    )
    steps = np.diff(res.pose, axis=0)
    response = -np.expm1(-(np.arange(1, res.t.size) * dt) / tau)
    np.testing.assert_allclose(steps, dt * response[:, None] * v, rtol=0, atol=TOL)


def test_fast_motors_approach_the_ideal_run():
    ideal = _run()
    gaps = [
        float(np.max(np.abs(_run(motor_time_constant=tau).pose - ideal.pose)))
        for tau in (0.1, 0.03, 0.01, 0.003)
    ]
    assert gaps[0] > 0.05
    assert all(a > 2 * b for a, b in zip(gaps, gaps[1:]))
    fastest = _run(motor_time_constant=1e-4)  # e^{−dt/τ} = e^{−100}: one-step response
    np.testing.assert_allclose(fastest.pose, ideal.pose, rtol=0, atol=TOL * 10.0)


# ------------------------------------------------------------------ refusals before any step

BAD_SETTINGS = {
    "euler-lambda-dt-2": (
        dict(controller=ExponentialController(200.0), integrator="euler"),
        r"ExponentialController with dt = 0\.01 s diverges .*"
        r"lambda\*dt must be < 2",
    ),
    "exact-lambda-dt-2": (
        dict(controller=ExponentialController(200.0), integrator="exact"),
        r"diverges \(spectral radius 1 >= 1",
    ),
    "euler-lambda-dt-3": (
        dict(controller=ExponentialController(300.0), integrator="euler"),
        r"diverges \(spectral radius 2 >= 1",
    ),
    "pi-diverges": (
        dict(controller=PIController(0.8, 1000.0)),
        r"PIController with dt = 0\.01 s diverges",
    ),
    "dt-zero": (dict(dt=0.0), r"dt = 0\.0: must be > 0"),
    "dt-negative": (dict(dt=-0.01), r"dt = -0\.01: must be > 0"),
    "dt-nan": (dict(dt=math.nan), r"dt = nan: must be a finite number"),
    "dt-inf": (dict(dt=math.inf), r"dt = inf: must be a finite number"),
    "dt-string": (dict(dt="0.01"), r"dt = '0\.01': must be a number"),
    "dt-longer-than-duration": (
        dict(dt=2.0, duration=1.0),
        r"dt = 2\.0 s is longer than duration = 1\.0 s",
    ),
    "duration-nan": (dict(duration=math.nan), r"duration = nan: must be a finite number"),
    "duration-inf": (dict(duration=math.inf), r"duration = inf: must be a finite number"),
    "duration-zero": (dict(duration=0.0), r"duration = 0\.0: must be > 0"),
    "too-many-steps": (
        dict(duration=1e5, dt=1e-3),
        rf"duration/dt = 1e\+08 steps; at most {MAX_STEPS} are allowed",
    ),
    "unknown-integrator": (
        dict(integrator="rk4"),
        r"integrator = 'rk4': must be one of exact, euler",
    ),
    "limit-zero": (dict(wheel_speed_limit=0.0), r"wheel_speed_limit = 0\.0: must be > 0"),
    "limit-negative": (dict(wheel_speed_limit=-40.0), r"wheel_speed_limit = -40\.0: must be > 0"),
    "limit-nan": (dict(wheel_speed_limit=math.nan), r"wheel_speed_limit = nan: must be a finite"),
    "tau-zero": (dict(motor_time_constant=0.0), r"motor_time_constant = 0\.0: must be > 0"),
    "tau-inf": (dict(motor_time_constant=math.inf), r"motor_time_constant = inf: must be a finite"),
    "pose-nan": (dict(x0=(0.0, math.nan, 0.0)), r"initial_pose = .*: must be 3 finite numbers"),
    "pose-inf": (dict(x0=(math.inf, 0.0, 0.0)), r"initial_pose = .*: must be 3 finite numbers"),
    "pose-two-numbers": (dict(x0=(0.0, 0.0)), r"initial_pose = \(0\.0, 0\.0\): must be 3 finite"),
    "not-a-robot": (
        dict(robot="three_omni"),
        r"robot = a string of 10 characters: must be an omnikin\.Robot",
    ),
}


@pytest.mark.parametrize("overrides, match", list(BAD_SETTINGS.values()), ids=list(BAD_SETTINGS))
def test_bad_settings_are_refused_before_any_step(overrides, match):
    target = CountingTarget(XS_FIG7)
    calls = []
    with pytest.raises(SimulationError, match=match):
        _run(target=target, progress=lambda k, n: calls.append(k), **overrides)
    assert target.calls == 0 and calls == []


class BrokenTarget:
    """A target that is not finite at t = 0.5 s (a singular expression, a bad data file)."""

    def __init__(self, what, shape=None):
        self.what, self.shape = what, shape

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        pose, vel = np.tile([1.0, 2.0, 0.5], (t.size, 1)), np.zeros((t.size, 3))
        at = np.isclose(t, 0.5)
        if self.what == "pose":
            pose[at, 1] = math.nan
        elif self.what == "velocity":
            vel[at, 0] = math.inf
        else:
            return pose[:, :2], vel
        return pose, vel


@pytest.mark.parametrize(
    "target, match",
    [
        (BrokenTarget("pose"), r"the target is not finite at t = 0\.5 s"),
        (BrokenTarget("velocity"), r"the target is not finite at t = 0\.5 s"),
        (
            BrokenTarget("shape"),
            r"target\.evaluate returned shapes \(100, 2\), \(100, 3\); "
            r"expected \(100, 3\) each",
        ),
        (
            TrajectoryTarget.from_expressions("1/(t - 0.5)", "0", theta="0"),
            r"x\* = inf at t = 0\.5 s: must be finite",
        ),
        (
            TrajectoryTarget.from_expressions("sqrt(t - 0.5)", "0", theta="0"),
            r"x\* = nan at t = 0 s: must be finite",
        ),
    ],
    ids=["nan-pose", "inf-velocity", "wrong-shape", "expression-pole", "expression-undefined"],
)
def test_a_broken_target_is_refused_before_any_step(target, match):
    calls = []
    with pytest.raises(SimulationError, match=match):
        _run(target=target, duration=1.0, progress=lambda k, n: calls.append(k))
    assert calls == []


@settings(max_examples=20)
@given(
    robot=robots(),
    lam_dt=reals(0.01, 1.99),
    x0=st.tuples(reals(-10, 10), reals(-10, 10), reals(-20, 20)),
    xs=st.tuples(reals(-10, 10), reals(-10, 10), reals(-20, 20)),
    integrator=st.sampled_from(["euler", "exact"]),
)
def test_any_accepted_run_is_finite_and_converges(robot, lam_dt, x0, xs, integrator):
    """Whatever robot, gain (λ·dt < 2) and poses are accepted: no NaN, and the heading error —
    which both integrators advance by the same dt·θ̇ — is exactly geometric, |1 − λdt| < 1.
    The position error shrinks every step under Euler; under the exact step only while
    λ·dt < φ·cot(φ/2), φ = θ̇·dt the turn per step (see the closed form below), so there λ·dt is
    kept ≤ 0.5 (then |φ| ≤ π/2 and φ·cot(φ/2) ≥ π/2)."""
    if integrator == "exact":
        lam_dt = 0.5 * lam_dt / 1.99
    dt = 0.01
    res = simulate(
        robot,
        ExponentialController(lam_dt / dt),
        StaticTarget(xs),
        x0,
        0.5,
        dt,
        integrator=integrator,
    )
    for name in ("pose", "reference", "error", "wheel_speeds", "saturation"):
        assert np.all(np.isfinite(getattr(res, name))), name
    k = np.arange(res.t.size)
    e0 = res.error[0, 2]
    # G_b†G_b = I to cond(G)·eps: each step's θ̇ carries that relative error of λ|e|
    atol = 1e-15 * robot.condition_number * (lam_dt / dt) * res.t.size + 1e-13
    np.testing.assert_allclose(res.error[:, 2], e0 * (1.0 - lam_dt) ** k, rtol=0, atol=atol)
    dist = np.linalg.norm(res.error[:, :2], axis=1)
    assert np.all(dist[1:] <= dist[:-1] * (1 + 1e-12) + 1e-12)


@pytest.mark.parametrize(
    "lam_dt, heading_error",
    [(0.008, 100 * DEG), (0.5, 3.0), (1.5, 3.0)],
    ids=["paper", "half-step", "expanding-large-turn-per-step"],
)
def test_exact_step_position_error_closed_form(lam_dt, heading_error):
    """Static target, exact step: the body twist held over the step moves the robot along an arc,
    x_{k+1} − x_k = −λdt·M(φ_k)·e_k with M(φ) = [[a, −b], [b, a]], a = sin φ/φ,
    b = (1 − cos φ)/φ and φ_k = −λdt·e_θ,k.  So |e_{k+1}| = |e_k|·√((1 − λdt·a)² + (λdt·b)²):
    a contraction iff λdt < φ·cot(φ/2) (→ 2 as φ → 0, the Euler bound).  With λdt = 1.5 and
    e_θ = 3 rad the robot turns 4.5 rad in one step and the distance grows at first."""
    dt = 0.01
    res = simulate(
        presets.three_omni(),
        ExponentialController(lam_dt / dt),
        StaticTarget((7.5, 8.0, heading_error)),
        (0.2, 0.2, 0.0),
        0.3,
        dt,
    )
    phi = -lam_dt * res.error[:-1, 2]
    a = np.sin(phi) / phi
    b = (1.0 - np.cos(phi)) / phi
    ratio = np.hypot(1.0 - lam_dt * a, lam_dt * b)
    dist = np.linalg.norm(res.error[:, :2], axis=1)
    np.testing.assert_allclose(dist[1:], dist[:-1] * ratio, rtol=1e-10, atol=1e-13)
    grows = lam_dt >= np.abs(phi[0]) / np.tan(np.abs(phi[0]) / 2) or np.abs(phi[0]) >= math.pi
    assert (dist[1] > dist[0]) == grows


def test_unknown_keyword_arguments_are_rejected():
    with pytest.raises(TypeError, match="wheel_limit"):
        _run(wheel_limit=40.0)


# ------------------------------------------------------------------ CSV export


def test_csv_header_is_exact():
    res = _run(presets.six_omni(), duration=1.0)
    header = res.to_csv_text().splitlines()[0]
    assert header == "t,x,y,theta,x_ref,y_ref,theta_ref,e_x,e_y,e_theta,u_1,u_2,u_3,u_4,u_5,u_6"
    assert csv_header(3) == [
        "t",
        "x",
        "y",
        "theta",
        "x_ref",
        "y_ref",
        "theta_ref",
        "e_x",
        "e_y",
        "e_theta",
        "u_1",
        "u_2",
        "u_3",
    ]


@pytest.mark.parametrize("wrap", [True, False], ids=["wrapped", "literal"])
def test_csv_round_trips_at_full_precision(tmp_path, wrap):
    res = _run(
        presets.four_mecanum(),
        ExponentialController(0.8, wrap_heading=wrap),
        duration=2.0,
        wheel_speed_limit=40.0,
    )
    path = tmp_path / "run.csv"
    res.to_csv(path)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert data.shape == (200, 14)
    np.testing.assert_array_equal(data, res.table())
    cols = dict(zip(csv_header(4), data.T))
    np.testing.assert_array_equal(cols["e_x"], cols["x"] - cols["x_ref"])
    assert cols["e_theta"][0] == pytest.approx((100 if wrap else -260) * DEG, abs=TOL)


def test_csv_is_written_atomically(tmp_path, monkeypatch):
    res = _run(duration=1.0)
    path = tmp_path / "run.csv"
    path.write_text("old contents\n")
    res.to_csv(path)
    assert sorted(os.listdir(tmp_path)) == ["run.csv"]  # no temporary file left
    assert path.read_text() == res.to_csv_text()

    import omnikin.files

    def fail(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(omnikin.files.os, "replace", fail)
    before = path.read_text()
    with pytest.raises(OSError, match="disk full"):
        _run(duration=2.0).to_csv(path)
    assert path.read_text() == before  # untouched
    assert sorted(os.listdir(tmp_path)) == ["run.csv"]


def test_exact_integrator_divergence_is_refused_not_returned():
    """λ·dt = 1.99 passes the per-axis check but, with a 3 rad heading error, the exact
    integrator's position loop does not contract (λ·dt > φ·cot(φ/2)): simulate must raise, not
    return a finite but absurd run."""
    from omnikin.errors import SimulationError
    from omnikin.targets import StaticTarget

    with pytest.raises(SimulationError, match=r"closed loop diverged at t = .* s: position error"):
        simulate(
            presets.three_omni(),
            ExponentialController(199.0),
            StaticTarget((1.0, 1.0, 3.0)),
            (0.0, 0.0, 0.0),
            20.0,
            0.01,
            integrator="exact",
        )


def test_unstable_pi_message_names_the_pi_rule():
    from omnikin.errors import SimulationError
    from omnikin.targets import StaticTarget

    with pytest.raises(
        SimulationError, match=r"eigenvalues of \[\[1 - kp\*dt, -ki\*dt\], \[dt, 1\]\]"
    ):
        simulate(
            presets.three_omni(),
            PIController(250.0, 0.4),
            StaticTarget((1.0, 1.0, 0.0)),
            (0.0, 0.0, 0.0),
            1.0,
            0.01,
        )


def test_negligible_gain_is_refused_as_not_contracting_not_as_diverging():
    from omnikin.errors import SimulationError
    from omnikin.targets import StaticTarget

    with pytest.raises(SimulationError, match=r"does not contract .*the gains are negligible"):
        simulate(
            presets.three_omni(),
            ExponentialController(1e-320),
            StaticTarget((1.0, 0.0, 0.0)),
            (0.0, 0.0, 0.0),
            1.0,
            0.01,
        )


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (
            dict(controller="pi"),
            r"controller = str object: must implement the omnikin\.control\.Controller interface",
        ),
        (dict(target="home"), r"target = str object: must be a target with evaluate"),
        (dict(initial_pose="abc"), r"initial_pose = 'abc': must be 3 finite numbers"),
        (
            dict(initial_pose={"x": 1}),
            r"initial_pose = a mapping of 1 key: must be 3 finite numbers",
        ),
        (dict(initial_pose=(1e300, 0.0, 0.0)), r"initial_pose = .*: must lie within 1e\+09"),
        (dict(progress=5), r"progress = 5: must be a callable"),
    ],
    ids=["controller-string", "target-string", "pose-string", "pose-dict", "pose-huge", "progress"],
)
def test_wrong_kinds_of_argument_are_refused_with_omnikin_errors(kwargs, match):
    from omnikin.errors import SimulationError
    from omnikin.targets import StaticTarget

    args = dict(
        controller=ExponentialController(0.8),
        target=StaticTarget((1.0, 0.0, 0.0)),
        initial_pose=(0.0, 0.0, 0.0),
        progress=None,
    )
    args.update(kwargs)
    with pytest.raises(SimulationError, match=match):
        simulate(
            presets.three_omni(),
            args["controller"],
            args["target"],
            args["initial_pose"],
            1.0,
            0.01,
            progress=args["progress"],
        )


def test_huge_static_target_is_refused_before_the_run():
    from omnikin.errors import SimulationError
    from omnikin.targets import StaticTarget

    with pytest.raises(SimulationError, match=r"target is farther than 1e\+09 from the origin"):
        simulate(
            presets.three_omni(),
            ExponentialController(0.8),
            StaticTarget((1e300, 0.0, 0.0)),
            (0.0, 0.0, 0.0),
            1.0,
            0.01,
        )


def test_a_pose_is_a_static_target_as_in_simulate_batch():
    robot = presets.four_mecanum()
    c = ExponentialController(0.8)
    a = simulate(robot, c, (1.0, 2.0, 0.5), (0.0, 0.0, 0.0), 3.0, 0.01)
    b = simulate(robot, c, StaticTarget((1.0, 2.0, 0.5)), (0.0, 0.0, 0.0), 3.0, 0.01)
    np.testing.assert_array_equal(a.pose, b.pose)
    assert isinstance(a.target, StaticTarget)
