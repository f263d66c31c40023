"""Study files → cases: the schema, stable case ids (canonical hashing), seeded draws, chunking by
robot, the cost bound, and every bad input refused with the file, the field and what was
expected."""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnikin import ConfigError, SimulationError
from omnikin.study import (
    canonical_json,
    case_id,
    check_cost,
    load_study,
    study_from_mapping,
    top_speed_slowest,
)

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "studies" / "four_wheel_design.yaml"


def base_scenario(**extra) -> dict:
    data = {
        "robot": {"preset": "four_mecanum"},
        "controller": {"type": "exponential", "gain": 1.0},
        "target": {"type": "static", "x": 1.0, "y": 0.5, "theta_deg": 30},
        "initial_pose": {"x": 0, "y": 0, "theta_deg": 0},
        "duration": 4,
        "dt": 0.01,
        "wheel_speed_limit": 40,
    }
    data.update(extra)
    return data


def study(parameters, **extra):
    data = {"scenario": base_scenario(), "parameters": parameters}
    data.update(extra)
    return study_from_mapping(data, "s.yaml")


BETA = {"grid": [30, 45], "signs": [-1, 1, -1, 1]}


# ------------------------------------------------------------------------------ case generation
def test_cases_are_the_grid_product_first_parameter_slowest():
    s = study({"wheels[*].beta_deg": BETA, "controller.gain": {"linspace": [0.5, 2.0, 4]}})
    assert s.n_cases == len(s.cases) == 8
    got = [(c.params["wheels[*].beta_deg"], c.params["controller.gain"]) for c in s.cases]
    assert got == list(itertools.product([30.0, 45.0], np.linspace(0.5, 2.0, 4).tolist()))
    assert [c.index for c in s.cases] == list(range(8))
    assert len({c.id for c in s.cases}) == 8


def test_same_file_gives_the_same_cases_and_ids(tmp_path):
    a, b = load_study(EXAMPLE), load_study(EXAMPLE)
    assert [(c.id, c.params) for c in a.cases] == [(c.id, c.params) for c in b.cases]
    assert [ch.id for ch in a.chunks] == [ch.id for ch in b.chunks]
    assert a.fingerprint == b.fingerprint
    # the file's comments and layout are not part of it; its content is
    text = EXAMPLE.read_text()
    (tmp_path / "copy.yaml").write_text(
        "# another comment\n"
        + text.replace(
            "../robots/four_mecanum.yaml", str(ROOT / "examples" / "robots" / "four_mecanum.yaml")
        )
    )
    assert load_study(tmp_path / "copy.yaml").fingerprint == a.fingerprint
    (tmp_path / "edit.yaml").write_text(
        text.replace("wheel_speed_limit: 20", "wheel_speed_limit: 21").replace(
            "../robots/four_mecanum.yaml", str(ROOT / "examples" / "robots" / "four_mecanum.yaml")
        )
    )
    assert load_study(tmp_path / "edit.yaml").fingerprint != a.fingerprint


def test_the_studys_fast_ids_are_case_id_of_each_case():
    s = study(
        {
            "wheels[*].beta_deg": BETA,
            "initial_pose.x": {"grid": [-0.0, 1e-300, 1 / 3]},
            "initial_pose.theta_deg": {"normal": [0, 30]},
        },
        samples=7,
        seed=9,
    )
    assert [c.id for c in s.cases] == [case_id(c.params) for c in s.cases]
    assert s.values.shape == (2 * 3 * 7, 3) and not s.values.flags.writeable


def test_case_id_is_sha256_of_the_canonical_parameters():
    params = {"wheels[*].beta_deg": 45, "controller.gain": 0.5}
    text = 'omnikin-case/1:{"controller.gain":0.5,"wheels[*].beta_deg":45.0}'
    assert case_id(params) == hashlib.sha256(text.encode()).hexdigest()[:16]


def test_ids_do_not_depend_on_the_order_of_the_parameters_in_the_file():
    a = study({"wheels[*].beta_deg": BETA, "controller.gain": {"grid": [1, 2]}})
    b = study({"controller.gain": {"grid": [1, 2]}, "wheels[*].beta_deg": BETA})
    assert {c.id: c.params for c in a.cases} == {c.id: dict(c.params) for c in b.cases}


