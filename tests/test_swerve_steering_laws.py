"""Steering rate limits inside the laws (issue 22, item 5): the steering wedges of
omnikin.control.swerve_capacity, the decoupled law's steerable blend and MPC's wedge rows, and
the module angles the closed loop hands to a controller."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import omnikin
from omnikin.control import ControlOutput
from omnikin.control.decoupled import DecoupledController
from omnikin.control.mpc import MPCController
from omnikin.control.swerve_capacity import steer_blend, steering_rows, wedge_slack
from omnikin.errors import SimulationError
from omnikin.formats.robot_file import load_robot
from omnikin.formats.scenario import load_scenario
from omnikin.kinematics.swerve import SwerveRobot
from omnikin.simulation.swerve_plant import simulate_swerve
from omnikin.targets import TrajectoryTarget

EXAMPLES = Path(omnikin.__file__).parent / "data" / "examples"
ROBOTS = EXAMPLES / "robots"
DT = 0.01
FIGURE_8 = TrajectoryTarget.from_expressions("sin(0.8*t)", "0.5*sin(1.6*t)", theta="0.8*t")


def _e(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def beyond(command, angles, reach) -> np.ndarray:
    """Each module's distance beyond its wedge [rad/s]: |u_i|·sin(max(0, Δ_i − h_i)), Δ_i the
    angle between u_i and the module's axis (mod π), shape (K, n)."""
    c = np.asarray(command).reshape(len(command), -1, 2)
    speed = np.hypot(c[..., 0], c[..., 1])
    off = np.abs((np.arctan2(c[..., 1], c[..., 0]) - angles + math.pi / 2) % math.pi - math.pi / 2)
    return speed * np.sin(np.clip(off - reach, 0.0, math.pi / 2))


# ---------------------------------------------------------------- the wedge


@pytest.mark.parametrize("a", [0.0, 0.7, -2.9, math.pi])
@pytest.mark.parametrize("h", [0.01, 0.3, 1.5])
def test_a_wedge_holds_the_directions_within_the_reach_and_no_others(a, h):
    w, on = steering_rows([a], [h])
    assert on.tolist() == [True, True]
    for d, inside in ((0.0, True), (0.999 * h, True), (-0.999 * h, True)):
        assert np.all(w @ (3.0 * _e(a + d)) >= 0.0) == inside
    for d in (1.001 * h, -1.001 * h, math.pi):
        assert not np.all(w @ _e(a + d) >= 0.0)
    assert np.allclose(np.linalg.norm(w, axis=1), 1.0)  # unit rows: W·u is a distance


def test_a_module_that_reaches_every_direction_has_no_wedge():
    w, on = steering_rows([0.0, 1.0], [math.pi / 2, math.inf])
    assert not on.any() and not w.any()


def test_the_flipped_wedge_is_taken_only_when_the_module_can_stop_in_time():
    back = np.array([-1.0, 0.0])
    w, _ = steering_rows([0.0], [0.1], desired=back, previous=[0.5, 0.0], flip_reach=1.0)
    assert np.all(w @ back >= 0.0)  # slow enough: it may reverse (speed negated, no turn)
    w, _ = steering_rows([0.0], [0.1], desired=back, previous=[5.0, 0.0], flip_reach=1.0)
    assert np.all(w @ np.array([1.0, 0.0]) >= 0.0)  # too fast: it slows along its axis first
    assert not np.all(w @ back >= 0.0)


def test_the_slack_is_a_fraction_of_the_limit_or_of_the_command():
    class Step:
        wheel_speed_limit = None

    assert wedge_slack(0.02, Step(), [3.0, 4.0, 0.0, 1.0]) == pytest.approx(0.1, rel=1e-15)
    assert wedge_slack(0.02, Step(), np.zeros(4)) == 1e-9  # never 0


# ---------------------------------------------------------------- the blend

