"""Studies of a robot with a drivetrain: section (issue 23 item 5, omnikin.study.drivetrain):
every case is the run ``omnikin.simulate`` does on the motors for that case's scenario, and
what the motors make meaningless is refused naming the parameter."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from omnikin.cli import main
from omnikin.errors import ConfigError
from omnikin.formats.scenario import scenario_from_mapping
from omnikin.study.run import run_study
from omnikin.study.spec import study_from_mapping

ROOT = Path(__file__).resolve().parents[1]
ROBOT = ROOT / "examples" / "robots" / "mecanum_neo_drivetrain.yaml"
SCENARIO = {
    "robot": str(ROBOT),
    "controller": {"type": "exponential", "gain": 3.0},
    "target": {"type": "static", "x": 0.6, "y": 0.3, "theta_deg": 20},
    "initial_pose": {"x": 0, "y": 0, "theta_deg": 0},
    "duration": 1.0,
    "dt": 0.01,
}


def _study(tmp_path, parameters, **extra):
    return study_from_mapping(
        {"scenario": SCENARIO, "parameters": parameters, **extra},
        str(tmp_path / "s.yaml"),
        tmp_path,
    )


def test_each_case_is_simulate_on_the_motors(tmp_path):
    study = _study(
        tmp_path, {"controller.gain": {"grid": [1.5, 4.0]}, "initial_pose.x": {"grid": [0.0, -0.2]}}
    )
    assert study.engine == "drivetrain" and study.base.drivetrain is not None
    assert study.base_data["robot"]["drivetrain"]["motor"] == "neo"
    run = run_study(study, tmp_path / "out")
    table = run.table
    assert list(table["status"]) == ["ok"] * 4
    base = scenario_from_mapping(SCENARIO, "s.yaml")
    for i in range(4):
        gain, x0 = float(table["controller.gain"][i]), float(table["initial_pose.x"][i])
        sc = dataclasses.replace(
            base,
            controller=dataclasses.replace(base.controller, gain=gain),
            initial_pose=(x0, 0.0, 0.0),
        )
        m = sc.run().metrics()
        assert table["final_error"][i] == pytest.approx(
            float(np.hypot(*m.final_error[:2])), rel=1e-12, abs=1e-15
        )
        assert table["iae"][i] == pytest.approx(m.iae, rel=1e-12)
        assert table["peak_wheel_speed"][i] == pytest.approx(m.peak_wheel_speed, rel=1e-12)
    # the motors are not the ideal plant: the same study without the section differs
    ideal = study_from_mapping(
        {
            "scenario": {**SCENARIO, "robot": {"preset": "four_mecanum"}},
            "parameters": {"controller.gain": {"grid": [1.5]}},
        },
        "i.yaml",
        tmp_path,
    )
    assert ideal.engine == "ideal"


@pytest.mark.parametrize(
    "parameters, message",
    [
        (
            {"wheel_speed_limit": {"grid": [20, 30]}},
            "wheel_speed_limit: the robot has a drivetrain: its motors set the wheel limits",
        ),
        (
            {"wheels[*].radius": {"grid": [0.05, 0.06]}},
            "the robot has a drivetrain: its mass matrix, inertia and limits are those of the "
            "robot file's layout",
        ),
    ],
    ids=["wheel-speed-limit", "geometry"],
)
def test_what_the_motors_decide_is_not_varied(tmp_path, parameters, message):
    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace("*", r"\*")):
        _study(tmp_path, parameters)


def test_the_physics_plant_is_refused_beside_a_drivetrain(tmp_path):
    with pytest.raises(
        ConfigError, match=r"plant: the robot has a drivetrain: its motors are the plant"
    ):
        _study(tmp_path, {"controller.gain": {"grid": [1.0]}}, plant="physics")


def test_the_drivetrain_budget_is_its_own(tmp_path, capsys):
    import yaml

    path = tmp_path / "study.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "scenario": {**SCENARIO, "duration": 100.0},
                "parameters": {"controller.gain": {"linspace": [1.0, 5.0, 100]}},
            }
        )
    )
    status = main(["study", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert (
        "100 cases x 10000 steps x 4 wheels = 4e+06 wheel-steps: above the budget of 1e+06" in err
    )
    assert "a drivetrain study (the motors' dynamic plant case by case" in err
    assert not (tmp_path / "out").exists()


def test_a_robot_override_with_a_drivetrain_times_waypoints_on_its_motors(tmp_path):
    # the scenario has no wheel limits: its waypoints are timed by the override's drivetrain
    scenario = {
        **SCENARIO,
        "robot": {"preset": "four_mecanum"},
        "target": {"type": "waypoints", "points": [{"x": 0, "y": 0}, {"x": 0.5, "y": 0.2}]},
    }
    study = study_from_mapping(
        {
            "scenario": scenario,
            "robot": str(ROBOT),
            "parameters": {"controller.gain": {"grid": [2.0]}},
        },
        str(tmp_path / "s.yaml"),
        tmp_path,
    )
    assert study.engine == "drivetrain" and study.base.drivetrain is not None
    assert study.base.wheel_speed_limit == pytest.approx(
        float(study.base.drivetrain.wheel_free_speed[0])
    )


def test_a_command_latency_beside_a_drivetrain_is_refused_naming_it(tmp_path):
    with pytest.raises(ConfigError, match=r"latency: not with a robot that has a drivetrain"):
        scenario_from_mapping({**SCENARIO, "latency": 2}, "s.yaml")
