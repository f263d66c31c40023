"""The batch engine (``simulate_batch``): run by run equal to ``simulate`` to 1e-12, on both
backends, for both laws × both integrators × with and without a wheel-speed limit, on robots
of 3, 4, 5 and 6 wheels; its options, its refusals, and its kernels' sin/cos and angle wrap."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
import warnings
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import Robot, SimulationError, Wheel, presets
from omnikin.control import ExponentialController, PIController
from omnikin.simulation import batch, batch_checks, batch_run
from omnikin.simulation.batch import BatchResult, simulate_batch
from omnikin.simulation.simulate import simulate
from strategies import robots

try:
    from omnikin.targets import StaticTarget
except ImportError:  # pragma: no cover - targets.py not there yet

    @dataclasses.dataclass(frozen=True)
    class StaticTarget:
        pose: tuple

        def evaluate(self, t):
            t = np.asarray(t, dtype=float)
            return np.tile(np.asarray(self.pose, dtype=float), (t.size, 1)), np.zeros((t.size, 3))


BACKENDS = ["numba", "numpy"] if batch.numba_available() else ["numpy"]
TOL = dict(rtol=1e-12, atol=1e-12)
DT = 0.02


def _five_mixed() -> Robot:
    """An irregular robot of omni and mecanum wheels with mixed radii (5 wheels → 8 lanes)."""
    return Robot(
        [
            Wheel(0.3, 0.1, 0.2, 0.0, 0.05),
            Wheel(-0.2, 0.35, 2.0, 0.6, 0.04),
            Wheel(-0.3, -0.2, -2.5, -0.4, 0.06),
            Wheel(0.1, -0.3, -1.2, 0.0, 0.05),
            Wheel(0.25, -0.05, 1.3, 0.785, 0.03),
        ],
        name="five-mixed",
    )


ROBOTS = {
    "three-omni": presets.three_omni(),
    "four-mecanum": presets.four_mecanum(),
    "five-mixed": _five_mixed(),
    "six-omni": presets.six_omni(),
}
CONTROLLERS = {"model": ExponentialController(1.5), "pi": PIController(1.2, 0.6)}

# Initial poses and static targets: a plain approach, a heading error beyond pi (converges to
# theta* + 2 pi: the kernel's extended wrap), one beyond 4 pi (its slow wrap), one already at the
# target, one at a huge heading (sin/cos fallback) and one with a half-turn heading error.
X0 = np.array(
    [
        [0.0, 0.0, 0.0],
        [1.0, -2.0, 3.0],
        [0.5, 0.5, 20.0],
        [2.0, 1.0, 0.5],
        [0.0, 0.0, 2.0e5],
        [-1.0, 0.3, math.pi],
    ]
)
TARGETS = np.array(
    [
        [2.0, 1.0, 0.5],
        [-1.5, 0.5, -3.0],
        [0.0, 0.0, 0.0],
        [2.0, 1.0, 0.5],
        [1.0, -1.0, 2.0e5 + 0.5],
        [1.0, 0.3, 0.0],
    ]
)
LAMBDAS = np.array([1.5, 0.7, 3.0, 1.0, 2.2, 0.4])
KPS, KIS = np.array([1.2, 0.5, 2.0, 1.0, 1.5, 0.8]), np.array([0.6, 0.0, 1.0, 0.3, 0.2, 0.5])


def _gains(controller):
    if isinstance(controller, ExponentialController):
        return {"gain": LAMBDAS}
    return {"kp": KPS, "ki": KIS}


@cache
def _reference(robot_name, law, integrator, limit, duration=3.0):
    """simulate() run by run: (results, controllers)."""
    robot, base = ROBOTS[robot_name], CONTROLLERS[law]
    gains = _gains(base)
    out = []
    for i in range(len(X0)):
        ctrl = dataclasses.replace(base, **{k: float(v[i]) for k, v in gains.items()})
        out.append(
            simulate(
                robot,
                ctrl,
                StaticTarget(tuple(TARGETS[i])),
                X0[i],
                duration,
                DT,
                integrator=integrator,
                wheel_speed_limit=limit,
            )
        )
    return tuple(out)


def _assert_matches(res: BatchResult, refs, every=None):
    for i, r in enumerate(refs):
        m = r.metrics()
        np.testing.assert_allclose(res.final_error[i], m.final_error, **TOL, err_msg=f"run {i}")
        np.testing.assert_allclose(res.iae[i], m.iae, **TOL, err_msg=f"run {i}")
        np.testing.assert_allclose(
            res.peak_wheel_speed[i], m.peak_wheel_speed, **TOL, err_msg=f"run {i}"
        )
        np.testing.assert_allclose(res.overshoot[i], m.overshoot, **TOL, err_msg=f"run {i}")
        assert res.settling_time[i] == m.settling_time, f"run {i}"
        assert tuple(res.settling_time_components[i]) == m.settling_time_components, f"run {i}"
        if every is not None:
            np.testing.assert_allclose(res.pose[i], r.pose[::every], **TOL)
            np.testing.assert_allclose(res.error[i], r.error[::every], **TOL)
            np.testing.assert_allclose(res.wheel_speeds[i], r.wheel_speeds[::every], **TOL)
            np.testing.assert_allclose(res.saturation[i], r.saturation[::every], **TOL)


# ------------------------------------------------------------------- equal to simulate()
@pytest.mark.parametrize("limit", [None, 12.0], ids=["free", "limited"])
@pytest.mark.parametrize("integrator", ["exact", "euler"])
@pytest.mark.parametrize("law", list(CONTROLLERS))
@pytest.mark.parametrize("robot_name", list(ROBOTS))
def test_equals_simulate_run_by_run(robot_name, law, integrator, limit):
    refs = _reference(robot_name, law, integrator, limit)
    if limit is not None:  # the limit must bite in some runs and not in others
        assert any(np.any(r.saturation < 1) for r in refs)
        assert any(np.all(r.saturation == 1) for r in refs)
    for backend in BACKENDS:
        res = simulate_batch(
            ROBOTS[robot_name],
            CONTROLLERS[law],
            targets=TARGETS,
            initial_poses=X0,
            duration=3.0,
            dt=DT,
            integrator=integrator,
            wheel_speed_limit=limit,
            gains=_gains(CONTROLLERS[law]),
            store_every=7,
            backend=backend,
        )
        assert res.backend == backend
        _assert_matches(res, refs, every=7)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(
    "controller",
    [
        ExponentialController(1.1, wrap_heading=False),
        PIController(1.0, 0.8, anti_windup=False),
        PIController(1.0, 0.8, wrap_heading=False),
    ],
    ids=["model-unwrapped", "pi-windup", "pi-unwrapped"],
)
def test_controller_options(controller, backend):
    """wrap_heading=False (the paper's literal error) and anti_windup=False, with a limit."""
    robot = presets.four_mecanum()
    refs = [
        simulate(
            robot,
            controller,
            StaticTarget(tuple(TARGETS[i])),
            X0[i],
            2.0,
            DT,
            wheel_speed_limit=10.0,
        )
        for i in range(len(X0))
    ]
    res = simulate_batch(
        robot,
        controller,
        targets=TARGETS,
        initial_poses=X0,
        duration=2.0,
        dt=DT,
        wheel_speed_limit=10.0,
        backend=backend,
    )
    _assert_matches(res, refs)


@pytest.mark.parametrize("backend", BACKENDS)
def test_motor_lag(backend):
    robot, ctrl = presets.three_omni(), PIController(1.5, 0.5)
    refs = [
        simulate(
            robot,
            ctrl,
            StaticTarget(tuple(TARGETS[i])),
            X0[i],
            2.0,
            DT,
            integrator="euler",
            wheel_speed_limit=15.0,
            motor_time_constant=0.1,
        )
        for i in range(len(X0))
    ]
    res = simulate_batch(
        robot,
        ctrl,
        targets=TARGETS,
        initial_poses=X0,
        duration=2.0,
        dt=DT,
        integrator="euler",
        wheel_speed_limit=15.0,
        motor_time_constant=0.1,
        store_every=1,
        backend=backend,
    )
    _assert_matches(res, refs, every=1)
    assert res.motor_time_constant == 0.1


class _Circle:
    """A moving target: a circle of radius 1 m at 0.5 rad/s, heading along the tangent."""

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        w = 0.5
        pose = np.column_stack([np.cos(w * t), np.sin(w * t), w * t + np.pi / 2])
        vel = np.column_stack([-w * np.sin(w * t), w * np.cos(w * t), np.full(t.size, w)])
        return pose, vel


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("integrator", ["exact", "euler"])
def test_shared_moving_target(integrator, backend):
    robot, ctrl = presets.six_omni(), PIController(2.0, 1.0)
    refs = [
        simulate(robot, ctrl, _Circle(), X0[i], 4.0, DT, integrator=integrator) for i in range(4)
    ]
    res = simulate_batch(
        robot,
        ctrl,
        targets=_Circle(),
        initial_poses=X0[:4],
        duration=4.0,
        dt=DT,
        integrator=integrator,
        backend=backend,
    )
    _assert_matches(res, refs)
    assert res.targets is None and isinstance(res.target, _Circle)


@pytest.mark.parametrize("backend", BACKENDS)
def test_static_target_object_is_a_static_target(backend):
    robot, ctrl = presets.three_omni(), ExponentialController(2.0)
    res = simulate_batch(
        robot,
        ctrl,
        targets=StaticTarget((1.0, 2.0, 0.3)),
        initial_poses=X0,
        duration=2.0,
        dt=DT,
        backend=backend,
    )
    ref = simulate_batch(
        robot, ctrl, targets=[1.0, 2.0, 0.3], initial_poses=X0, duration=2.0, dt=DT, backend=backend
    )
    np.testing.assert_array_equal(res.final_error, ref.final_error)
    np.testing.assert_array_equal(res.targets, np.tile([1.0, 2.0, 0.3], (len(X0), 1)))


def test_many_runs_across_blocks_and_threads():
    """More runs than one block, odd count, several threads: each run is its own simulation."""
    rng = np.random.default_rng(7)
    n = 203
    x0 = rng.uniform(-2, 2, (n, 3))
    tg = rng.uniform(-2, 2, (n, 3))
    lam = rng.uniform(0.3, 4.0, n)
    robot, ctrl = presets.four_mecanum(), ExponentialController(1.0)
    results = [
        simulate_batch(
            robot,
            ctrl,
            targets=tg,
            initial_poses=x0,
            duration=1.0,
            dt=DT,
            gains={"gain": lam},
            backend=b,
            threads=th,
        )
        for b in BACKENDS
        for th in (1, 3)
    ]
    for r in results[1:]:
        np.testing.assert_allclose(r.final_error, results[0].final_error, **TOL)
        np.testing.assert_allclose(r.iae, results[0].iae, **TOL)
        np.testing.assert_array_equal(r.settling_time, results[0].settling_time)
    for i in (0, 64, 127, 128, 202):
        m = simulate(
            robot, ExponentialController(lam[i]), StaticTarget(tuple(tg[i])), x0[i], 1.0, DT
        ).metrics()
        np.testing.assert_allclose(results[0].final_error[i], m.final_error, **TOL)


@settings(max_examples=15)
@given(
    robot=robots(),
    exact=st.booleans(),
    limited=st.booleans(),
    law=st.sampled_from(["model", "pi"]),
    seed=st.integers(0, 2**16),
)
def test_random_robots_equal_simulate(robot, exact, limited, law, seed):
    """Any well-conditioned layout of 3–8 mixed wheels, random poses, gains and targets."""
    rng = np.random.default_rng(seed)
    x0, tg = rng.uniform(-3, 3, (3, 3)), rng.uniform(-3, 3, (3, 3))
    base = CONTROLLERS[law]
    gains = (
        {"gain": rng.uniform(0.2, 5.0, 3)}
        if law == "model"
        else {"kp": rng.uniform(0.2, 5.0, 3), "ki": rng.uniform(0.0, 2.0, 3)}
    )
    integrator = "exact" if exact else "euler"
    limit = float(np.max(np.abs(robot.body_jacobian))) * 2.0 if limited else None
    refs = [
        simulate(
            robot,
            dataclasses.replace(base, **{k: float(v[i]) for k, v in gains.items()}),
            StaticTarget(tuple(tg[i])),
            x0[i],
            1.0,
            DT,
            integrator=integrator,
            wheel_speed_limit=limit,
        )
        for i in range(3)
    ]
    res = simulate_batch(
        robot,
        base,
        targets=tg,
        initial_poses=x0,
        duration=1.0,
        dt=DT,
        integrator=integrator,
        wheel_speed_limit=limit,
        gains=gains,
        backend=BACKENDS[0],
    )
    _assert_matches(res, refs)


def test_paper_literal_baseline_is_the_same_simulation():
    """The benchmark's paper-literal loop (Eq.25 per step + pinv) simulates what the engine
    simulates (Euler, unwrapped error): the speed comparison compares like with like."""
    from omnikin.bench.suite import paper_literal_run

    robot = presets.four_mecanum()
    final = paper_literal_run(robot, X0[0], TARGETS[0], 0.8, DT, 50)
    res = simulate_batch(
        robot,
        ExponentialController(0.8, wrap_heading=False),
        targets=TARGETS[0],
        initial_poses=X0[0],
        duration=51 * DT,
        dt=DT,
        integrator="euler",
        store_every=50,
        backend="numpy",
    )
    np.testing.assert_allclose(res.pose[0, 1], final, rtol=0, atol=1e-12)


# ------------------------------------------------------------------------ API and result
def test_broadcasts_one_pose_one_target_to_the_gains():
    lam = np.linspace(1.0, 3.0, 5)
    res = simulate_batch(
        presets.four_mecanum(),
        ExponentialController(1.0),
        targets=[1.0, 0.5, 0.2],
        initial_poses=[0, 0, 0],
        duration=5.0,
        dt=DT,
        gains={"gain": lam},
        backend="numpy",
    )
    assert len(res) == res.n_runs == 5
    np.testing.assert_array_equal(res.gains["gain"], lam)
    assert np.all(np.diff(res.settling_time) < 0)  # faster with a larger lambda
    assert res.controller_for(3) == ExponentialController(lam[3])
    assert res.pose is None and res.t is None  # nothing stored by default


def test_pi_gains_partly_overridden():
    res = simulate_batch(
        presets.three_omni(),
        PIController(1.0, 0.5),
        targets=[1, 1, 0],
        initial_poses=[0, 0, 0],
        duration=2.0,
        dt=DT,
        gains={"ki": [0.0, 0.5, 1.0]},
        backend="numpy",
    )
    np.testing.assert_array_equal(res.gains["kp"], [1.0, 1.0, 1.0])
    np.testing.assert_array_equal(res.gains["ki"], [0.0, 0.5, 1.0])
    assert res.controller_for(2) == PIController(1.0, 1.0)


def test_result_is_frozen_and_read_only():
    res = simulate_batch(
        presets.three_omni(),
        ExponentialController(1.0),
        targets=TARGETS[:2],
        initial_poses=X0[:2],
        duration=1.0,
        dt=DT,
        store_every=10,
        backend="numpy",
    )
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.iae = None
    for a in (res.iae, res.final_error, res.pose, res.gains["gain"], res.t):
        assert not a.flags.writeable
    assert res.t.tolist() == pytest.approx([0.0, 0.2, 0.4, 0.6, 0.8])
    assert res.pose.shape == (2, 5, 3) and res.wheel_speeds.shape == (2, 5, 3)


def test_csv(tmp_path):
    res = simulate_batch(
        presets.three_omni(),
        PIController(1.0, 0.5),
        targets=TARGETS[:3],
        initial_poses=X0[:3],
        duration=0.5,
        dt=DT,
        backend="numpy",
    )
    path = tmp_path / "runs.csv"
    res.to_csv(path)
    lines = path.read_text().splitlines()
    assert lines[0].split(",")[:6] == ["run", "kp", "ki", "settling_time", "overshoot", "iae"]
    assert len(lines) == 4
    table = np.genfromtxt(path, delimiter=",", skip_header=1)
    np.testing.assert_array_equal(table[:, 5], res.iae)


def test_never_settled_is_inf_and_one_sample_runs():
    res = simulate_batch(
        presets.three_omni(),
        ExponentialController(0.1),
        targets=[5, 0, 0],
        initial_poses=[0, 0, 0],
        duration=1.0,
        dt=DT,
        backend="numpy",
    )
    assert res.settling_time[0] == math.inf
    one = simulate_batch(
        presets.three_omni(),
        ExponentialController(1.0),
        targets=[0, 0, 0],
        initial_poses=[0, 0, 0],
        duration=DT,
        dt=DT,
        backend="numpy",
    )
    assert one.n_steps == 1 and one.iae[0] == 0.0 and one.settling_time[0] == 0.0


def test_auto_falls_back_to_numpy_without_numba(monkeypatch):
    monkeypatch.setattr(batch_run, "_NUMBA", [False])
    res = simulate_batch(
        presets.three_omni(),
        ExponentialController(1.0),
        targets=[1, 0, 0],
        initial_poses=[0, 0, 0],
        duration=0.2,
        dt=DT,
    )
    assert res.backend == "numpy"
    with pytest.raises(SimulationError, match="numba is not installed"):
        simulate_batch(
            presets.three_omni(),
            ExponentialController(1.0),
            targets=[1, 0, 0],
            initial_poses=[0, 0, 0],
            duration=0.2,
            dt=DT,
            backend="numba",
        )


def test_import_omnikin_does_not_import_numba():
    code = (
        "import sys, omnikin, omnikin.simulation.batch; "
        "bad = [m for m in ('numba', 'matplotlib', 'mujoco') if m in sys.modules]; "
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


# ----------------------------------------------------------------------------- refusals
ROBOT, MODEL = presets.four_mecanum(), ExponentialController(1.0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (
            dict(gains={"gain": [1.0, 120.0]}),
            r"gains\['gain'\]\[1\] = 120.0: the discrete closed loop",
        ),
        (dict(gains={"gain": [1.0, -1.0]}), r"gains\['gain'\]\[1\] = -1.0: gain = -1.0: must be"),
        (dict(gains={"kp": [1.0, 2.0]}), r"unknown key 'kp': ExponentialController takes 'gain'"),
        (dict(gains={"gain": [1.0, 2.0, 3.0]}), r"number of runs disagrees"),
        (dict(gains={"gain": [[1.0, 2.0]]}), r"gains\['gain'\] has shape \(1, 2\)"),
        (dict(gains=[1.0, 2.0]), r"gains = \[1.0, 2.0\]: must be a mapping"),
        (dict(gains={"gain": ["fast", 1.0]}), r"must be numbers"),
        (dict(store_every=0), r"store_every = 0: must be an integer >= 1"),
        (dict(store_every=2.5), r"store_every = 2.5"),
        (dict(backend="cuda"), r"backend = 'cuda': must be one of auto, numba, numpy"),
        (dict(threads=0), r"threads = 0"),
        (dict(integrator="rk4"), r"integrator = 'rk4'"),
        (dict(wheel_speed_limit=-1.0), r"wheel_speed_limit = -1.0: must be > 0"),
        (dict(motor_time_constant=0.0), r"motor_time_constant = 0.0: must be > 0"),
        (dict(rel_tol=-0.1), r"rel_tol = -0.1"),
    ],
    ids=lambda v: v if isinstance(v, str) and len(v) < 20 else None,
)
def test_refuses_bad_settings_before_running(kwargs, match):
    with pytest.raises(SimulationError, match=match):
        simulate_batch(
            ROBOT,
            MODEL,
            targets=[1.0, 0.0, 0.0],
            initial_poses=np.zeros((2, 3)),
            duration=1.0,
            dt=DT,
            **kwargs,
        )


@pytest.mark.parametrize(
    "poses, targets, match",
    [
        (np.zeros((2, 2)), [0, 0, 0], r"initial_poses has shape \(2, 2\)"),
        (np.zeros((2, 3)), np.zeros((3, 3)), r"initial_poses has 2, targets has 3"),
        (
            [[0, 0, 0], [0, np.nan, 0]],
            [0, 0, 0],
            r"initial_poses\[1\] = \[0.0, nan, 0.0\]: must be",
        ),
        ([0, 0, 0], [0, 0, np.inf], r"targets\[0\] = \[0.0, 0.0, inf\]"),
        (np.zeros((0, 3)), [0, 0, 0], r"initial_poses has shape \(0, 3\)"),
        ([0, 0, 0], "home", r"targets = 'home': must be"),
        ([0, 0, 0], [[0, 0], [1, 2, 3]], r"targets = .*: must be"),
    ],
)
def test_refuses_bad_shapes(poses, targets, match):
    with pytest.raises(SimulationError, match=match):
        simulate_batch(ROBOT, MODEL, targets=targets, initial_poses=poses, duration=1.0, dt=DT)


def test_refuses_other_controllers_and_robots():
    with pytest.raises(
        SimulationError,
        match=r"controller = object object: must implement the omnikin\.control\.Controller interface",
    ):
        simulate_batch(
            ROBOT, object(), targets=[1, 0, 0], initial_poses=[0, 0, 0], duration=1.0, dt=DT
        )
    with pytest.raises(SimulationError, match="must be an omnikin.Robot"):
        simulate_batch(
            "robot", MODEL, targets=[1, 0, 0], initial_poses=[0, 0, 0], duration=1.0, dt=DT
        )
    with pytest.raises(SimulationError, match="dt = 2.0 s is longer than duration"):
        simulate_batch(
            ROBOT, MODEL, targets=[1, 0, 0], initial_poses=[0, 0, 0], duration=1.0, dt=2.0
        )


def test_refuses_too_many_stored_samples(monkeypatch):
    monkeypatch.setattr(batch_checks, "MAX_STORED_VALUES", 1000)
    with pytest.raises(SimulationError, match="store fewer samples"):
        simulate_batch(
            ROBOT,
            MODEL,
            targets=[1, 0, 0],
            initial_poses=np.zeros((10, 3)),
            duration=1.0,
            dt=DT,
            store_every=1,
        )


@pytest.mark.parametrize("backend", BACKENDS)
def test_divergence_names_the_run(backend):
    """The exact integrator with a large λ·dt at a large turn per step leaves simulate's
    divergence radius; both report it as simulate does, naming the first failed run."""
    robot, ctrl = presets.three_omni(), ExponentialController(99.0)
    x0 = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 3.0]])
    with pytest.raises(SimulationError, match="diverged") as ref:
        simulate(robot, ctrl, StaticTarget((1.0, 0.0, 0.0)), x0[1], 2.0, DT)
    with pytest.raises(
        SimulationError, match=r"run 1: the (closed loop|simulation) diverged"
    ) as got:
        simulate_batch(
            robot,
            ctrl,
            targets=[1.0, 0.0, 0.0],
            initial_poses=x0,
            duration=2.0,
            dt=DT,
            backend=backend,
        )
    assert ("position error" in str(ref.value)) == ("position error" in str(got.value))


