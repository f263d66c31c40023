"""MPC on OSQP: hard wheel limits (never exceeded, including from the previous command), one QP
set up per run and warm-started, flags and the safe fallback, infeasible targets, refusals."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import omnikin
from omnikin import ConfigError, SimulationError
from omnikin.control.controller import ControlStep
from omnikin.control.mpc import MAX_HORIZON, MPCController
from omnikin.control.read_ahead import BLOCK
from omnikin.formats.scenario import controller_from_mapping
from omnikin.formats.schema import Field

ROBOT = omnikin.presets.four_mecanum()


def _step(c, state, pose, target, previous, limit=200.0, accel=3000.0, k=0, dt=0.01):
    ref, vel = target.evaluate(np.array([k * dt]))
    pose = np.asarray(pose, dtype=float)
    return c.step(
        ControlStep(
            k,
            k * dt,
            dt,
            pose,
            ref[0],
            vel[0],
            pose - ref[0],
            target,
            ROBOT,
            np.asarray(previous, dtype=float),
            limit,
            accel,
        ),
        state,
    )


def test_defaults_from_a_scenario_mapping():
    c = controller_from_mapping({"type": "mpc", "horizon": 20}, Field("s.yaml", "controller"))
    assert c == MPCController()
    assert controller_from_mapping({"type": "mpc"}, Field("s.yaml", "controller")).horizon == 20


@pytest.mark.parametrize(
    "mapping, match",
    [
        ({"type": "mpc", "horizon": 0}, r"controller\.horizon = 0: must be >= 1 and <= 500"),
        ({"type": "mpc", "horizon": 10**6}, r"horizon = 1000000: must be >= 1 and <= 500"),
        ({"type": "mpc", "horizon": 2.5}, r"controller\.horizon = 2\.5: must be a whole number"),
        ({"type": "mpc", "position_weight": 0}, r"position_weight = 0: must be > 0"),
        ({"type": "mpc", "rate_weight": -1.0}, r"rate_weight = -1\.0: must be > 0"),
        ({"type": "mpc", "max_iter": 0}, r"max_iter = 0: must be a whole number >= 1"),
    ],
    ids=["horizon-0", "horizon-huge", "horizon-float", "weight-0", "weight-neg", "iter"],
)
def test_bad_fields_are_refused(mapping, match):
    with pytest.raises(ConfigError, match=match):
        controller_from_mapping(mapping, Field("s.yaml", "controller"))


def test_horizon_bound_in_python():
    with pytest.raises(SimulationError, match=f"horizon = {MAX_HORIZON + 1}: must be"):
        MPCController(horizon=MAX_HORIZON + 1)
    with pytest.raises(SimulationError, match="horizon = True: must be a whole number"):
        MPCController(horizon=True)


def test_one_qp_per_run_warm_started_and_solved():
    c = MPCController(horizon=10)
    state = c.start(ROBOT, 0.01)
    solver = state.solver
    target = omnikin.StaticTarget((0.5, 0.2, 0.3))
    u, pose = np.zeros(4), np.zeros(3)
    for k in range(30):
        out = _step(c, state, pose, target, u, k=k)
        assert out.state is state and state.solver is solver
        u = np.asarray(out.wheel_speeds)
        pose = pose + 0.01 * ROBOT.world_velocity(u, pose[2])
    assert state.setups == 1 and state.solves == 30 and state.z is not None
    assert state.iterations / state.solves < c.max_iter


def test_limits_are_hard_from_the_previous_command():
    c = MPCController(horizon=8)
    state = c.start(ROBOT, 0.01)
    target = omnikin.StaticTarget((-5.0, 3.0, 2.0))  # far: every wheel wants to saturate
    prev = np.array([100.0, -100.0, 50.0, 0.0])
    out = _step(c, state, np.zeros(3), target, prev, limit=100.0, accel=1000.0)
    u = np.asarray(out.wheel_speeds)
    assert np.max(np.abs(u)) <= 100.0 and np.max(np.abs(u - prev)) <= 10.0 * (1 + 1e-12)


@settings(max_examples=8, deadline=None)
@given(
    limit=st.floats(10.0, 300.0),
    accel=st.floats(100.0, 5000.0),
    x=st.floats(-2, 2),
    y=st.floats(-2, 2),
    speed=st.floats(0.5, 12.0),
)
def test_never_beyond_the_limits_even_for_an_unreachable_target(limit, accel, x, y, speed):
    target = omnikin.TrajectoryTarget.from_expressions(
        f"{x} + {speed}*cos(4*t)", f"{y} + {speed}*sin(8*t)"
    )
    res = omnikin.simulate(
        ROBOT,
        MPCController(horizon=10),
        target,
        (0.0, 0.0, 0.0),
        duration=0.25,
        dt=0.01,
        wheel_speed_limit=limit,
        wheel_acceleration_limit=accel,
    )
    u = res.wheel_speeds
    assert np.all(np.isfinite(u))
    assert np.max(np.abs(u)) <= limit * (1 + 1e-9)
    du = np.abs(np.diff(np.vstack([np.zeros(4), u]), axis=0))
    assert np.max(du) <= accel * 0.01 * (1 + 1e-6)
    assert np.all(res.saturation == 1.0)
    assert set(res.controller_flags.tolist()) <= {0, 1, 3}


def test_a_step_not_solved_to_tolerance_is_flagged_1():
    res = omnikin.simulate(
        ROBOT,
        MPCController(horizon=20, max_iter=1, tolerance=1e-9),
        omnikin.StaticTarget((1.0, 1.0, 1.0)),
        (0.0, 0.0, 0.0),
        duration=0.1,
        dt=0.01,
        wheel_speed_limit=100.0,
        wheel_acceleration_limit=1000.0,
    )
    assert np.all(res.controller_flags == 1)
    assert np.max(np.abs(res.wheel_speeds)) <= 100.0


def test_solver_failure_is_flagged_2_and_brakes_within_the_acceleration_limit():
    c = MPCController(horizon=5)
    state = c.start(ROBOT, 0.01)

    class Broken:
        def __getattr__(self, name):
            return getattr(solver, name)

        def solve(self, **kw):
            raise RuntimeError("numerical trouble")

    solver = state.solver
    state.solver = Broken()
    prev = np.array([80.0, -40.0, 20.0, 0.0])
    out = _step(
        c,
        state,
        np.zeros(3),
        omnikin.StaticTarget((1.0, 0.0, 0.0)),
        prev,
        limit=100.0,
        accel=1000.0,
    )
    u = np.asarray(out.wheel_speeds)
    assert out.flag == 2 and np.all(np.isfinite(u))
    np.testing.assert_allclose(u, prev * (1 - 10.0 / 80.0), rtol=1e-12)  # slowed, direction kept
    assert np.max(np.abs(u - prev)) <= 10.0 * (1 + 1e-12)
    assert MPCController.fallback(prev, None, 0.01).tolist() == [0.0, 0.0, 0.0, 0.0]


def test_missing_solver_gives_the_install_hint(monkeypatch):
    monkeypatch.setitem(sys.modules, "osqp", None)
    with pytest.raises(SimulationError, match=r'pip install "omnikin\[mpc\]"'):
        MPCController().start(ROBOT, 0.01)


def test_import_omnikin_does_not_import_the_solver():
    code = "import sys, omnikin; print('osqp' in sys.modules, 'scipy' in sys.modules)"
    src = str(Path(__file__).resolve().parents[1] / "src")
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={"PYTHONPATH": src, "PATH": ""},
        check=True,
    )
    assert out.stdout.split() == ["False", "False"]


def test_tracks_a_reachable_figure8_closely():
    target = omnikin.paper_moving_target("four_mecanum")
    res = omnikin.simulate(
        ROBOT,
        MPCController(),
        target,
        (1.2, 0.9, 1.107),
        duration=1.5,
        dt=0.01,
        wheel_speed_limit=350.0,
        wheel_acceleration_limit=5000.0,
    )
    m = res.t >= 0.5
    assert np.sqrt(np.mean(res.error[m, 0] ** 2 + res.error[m, 1] ** 2)) < 0.02


def test_an_unreachable_target_is_reported_per_step():
    fast = omnikin.TrajectoryTarget.from_expressions("20*t", "0")  # 20 m/s: beyond 100 rad/s
    res = omnikin.simulate(
        ROBOT,
        MPCController(horizon=10),
        fast,
        (0.0, 0.0, 0.0),
        duration=0.3,
        dt=0.01,
        wheel_speed_limit=100.0,
        wheel_acceleration_limit=3000.0,
    )
    assert np.count_nonzero(res.controller_flags == 3) > 20
    slow = omnikin.TrajectoryTarget.from_expressions("0.2*t", "0")
    res = omnikin.simulate(
        ROBOT,
        MPCController(horizon=10),
        slow,
        (0.0, 0.0, 0.0),
        duration=0.3,
        dt=0.01,
        wheel_speed_limit=100.0,
        wheel_acceleration_limit=3000.0,
    )
    assert not np.any(res.controller_flags == 3)


# ------------------------------------------------------------ the scaled QP and the tail (issue 12)
def _lockstep(controllers, target, pose, steps, limit=200.0, accel=3000.0, dt=0.01):
    """Feed the same steps to each controller (the first one's commands drive the robot)."""
    states = [c.start(ROBOT, dt) for c in controllers]
    pose, u, outs = np.asarray(pose, dtype=float), np.zeros(4), []
    for k in range(steps):
        ref, vel = target.evaluate(np.array([k * dt]))
        s = ControlStep(
            k, k * dt, dt, pose, ref[0], vel[0], pose - ref[0], target, ROBOT, u, limit, accel
        )
        step = [c.step(s, st) for c, st in zip(controllers, states)]
        outs.append(step)
        u = np.asarray(step[0].wheel_speeds)
        pose = pose + dt * ROBOT.world_velocity(u, pose[2])
    return outs, states


def test_the_dual_warm_start_gives_the_cold_start_solution():
    # tolerance 1e-6 on the scaled QP (v in m/s): the body twist to ~1e-3 m/s, the wheel speeds
    # (whose internal mode costs only the tiny wheel weight) to a few hundredths of a rad/s
    kw = {"tolerance": 1e-6, "max_iter": 20000}
    outs, states = _lockstep(
        [MPCController(**kw), MPCController(warm_start=False, **kw)],
        omnikin.paper_moving_target("four_mecanum"),
        (1.2, 0.9, 1.107),
        40,
    )
    f = np.asarray(ROBOT.body_pseudo_inverse)
    for warm, cold in outs:
        assert warm.flag in (0, 3) and cold.flag in (0, 3)  # both solved
        du = np.asarray(warm.wheel_speeds) - np.asarray(cold.wheel_speeds)
        assert np.max(np.abs(du)) < 0.1 and np.max(np.abs(f @ du)) < 2e-3
    assert states[0].iterations < states[1].iterations  # and the warm start is cheaper


def test_the_qp_is_the_same_anywhere_on_the_floor():
    # the target enters relative to the pose: moving both by 50 m gives the same commands
    near = omnikin.TrajectoryTarget.from_expressions("0.3 + 0.5*sin(2*t)", "0.5*sin(4*t)")
    far = omnikin.TrajectoryTarget.from_expressions("50.3 + 0.5*sin(2*t)", "-50 + 0.5*sin(4*t)")
    c = MPCController()
    a, _ = _lockstep([c], near, (0.0, 0.0, 0.2), 15)
    b, _ = _lockstep([c], far, (50.0, -50.0, 0.2), 15)
    for (x,), (y,) in zip(a, b):
        np.testing.assert_allclose(x.wheel_speeds, y.wheel_speeds, rtol=0, atol=1e-6)
        assert x.flag == y.flag


def test_a_step_stopped_by_the_time_limit_is_flagged_1_and_safe():
    limit, accel = 100.0, 1000.0
    res = omnikin.simulate(
        ROBOT,
        MPCController(time_limit=1e-7),
        omnikin.TrajectoryTarget.from_expressions("3*sin(5*t)", "2*t"),
        (0.0, 0.0, 0.0),
        duration=0.2,
        dt=0.01,
        wheel_speed_limit=limit,
        wheel_acceleration_limit=accel,
    )
    assert np.all(res.controller_flags == 1)
    u = res.wheel_speeds
    assert np.all(np.isfinite(u)) and np.max(np.abs(u)) <= limit * (1 + 1e-9)
    du = np.abs(np.diff(np.vstack([np.zeros(4), u]), axis=0))
    assert np.max(du) <= accel * 0.01 * (1 + 1e-6)
    assert np.all(res.saturation == 1.0)


def test_a_generous_time_limit_changes_nothing():
    target = omnikin.StaticTarget((0.4, -0.3, 0.5))
    runs = [
        omnikin.simulate(
            ROBOT,
            c,
            target,
            (0.0, 0.0, 0.0),
            duration=0.3,
            dt=0.01,
            wheel_speed_limit=50.0,
            wheel_acceleration_limit=500.0,
        )
        for c in (MPCController(horizon=10), MPCController(horizon=10, time_limit=10.0))
    ]
    np.testing.assert_array_equal(runs[0].wheel_speeds, runs[1].wheel_speeds)
    assert not np.any(runs[1].controller_flags == 1)


@pytest.mark.parametrize(
    "mapping, match",
    [
        ({"type": "mpc", "time_limit": 0}, r"controller\.time_limit = 0: must be > 0 and <= 1000"),
        (
            {"type": "mpc", "time_limit": "fast"},
            r"controller\.time_limit = a string of 4 characters: must be a number",
        ),
        ({"type": "mpc", "warm_start": "yes"}, r"controller\.warm_start"),
    ],
    ids=["time-limit-0", "time-limit-text", "warm-start-text"],
)
def test_bad_new_fields_are_refused(mapping, match):
    with pytest.raises(ConfigError, match=match):
        controller_from_mapping(mapping, Field("s.yaml", "controller"))


def test_new_fields_from_a_scenario_mapping():
    c = controller_from_mapping(
        {"type": "mpc", "time_limit": 0.004, "warm_start": False}, Field("s.yaml", "controller")
    )
    assert c == MPCController(time_limit=0.004, warm_start=False)
    assert (
        controller_from_mapping(
            {"type": "mpc", "time_limit": None}, Field("s.yaml", "controller")
        ).time_limit
        is None
    )


def test_without_limits_the_qp_has_open_bounds_and_tracks():
    res = omnikin.simulate(
        ROBOT,
        MPCController(horizon=10),
        omnikin.StaticTarget((0.5, 0.2, 0.3)),
        (0.0, 0.0, 0.0),
        duration=1.0,
        dt=0.01,
    )
    assert np.all(res.controller_flags == 0) and np.all(np.isfinite(res.wheel_speeds))
    assert np.max(np.abs(res.error[-1])) < 1e-3


@settings(max_examples=25, deadline=None)
@given(
    horizon=st.integers(1, 25),
    limit=st.floats(5.0, 400.0),
    accel=st.floats(50.0, 8000.0),
    frac=st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4),
    goal=st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(-7, 7)),
    pose=st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(-7, 7)),
)
def test_one_step_from_any_state_stays_in_the_box(horizon, limit, accel, frac, goal, pose):
    c = MPCController(horizon=horizon)
    state = c.start(ROBOT, 0.01)
    prev = limit * np.asarray(frac)
    target = omnikin.StaticTarget(goal)
    for k in range(2):  # the first step (hold) and a warm-started one
        out = _step(c, state, pose, target, prev, limit=limit, accel=accel, k=k)
        u = np.asarray(out.wheel_speeds)
        assert np.all(np.isfinite(u)) and out.flag in (0, 1, 3)
        assert np.max(np.abs(u)) <= limit * (1 + 1e-9)
        assert np.max(np.abs(u - prev)) <= accel * 0.01 * (1 + 1e-6)
        prev = u