pairs = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(
    n=st.integers(1, 4),
    data=st.data(),
    accel=st.one_of(st.none(), st.floats(1.0, 100.0)),
)
def test_the_blend_keeps_every_module_in_its_wedge_and_its_discs(n, data, accel):
    """Property: from a p and u inside both discs, the blend is inside them too, and inside
    every wedge widened by the slack (or u itself, r* = 0, when no blend fits)."""
    lim, dt = 10.0, 0.01
    p = 10.0 * np.array(data.draw(st.lists(pairs, min_size=2 * n, max_size=2 * n)))
    u = p + 10.0 * np.array(data.draw(st.lists(pairs, min_size=2 * n, max_size=2 * n)))
    p, u = (x.reshape(-1, 2) for x in (p, u))
    for x in (p, u):  # both inside the speed disc
        size = np.hypot(x[:, 0], x[:, 1])
        x *= np.minimum(1.0, lim / np.maximum(size, 1e-300))[:, None]
    if accel is not None:  # and u within one step of p
        d = u - p
        size = np.hypot(d[:, 0], d[:, 1])
        u = p + d * np.minimum(1.0, accel * dt / np.maximum(size, 1e-300))[:, None]
    angles = np.array(data.draw(st.lists(st.floats(-3.1, 3.1), min_size=n, max_size=n)))
    reach = np.array(data.draw(st.lists(st.floats(0.001, 1.6), min_size=n, max_size=n)))
    slack = 0.02 * lim
    out, r = steer_blend(u.ravel(), p.ravel(), angles, reach, slack, accel, dt)
    q = out.reshape(-1, 2)
    assert 0.0 <= r <= 1.0
    assert np.all(np.hypot(q[:, 0], q[:, 1]) <= lim * (1 + 1e-12))
    if accel is not None:
        assert np.all(np.hypot(*(q - p).T) <= accel * dt * (1 + 1e-9) + 1e-12)
    w, on = steering_rows(
        angles, reach, u.ravel(), p.ravel(), None if accel is None else accel * dt
    )
    if r > 0.0:
        assert np.all((w @ out)[on] >= -slack * (1 + 1e-9) - 1e-12)
    else:
        assert np.array_equal(out, u.ravel())
    if not on.any() or np.all((w @ u.ravel())[on] >= -slack):
        assert np.array_equal(out, u.ravel()) and r == 1.0  # a steerable command is kept


def test_the_blend_turns_a_moving_module_by_its_reach_and_keeps_its_speed():
    # moving along +x at 1, asked to go +y: it turns 0.1 rad and keeps going
    out, r = steer_blend([0.0, 1.0], [1.0, 0.0], [0.0], [0.1], 1e-12, None, 0.01)
    assert math.atan2(out[1], out[0]) == pytest.approx(0.1, abs=1e-9)
    assert r == pytest.approx(math.tan(0.1) / (1 + math.tan(0.1)), rel=1e-9)


# ---------------------------------------------------------------- the laws in the loop


class Recorder:
    """A law that records the module angles the loop hands it and holds a strafe."""

    def __init__(self):
        self.seen = []

    def start(self, robot, dt):
        return None

    def step(self, s, state):
        self.seen.append(None if s.module_angles is None else s.module_angles.copy())
        return ControlOutput(s.robot.body_wheel_speeds([0.0, 0.3, 0.2]), state)


def test_the_loop_hands_the_law_the_module_angles_the_plant_has():
    robot = SwerveRobot.square(0.3, radius=0.05, steering_rate_limit=3.0)
    law = Recorder()
    res = simulate_swerve(robot, law, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.5, DT)
    assert np.array_equal(np.array(law.seen), res.module_angles)
    assert np.abs(np.diff(res.module_angles, axis=0)).max() > 0  # they did turn

    law = Recorder()
    omnikin.simulate(omnikin.presets.three_omni(), law, (1.0, 0.0, 0.0), (0, 0, 0), 0.05, DT)
    assert law.seen and all(a is None for a in law.seen)  # not a swerve plant: nothing to say


def _eight(robot, law):
    from omnikin.kinematics.swerve_command import SwerveCommandModel

    model = SwerveCommandModel(robot)
    pose, vel = FIGURE_8.evaluate(np.arange(0.0, 10.0, DT))
    lim = 0.8 * max(model.command_peak(model.wheel_speeds(v, p[2])) for p, v in zip(pose, vel))
    x0 = tuple(pose[0])
    run = simulate_swerve(
        robot, law, FIGURE_8, x0, 5.0, DT, wheel_speed_limit=lim, wheel_acceleration_limit=10 * lim
    )
    return run, lim


