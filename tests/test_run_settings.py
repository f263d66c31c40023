"""``RunSettings`` (:mod:`omnikin.simulation.settings`): one checked value for the settings of a
run, taken by simulate, simulate_batch, physics.closed_loop, Scenario and studies — each value
validated once on the way in — and simulate_batch's argument order (targets, initial_poses)."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

import omnikin
from omnikin import RunSettings, SimulationError, presets
from omnikin.control import ExponentialController, PIController
from omnikin.formats.scenario import Scenario, scenario_from_mapping
from omnikin.simulation import batch, settings as settings_module
from omnikin.simulation.batch import simulate_batch
from omnikin.simulation.plant import IdealPlant
from omnikin.simulation.simulate import simulate
from omnikin.targets import StaticTarget

ROBOT = presets.four_mecanum()
LAW = ExponentialController(1.2)
#: two runs whose targets and initial poses differ, so a swap shows in every metric
TARGETS = np.array([[1.0, 0.5, 0.3], [-0.4, 2.0, -1.0]])
STARTS = np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 0.5]])

SCENARIO = {
    "robot": {"preset": "three_omni"},
    "controller": {"type": "exponential", "gain": 0.8},
    "target": {"type": "static", "x": 1.0, "y": 0.5, "theta_deg": 30},
    "initial_pose": {"x": 0, "y": 0, "theta_deg": 0},
    "duration": 2,
    "dt": 0.01,
    "wheel_speed_limit": 15,
    "wheel_acceleration_limit": 500,
    "motor_time_constant": 0.03,
}


@pytest.fixture
def counted(monkeypatch):
    """The calls of check_settings, the one function that validates the run settings."""
    calls = []
    real = settings_module.check_settings

    def counting(*args):
        calls.append(args)
        return real(*args)

    monkeypatch.setattr(settings_module, "check_settings", counting)
    return calls


# ------------------------------------------------------------------------------ the value
def test_settings_are_frozen_and_hold_floats():
    s = RunSettings(2, 1, wheel_speed_limit=30, wheel_acceleration_limit=400)
    assert (s.duration, s.dt, s.wheel_speed_limit, s.wheel_acceleration_limit) == (
        2.0,
        1.0,
        30.0,
        400.0,
    )
    assert all(type(v) is float for v in (s.duration, s.dt, s.wheel_speed_limit))
    assert s.integrator == "exact" and s.motor_time_constant is None
    assert (s.n_steps, s.time_grid().tolist()) == (2, [0.0, 1.0])
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.dt = 0.5  # type: ignore[misc]
    assert dataclasses.replace(s, dt=0.5).n_steps == 4
    assert RunSettings(2.0, 1.0, wheel_speed_limit=30.0, wheel_acceleration_limit=400.0) == s


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(duration=-1.0, dt=0.01), r"duration = -1\.0: must be > 0"),
        (dict(duration=1.0, dt=0.0), r"dt = 0\.0: must be > 0"),
        (dict(duration=1.0, dt=2.0), r"dt = 2\.0 s is longer than duration = 1\.0 s"),
        (dict(duration=math.nan, dt=0.01), r"duration = nan: must be a finite number"),
        (dict(duration=1e6, dt=1e-5), r"duration/dt = 1e\+11 steps; at most 10000000"),
        (dict(duration=1.0, dt=0.01, integrator="rk4"), r"integrator = 'rk4': must be one of"),
        (
            dict(duration=1.0, dt=0.01, wheel_speed_limit=-5.0),
            r"wheel_speed_limit = -5\.0: must be > 0",
        ),
        (
            dict(duration=1.0, dt=0.01, wheel_acceleration_limit=0.0),
            r"wheel_acceleration_limit = 0\.0: must be > 0",
        ),
        (
            dict(duration=1.0, dt=0.01, motor_time_constant=math.inf),
            r"motor_time_constant = inf: must be a finite number",
        ),
        (dict(duration="1", dt=0.01), r"duration = '1': must be a number"),
    ],
    ids=[
        "negative-duration",
        "zero-dt",
        "dt-over-duration",
        "nan-duration",
        "too-many-steps",
        "unknown-integrator",
        "negative-limit",
        "zero-acceleration",
        "infinite-lag",
        "text-duration",
    ],
)
def test_settings_refuse_what_cannot_run(kwargs, match):
    with pytest.raises(SimulationError, match=match):
        RunSettings(**kwargs)


# -------------------------------------------------------------------------------- simulate
def test_simulate_with_settings_is_the_keyword_form():
    kw = dict(
        integrator="euler",
        wheel_speed_limit=12.0,
        wheel_acceleration_limit=300.0,
        motor_time_constant=0.04,
    )
    target, x0 = (1.0, -0.5, 0.7), (0.0, 0.0, 0.0)
    a = simulate(ROBOT, LAW, target, x0, 3.0, 0.01, **kw)
    b = simulate(ROBOT, LAW, target, x0, settings=RunSettings(3.0, 0.01, **kw))
    for name in ("t", "pose", "error", "wheel_speeds", "saturation"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert b.integrator == "euler" and np.min(b.saturation) < 1.0  # the limits did act


@pytest.mark.parametrize(
    "call, match",
    [
        (
            lambda: simulate(ROBOT, LAW, (1, 0, 0), (0, 0, 0), 1.0, settings=RunSettings(1, 0.1)),
            r"settings and duration: give the run settings once",
        ),
        (
            lambda: simulate(
                ROBOT, LAW, (1, 0, 0), (0, 0, 0), settings=RunSettings(1, 0.1), integrator="euler"
            ),
            r"settings and integrator: give the run settings once",
        ),
        (
            lambda: simulate(ROBOT, LAW, (1, 0, 0), (0, 0, 0), settings=(1.0, 0.1)),
            r"settings = a list of 2 entries: must be an omnikin.RunSettings",
        ),
        (
            lambda: simulate(ROBOT, LAW, (1, 0, 0), (0, 0, 0), 1.0),
            r"dt: missing; give duration and dt \[s\], or settings=RunSettings",
        ),
        (
            lambda: simulate(ROBOT, LAW, (1, 0, 0), (0, 0, 0)),
            r"duration and dt: missing",
        ),
    ],
    ids=["duration-twice", "integrator-twice", "not-settings", "no-dt", "nothing"],
)
def test_simulate_refuses_settings_given_twice_or_not_at_all(call, match):
    with pytest.raises(SimulationError, match=match):
        call()


def test_the_keyword_form_validates_once(counted):
    simulate(ROBOT, LAW, (1, 0, 0), (0, 0, 0), 0.5, 0.01, wheel_speed_limit=20.0)
    assert len(counted) == 1


def test_settings_are_not_validated_again_below_the_entry_point(counted):
    s = RunSettings(0.5, 0.01, wheel_speed_limit=20.0)
    assert len(counted) == 1
    simulate(ROBOT, LAW, (1, 0, 0), (0, 0, 0), settings=s)
    simulate_batch(ROBOT, LAW, targets=TARGETS, initial_poses=STARTS, settings=s)
    simulate_batch(ROBOT, LAW, targets=TARGETS, initial_poses=STARTS, settings=s, backend="general")
    assert len(counted) == 1


def test_the_ideal_plant_takes_the_settings():
    s = RunSettings(1.0, 0.1, integrator="euler", motor_time_constant=0.2)
    a = IdealPlant.from_settings(ROBOT, (0, 0, 0), s)
    b = IdealPlant(ROBOT, (0, 0, 0), dt=0.1, integrator="euler", motor_time_constant=0.2)
    u = ROBOT.wheel_speeds([0.4, 0.1, 0.3], 0.0)
    for _ in range(5):
        a.apply(u)
        b.apply(u)
    np.testing.assert_array_equal(a.pose(), b.pose())


# ----------------------------------------------------------------------- simulate_batch
def _no_warnings(call):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return call()


def test_batch_keyword_order_matches_simulate_run_by_run():
    s = RunSettings(4.0, 0.01, wheel_speed_limit=25.0)
    res = _no_warnings(
        lambda: simulate_batch(
            ROBOT, LAW, targets=TARGETS, initial_poses=STARTS, settings=s, backend="numpy"
        )
    )
    np.testing.assert_array_equal(res.targets, TARGETS)
    np.testing.assert_array_equal(res.initial_poses, STARTS)
    for i in range(2):
        one = simulate(ROBOT, LAW, StaticTarget(tuple(TARGETS[i])), STARTS[i], settings=s)
        np.testing.assert_allclose(res.final_error[i], one.error[-1], rtol=0, atol=1e-12)
    assert (res.duration, res.dt, res.wheel_speed_limit) == (4.0, 0.01, 25.0)


def test_batch_old_positional_order_warns_and_keeps_its_meaning():
    new = simulate_batch(
        ROBOT, LAW, targets=TARGETS, initial_poses=STARTS, duration=2.0, dt=0.01, backend="numpy"
    )
    with pytest.warns(
        DeprecationWarning,
        match=r"passing the poses by position is deprecated .* name them: "
        r"simulate_batch\(robot, controller, targets=\.\.\., initial_poses=\.\.\.",
    ):
        old = simulate_batch(ROBOT, LAW, STARTS, TARGETS, 2.0, 0.01, backend="numpy")
    np.testing.assert_array_equal(old.initial_poses, STARTS)  # first positional: the poses
    np.testing.assert_array_equal(old.final_error, new.final_error)
    with pytest.warns(DeprecationWarning):  # poses by position, the rest by keyword
        mixed = simulate_batch(ROBOT, LAW, STARTS, targets=TARGETS, duration=2.0, dt=0.01)
    np.testing.assert_allclose(mixed.final_error, new.final_error, rtol=0, atol=1e-12)


def test_batch_warning_points_at_the_caller():
    with pytest.warns(DeprecationWarning) as record:
        simulate_batch(ROBOT, LAW, STARTS, TARGETS, 0.1, 0.01, backend="numpy")
    assert record[0].filename == __file__


@pytest.mark.parametrize(
    "call, error, match",
    [
        (
            lambda: simulate_batch(ROBOT, LAW, STARTS, initial_poses=STARTS, duration=1, dt=0.1),
            TypeError,
            r"got multiple values for argument 'initial_poses'",
        ),
        (
            lambda: simulate_batch(ROBOT, LAW, STARTS, TARGETS, 1.0, 0.1, 3),
            TypeError,
            r"takes at most 6 positional arguments \(7 given\)",
        ),
        (
            lambda: simulate_batch(ROBOT, LAW, targets=TARGETS, settings=RunSettings(1, 0.1)),
            SimulationError,
            r"initial_poses: missing; call simulate_batch\(robot, controller, targets=",
        ),
        (
            lambda: simulate_batch(
                ROBOT,
                LAW,
                targets=TARGETS,
                initial_poses=STARTS,
                settings=RunSettings(1, 0.1),
                wheel_speed_limit=3.0,
            ),
            SimulationError,
            r"settings and wheel_speed_limit: give the run settings once",
        ),
    ],
    ids=["twice", "too-many", "no-poses", "settings-twice"],
)
def test_batch_refuses_ambiguous_calls(call, error, match):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        with pytest.raises(error, match=match):
            call()


def test_batch_module_reads_check_plan_run_collect():
    import inspect

    body = inspect.getsource(batch.simulate_batch).split('"""')[-1]
    assert len(body.strip().splitlines()) < 45
    for step in ("run_settings(", "check_options(", "plan_batch(", "run_plan(", "collect("):
        assert step in body, step
    from omnikin.simulation.batch import BatchResult  # the old import path

    assert BatchResult.__module__ == "omnikin.simulation.batch_result"