names = st.text(alphabet="abcxyz_.[]*0123", min_size=1, max_size=12)
values = st.floats(allow_nan=False, allow_infinity=False, width=64)


@given(st.dictionaries(names, values, min_size=1, max_size=6), st.randoms())
def test_canonical_hash_ignores_insertion_order(params, rnd):
    keys = list(params)
    rnd.shuffle(keys)
    assert case_id({k: params[k] for k in keys}) == case_id(params)
    assert json.loads(canonical_json(params)) == {k: v + 0.0 for k, v in params.items()}


@given(st.dictionaries(names, st.integers(-(10**6), 10**6), min_size=1, max_size=5))
def test_integers_and_equal_floats_and_signed_zeros_are_one_case(params):
    as_float = {k: float(v) for k, v in params.items()}
    assert case_id(params) == case_id(as_float)
    zero = {k: (-0.0 if v == 0 else v) for k, v in as_float.items()}
    assert case_id(zero) == case_id(as_float)


@given(st.dictionaries(names, values, min_size=1, max_size=5), st.data())
def test_a_changed_value_changes_the_id(params, data):
    key = data.draw(st.sampled_from(sorted(params)))
    new = data.draw(values.filter(lambda v: v + 0.0 != params[key] + 0.0))
    assert case_id({**params, key: new}) != case_id(params)


def test_seeded_draws_are_reproducible_and_independent_of_other_parameters():
    rand = {"initial_pose.theta_deg": {"uniform": [-90, 90]}}
    a = study({**rand, "controller.gain": {"grid": [1, 2]}}, samples=5, seed=3)
    b = study(rand, samples=5, seed=3)
    c = study(rand, samples=5, seed=4)
    draws_a = [x.params["initial_pose.theta_deg"] for x in a.cases]
    draws_b = [x.params["initial_pose.theta_deg"] for x in b.cases]
    assert draws_a == draws_b * 2  # every grid point sees the same draws
    assert draws_b != [x.params["initial_pose.theta_deg"] for x in c.cases]
    assert all(-90 <= v <= 90 for v in draws_b)
    n = study({"initial_pose.x": {"normal": [0.5, 0.1]}}, samples=4000, seed=1)
    xs = np.array([x.params["initial_pose.x"] for x in n.cases])
    assert abs(xs.mean() - 0.5) < 5 * 0.1 / math.sqrt(4000) and abs(xs.std() - 0.1) < 0.01


def test_chunks_group_one_robot_each_and_cover_every_case_once():
    s = study(
        {
            "wheels[*].beta_deg": BETA,
            "controller.gain": {"linspace": [0.5, 2.0, 5]},
            "initial_pose.x": {"grid": [0, 1]},
        },
        chunk_size=4,
    )
    covered = sorted(i for ch in s.chunks for i in ch.cases)
    assert covered == list(range(s.n_cases))
    for ch in s.chunks:
        assert len(ch.cases) <= 4
        assert len({s.cases[i].params["wheels[*].beta_deg"] for i in ch.cases}) == 1
    assert [len(ch.cases) for ch in s.chunks] == [4, 4, 2, 4, 4, 2]
    assert len({ch.id for ch in s.chunks}) == len(s.chunks)


def test_physics_plant_defaults_to_one_case_per_chunk():
    s = study({"controller.gain": {"grid": [1, 2, 3]}}, plant={"type": "physics", "rollers": 8})
    assert s.plant == "physics" and s.physics == {"rollers": 8}
    assert [len(ch.cases) for ch in s.chunks] == [1, 1, 1]


def test_cost_estimate_is_cases_times_steps_times_wheels():
    s = study({"controller.gain": {"linspace": [0.5, 2.0, 10]}})
    assert s.n_steps == 400
    assert check_cost(s) == s.cost == 10 * 400 * 4
    with pytest.raises(
        SimulationError,
        match=r"s.yaml: 10 cases x 400 steps x 4 wheels = "
        r"1.6e\+04 wheel-steps: above the budget of 1e\+04",
    ):
        check_cost(s, budget=1e4)
    with pytest.raises(SimulationError, match=r"10 cases: more than --max-cases 9 \(estimate"):
        check_cost(s, max_cases=9)