def test_the_duals_of_the_dynamics_rows_are_the_summed_tracking_errors():
    # the identity the shifted dual warm start relies on (module documentation)
    c = MPCController(horizon=12, tolerance=1e-9, max_iter=100000)
    state = c.start(ROBOT, 0.01)
    target = omnikin.TrajectoryTarget.from_expressions("1 + 0.5*t", "0.3*sin(3*t)", "0.2")
    pose = np.array([0.9, 0.1, 0.1])
    _step(c, state, pose, target, np.array([5.0, -3.0, 2.0, 1.0]), k=3)
    ref, _ = target.evaluate(0.03 + 0.01 * np.arange(1, 13))
    err = state.z[:36].reshape(12, 3) - (ref - pose)
    q = np.array([c.position_weight, c.position_weight, c.heading_weight])
    expected = -np.cumsum((q * err)[::-1], axis=0)[::-1]  # −Σ_{i≥j+1} Q e_i for row j
    np.testing.assert_allclose(state.y[:36].reshape(12, 3), expected, rtol=0, atol=1e-6)


def test_the_block_read_ahead_equals_reading_the_target_at_every_step(monkeypatch):
    """MPC keeps the target's next N + BLOCK poses in its state; reading the N poses afresh at
    every step (BLOCK = 0) gives the same run."""
    import omnikin.control.read_ahead as read_ahead

    calls = []

    class Counted(omnikin.TrajectoryTarget):
        def evaluate(self, t):
            calls.append(np.size(t))
            return super().evaluate(t)

    def run():
        calls.clear()
        target = Counted.from_expressions("1.2 + 0.7*sin(2*pi*t)", "0.9 + 0.7*sin(4*pi*t)")
        return omnikin.simulate(
            ROBOT,
            MPCController(),
            target,
            (0.2, 0.2, -0.5),
            duration=3.0,
            dt=0.01,
            wheel_speed_limit=200.0,
            wheel_acceleration_limit=3000.0,
        )

    cached = run()
    reads = list(calls)
    monkeypatch.setattr(read_ahead, "BLOCK", 0)
    fresh = run()
    # the sample times differ in the last bit (t_r + (k − r + j)·dt against t_k + j·dt)
    np.testing.assert_allclose(cached.wheel_speeds, fresh.wheel_speeds, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(cached.controller_flags, fresh.controller_flags)
    assert reads.count(20 + 128) == 3 and calls.count(20) == 300  # 300 steps


def test_steps_off_the_time_grid_read_the_target_afresh():
    c = MPCController(horizon=5)
    state = c.start(ROBOT, 0.01)
    target = omnikin.TrajectoryTarget.from_expressions("t", "0")
    read_at = []
    for k, t in ((0, 0.0), (1, 0.01), (2, 0.5), (3, 0.51)):  # a jump in time at step 2
        ref, vel = target.evaluate(np.array([t]))
        c.step(
            ControlStep(
                k,
                t,
                0.01,
                np.zeros(3),
                ref[0],
                vel[0],
                -ref[0],
                target,
                ROBOT,
                np.zeros(4),
                100.0,
                1000.0,
            ),
            state,
        )
        read_at.append(state.block[:2])
    assert read_at == [(0, 0.0), (0, 0.0), (2, 0.5), (2, 0.5)]
    np.testing.assert_allclose(state.block[3][:, 0], 0.5 + 0.01 * np.arange(1, 5 + BLOCK + 1))