# ----------------------------------------------------------------------------- Scenario
def test_a_scenario_file_validates_its_settings_once(counted):
    sc = scenario_from_mapping(SCENARIO, "s.yaml")
    sc.run()
    assert len(counted) == 1
    assert sc.settings == RunSettings(
        2.0, 0.01, wheel_speed_limit=15.0, wheel_acceleration_limit=500.0, motor_time_constant=0.03
    )
    assert (sc.duration, sc.dt, sc.wheel_speed_limit, sc.motor_time_constant) == (
        2.0,
        0.01,
        15.0,
        0.03,
    )


def test_a_scenario_in_python_validates_its_settings_once(counted):
    sc = Scenario(ROBOT, LAW, StaticTarget((1.0, 0.0, 0.0)), (0.0, 0.0, 0.0), 1.0, 0.01)
    sc.run()
    assert len(counted) == 1


def test_a_scenario_takes_settings_and_replace_changes_them():
    s = RunSettings(1.0, 0.01, wheel_speed_limit=10.0)
    sc = Scenario(ROBOT, LAW, StaticTarget((1.0, 0.0, 0.0)), (0.0, 0.0, 0.0), settings=s)
    assert sc.settings is s
    a = dataclasses.replace(sc, dt=0.02)
    assert a.settings == RunSettings(1.0, 0.02, wheel_speed_limit=10.0)
    b = dataclasses.replace(sc, wheel_speed_limit=None)  # None is a value: no limit
    assert b.settings.wheel_speed_limit is None
    assert dataclasses.replace(sc, controller=PIController(0.8, 0.4)).settings is s
    np.testing.assert_array_equal(
        sc.run().pose,
        simulate(
            ROBOT, LAW, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1.0, 0.01, wheel_speed_limit=10.0
        ).pose,
    )