def test_top_speed_slowest_is_the_slowest_direction_of_a_dense_search():
    s = study({"wheels[*].beta_deg": {"grid": [20, 45, 70], "signs": [-1, 1, -1, 1]}})
    from omnikin.study.parameters import case_robot

    for c in s.cases:
        robot = case_robot(s.base.robot, c.params, s.parameters)
        speed, angle = top_speed_slowest(robot, 40.0)
        d = np.array([math.cos(angle), math.sin(angle)])
        u = robot.body_jacobian[:, :2] @ (speed * d)
        assert abs(np.abs(u).max() - 40.0) < 1e-12 * 40  # a wheel at the limit
        phi = np.linspace(0, 2 * np.pi, 20001)
        dirs = np.column_stack([np.cos(phi), np.sin(phi)])
        top = 40.0 / np.abs(dirs @ robot.body_jacobian[:, :2].T).max(axis=1)
        assert top.min() >= speed * (1 - 1e-12)
        assert top.min() <= speed * (1 + 1e-6)
        beta = math.radians(c.params["wheels[*].beta_deg"])
        assert speed == pytest.approx(40.0 * 0.05 * math.cos(beta), rel=1e-12)


def test_study_robot_replaces_the_scenarios_and_scenario_files_are_relative(tmp_path):
    (tmp_path / "sc").mkdir()
    (tmp_path / "sc" / "base.yaml").write_text(
        "robot: {preset: three_omni}\ncontroller: {type: pi, kp: 1, ki: 0.2}\n"
        "target: {type: static, x: 1, y: 0, theta_deg: 0}\ninitial_pose: {x: 0, y: 0}\n"
        "duration: 2\ndt: 0.01\n"
    )
    (tmp_path / "a.yaml").write_text(
        "scenario: sc/base.yaml\nparameters:\n  controller.kp: {grid: [1, 2]}\n"
    )
    (tmp_path / "b.yaml").write_text(
        "scenario: sc/base.yaml\nrobot: {preset: six_omni}\n"
        "parameters:\n  controller.ki: {grid: [0, 0.5]}\n"
    )
    assert load_study(tmp_path / "a.yaml").base.robot.n_wheels == 3
    assert load_study(tmp_path / "b.yaml").base.robot.n_wheels == 6