@pytest.mark.parametrize("backend", BACKENDS)
def test_non_finite_pose_names_the_step(backend):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        # poses this far are refused before the run (their squares overflow), as by simulate
        with pytest.raises(SimulationError, match=r"initial_poses\[0\]: must lie within 1e\+09"):
            simulate_batch(
                ROBOT,
                ExponentialController(1.0),
                targets=[-1e308, 0, 0],
                initial_poses=[1e308, 0, 0],
                duration=1.0,
                dt=DT,
                backend=backend,
            )


# ------------------------------------------------------------------------ kernel pieces
@pytest.mark.skipif("numba" not in BACKENDS, reason="numba not installed")
def test_kernel_sincos_within_one_ulp():
    from omnikin.simulation import _kernels

    rng = np.random.default_rng(3)
    x = np.concatenate(
        [
            rng.uniform(-4, 4, 20000),
            rng.uniform(-1e5, 1e5, 20000),
            rng.normal(0, 1e-6, 1000),
            [0.0, -0.0, 1e-300, 1e6, -3e7, 1e300],
        ]
    )
    s, c = np.empty_like(x), np.empty_like(x)
    _kernels.sincos_array(x, s, c)
    for got, want in ((s, np.sin(x)), (c, np.cos(x))):
        ulp = np.abs(got - want) / np.spacing(np.abs(want))
        assert np.max(ulp) <= 1.0


@pytest.mark.skipif("numba" not in BACKENDS, reason="numba not installed")
def test_kernel_mod_two_pi_is_numpys():
    from omnikin.simulation import _kernels

    rng = np.random.default_rng(4)
    edges = [k * 2 * np.pi for k in (-3, -2, -1, 0, 1, 2, 3)]
    y = np.concatenate(
        [
            rng.uniform(-40, 40, 50000),
            [0.0, -0.0, 1e-300, -1e-300],
            edges,
            np.nextafter(edges, np.inf),
            np.nextafter(edges, -np.inf),
        ]
    )
    out = np.empty_like(y)
    _kernels.mod_two_pi_array(y, out)
    np.testing.assert_array_equal(out, np.mod(y, 2 * np.pi))