def test_a_scenario_file_names_the_field_of_bad_settings():
    with pytest.raises(
        omnikin.ConfigError, match=r"s\.yaml: dt: duration/dt = 1e\+11 steps; at most 10000000"
    ):
        scenario_from_mapping({**SCENARIO, "duration": 100, "dt": 1e-9}, "s.yaml")
    with pytest.raises(omnikin.ConfigError, match=r"s\.yaml: wheel_speed_limit = -2: must be > 0"):
        scenario_from_mapping({**SCENARIO, "wheel_speed_limit": -2}, "s.yaml")


# -------------------------------------------------------------------------------- studies
def test_a_study_runs_with_its_scenarios_settings(counted, tmp_path):
    from omnikin.study import run_study, study_from_mapping

    study = study_from_mapping(
        {
            "scenario": {**SCENARIO, "motor_time_constant": None, "wheel_acceleration_limit": None},
            "parameters": {"controller.gain": {"linspace": [0.5, 2.0, 3]}},
        }
    )
    n_parse = len(counted)
    assert study.base.settings.wheel_speed_limit == 15.0
    run = run_study(study, tmp_path / "out")
    # the worker reads the base scenario once (as a Dask worker would), then every chunk and
    # case runs with its settings: no check per run
    assert len(counted) - n_parse <= 1
    assert run.n_failed == 0 and study.n_cases == 3