# ------------------------------------------------------------------------------- bad input
BAD = [
    (
        "unknown",
        {"parameters": {"wheels[*].colour": {"grid": [1]}}},
        r"s.yaml: parameters.wheels\[\*\].colour: unknown wheel field 'colour'",
    ),
    (
        "unknown-name",
        {"parameters": {"payload": {"grid": [1]}}},
        r"parameters.payload: unknown parameter; accepted: wheels\[i\]",
    ),
    (
        "noise-by-scenario-key",
        {"parameters": {"sensor_noise.position": {"grid": [0.01]}}},
        r"parameters.sensor_noise.position: sensor_noise: sensor noise is varied by its scenario "
        r"key: sensors.<sensor>.<field> \(the scenario's keys, e.g. sensors.encoders.noise",
    ),
    (
        "slip-unknown",
        {"parameters": {"slip.ratio": {"grid": [0.1]}}},
        r"parameters.slip.ratio: unknown slip parameter; accepted: slip.traction_limit, "
        r"slip.events\[i\].<field>",
    ),
    (
        "sensors-without-estimator",
        {"parameters": {"sensors.encoders.noise": {"grid": [0.01]}}},
        r"parameters.sensors.encoders.noise: sensors.\* varies what the estimator sees: the base "
        r"scenario needs an estimator:",
    ),
    (
        "no-slip-event",
        {"parameters": {"slip.events[0].fraction": {"grid": [0.1]}}},
        r"slip.events\[0\].fraction: varies a slip event: the base scenario has none",
    ),
    (
        "wheel-index",
        {"parameters": {"wheels[4].x": {"grid": [1]}}},
        r"the base robot has 4 wheels \(wheels\[0\] .. wheels\[3\]\)",
    ),
    (
        "wrong-gain",
        {"parameters": {"controller.kp": {"grid": [1]}}},
        r"parameters.controller.kp: the base scenario's controller is model-based",
    ),
    (
        "empty-grid",
        {"parameters": {"controller.gain": {"grid": []}}},
        r"parameters.controller.gain.grid = .*: must have at least 1 entries, has 0",
    ),
    (
        "repeated",
        {"parameters": {"controller.gain": {"grid": [1, 2, 1.0]}}},
        r"grid\[2\] = 1.0: repeats parameters.controller.gain.grid\[0\]",
    ),
    (
        "huge-linspace",
        {"parameters": {"controller.gain": {"linspace": [1, 2, 10**9]}}},
        r"linspace\[2\] = 1000000000: must be between 1 and 100000",
    ),
    (
        "huge-product",
        {
            "parameters": {
                "controller.gain": {"linspace": [1, 2, 100000]},
                "initial_pose.x": {"linspace": [0, 1, 1000]},
            }
        },
        r"s.yaml: 100000 \(controller.gain\) x 1000 \(initial_pose.x\) = 100000000 cases: more "
        r"than the 10000000 accepted",
    ),
    ("no-parameters", {"parameters": {}}, r"parameters: lists no parameter to vary"),
    (
        "two-kinds",
        {"parameters": {"controller.gain": {"grid": [1], "uniform": [0, 1]}}},
        r"give exactly one of grid, linspace, uniform, normal \(found grid, uniform\)",
    ),
    (
        "overlap",
        {"parameters": {"wheels[*].beta_deg": BETA, "wheels[2].beta_deg": {"grid": [5]}}},
        r"wheels\[2\].beta_deg: sets wheels\[2\].beta_deg, which wheels\[\*\].beta_deg sets too",
    ),
    (
        "signs-length",
        {"parameters": {"wheels[*].x": {"grid": [0.2], "signs": [1, -1]}}},
        r"wheels\[\*\].x.signs = .*: must have at least 4 entries, has 2",
    ),
    (
        "signs-value",
        {"parameters": {"wheels[*].x": {"grid": [0.2], "signs": [1, 2, 1, 1]}}},
        r"signs\[1\] = 2: must be 1 or -1",
    ),
    (
        "radius-sign",
        {"parameters": {"wheels[*].radius": {"grid": [0.05], "signs": [1, 1, 1, -1]}}},
        r"a radius takes no signs",
    ),
    (
        "radius",
        {"parameters": {"wheels[1].radius": {"grid": [0.05, -0.05]}}},
        r"grid\[1\] = -0.05: must be > 0",
    ),
    (
        "no-seed",
        {"parameters": {"controller.gain": {"uniform": [1, 2]}}, "samples": 3},
        r"missing required key 'seed' \(the parameters controller.gain are random\)",
    ),
    (
        "samples-grid",
        {"parameters": {"controller.gain": {"grid": [1]}}, "samples": 3},
        r"samples: only with random parameters",
    ),
    (
        "uniform",
        {"parameters": {"controller.gain": {"uniform": [2, 1]}}, "samples": 2, "seed": 0},
        r"gain.uniform: \[low, high\] = \[2, 1\]: low must be below high",
    ),
    (
        "sigma",
        {"parameters": {"initial_pose.x": {"normal": [0, 0]}}, "samples": 2, "seed": 0},
        r"normal\[1\] = 0: sigma must be > 0",
    ),
    (
        "seed",
        {"parameters": {"initial_pose.x": {"normal": [0, 1]}}, "samples": 2, "seed": 1.5},
        r"seed = 1.5: must be a whole number",
    ),
    (
        "metric",
        {"parameters": {"controller.gain": {"grid": [1]}}, "metrics": ["speed"]},
        r"metrics\[0\] = 'speed': must be one of: settling_time",
    ),
    (
        "pareto",
        {
            "parameters": {"controller.gain": {"grid": [1]}},
            "metrics": ["iae"],
            "summary": {"pareto": ["iae", "overshoot"]},
        },
        r"summary.pareto\[1\] = 'overshoot': must be one of: iae",
    ),
    (
        "plant",
        {"parameters": {"controller.gain": {"grid": [1]}}, "plant": "mujoco"},
        r"plant = 'mujoco': must be one of: ideal, physics",
    ),
    (
        "physics-setting",
        {
            "parameters": {"controller.gain": {"grid": [1]}},
            "plant": {"type": "physics", "roller_count": 3},
        },
        r"plant.roller_count: unknown key",
    ),
    (
        "physics-value",
        {
            "parameters": {"controller.gain": {"grid": [1]}},
            "plant": {"type": "physics", "rollers": 1},
        },
        r"plant: rollers = 1: must be a whole number from",
    ),
    (
        "key",
        {"parameters": {"controller.gain": {"grid": [1]}}, "sample": 3},
        r"s.yaml: sample: unknown key; expected one of: chunk_size, metrics",
    ),
]


