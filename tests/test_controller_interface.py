"""The Controller interface and the one closed loop: a user's controller runs through simulate,
simulate_batch (general path) and, like the paper's laws, through the same loop; the batch
engine's fast and general paths agree to 1e-12 on the paper's laws; malformed controllers and
commands are refused with one-line messages."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from omnikin import (
    ExponentialController,
    PIController,
    SimulationError,
    StaticTarget,
    TrajectoryTarget,
    presets,
    simulate,
    simulate_batch,
)
from omnikin.control import Controller, ControlOutput, ControlStep, KernelLaw
from omnikin.simulation import batch
from omnikin.simulation.kernel_layout import OUT_COLUMNS, KernelArgs

TOL = dict(rtol=1e-12, atol=1e-12)
FAST = ["numba", "numpy"] if batch.numba_available() else ["numpy"]


@dataclasses.dataclass(frozen=True)
class BodyFrameP:
    """A user's law: proportional on the error, rotated into the body frame, saturating itself."""

    gain: float = 1.5

    def start(self, robot, dt):
        if not self.gain * dt < 2.0:
            raise SimulationError(f"gain*dt = {self.gain * dt:g}: must be < 2")
        return {"steps": 0}

    def step(self, s: ControlStep, state):
        v = s.reference_velocity - self.gain * s.error
        u = s.robot.wheel_speeds(v, s.pose[2])
        return ControlOutput(u, {"steps": state["steps"] + 1}, int(s.k % 7 == 0))


class PaperLawWithoutKernel:
    """The exponential law through the interface only (no kernel_law): the general path."""

    def __init__(self, gain, wrap_heading=True):
        self.law = ExponentialController(gain, wrap_heading=wrap_heading)
        self.wrap_heading = wrap_heading

    def start(self, robot, dt):
        return self.law.start(robot, dt)

    def step(self, s, state):
        return self.law.step(s, state)


def test_the_paper_laws_implement_the_interface():
    for law in (ExponentialController(0.8), PIController(0.8, 0.4)):
        assert isinstance(law, Controller)
        assert isinstance(law.kernel_law, KernelLaw)
    assert isinstance(BodyFrameP(), Controller)


def test_a_users_controller_sees_each_step_and_its_flags_are_kept():
    seen = []

    class Recorder(BodyFrameP):
        def step(self, s, state):
            seen.append(s)
            return super().step(s, state)

    robot = presets.four_mecanum()
    res = simulate(
        robot,
        Recorder(),
        StaticTarget((1.0, -0.5, 0.3)),
        (0.0, 0.0, 0.0),
        1.0,
        0.01,
        wheel_speed_limit=5.0,
    )
    assert [s.k for s in seen] == list(range(100))
    np.testing.assert_allclose([s.t for s in seen], res.t, rtol=0, atol=0)
    np.testing.assert_array_equal(np.array([s.pose for s in seen]), res.pose)
    np.testing.assert_array_equal(np.array([s.error for s in seen]), res.error)
    assert all(s.target is res.target and s.robot is robot and s.dt == 0.01 for s in seen)
    assert all(s.wheel_speed_limit == 5.0 for s in seen)
    np.testing.assert_array_equal(seen[0].previous_command, np.zeros(4))
    for a, b in zip(seen[1:], res.wheel_speeds[:-1]):  # u_{k-1} after the limit
        np.testing.assert_array_equal(a.previous_command, b)
    np.testing.assert_array_equal(res.controller_flags, (np.arange(100) % 7 == 0).astype(int))


def test_a_users_controller_converges_like_the_closed_form():
    """e_{k+1} = (1 − g·dt) e_k per axis on the Euler plant, as for the exponential law."""
    robot, dt, g = presets.three_omni(), 0.01, 1.5
    res = simulate(
        robot,
        BodyFrameP(g),
        StaticTarget((1.0, 2.0, 0.5)),
        (0.0, 0.0, 0.0),
        2.0,
        dt,
        integrator="euler",
    )
    k = np.arange(res.t.size)[:, None]
    np.testing.assert_allclose(res.error, res.error[0] * (1 - g * dt) ** k, rtol=0, atol=1e-12)


