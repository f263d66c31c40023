"""The decoupled law and MPC on swerve robots (issue 22, item 5): module speed and acceleration
limits as discs (inscribed 16-gons for the QP; the decoupled law's allocation exact on the discs),
steering at the plant's rate."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import omnikin
from omnikin.control.decoupled import DecoupledController, swerve_allocate
from omnikin.control.swerve_capacity import SIDES, from_rows, guard, polygon_rows, shrink
from omnikin.formats.robot_file import load_robot
from omnikin.kinematics.swerve_command import SwerveCommandModel
from omnikin.simulation.swerve_plant import SwerveSimulationResult, simulate_swerve
from omnikin.targets import StaticTarget, TrajectoryTarget

ROBOTS = Path(omnikin.__file__).parent / "data" / "examples" / "robots"
NAMES = ["swerve_square", "swerve_three", "swerve_six_long"]
EXAMPLES = {n: load_robot(ROBOTS / f"{n}.yaml", swerve=True) for n in NAMES}
FIGURE_8 = TrajectoryTarget.from_expressions("sin(0.8*t)", "0.5*sin(1.6*t)", theta="0.8*t")
CIRCLE = TrajectoryTarget.from_expressions("cos(0.6*t)", "sin(0.6*t)", theta="0.6*t + 1.5708")
DT = 0.01


def _needed(robot, target, duration=10.0):
    """The largest module spin the target asks for [rad/s]."""
    model = SwerveCommandModel(robot)
    pose, vel = target.evaluate(np.arange(0.0, duration, DT))
    return max(model.command_peak(model.wheel_speeds(v, p[2])) for p, v in zip(pose, vel))


def _module_steps(res):
    """|u_i(k) − u_i(k−1)| per module and step (from rest)."""
    u = res.command.reshape(res.t.size, -1, 2)
    d = np.diff(np.concatenate([np.zeros((1,) + u.shape[1:]), u]), axis=0)
    return np.hypot(d[..., 0], d[..., 1])


def _rms_position(res) -> float:
    return float(np.sqrt(np.mean(res.error[:, 0] ** 2 + res.error[:, 1] ** 2)))


def _mpc(**kw):
    pytest.importorskip("osqp")
    from omnikin.control.mpc import MPCController

    return MPCController(**kw)


# ------------------------------------------------------------------ the polygon
def test_the_polygon_is_inside_the_disc_and_touches_it():
    rows = polygon_rows(1, SIDES)
    c = shrink(SIDES)
    ang = np.linspace(0.0, 2.0 * np.pi, 20001)
    # the polygon's boundary along each direction: the largest s with |N·s·e| ≤ cos(π/m)
    e = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    s = c / np.max(np.abs(e @ rows.T), axis=1)
    assert s.max() <= 1.0 + 1e-12 and s.max() >= 1.0 - 1e-12  # vertices on the circle
    assert s.min() >= c - 1e-12  # at most 1 − cos(π/16) = 1.9 % lost
    assert 1.0 - c == pytest.approx(0.019215, abs=1e-6)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-50, 50), min_size=8, max_size=8))
def test_rows_round_trip_exactly(u):
    u = np.array(u)
    assert np.allclose(from_rows(polygon_rows(4, SIDES) @ u, SIDES), u, atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.floats(-30, 30), min_size=6, max_size=6),
    st.lists(st.floats(-7, 7), min_size=6, max_size=6),  # |p_i| < 10: inside the disc
    st.floats(0.1, 20.0),
)
def test_guard_keeps_both_discs(u, p, step):
    p = np.array(p)
    out = guard(np.array(u), p, 10.0, step / 0.01, 0.01).reshape(-1, 2)
    assert np.hypot(out[:, 0], out[:, 1]).max() <= 10.0 * (1 + 1e-12)
    d = out - p.reshape(-1, 2)
    assert np.hypot(d[:, 0], d[:, 1]).max() <= step * (1 + 1e-12)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.floats(-30, 30), min_size=8, max_size=8),
    st.lists(st.floats(-30, 30), min_size=8, max_size=8),
    st.floats(-5, 5),
    st.lists(st.floats(-7, 7), min_size=8, max_size=8),
)
def test_swerve_allocation_never_leaves_the_discs(a, b, omega, p):
    a, b, p = np.array(a), np.array(b), np.array(p)
    u, s = swerve_allocate(a, b, omega, p, 10.0, 200.0, 0.01)
    pairs = u.reshape(-1, 2)
    assert np.hypot(pairs[:, 0], pairs[:, 1]).max() <= 10.0 * (1 + 1e-12)
    d = pairs - p.reshape(-1, 2)
    assert np.hypot(d[:, 0], d[:, 1]).max() <= 2.0 * (1 + 1e-12)
    assert 0.0 <= s <= 1.0


def test_an_unlimited_swerve_allocation_is_the_command():
    a, b = np.arange(8.0), np.ones(8)
    u, s = swerve_allocate(a, b, 0.5, np.zeros(8), None, None, 0.01)
    assert s == 1.0 and np.array_equal(u, a + 0.5 * b)
    u, s = swerve_allocate(a, b, 0.5, np.zeros(8), 1e6, None, 0.01)  # loose: unchanged
    assert s == 1.0 and np.allclose(u, a + 0.5 * b, atol=1e-12)


def test_the_module_acceleration_limit_is_a_disc():
    model = SwerveCommandModel(EXAMPLES["swerve_square"])
    u, s = model.rate_limited(np.array([3.0, 4.0, 0.0, 1.0] * 2), np.zeros(8), 1.0)
    assert s == pytest.approx(0.2, abs=1e-15)
    # already moving faster than one step can stop: approached as fast as allowed
    p = np.array([10.0, 0.0] * 4)
    u, r = model.rate_limited(-p, p, 1.0)
    assert np.allclose(u, p * (1 - 0.1)) and r == pytest.approx(0.05)


# ------------------------------------------------------------------ the laws under limits
def _laws():
    return {
        "exponential": omnikin.ExponentialController(1.5),
        "decoupled": DecoupledController(),
        "mpc": _mpc(horizon=20),
    }


@pytest.fixture(scope="module")
def figure_8_runs():
    """Every law on every robot, the figure-8 with the module limit at 80 % of what it needs
    and a module acceleration limit of 10·L per second."""
    runs = {}
    for name in NAMES:
        robot = EXAMPLES[name]
        lim = 0.8 * _needed(robot, FIGURE_8)
        for law, ctrl in _laws().items():
            runs[name, law] = (
                lim,
                simulate_swerve(
                    robot,
                    ctrl,
                    FIGURE_8,
                    (0.0, 0.0, 0.0),
                    10.0,
                    DT,
                    wheel_speed_limit=lim,
                    wheel_acceleration_limit=10.0 * lim,
                ),
            )
    return runs


@pytest.mark.slow  # closed-loop runs of MPC: about a minute on a loaded machine
@pytest.mark.parametrize("law", ["exponential", "decoupled", "mpc"])
@pytest.mark.parametrize("name", NAMES)
def test_no_module_above_its_limits(figure_8_runs, name, law):
    lim, res = figure_8_runs[name, law]
    assert isinstance(res, SwerveSimulationResult)
    assert res.module_speeds.max() <= lim * (1 + 1e-9)
    assert _module_steps(res).max() <= 10.0 * lim * DT * (1 + 1e-9)


@pytest.mark.slow  # closed-loop runs of MPC: about a minute on a loaded machine
@pytest.mark.parametrize("law", ["decoupled", "mpc"])
@pytest.mark.parametrize("name", NAMES)
def test_tracks_the_figure_8_better_than_the_exponential_law(figure_8_runs, name, law):
    """Position RMS error (measured, docs/swerve.md): exponential 7.1–8.4 cm, decoupled
    1.1–1.5 cm, MPC 0.9–2.0 cm."""
    _, exp = figure_8_runs[name, "exponential"]
    _, res = figure_8_runs[name, law]
    assert _rms_position(res) <= 0.5 * _rms_position(exp)
    if law == "mpc":  # the MPC also keeps the heading better
        assert np.sqrt(np.mean(res.error[:, 2] ** 2)) <= np.sqrt(np.mean(exp.error[:, 2] ** 2))


@pytest.mark.slow  # closed-loop runs of MPC: about a minute on a loaded machine
@pytest.mark.parametrize("name", NAMES)
def test_tracks_a_circle_at_least_as_well(name):
    robot = EXAMPLES[name]
    lim = 0.8 * _needed(robot, CIRCLE)
    pose0 = tuple(CIRCLE.evaluate(np.array([0.0]))[0][0])
    rms = {}
    for law in ("exponential", "decoupled"):
        res = simulate_swerve(robot, _laws()[law], CIRCLE, pose0, 10.0, DT, wheel_speed_limit=lim)
        assert res.module_speeds.max() <= lim * (1 + 1e-9)
        rms[law] = _rms_position(res)
    assert rms["decoupled"] <= rms["exponential"]


@pytest.mark.slow  # closed-loop runs of MPC: about a minute on a loaded machine
@pytest.mark.parametrize("law", ["decoupled", "mpc"])
@pytest.mark.parametrize("name", NAMES)
def test_from_a_misaligned_start_steering_stays_within_its_rate(name, law):
    """Every module starts 90° off the first command: the plant turns it at its rate limit
    (never faster), the limits hold and the law still reaches the target."""
    robot = EXAMPLES[name]
    lim = 25.0
    ctrl = _laws()[law]
    res = simulate_swerve(
        robot,
        ctrl,
        StaticTarget((1.0, 0.0, 0.3)),
        (0.0, 0.0, 0.0),
        6.0,
        0.02,
        wheel_speed_limit=lim,
        wheel_acceleration_limit=200.0,
        module_angles=[math.pi / 2] * robot.n_modules,
    )
    turn = np.abs(np.angle(np.exp(1j * np.diff(res.module_angles, axis=0))))
    assert np.all(turn <= robot.steering_rate_limits * 0.02 + 1e-12)
    assert turn.max() >= robot.steering_rate_limits.min() * 0.02 * (1 - 1e-9)  # it did steer
    assert res.module_speeds.max() <= lim * (1 + 1e-9)
    assert np.hypot(*res.error[-1, :2]) < 1e-2 and abs(res.error[-1, 2]) < 1e-2


def test_results_have_the_simulation_result_fields():
    res = simulate_swerve(
        EXAMPLES["swerve_three"], DecoupledController(), (0.5, 0.0, 0.0), (0, 0, 0), 5.0, DT
    )
    assert res.wheel_speeds.shape == (res.t.size, 3) and res.command.shape == (res.t.size, 6)
    assert res.module_speeds is res.wheel_speeds
    assert res.module_angles.shape == (res.t.size, 3)
    assert res.controller_flags.shape == res.t.shape and res.saturation.shape == res.t.shape
    assert res.metrics().settling_time < 5.0


def test_pi_anti_windup_holds_on_the_module_spin():
    """A diagonal command whose components fit the limit but whose module spin does not: the
    P-I law's integral is held (anti-windup on |u_i| per module, as the loop limits it)."""
    from omnikin.control.controller import ControlStep

    robot = EXAMPLES["swerve_square"]
    model = SwerveCommandModel(robot)
    law = omnikin.PIController(kp=1.0, ki=0.5)
    err = np.array([-1.0, -1.0, 0.0])  # v = (1, 1, 0) m/s: every module at 45°
    u = model.wheel_speeds(-law.kp * err, 0.0)
    comp, spin = float(np.abs(u).max()), model.command_peak(u)
    lim = 0.5 * (comp + spin)  # between the largest component and the module spin
    assert comp < lim < spin

    def step(limit):
        s = ControlStep(
            0, 0.0, DT, np.zeros(3), -err, np.zeros(3), err, None, model, np.zeros(8), limit
        )
        return law.step(s, law.start(model, DT)).state

    assert np.array_equal(step(lim), np.zeros(3))  # held
    assert np.allclose(step(2 * spin), -DT * err)  # not saturated: integrates


def test_the_decoupled_allocation_is_exact_on_the_discs():
    """A translation along a polygon facet's normal (between two vertices), twice what the
    modules can take, with no heading command: the 16-gon alone would give cos(π/16) of the
    limit; the exact allocation (bisection on the discs from the polygon's answer) gives it
    all, to 1e-9."""
    model = SwerveCommandModel(EXAMPLES["swerve_square"])
    gb = model.body_jacobian
    phi = math.pi / SIDES
    lim = 20.0
    a = gb[:, 0] * math.cos(phi) + gb[:, 1] * math.sin(phi)
    a = a * (2.0 * lim / model.command_peak(a))
    u, s = swerve_allocate(a, gb[:, 2], 0.0, np.zeros(8), lim, None, DT)
    assert model.command_peak(u) == pytest.approx(lim, rel=1e-9)
    assert s == pytest.approx(0.5, rel=1e-9)
    y, s_poly = DecoupledController.allocate(
        polygon_rows(4) @ a, polygon_rows(4) @ gb[:, 2], 0.0, np.zeros(32), lim * shrink(), None, DT
    )
    assert s_poly == pytest.approx(0.5 * shrink(), rel=1e-9)