def test_a_batch_result_and_a_study_carry_their_settings():
    s = RunSettings(1.0, 0.01, integrator="euler", wheel_speed_limit=9.0, motor_time_constant=0.1)
    res = simulate_batch(ROBOT, LAW, targets=TARGETS, initial_poses=STARTS, settings=s)
    assert res.settings == s
    from omnikin.study import study_from_mapping

    study = study_from_mapping(
        {"scenario": SCENARIO, "parameters": {"controller.gain": {"grid": [1.0, 2.0]}}}
    )
    assert study.settings is study.base.settings and study.n_steps == 200


# -------------------------------------------------------------------------------- physics
def test_the_physics_loop_takes_the_settings(counted):
    pytest.importorskip("mujoco")
    from omnikin.physics import closed_loop, load_model

    model = load_model(presets.three_omni())
    target, x0 = StaticTarget((0.3, 0.1, 0.2)), (0.0, 0.0, 0.0)
    s = RunSettings(0.3, 0.01, wheel_speed_limit=8.0)
    n = len(counted)
    a = closed_loop(model, LAW, target, x0, settings=s)
    assert len(counted) == n  # not checked again
    b = closed_loop(model, LAW, target, x0, 0.3, 0.01, wheel_speed_limit=8.0)
    np.testing.assert_array_equal(a.pose, b.pose)
    assert a.integrator == "mujoco" and np.max(np.abs(a.wheel_speeds)) <= 8.0 + 1e-12
    with pytest.raises(SimulationError, match=r"motor_time_constant and settings.integrator do"):
        closed_loop(
            model, LAW, target, x0, settings=dataclasses.replace(s, motor_time_constant=0.1)
        )