@pytest.mark.parametrize("backend", FAST)
@pytest.mark.parametrize(
    "law", [ExponentialController(1.2), PIController(1.0, 0.3)], ids=["exponential", "pi"]
)
@pytest.mark.parametrize("integrator", ["euler", "exact"])
@pytest.mark.parametrize("limit", [None, 12.0], ids=["free", "limited"])
def test_fast_and_general_paths_agree_on_the_paper_laws(backend, law, integrator, limit):
    robot = presets.four_mecanum()
    rng = np.random.default_rng(3)
    starts, goals = rng.uniform(-2, 2, (9, 3)), rng.uniform(-2, 2, (9, 3))
    kw = dict(
        duration=4.0,
        dt=0.02,
        integrator=integrator,
        wheel_speed_limit=limit,
        motor_time_constant=0.05,
        store_every=5,
    )
    fast = simulate_batch(robot, law, targets=goals, initial_poses=starts, backend=backend, **kw)
    general = simulate_batch(
        robot, law, targets=goals, initial_poses=starts, backend="general", **kw
    )
    assert (fast.backend, general.backend) == (backend, "general")
    for name in (
        "final_error",
        "settling_time",
        "settling_time_components",
        "overshoot",
        "iae",
        "peak_wheel_speed",
        "pose",
        "error",
        "wheel_speeds",
        "saturation",
    ):
        np.testing.assert_allclose(getattr(general, name), getattr(fast, name), **TOL, err_msg=name)


@pytest.mark.parametrize("backend", FAST)
def test_general_path_on_a_moving_target_with_per_run_gains(backend):
    robot = presets.six_omni()
    target = TrajectoryTarget.from_expressions(x="cos(t)", y="sin(2*t)")
    lam = np.array([0.5, 1.0, 2.0])
    kw = dict(duration=3.0, dt=0.01, gains={"gain": lam}, store_every=10)
    fast = simulate_batch(
        robot,
        ExponentialController(1.0),
        targets=target,
        initial_poses=(0.2, 0.0, 0.0),
        backend=backend,
        **kw,
    )
    general = simulate_batch(
        robot,
        ExponentialController(1.0),
        targets=target,
        initial_poses=(0.2, 0.0, 0.0),
        backend="general",
        **kw,
    )
    for name in ("final_error", "iae", "peak_wheel_speed", "pose", "wheel_speeds"):
        np.testing.assert_allclose(getattr(general, name), getattr(fast, name), **TOL)
    np.testing.assert_array_equal(general.gains["gain"], lam)


def test_a_controller_without_kernel_runs_on_the_general_path_and_equals_simulate():
    robot = presets.four_mecanum()
    starts = [(0.0, 0.0, 0.0), (1.0, -1.0, 2.0)]
    goals = [(1.0, 0.5, 0.0), (-2.0, 0.0, -1.0)]
    res = simulate_batch(
        robot,
        PaperLawWithoutKernel(0.8),
        targets=goals,
        initial_poses=starts,
        duration=6.0,
        dt=0.01,
        wheel_speed_limit=20.0,
        store_every=1,
    )
    assert res.backend == "general"
    for i in range(2):
        one = simulate(
            robot,
            PaperLawWithoutKernel(0.8),
            StaticTarget(goals[i]),
            starts[i],
            6.0,
            0.01,
            wheel_speed_limit=20.0,
        )
        np.testing.assert_array_equal(res.pose[i], one.pose)
        assert res.settling_time[i] == one.metrics().settling_time
        np.testing.assert_allclose(res.iae[i], one.metrics().iae, rtol=1e-14)


def test_a_users_dataclass_controller_takes_per_run_gains_on_the_general_path():
    robot = presets.three_omni()
    g = np.array([0.5, 1.0, 3.0])
    res = simulate_batch(
        robot,
        BodyFrameP(),
        targets=(1.0, 0.0, 0.0),
        initial_poses=(0, 0, 0),
        duration=8.0,
        dt=0.01,
        gains={"gain": g},
    )
    assert res.backend == "general"
    assert np.all(np.diff(res.settling_time) < 0)  # faster with a larger gain
    expected = [
        simulate(robot, BodyFrameP(x), StaticTarget((1, 0, 0)), (0, 0, 0), 8.0, 0.01)
        .metrics()
        .settling_time
        for x in g
    ]
    np.testing.assert_array_equal(res.settling_time, expected)