def _rms(run) -> float:
    return math.sqrt(float(np.mean(run.error[:, 0] ** 2 + run.error[:, 1] ** 2)))


@pytest.mark.parametrize("name", ["swerve_square", "swerve_six_long"])
def test_the_decoupled_law_with_steering_asks_no_module_beyond_its_reach(name):
    robot = load_robot(ROBOTS / f"{name}.yaml", swerve=True)
    run, lim = _eight(robot, DecoupledController(steering=True))
    slack = 0.02 * lim
    out = beyond(run.command, run.module_angles, robot.steering_rate_limits * DT)
    assert out.max() <= slack * (1 + 1e-9)
    free, _ = _eight(robot, DecoupledController())
    # without it the law asks for directions the modules cannot reach in a step
    assert beyond(free.command, free.module_angles, robot.steering_rate_limits * DT).max() > (
        5 * slack
    )
    assert np.abs(run.error[-1, :2]).max() < 0.2  # still on the path


def test_mpc_with_steering_plans_within_the_reach_and_tracks_as_well():
    pytest.importorskip("osqp")
    robot = load_robot(ROBOTS / "swerve_six_long.yaml", swerve=True)
    on, lim = _eight(robot, MPCController(horizon=20, steering=True))
    off, _ = _eight(robot, MPCController(horizon=20))
    reach = robot.steering_rate_limits * DT
    b_on = beyond(on.command, on.module_angles, reach)
    b_off = beyond(off.command, off.module_angles, reach)
    # the QP's wedge holds to its tolerance; the share beyond the reach drops > 5x
    assert b_on.max() <= 0.02 * lim + 1e-3 * lim
    share_on = b_on.sum() / np.hypot(*on.command.reshape(-1, 2).T).sum()
    share_off = b_off.sum() / np.hypot(*off.command.reshape(-1, 2).T).sum()
    assert share_on < 0.2 * share_off
    assert _rms(on) <= 1.2 * _rms(off)
    assert (on.controller_flags != 2).all()


@pytest.mark.parametrize(
    "law",
    [DecoupledController(steering=True), MPCController(horizon=10, steering=True)],
    ids=["decoupled", "mpc"],
)
def test_steering_on_a_robot_without_a_rate_limit_changes_nothing(law):
    if isinstance(law, MPCController):
        pytest.importorskip("osqp")
    robot = SwerveRobot.square(0.3, radius=0.05)
    kw = dict(wheel_speed_limit=20.0, wheel_acceleration_limit=400.0)
    a = simulate_swerve(robot, law, FIGURE_8, (0.0, 0.0, 0.0), 2.0, DT, **kw)
    plain = type(law)(**{**law.__dict__, "steering": False})
    b = simulate_swerve(robot, plain, FIGURE_8, (0.0, 0.0, 0.0), 2.0, DT, **kw)
    assert np.array_equal(a.command, b.command)


@pytest.mark.parametrize("cls", [DecoupledController, MPCController])
@pytest.mark.parametrize(
    "field, value, message",
    [
        ("steering", "yes", "steering = 'yes'"),
        ("steering_slack", 0.0, "steering_slack = 0"),
        ("steering_slack", 2.0, "steering_slack = 2"),
    ],
)
def test_bad_steering_settings_are_refused(cls, field, value, message):
    with pytest.raises(SimulationError, match=message):
        cls(**{field: value})


def test_a_scenario_file_turns_the_steering_on(tmp_path):
    data = yaml.safe_load((EXAMPLES / "scenarios" / "swerve_square_eight.yaml").read_text())
    data["robot"] = str(ROBOTS / "swerve_square.yaml")
    data["controller"] = {"type": "decoupled", "steering": True, "steering_slack": 0.05}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data))
    scenario = load_scenario(path, swerve=True)
    assert scenario.controller == DecoupledController(steering=True, steering_slack=0.05)