@pytest.mark.parametrize("extra, match", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_study_is_refused_naming_the_field(extra, match):
    data = {"scenario": base_scenario()}
    data.update(copy.deepcopy(extra))
    with pytest.raises(ConfigError, match=match):
        study_from_mapping(data, "s.yaml")


def test_target_parameters_need_a_static_target():
    data = {
        "scenario": base_scenario(target={"type": "trajectory", "x": "cos(t)", "y": "sin(t)"}),
        "parameters": {"target.x": {"grid": [1.0]}},
    }
    with pytest.raises(
        ConfigError,
        match=r"target.x: target.\* varies a static target; the "
        r"base scenario's target moves",
    ):
        study_from_mapping(data, "s.yaml")


def test_top_speed_needs_a_wheel_speed_limit():
    sc = base_scenario()
    del sc["wheel_speed_limit"]
    data = {
        "scenario": sc,
        "parameters": {"controller.gain": {"grid": [1]}},
        "metrics": ["iae", "top_speed_slowest"],
    }
    with pytest.raises(
        ConfigError,
        match=r"metrics\[1\] = 'top_speed_slowest': needs the "
        r"scenario's wheel_speed_limit",
    ):
        study_from_mapping(data, "s.yaml")
    del data["metrics"]
    assert "top_speed_slowest" not in study_from_mapping(data, "s.yaml").metrics


def test_physics_plant_checks_dt_and_motor_lag():
    data = {
        "scenario": base_scenario(dt=0.003),
        "parameters": {"controller.gain": {"grid": [1]}},
        "plant": "physics",
    }
    with pytest.raises(
        ConfigError,
        match=r"dt = 0.003 s must be a whole multiple of the "
        r"physics timestep 0.002 s",
    ):
        study_from_mapping(data, "s.yaml")
    data["scenario"] = base_scenario(motor_time_constant=0.05)
    with pytest.raises(ConfigError, match=r"motor_time_constant does not apply"):
        study_from_mapping(data, "s.yaml")


def test_a_bad_scenario_is_reported_with_its_field(tmp_path):
    with pytest.raises(ConfigError, match=r"s.yaml: scenario: .*missing.yaml: cannot read"):
        study_from_mapping({"scenario": "missing.yaml", "parameters": {}}, "s.yaml", tmp_path)
    with pytest.raises(ConfigError, match=r"s.yaml: scenario: dt = -1: must be > 0"):
        study_from_mapping(
            {"scenario": base_scenario(dt=-1), "parameters": {"controller.gain": {"grid": [1]}}},
            "s.yaml",
        )
    sc = base_scenario()
    del sc["robot"]
    with pytest.raises(ConfigError, match=r"the scenario names no robot: give robot:"):
        study_from_mapping({"scenario": sc, "parameters": {}}, "s.yaml")


def test_example_study_file_loads():
    s = load_study(EXAMPLE)
    assert s.n_cases == 7 * 5 * 3 * 3 and len(s.chunks) == 7 * 5 * 3
    assert s.pareto == ("top_speed_slowest", "mean_error")


def test_a_scenario_with_sensors_but_no_estimator_is_refused_before_any_case_runs():
    data = {
        "scenario": base_scenario(sensors={"gyro": {"noise_density": 2e-4}}, seed=1),
        "parameters": {"controller.gain": {"grid": [1]}},
    }
    with pytest.raises(
        ConfigError,
        match=r"s.yaml: scenario: sensors/slip_detector given "
        r"without an estimator: pass estimator=",
    ):
        study_from_mapping(data, "s.yaml")
