"""Scenario files whose robot has a drivetrain: section run on the dynamic plant, with the
drivetrain's limits replacing the hand-set wheel limits (omnikin.formats.scenario_drivetrain,
``omnikin simulate``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from omnikin.cli import main
from omnikin.errors import ConfigError
from omnikin.formats.drivetrain_file import load_drivetrain
from omnikin.formats.scenario import load_scenario, scenario_from_mapping
from omnikin.formats.scenario_drivetrain import implied_limits
from omnikin.simulation import simulate

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "examples" / "scenarios" / "waypoints_mecanum_neo_drivetrain.yaml"
ROBOT = ROOT / "examples" / "robots" / "mecanum_neo_drivetrain.yaml"


def _static(robot, **extra):
    return {
        "robot": robot,
        "controller": {"type": "exponential", "gain": 3.0},
        "target": {"type": "static", "x": 1.0, "y": 0.5, "theta_deg": 30},
        "initial_pose": {"x": 0, "y": 0, "theta_deg": 0},
        "duration": 3.0,
        "dt": 0.01,
        **extra,
    }


def test_the_example_runs_on_the_motors_through_the_cli(tmp_path, capsys):
    status = main(["simulate", str(SCENARIO), "--out", str(tmp_path)])
    out, err = capsys.readouterr()
    assert status == 0, err
    _, dt = load_drivetrain(ROBOT)
    speed, acc = implied_limits(dt)
    assert out.splitlines()[0].startswith("plant: Drivetrain(")
    assert (
        f"drivetrain limits: wheel_speed_limit {speed:.4g} rad/s, wheel_acceleration_limit "
        f"{acc:.4g} rad/s^2 (they replace the scenario's wheel_speed_limit 60, "
        f"wheel_acceleration_limit 300)" in out
    )
    doc = json.loads((tmp_path / f"{SCENARIO.stem}.metrics.json").read_text())
    sc = doc["scenario"]
    assert sc["wheel_speed_limit"] == speed and sc["wheel_acceleration_limit"] == acc
    assert sc["drivetrain"]["motor"] == "neo"
    assert sc["drivetrain"]["replaced_wheel_speed_limit"] == 60
    # the robot reaches the last waypoint and stays there
    assert max(abs(e) for e in doc["metrics"]["final_error"]) < 1e-3


def test_the_scenario_run_equals_simulate_with_the_drivetrain():
    sc = scenario_from_mapping(_static(str(ROBOT)), "s.yaml")
    _, dt = load_drivetrain(ROBOT)
    speed, acc = implied_limits(dt)
    assert sc.drivetrain is not None
    assert (sc.wheel_speed_limit, sc.wheel_acceleration_limit) == (speed, acc)
    assert sc.drivetrain_limits.replaced_speed_limit is None
    res = sc.run()
    ref = simulate(
        sc.robot,
        sc.controller,
        sc.target,
        sc.initial_pose,
        sc.duration,
        sc.dt,
        wheel_speed_limit=speed,
        wheel_acceleration_limit=acc,
        drivetrain=dt,
    )
    assert np.array_equal(res.pose, ref.pose)
    ideal = simulate(sc.robot, sc.controller, sc.target, sc.initial_pose, sc.duration, sc.dt)
    assert not np.allclose(res.pose, ideal.pose, atol=1e-3)  # the motors are not ideal


def test_an_inline_robot_with_a_drivetrain_section():
    robot = {
        "preset": "three_omni",
        "drivetrain": {"motor": "gobilda-5203-312", "mass": 12.0, "mu": 0.9},
    }
    sc = scenario_from_mapping(_static(robot, wheel_speed_limit=5), "s.yaml")
    assert sc.drivetrain.motor.name == "gobilda-5203-312"
    assert sc.drivetrain_limits.replaced_speed_limit == 5
    assert sc.wheel_speed_limit == pytest.approx(float(sc.drivetrain.wheel_free_speed[0]))


def test_a_robot_without_drivetrain_keeps_the_ideal_plant():
    sc = scenario_from_mapping(_static({"preset": "three_omni"}, wheel_speed_limit=5), "s.yaml")
    assert sc.drivetrain is None and sc.wheel_speed_limit == 5


def test_a_motor_lag_beside_a_drivetrain_is_refused():
    with pytest.raises(
        ConfigError, match=r"s\.yaml: motor_time_constant: not with a robot that has a drivetrain"
    ):
        scenario_from_mapping(_static(str(ROBOT), motor_time_constant=0.05), "s.yaml")


def test_a_bad_drivetrain_section_names_the_robot_file(tmp_path, capsys):
    robot = tmp_path / "r.yaml"
    robot.write_text(ROBOT.read_text().replace("mu: 1.1", "mu: 4"))
    scen = tmp_path / "s.yaml"
    scen.write_text(SCENARIO.read_text().replace("../robots/mecanum_neo_drivetrain.yaml", "r.yaml"))
    status = main(["simulate", str(scen), "--out", str(tmp_path / "out")])
    _, err = capsys.readouterr()
    assert status == 2
    assert "r.yaml" in err and "drivetrain.mu = 4" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()
    with pytest.raises(ConfigError, match="drivetrain.mu = 4"):
        load_scenario(scen)


def test_sweep_refuses_a_drivetrain_scenario(tmp_path, capsys):
    status = main(["sweep", str(SCENARIO), "--lambda", "1:2:2", "--out", str(tmp_path / "o")])
    _, err = capsys.readouterr()
    assert status == 2
    assert "the sweep runs the ideal plant (batch engine), not the motors" in err
    assert not (tmp_path / "o").exists()
