"""Sensing and slip studies: parameters named by the scenario's sensing keys, each case equal (bit
for bit) to omnikin.simulate of that case with its sensors, estimator, slip detector and injected
slip; sensor seeds derived from the study seed and the case id (distinct per case, the same
whatever the chunking); estimation metrics on the true pose; studies of any registered law (MPC,
decoupled); every refusal named; progress lines when stderr is no terminal."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import omnikin
from omnikin import ConfigError, SimulationError
from omnikin.cli import main
from omnikin.control.mpc import MPCController
from omnikin.sensing import Gyro, KalmanFilter, PoseSensor, Sensors, SlipDetector, WheelEncoders
from omnikin.simulation.plant import PlantImperfections, SlipEvent
from omnikin.study import check_cost, load_study, run_study, study_from_mapping
from omnikin.study.execute import chunk_payload, chunk_table, chunk_task, run_chunk

from test_study_run import equal_tables

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "studies" / "ekf_robustness.yaml"


def sensing_scenario(**extra) -> dict:
    data = {
        "robot": {"preset": "four_mecanum"},
        "controller": {"type": "exponential", "gain": 2.0},
        "target": {"type": "trajectory", "x": "0.5*sin(t)", "y": "0.5 - 0.5*cos(t)"},
        "initial_pose": {"x": 0, "y": 0, "theta_deg": 0},
        "duration": 2.5,
        "dt": 0.01,
        "wheel_speed_limit": 40,
        "sensors": {
            "encoders": {"counts_per_revolution": 2048},
            "gyro": {"noise_density": 2e-4, "bias": 2e-3},
            "pose": {"rate": 10, "latency": 0.05},
        },
        "estimator": {"type": "ekf"},
        "slip_detector": {"threshold": 0.15, "hold_time": 0.05, "window": 0.1},
        "slip": {"events": [{"wheel": 2, "start": 1.0, "duration": 0.4, "fraction": 0.2}]},
    }
    data.update(extra)
    return data


def sensing_study(**extra):
    data = {
        "scenario": sensing_scenario(),
        "parameters": {
            "sensors.encoders.noise": {"grid": [0.0, 2e-3]},
            "slip.events[0].fraction": {"grid": [0.1, 0.5]},
            "initial_pose.x": {"uniform": [-0.05, 0.05]},
        },
        "samples": 2,
        "seed": 3,
    }
    data.update(extra)
    return study_from_mapping(data, "sensing.yaml")


@pytest.fixture(scope="module")
def sensing_run(tmp_path_factory):
    s = sensing_study()
    return s, run_study(s, tmp_path_factory.mktemp("sensing") / "out")


def seed_of(study_seed: int, cid: str) -> int:
    """The documented derivation, written out: 53 bits of SHA-256."""
    text = f"omnikin-sensor-seed/1:{study_seed}:{cid}".encode()
    return int.from_bytes(hashlib.sha256(text).digest()[:8], "big") >> 11


def test_each_sensing_case_equals_simulate_of_that_case_bit_for_bit(sensing_run):
    s, run = sensing_run
    t = run.table
    assert s.engine == "sensing" and s.n_cases == 8 and t["status"].tolist() == ["ok"] * 8
    assert [c.id for c in s.cases] == [str(x) for x in t["case_id"]]
    for i, case in enumerate(s.cases):
        p = case.params
        assert t["sensor_seed"][i] == seed_of(3, case.id)
        sensors = Sensors(
            encoders=WheelEncoders(2048, noise=p["sensors.encoders.noise"]),
            gyro=Gyro(noise_density=2e-4, bias=2e-3),
            pose=PoseSensor(rate=10.0, latency=0.05),
            seed=seed_of(3, case.id),
        )
        imp = PlantImperfections(
            slip_events=(
                SlipEvent(wheel=2, start=1.0, duration=0.4, fraction=p["slip.events[0].fraction"]),
            )
        )
        res = omnikin.simulate(
            s.base.robot,
            s.base.controller,
            s.base.target,
            (p["initial_pose.x"], 0.0, 0.0),
            2.5,
            0.01,
            wheel_speed_limit=40.0,
            sensors=sensors,
            estimator=KalmanFilter(),
            slip_detector=SlipDetector(0.15, 0.05, 0.1),
            imperfections=imp,
        )
        m = res.metrics()  # the tracking metrics: on the TRUE pose
        assert t["iae"][i] == m.iae and t["settling_time"][i] == m.settling_time
        assert t["peak_wheel_speed"][i] == m.peak_wheel_speed
        assert t["final_error"][i] == math.hypot(*m.final_error[:2])
        d = np.hypot(res.estimate[:, 0] - res.pose[:, 0], res.estimate[:, 1] - res.pose[:, 1])
        assert t["estimate_final_error"][i] == d[-1]
        assert t["estimate_rms_error"][i] == math.sqrt(np.mean(d**2))
        assert t["estimate_final_heading_error"][i] == abs(res.estimate[-1, 2] - res.pose[-1, 2])
        flagged = res.slip != 0
        assert t["slip_detection_rate"][i] == float(
            flagged[(res.t >= 1.0) & (res.t <= 1.0 + 0.4 + 0.15)].any()
        )
    # a larger slip is seen; the EKF with fixes stays within centimetres of the truth
    assert np.all(t["slip_detection_rate"][t["slip.events[0].fraction"] == 0.5] == 1.0)
    assert np.all(t["estimate_rms_error"] < 0.03)
    assert np.all(t["slip_false_alarms"] == 0.0)


def test_sensor_seeds_differ_per_case_and_do_not_depend_on_chunking(sensing_run, tmp_path):
    s, run = sensing_run
    seeds = run.table["sensor_seed"]
    assert seeds.dtype == np.int64 and len(set(seeds.tolist())) == s.n_cases
    assert len(s.chunks) == 8  # 8 cases // 16 -> one case per chunk
    other = sensing_study(chunk_size=3)
    assert [len(c.cases) for c in other.chunks] == [3, 3, 2]
    again = run_study(other, tmp_path / "chunked")
    assert equal_tables(again.table, run.table)
    # a chunk run alone (as a worker does, from plain data) gives the same rows
    chunk = other.chunks[1]
    alone = chunk_table(other, chunk, run_chunk(chunk_task(other), chunk_payload(other, chunk)))
    rows = list(chunk.cases)
    assert equal_tables(alone, {k: v[rows] for k, v in run.table.items()})
    # another study seed: other noise, the same cases
    reseeded = sensing_study(seed=4)
    assert [c.id for c in reseeded.cases] != [c.id for c in s.cases]  # the draws differ too
    grid = study_from_mapping(
        {
            "scenario": sensing_scenario(),
            "seed": 9,
            "parameters": {"sensors.encoders.noise": {"grid": [0.0, 1e-3]}},
        },
        "g.yaml",
    )
    assert grid.seed == 9 and grid.sensor_seeds.tolist() == [seed_of(9, c.id) for c in grid.cases]
    base_seed = study_from_mapping(
        {
            "scenario": sensing_scenario(seed=5),
            "parameters": {"sensors.encoders.noise": {"grid": [0.0, 1e-3]}},
        },
        "g.yaml",
    )
    assert base_seed.seed == 5  # without a study seed: the scenario's


def test_every_sensing_key_is_a_parameter_and_reaches_the_case():
    from omnikin.study.sensing import case_sensing

    values = {
        "sensors.encoders.noise": 1e-3,
        "sensors.encoders.counts_per_revolution": 4096,
        "sensors.gyro.noise_density": 1e-3,
        "sensors.gyro.bias": 0.01,
        "sensors.gyro.bias_drift": 1e-5,
        "sensors.pose.rate": 20,
        "sensors.pose.latency": 0.1,
        "sensors.pose.noise.x": 0.02,
        "sensors.pose.noise.theta": 0.01,
        "estimator.slip_std": 0.05,
        "slip_detector.threshold": 0.3,
        "slip_detector.hold_time": 0.1,
        "slip_detector.window": 0.2,
        "slip.traction_limit": 150,
        "slip.events[*].start": 1.5,
        "slip.events[0].duration": 0.3,
        "slip.events[0].wheel": 3,
        "latency": 2,
    }
    s = study_from_mapping(
        {
            "scenario": sensing_scenario(),
            "parameters": {k: {"grid": [v]} for k, v in values.items()},
        },
        "all.yaml",
    )
    case = s.cases[0]
    kw = case_sensing(s.base_data, case.params, s.parameters, 7, s.base.robot, s.base.dt)
    assert kw["sensors"] == Sensors(
        WheelEncoders(4096, 1e-3),
        Gyro(1e-3, 0.01, 1e-5),
        PoseSensor(20.0, (0.02, 0.01, 0.01), 0.1),
        seed=7,
    )
    assert kw["estimator"] == KalmanFilter(slip_std=0.05)
    assert kw["slip_detector"] == SlipDetector(0.3, 0.1, 0.2)
    assert kw["imperfections"] == PlantImperfections(
        slip_events=(SlipEvent(3, 1.5, 0.3, 0.2),), traction_limit=150.0, latency_steps=2
    )
    assert [p.integer for p in s.parameters if p.integer] == [True] * 3


BAD = [
    (
        "physics-slip",
        {"plant": {"type": "physics", "rollers": 8}, "scenario": sensing_scenario(slip=None)},
        {"slip.traction_limit": {"grid": [100]}},
        r"parameters.slip.traction_limit: plant physics: the MuJoCo closed loop has no injected "
        r"slip or command latency",
    ),
    (
        "physics-base-slip",
        {"plant": {"type": "physics", "rollers": 8}},
        {"controller.gain": {"grid": [1]}},
        r"plant physics: the scenario's slip/latency \(injected imperfections\) are not modelled",
    ),
    (
        "negative-noise",
        {},
        {"sensors.encoders.noise": {"grid": [0.001, -0.001]}},
        r"parameters.sensors.encoders.noise: the value -0.001 is refused: sensors.encoders.noise "
        r"= -0.001: must be >= 0",
    ),
    (
        "rate-above-control",
        {},
        {"sensors.pose.rate": {"uniform": [5, 500]}},
        r"the value 500 is refused: sensors.pose.rate = 500.0: must not exceed the control rate "
        r"1/dt = 100 Hz",
    ),
    (
        "whole-counts",
        {},
        {"sensors.encoders.counts_per_revolution": {"grid": [1024, 1500.5]}},
        r"counts_per_revolution.grid\[1\] = 1500.5: must be a whole number",
    ),
    (
        "random-latency",
        {"samples": 2, "seed": 1},
        {"latency": {"uniform": [0, 3]}},
        r"parameters.latency: takes whole numbers: give a grid \(or linspace\) of them",
    ),
    (
        "event-index",
        {},
        {"slip.events[1].fraction": {"grid": [0.1]}},
        r"the base scenario has 1 slip events \(slip.events\[0\] .. slip.events\[0\]\)",
    ),
    (
        "event-overlap",
        {},
        {"slip.events[*].start": {"grid": [1]}, "slip.events[0].start": {"grid": [2]}},
        r"slip.events\[0\].start: sets slip.events.start of an event slip.events\[\*\].start sets",
    ),
    (
        "unknown-sensor",
        {},
        {"sensors.lidar.noise": {"grid": [0.1]}},
        r"unknown sensor 'lidar'; expected one of: encoders, gyro, pose",
    ),
    (
        "unknown-sensor-field",
        {},
        {"sensors.gyro.scale": {"grid": [0.1]}},
        r"unknown field of sensors.gyro; expected one of: sensors.gyro.noise_density",
    ),
    (
        "estimator-field",
        {},
        {"estimator.gain": {"grid": [0.1]}},
        r"the base scenario's estimator \(KalmanFilter\) has no setting 'gain'; expected one of: "
        r"estimator.initial_position_std",
    ),
    (
        "metric-unknown",
        {"metrics": ["estimate_error"]},
        {"sensors.encoders.noise": {"grid": [0]}},
        r"metrics\[0\] = 'estimate_error': must be one of: settling_time, .*estimate_final_error",
    ),
]


@pytest.mark.parametrize("name, extra, parameters, match", BAD, ids=[b[0] for b in BAD])
def test_bad_sensing_input_is_refused_naming_the_field(name, extra, parameters, match):
    data = {"scenario": sensing_scenario(), "parameters": parameters}
    data.update(extra)
    if data["scenario"].get("slip", 1) is None:
        del data["scenario"]["slip"]
    with pytest.raises(ConfigError, match=match):
        study_from_mapping(data, "s.yaml")


def test_metrics_need_what_they_measure():
    plain = {
        "robot": {"preset": "four_mecanum"},
        "controller": {"type": "exponential", "gain": 1.0},
        "target": {"type": "static", "x": 1, "y": 0},
        "initial_pose": {"x": 0, "y": 0},
        "duration": 2,
        "dt": 0.01,
        "slip": {"events": [{"wheel": 1, "start": 0.5, "duration": 0.2, "fraction": 0.3}]},
    }
    s = study_from_mapping(
        {"scenario": plain, "parameters": {"slip.events[0].fraction": {"grid": [0.1, 0.3]}}},
        "p.yaml",
    )
    assert s.engine == "sensing" and not s.has_sensors and s.seed is None
    assert "estimate_final_error" not in s.metrics and "iae" in s.metrics
    with pytest.raises(
        ConfigError,
        match=r"metrics\[0\] = 'estimate_rms_error': needs an "
        r"estimator \(the base scenario's estimator: and "
        r"sensors:\)",
    ):
        study_from_mapping(
            {
                "scenario": plain,
                "metrics": ["estimate_rms_error"],
                "parameters": {"slip.events[0].fraction": {"grid": [0.1]}},
            },
            "p.yaml",
        )
    no_detector = sensing_scenario()
    del no_detector["slip_detector"]
    with pytest.raises(
        ConfigError,
        match=r"metrics\[1\] = 'slip_false_alarms': needs a slip "
        r"detector",
    ):
        study_from_mapping(
            {
                "scenario": no_detector,
                "metrics": ["iae", "slip_false_alarms"],
                "parameters": {"sensors.encoders.noise": {"grid": [0]}},
            },
            "p.yaml",
        )
    with pytest.raises(
        ConfigError,
        match=r"seed: only with random parameters .* \(or with "
        r"sensors: the seed of their noise\)",
    ):
        study_from_mapping(
            {
                "scenario": plain,
                "seed": 1,
                "parameters": {"slip.events[0].fraction": {"grid": [0.1]}},
            },
            "p.yaml",
        )


def test_a_sensing_case_is_dearer_and_the_cost_bound_knows_it(tmp_path):
    sc = sensing_scenario(duration=10.0)
    s = study_from_mapping(
        {"scenario": sc, "parameters": {"sensors.encoders.noise": {"linspace": [0, 1e-3, 1000]}}},
        "big.yaml",
    )
    assert s.cost == 1000 * 1000 * 4 and len(s.chunks) == 125  # 8 cases per chunk
    with pytest.raises(
        SimulationError,
        match=r"big.yaml: 1000 cases x 1000 steps x 4 wheels = "
        r"4e\+06 wheel-steps: above the budget of 1e\+06 "
        r"for a sensing study \(one closed loop per case",
    ):
        check_cost(s, budget=1e6)
    # the same wheel-steps on the batch engine are far inside its default budget; a sensing
    # study of 1e9 wheel-steps is not
    huge = study_from_mapping(
        {
            "scenario": sc,
            "parameters": {"sensors.encoders.noise": {"linspace": [0, 1e-3, 100_000]}},
        },
        "huge.yaml",
    )
    with pytest.raises(
        SimulationError,
        match=r"4e\+08 wheel-steps: above the budget of 1e\+08 "
        r"for a sensing study",
    ):
        run_study(huge, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_a_failing_sensing_case_is_a_row_with_its_reason(tmp_path):
    # beta = 0: a robot that is not omnidirectional; the row says why, the study goes on
    s = study_from_mapping(
        {
            "scenario": sensing_scenario(),
            "parameters": {
                "wheels[*].beta_deg": {"grid": [0, 45], "signs": [-1, 1, -1, 1]},
                "sensors.encoders.noise": {"grid": [0.0]},
            },
        },
        "f.yaml",
    )
    run = run_study(s, tmp_path / "out")
    assert run.table["status"].tolist() == ["failed", "ok"]
    assert run.table["reason"][0].startswith("GeometryError: robot is not omnidirectional")
    assert math.isnan(run.table["estimate_rms_error"][0])


# ----------------------------------------------------------------- any registered controller
def test_an_mpc_study_on_the_batch_engine_equals_simulate_case_by_case(tmp_path):
    sc = {
        "robot": {"preset": "four_mecanum"},
        "controller": {"type": "mpc", "horizon": 8},
        "target": {"type": "static", "x": 0.5, "y": 0.2, "theta_deg": 20},
        "initial_pose": {"x": 0, "y": 0},
        "duration": 1.0,
        "dt": 0.02,
        "wheel_speed_limit": 40,
    }
    s = study_from_mapping(
        {
            "scenario": sc,
            "parameters": {
                "controller.horizon": {"grid": [4, 8]},
                "controller.position_weight": {"grid": [10.0, 100.0]},
            },
        },
        "mpc.yaml",
    )
    assert s.engine == "ideal" and len(s.chunks) == 2  # one batch per horizon
    run = run_study(s, tmp_path / "out")
    assert run.table["status"].tolist() == ["ok"] * 4
    for i, c in enumerate(s.cases):
        ctrl = MPCController(
            horizon=int(c.params["controller.horizon"]),
            position_weight=c.params["controller.position_weight"],
        )
        m = omnikin.simulate(
            s.base.robot, ctrl, s.base.target, (0, 0, 0), 1.0, 0.02, wheel_speed_limit=40.0
        ).metrics()
        np.testing.assert_allclose(run.table["iae"][i], m.iae, rtol=1e-12)
    with pytest.raises(ConfigError, match=r"controller.horizon: takes whole numbers"):
        study_from_mapping(
            {
                "scenario": sc,
                "samples": 2,
                "seed": 0,
                "parameters": {"controller.horizon": {"uniform": [4, 8]}},
            },
            "mpc.yaml",
        )
    with pytest.raises(
        ConfigError,
        match=r"controller.gain: the base scenario's controller "
        r"\(MPCController\) has no number field 'gain'; "
        r"expected one of: controller.horizon",
    ):
        study_from_mapping(
            {"scenario": sc, "parameters": {"controller.gain": {"grid": [1]}}}, "mpc.yaml"
        )
    with pytest.raises(
        ConfigError,
        match=r"controller.horizon: the value 0 is refused: "
        r"horizon = 0",
    ):
        study_from_mapping(
            {"scenario": sc, "parameters": {"controller.horizon": {"grid": [0, 4]}}}, "mpc.yaml"
        )


@pytest.mark.parametrize("kind", ["decoupled", "exponential", "pi"])
def test_every_registered_law_runs_in_a_study(kind, tmp_path):
    from omnikin.formats.scenario import CONTROLLERS

    ctrl = {"exponential": {"gain": 1.5}, "pi": {"kp": 1.5, "ki": 0.3}}.get(kind, {})
    sc = {
        "robot": {"preset": "four_mecanum"},
        "controller": {"type": kind, **ctrl},
        "target": {"type": "static", "x": 0.5, "y": 0.2, "theta_deg": 20},
        "initial_pose": {"x": 0, "y": 0},
        "duration": 2.0,
        "dt": 0.01,
        "wheel_speed_limit": 40,
    }
    s = study_from_mapping(
        {
            "scenario": sc,
            "parameters": {
                "controller.kp" if kind != "exponential" else "controller.gain": {
                    "grid": [1.0, 2.0]
                },
                "initial_pose.x": {"grid": [0.0, -0.2]},
            },
        },
        "law.yaml",
    )
    run = run_study(s, tmp_path / "out")
    assert run.table["status"].tolist() == ["ok"] * 4
    for i, c in enumerate(s.cases):
        gain = {k.split(".")[1]: v for k, v in c.params.items() if k.startswith("controller.")}
        law = dataclasses.replace(s.base.controller, **gain)
        assert isinstance(law, CONTROLLERS[kind])
        m = omnikin.simulate(
            s.base.robot,
            law,
            s.base.target,
            (c.params["initial_pose.x"], 0, 0),
            2.0,
            0.01,
            wheel_speed_limit=40.0,
        ).metrics()
        np.testing.assert_allclose(run.table["iae"][i], m.iae, rtol=1e-12)


def test_a_monte_carlo_study_with_sensing_and_mpc_runs_end_to_end(tmp_path, capsys):
    sc = sensing_scenario(
        controller={"type": "mpc", "horizon": 6},
        duration=1.5,
        dt=0.02,
        slip={"events": [{"wheel": 2, "start": 0.5, "duration": 0.4, "fraction": 0.3}]},
    )
    sc["sensors"]["pose"]["latency"] = 0.04
    path = tmp_path / "mc.yaml"
    import yaml

    path.write_text(
        yaml.safe_dump(
            {
                "name": "mpc monte carlo",
                "scenario": sc,
                "samples": 3,
                "seed": 2,
                "parameters": {
                    "initial_pose.y": {"normal": [0.0, 0.05]},
                    "sensors.gyro.bias": {"uniform": [-5e-3, 5e-3]},
                },
                "metrics": ["mean_error", "estimate_rms_error", "slip_detection_rate"],
            }
        )
    )
    assert (
        main(["study", str(path), "--out", str(tmp_path / "out"), "--in-process", "--no-plot"]) == 0
    )
    out = capsys.readouterr().out
    assert "3 cases in 3 chunks, ideal plant, sensing: one closed loop per case" in out
    assert "done: 3 cases (0 failed)" in out
    s = load_study(path)
    run = run_study(s, tmp_path / "out")  # resumed: nothing to do, the same table
    assert run.chunks_run == 0 and np.all(run.table["estimate_rms_error"] < 0.05)


# --------------------------------------------------------------------------- physics + EKF
@pytest.mark.physics
def test_physics_cases_take_the_sensors_and_estimator(tmp_path):
    pytest.importorskip("mujoco")
    from omnikin.physics import closed_loop, load_model

    sc = sensing_scenario(duration=0.5, target={"type": "static", "x": 0.1, "y": 0.05})
    del sc["slip"]
    s = study_from_mapping(
        {
            "scenario": sc,
            "plant": {"type": "physics", "rollers": 8},
            "parameters": {"sensors.encoders.noise": {"grid": [0.0, 1e-3]}},
            "metrics": ["iae", "estimate_final_error", "slip_false_alarms"],
        },
        "phys.yaml",
    )
    assert s.engine == "physics" and len(s.chunks) == 2
    run = run_study(s, tmp_path / "out")
    assert run.table["status"].tolist() == ["ok", "ok"]
    model = load_model(s.base.robot, rollers=8)
    for i, c in enumerate(s.cases):
        sensors = Sensors(
            WheelEncoders(2048, c.params["sensors.encoders.noise"]),
            Gyro(2e-4, 2e-3),
            PoseSensor(10.0, latency=0.05),
            seed=int(run.table["sensor_seed"][i]),
        )
        res = closed_loop(
            model,
            s.base.controller,
            s.base.target,
            (0, 0, 0),
            0.5,
            0.01,
            wheel_speed_limit=40.0,
            sensors=sensors,
            estimator=KalmanFilter(),
            slip_detector=SlipDetector(0.15, 0.05, 0.1),
        )
        assert run.table["iae"][i] == res.metrics().iae
        assert run.table["estimate_final_error"][i] == math.hypot(
            *(res.estimate[-1, :2] - res.pose[-1, :2])
        )


# ------------------------------------------------------------------ progress without a TTY
def test_progress_lines_when_stderr_is_no_terminal(tmp_path, capsys):
    path = tmp_path / "p.yaml"
    import yaml

    path.write_text(
        yaml.safe_dump(
            {
                "name": "lines",
                "scenario": sensing_scenario(duration=0.5),
                "parameters": {
                    "wheels[*].beta_deg": {"grid": [0, 30, 45], "signs": [-1, 1, -1, 1]}
                },
            }
        )
    )
    assert (
        main(
            [
                "study",
                str(path),
                "--out",
                str(tmp_path / "out"),
                "--in-process",
                "--no-plot",
                "--progress-every",
                "0",
            ]
        )
        == 0
    )
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == "lines: 0/3 chunks, 0 failed cases, 0 s".replace("lines", "study lines")
    assert re.fullmatch(r"study lines: 1/3 chunks, 1 failed cases, \d+ s, ~\d+ s left", lines[1])
    assert re.fullmatch(r"study lines: 2/3 chunks, 1 failed cases, \d+ s, ~\d+ s left", lines[2])
    assert re.fullmatch(r"study lines: 3/3 chunks, 1 failed cases, \d+ s", lines[3])
    assert len(lines) == 4
    # resumed: says how many were saved; the default interval prints the first and last only
    (tmp_path / "out" / "results.parquet").unlink(missing_ok=True)
    for f in sorted((tmp_path / "out" / "chunks").iterdir())[1:]:
        f.unlink()
    assert (
        main(["study", str(path), "--out", str(tmp_path / "out"), "--in-process", "--no-plot"]) == 0
    )
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == "study lines: 1/3 chunks, 0 failed cases, 0 s (1 already saved)"
    assert (
        re.fullmatch(
            r"study lines: 3/3 chunks, 0 failed cases, \d+ s \(1 already saved\)", lines[-1]
        )
        and len(lines) == 2
    )


# ------------------------------------------------------------------------ the worked example
def test_the_ekf_robustness_example_runs_and_shows_what_it_claims(tmp_path):
    s = load_study(EXAMPLE)
    assert s.engine == "sensing" and s.n_cases == 4 * 4 * 2
    run = run_study(s, tmp_path / "out")
    t = run.table
    assert (t["status"] == "ok").all()
    noise, frac = t["sensors.encoders.noise"], t["slip.events[*].fraction"]
    # every slip (10 % to 50 %) is flagged; the detector's fixed threshold raises no false alarm
    # up to 1e-3 rad of encoder noise per sample, and many at 1e-2 (its threshold must grow
    # with the noise: what the study is for)
    assert np.all(t["slip_detection_rate"] == 1.0) and set(frac) == {0.1, 0.2, 0.35, 0.5}
    assert np.all(t["slip_false_alarms"][noise <= 1e-3] == 0.0)
    assert np.all(t["slip_false_alarms"][noise == 1e-2] >= 5.0)
    # the EKF's estimate stays within a centimetre up to 1e-3 rad, within 2 cm at 1e-2
    assert np.all(t["estimate_rms_error"][noise <= 1e-3] < 0.01)
    assert np.all(t["estimate_rms_error"] < 0.02)


@given(
    seed=st.integers(0, 2**63 - 1),
    noise=st.floats(0.0, 1.0),
    fraction=st.floats(-1.0, 1.0).filter(lambda x: x != 0.0),
)
def test_a_cases_sensing_is_the_base_with_its_values_and_the_base_is_untouched(
    seed, noise, fraction
):
    from omnikin.study.sensing import case_sensing, sensor_seed

    s = SENSING_FOR_PROPERTY
    before = copy.deepcopy(dict(s.base_data))
    params = {"sensors.encoders.noise": noise, "slip.events[*].fraction": fraction}
    cid = "%016x" % (seed % 2**64)
    kw = case_sensing(
        s.base_data, params, s.parameters, sensor_seed(seed, cid), s.base.robot, s.base.dt
    )
    assert kw["sensors"].encoders.noise == noise and kw["sensors"].seed == seed_of(seed, cid)
    assert 0 <= kw["sensors"].seed < 2**53 and float(kw["sensors"].seed) == kw["sensors"].seed
    assert [e.fraction for e in kw["imperfections"].slip_events] == [fraction]
    assert kw["sensors"].gyro == s.base.sensors.gyro and kw["estimator"] == s.base.estimator
    assert dict(s.base_data) == before


SENSING_FOR_PROPERTY = study_from_mapping(
    {
        "scenario": sensing_scenario(),
        "parameters": {
            "sensors.encoders.noise": {"grid": [0.0]},
            "slip.events[*].fraction": {"grid": [0.1]},
        },
    },
    "prop.yaml",
)


def test_replicates_are_independent_noise_draws_of_one_setting(tmp_path):
    s = study_from_mapping(
        {
            "scenario": sensing_scenario(duration=1.0),
            "seed": 2,
            "parameters": {
                "sensors.encoders.noise": {"grid": [1e-3]},
                "replicate": {"linspace": [0, 2, 3]},
            },
        },
        "r.yaml",
    )
    run = run_study(s, tmp_path / "out")
    t = run.table
    assert t["replicate"].tolist() == [0.0, 1.0, 2.0] and (t["status"] == "ok").all()
    assert len(set(t["sensor_seed"].tolist())) == 3
    assert len(set(t["estimate_rms_error"].tolist())) == 3  # three noise sequences
    with pytest.raises(
        ConfigError,
        match=r"parameters.replicate: replicate changes only the "
        r"case's sensor seed: the base scenario has no sensors",
    ):
        study_from_mapping(
            {
                "scenario": {
                    k: v
                    for k, v in sensing_scenario().items()
                    if k not in ("sensors", "estimator", "slip_detector")
                },
                "parameters": {"replicate": {"grid": [0, 1]}},
            },
            "r.yaml",
        )
    with pytest.raises(ConfigError, match=r"replicate.grid\[1\] = 0.5: must be a whole number"):
        study_from_mapping(
            {"scenario": sensing_scenario(), "parameters": {"replicate": {"grid": [0, 0.5]}}},
            "r.yaml",
        )


def test_a_study_varies_an_optional_number_field_of_a_law(tmp_path):
    # the limited law's command timeout is `float | None`: a study gives it numbers
    sc = {
        "robot": {"preset": "three_omni"},
        "controller": {
            "type": "limited",
            "inner": {"type": "exponential", "gain": 2.0},
            "limiter": {"linear_x": {"max_velocity": 0.5}},
        },
        "target": {"type": "static", "x": 1.0, "y": 0.0, "theta_deg": 0},
        "initial_pose": {"x": 0, "y": 0},
        "duration": 3.0,
        "dt": 0.01,
    }
    s = study_from_mapping(
        {"scenario": sc, "parameters": {"controller.message_period": {"grid": [0.01, 0.05]}}},
        "limited.yaml",
    )
    run = run_study(s, tmp_path / "out")
    assert run.table["status"].tolist() == ["ok"] * 2
    for i, c in enumerate(s.cases):
        law = dataclasses.replace(
            s.base.controller, message_period=c.params["controller.message_period"]
        )
        m = omnikin.simulate(s.base.robot, law, s.base.target, (0, 0, 0), 3.0, 0.01).metrics()
        assert run.table["iae"][i] == m.iae
    assert run.table["iae"][0] != run.table["iae"][1]