@pytest.mark.parametrize(
    "call, match",
    [
        (
            lambda r: simulate_batch(
                r,
                BodyFrameP(),
                targets=(1, 0, 0),
                initial_poses=(0, 0, 0),
                duration=1.0,
                dt=0.01,
                gains={"gain": [1.0, 300.0]},
            ),
            r"gains\['gain'\]\[1\] = 300\.0: gain\*dt = 3: must be < 2",
        ),
        (
            lambda r: simulate_batch(
                r,
                BodyFrameP(),
                targets=(1, 0, 0),
                initial_poses=(0, 0, 0),
                duration=1.0,
                dt=0.01,
                gains={"kp": 1.0},
            ),
            r"gains has unknown key 'kp': BodyFrameP takes 'gain'",
        ),
        (
            lambda r: simulate_batch(
                r,
                PaperLawWithoutKernel(1.0),
                targets=(1, 0, 0),
                initial_poses=(0, 0, 0),
                duration=1.0,
                dt=0.01,
                gains={"gain": 2.0},
            ),
            r"gains: PaperLawWithoutKernel has no gains a batch can vary",
        ),
        (
            lambda r: simulate_batch(
                r,
                BodyFrameP(),
                targets=(1, 0, 0),
                initial_poses=(0, 0, 0),
                duration=1.0,
                dt=0.01,
                backend="numpy",
            ),
            r"backend = 'numpy': BodyFrameP declares no kernel_law for the fast path",
        ),
    ],
    ids=["unstable-run-gain", "unknown-gain", "not-a-dataclass", "fast-backend"],
)
def test_general_path_refusals(call, match):
    with pytest.raises(SimulationError, match=match):
        call(presets.four_mecanum())


class _Bad:
    def __init__(self, out):
        self.out = out

    def start(self, robot, dt):
        return None

    def step(self, s, state):
        return self.out(s)


@pytest.mark.parametrize(
    "out, match",
    [
        (lambda s: np.zeros(4), r"step returned 4 values at step 0"),
        (lambda s: 3.0, r"step returned float at step 0: expected ControlOutput"),
        (
            lambda s: ControlOutput(np.zeros(3), None),
            r"wheel command at step 0 is not 4 real numbers",
        ),
        (
            lambda s: ControlOutput(["a"] * 4, None),
            r"wheel command at step 0 is not 4 real numbers",
        ),
        (
            lambda s: ControlOutput(np.full(4, math.nan), None),
            r"wheel command is not finite at t = 0 s \(step 0\)",
        ),
        (
            lambda s: ControlOutput(np.full(4, 1e300), None),
            r"the closed loop diverged at t = 0\.01 s: position error 9\.13e\+15 m",
        ),
    ],
    ids=["plain-array", "scalar", "short", "text", "nan", "overflow"],
)
def test_bad_commands_are_refused_naming_the_step(out, match):
    with pytest.raises(SimulationError, match=match):
        simulate(presets.four_mecanum(), _Bad(out), StaticTarget((1, 0, 0)), (0, 0, 0), 1.0, 0.01)


def test_kernel_layout_matches_the_kernels_signature():
    pytest.importorskip("numba")
    from omnikin.simulation import _kernels as kn

    names = kn.run_blocks.py_func.__code__.co_varnames
    assert names[1 : 1 + len(KernelArgs._fields)] == KernelArgs._fields
    assert kn.OUT_COLUMNS is OUT_COLUMNS


# ------------------------------------------------------------ the wheel acceleration limit
@pytest.mark.parametrize(
    "law", [ExponentialController(2.0), PIController(2.0, 0.5)], ids=["exponential", "pi"]
)
def test_acceleration_limit_holds_from_rest_and_keeps_the_twist_direction(law):
    robot, dt, a = presets.four_mecanum(), 0.01, 40.0
    res = simulate(
        robot,
        law,
        StaticTarget((2.0, -1.0, 1.0)),
        (0, 0, 0),
        4.0,
        dt,
        wheel_speed_limit=15.0,
        wheel_acceleration_limit=a,
    )
    u = np.vstack([np.zeros(4), res.wheel_speeds])  # at rest before the first step
    assert np.max(np.abs(np.diff(u, axis=0))) <= a * dt * (1 + 1e-12)
    assert np.max(np.abs(res.wheel_speeds)) <= 15.0 * (1 + 1e-12)
    assert np.any(res.saturation < 1.0)
    free = simulate(robot, law, StaticTarget((2.0, -1.0, 1.0)), (0, 0, 0), 4.0, dt)
    assert res.metrics().iae > free.metrics().iae  # the limits cost tracking


def test_rate_limited_scales_the_command_or_else_the_change():
    from omnikin.control import rate_limited

    u, s = rate_limited(np.array([4.0, 2.0]), np.array([1.0, 0.5]), 1.0)  # s = 0.5
    np.testing.assert_allclose(u, [2.0, 1.0], rtol=0, atol=1e-15)
    assert s == 0.5
    u, s = rate_limited(np.array([-5.0, 0.0]), np.array([5.0, 0.0]), 1.0)  # cannot keep direction
    np.testing.assert_allclose(u, [4.0, 0.0], rtol=0, atol=1e-15)
    assert s == pytest.approx(0.1, rel=1e-15)
    u, s = rate_limited(np.array([0.5, 0.2]), np.array([0.0, 0.0]), 1.0)  # within the limit
    np.testing.assert_array_equal(u, [0.5, 0.2])
    assert s == 1.0


def test_acceleration_limit_in_batch_runs_the_general_path_and_equals_simulate():
    robot = presets.three_omni()
    law = ExponentialController(1.0)
    res = simulate_batch(
        robot,
        law,
        targets=(0.5, -0.5, 0.2),
        initial_poses=[(0, 0, 0), (1, 1, 0)],
        duration=3.0,
        dt=0.01,
        wheel_acceleration_limit=20.0,
        store_every=1,
    )
    assert res.backend == "general" and res.wheel_acceleration_limit == 20.0
    one = simulate(
        robot,
        law,
        StaticTarget((0.5, -0.5, 0.2)),
        (1, 1, 0),
        3.0,
        0.01,
        wheel_acceleration_limit=20.0,
    )
    np.testing.assert_array_equal(res.wheel_speeds[1], one.wheel_speeds)
    with pytest.raises(SimulationError, match=r"the compiled kernels have no wheel acceleration"):
        simulate_batch(
            robot,
            law,
            targets=(1, 0, 0),
            initial_poses=(0, 0, 0),
            duration=1.0,
            dt=0.01,
            backend="numpy",
            wheel_acceleration_limit=20.0,
        )
    with pytest.raises(SimulationError, match=r"wheel_acceleration_limit = -1: must be > 0"):
        simulate(
            robot, law, StaticTarget((1, 0, 0)), (0, 0, 0), 1.0, 0.01, wheel_acceleration_limit=-1
        )


# ------------------------------------------------------------- scenario files: one line
def test_a_new_law_is_one_registry_line_for_scenario_files(monkeypatch):
    from omnikin import ConfigError
    from omnikin.formats.scenario import CONTROLLERS, scenario_from_mapping

    @dataclasses.dataclass(frozen=True)
    class Checked(BodyFrameP):
        use_limit: bool = True

        def __post_init__(self):
            if not self.gain > 0:
                raise SimulationError(f"gain = {self.gain!r}: must be > 0")

    monkeypatch.setitem(CONTROLLERS, "bodyp", Checked)
    base = {
        "robot": {"preset": "three_omni"},
        "target": {"type": "static", "x": 1, "y": 0},
        "initial_pose": {"x": 0, "y": 0},
        "duration": 2.0,
        "dt": 0.01,
    }
    sc = scenario_from_mapping(
        {**base, "controller": {"type": "bodyp", "gain": 2.5, "use_limit": False}}, "s.yaml"
    )
    assert sc.controller == Checked(gain=2.5, use_limit=False)
    assert abs(sc.run().metrics().final_error[0]) < 1.0 * (1 - 2.5 * 0.01) ** 199 * 1.01
    default = scenario_from_mapping({**base, "controller": {"type": "bodyp"}}, "s.yaml")
    assert default.controller == Checked()
    for ctrl, match in [
        ({"type": "bodyp", "gain": -1.0}, r"^s\.yaml: controller\.gain = -1\.0: must be > 0$"),
        (
            {"type": "bodyp", "gain": "fast"},
            r"^s\.yaml: controller\.gain = a string of 4 "
            r"characters: must be a number$",
        ),
        ({"type": "bodyp", "use_limit": 1}, r"^s\.yaml: controller\.use_limit = 1: "),
        (
            {"type": "bodyp", "kp": 1.0},
            r"^s\.yaml: controller\.kp: unknown key; expected one of: gain, type, use_limit$",
        ),
        ({"type": "bodyp", "gain": 300.0}, r"^s\.yaml: controller: gain\*dt = 3: must be < 2$"),
        (
            {"type": "nope"},
            r"^s\.yaml: controller\.type = 'nope': must be one of: exponential, pi, decoupled, mpc, limited, bodyp$",
        ),
    ]:
        with pytest.raises(ConfigError, match=match):
            scenario_from_mapping({**base, "controller": ctrl}, "s.yaml")
