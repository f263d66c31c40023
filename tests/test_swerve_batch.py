"""``simulate_batch`` on a swerve robot (issue 22, item 5): every run of the batch is the run
``omnikin.simulate`` does for that run's gains, start and target (to 1e-12; it is the same loop on
the same plant), and what a swerve batch cannot do is refused."""

from __future__ import annotations

import numpy as np
import pytest

import omnikin
from omnikin import ExponentialController, PIController, RunSettings, TrajectoryTarget
from omnikin.errors import SimulationError
from omnikin.kinematics.swerve import SwerveRobot
from omnikin.simulation import simulate_batch

ROBOT = SwerveRobot.square(0.29, radius=0.0508, steering_rate_limit=8.0)
THREE = omnikin.load_robot(omnikin.data.example_path("robots") / "swerve_three.yaml", swerve=True)
TOL = 1e-12


def _check_runs(res, robot, controllers, targets, poses, duration, dt, limit, accel=None):
    for i, (ctrl, target, pose) in enumerate(zip(controllers, targets, poses)):
        one = omnikin.simulate(
            robot,
            ctrl,
            target,
            pose,
            duration,
            dt,
            wheel_speed_limit=limit,
            wheel_acceleration_limit=accel,
        )
        m = one.metrics()
        np.testing.assert_allclose(res.final_error[i], one.error[-1], rtol=0, atol=TOL)
        assert res.settling_time[i] == pytest.approx(m.settling_time, abs=TOL)
        assert res.peak_wheel_speed[i] == pytest.approx(m.peak_wheel_speed, rel=TOL)
        assert res.iae[i] == pytest.approx(m.iae, rel=TOL)
        assert res.overshoot[i] == pytest.approx(m.overshoot, abs=TOL)
        np.testing.assert_allclose(res.pose[i], one.pose[::5], rtol=0, atol=TOL)
        np.testing.assert_allclose(res.error[i], one.error[::5], rtol=0, atol=TOL)
        np.testing.assert_allclose(res.wheel_speeds[i], one.wheel_speeds[::5], rtol=0, atol=TOL)
        np.testing.assert_allclose(res.saturation[i], one.saturation[::5], rtol=0, atol=TOL)


@pytest.mark.parametrize("robot", [ROBOT, THREE], ids=["square", "three"])
def test_each_batch_run_is_simulate_for_that_run_static_targets(robot):
    rng = np.random.default_rng(7)
    n = 6
    poses = rng.uniform(-1.0, 1.0, (n, 3))
    targets = rng.uniform(-1.0, 1.0, (n, 3))
    lam = np.array([0.5, 1.0, 1.5, 2.0, 3.0, 4.0])
    res = simulate_batch(
        robot,
        ExponentialController(1.0),
        targets=targets,
        initial_poses=poses,
        settings=RunSettings(4.0, 0.01, wheel_speed_limit=30.0),
        gains={"gain": lam},
        store_every=5,
    )
    assert res.backend == "general" and res.wheel_speeds.shape == (n, 80, robot.n_modules)
    assert np.any(res.saturation < 1.0)  # the limit acted somewhere
    ctrls = [ExponentialController(float(g)) for g in lam]
    _check_runs(res, robot, ctrls, [tuple(t) for t in targets], poses, 4.0, 0.01, 30.0)


def test_each_batch_run_is_simulate_for_that_run_moving_target_pi():
    eight = TrajectoryTarget.from_expressions(x="sin(t)", y="0.5*sin(2*t)")
    poses = np.array([[0.1, 0.0, 0.0], [-0.2, 0.3, 1.0], [0.0, -0.4, -2.0]])
    kp = np.array([0.5, 1.0, 2.0])
    res = simulate_batch(
        ROBOT,
        PIController(0.8, 0.4),
        targets=eight,
        initial_poses=poses,
        settings=RunSettings(5.0, 0.01, wheel_speed_limit=25.0),
        gains={"kp": kp},
        store_every=5,
    )
    ctrls = [PIController(float(k), 0.4) for k in kp]
    _check_runs(res, ROBOT, ctrls, [eight] * 3, poses, 5.0, 0.01, 25.0)


def test_each_batch_run_is_simulate_for_that_run_with_an_acceleration_limit():
    poses = np.array([[0.0, 0.0, 0.0], [0.5, -0.5, 1.0]])
    targets = np.array([[1.0, 0.5, 0.3], [-1.0, 0.0, -1.0]])
    res = simulate_batch(
        ROBOT,
        ExponentialController(2.0),
        targets=targets,
        initial_poses=poses,
        settings=RunSettings(3.0, 0.01, wheel_speed_limit=30.0, wheel_acceleration_limit=200.0),
        store_every=5,
    )
    assert res.backend == "general"
    ctrls = [ExponentialController(2.0)] * 2
    _check_runs(res, ROBOT, ctrls, [tuple(t) for t in targets], poses, 3.0, 0.01, 30.0, 200.0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"backend": "numba"}, r"^backend = 'numba': a swerve robot's batch runs on the general"),
        ({"backend": "numpy"}, r"^backend = 'numpy': a swerve robot's batch runs on the general"),
        ({"motor_time_constant": 0.05}, r"^motor_time_constant = 0.05: the ideal swerve plant"),
        ({"gains": {"gain": [1.0, 300.0]}}, r"^gains\['gain'\]\[1\] = 300.0: "),
    ],
    ids=["numba", "numpy", "motor-lag", "unstable-gain"],
)
def test_what_a_swerve_batch_cannot_do_is_refused(kwargs, message):
    with pytest.raises(SimulationError, match=message):
        simulate_batch(
            ROBOT,
            ExponentialController(1.0),
            targets=[[1, 0, 0], [0, 1, 0]],
            initial_poses=[0, 0, 0],
            duration=1.0,
            dt=0.01,
            **kwargs,
        )


# ------------------------------------------------------------------------------------ studies
STUDY_EXAMPLE = omnikin.data.example_path("studies") / "swerve_gain_steering.yaml"
EIGHT = omnikin.data.example_path("scenarios") / "swerve_square_eight.yaml"


def _study(tmp_path, parameters, duration=16.0, **extra):
    import yaml

    scenario = yaml.safe_load(EIGHT.read_text())
    scenario["robot"] = str(omnikin.data.example_path("robots") / "swerve_square.yaml")
    scenario["duration"] = duration
    (tmp_path / "eight.yaml").write_text(yaml.safe_dump(scenario))
    data = {
        "name": "swerve test",
        "scenario": "eight.yaml",
        "parameters": parameters,
        "metrics": ["mean_error", "final_error", "peak_wheel_speed", "settling_time"],
        **extra,
    }
    p = tmp_path / "study.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_a_study_over_a_swerve_robot_runs_each_case_as_simulate(tmp_path):
    import dataclasses

    from omnikin.formats.scenario import load_scenario
    from omnikin.study.run import run_study
    from omnikin.study.spec import load_study

    path = _study(
        tmp_path,
        {"controller.gain": {"grid": [1.0, 3.0]}, "steering_rate_limit": {"grid": [3.0, 20.0]}},
        duration=3.0,  # a short run: the first 3 s of the eight
    )
    study = load_study(path)
    assert study.engine == "swerve" and study.n_cases == 4
    run = run_study(study, tmp_path / "out")
    assert run.n_failed == 0
    base = load_scenario(EIGHT, swerve=True)
    for k in range(4):
        gain, rate = run.table["controller.gain"][k], run.table["steering_rate_limit"][k]
        robot = SwerveRobot(
            [dataclasses.replace(m, steering_rate_limit=rate) for m in base.robot.modules]
        )
        res = omnikin.simulate(
            robot,
            ExponentialController(gain),
            base.target,
            base.initial_pose,
            3.0,
            base.dt,
            wheel_speed_limit=base.wheel_speed_limit,
        )
        m = res.metrics()
        assert run.table["mean_error"][k] == pytest.approx(m.iae / 3.0, rel=TOL)
        assert run.table["peak_wheel_speed"][k] == pytest.approx(m.peak_wheel_speed, rel=TOL)
        assert run.table["final_error"][k] == pytest.approx(
            float(np.hypot(*res.error[-1, :2])), rel=TOL
        )
    # a faster steering servo tracks better at either gain
    err = {
        (g, r): e
        for g, r, e in zip(
            run.table["controller.gain"], run.table["steering_rate_limit"], run.table["mean_error"]
        )
    }
    assert err[(1.0, 20.0)] < err[(1.0, 3.0)] and err[(3.0, 20.0)] < err[(3.0, 3.0)]


def test_the_example_swerve_study_reads_as_written():
    from omnikin.study.spec import load_study

    study = load_study(STUDY_EXAMPLE)
    assert study.engine == "swerve" and study.n_cases == 9
    assert [p.name for p in study.parameters] == ["controller.gain", "steering_rate_limit"]
    assert study.cost == 9 * 1600 * 4


@pytest.mark.parametrize(
    "parameters, extra, message",
    [
        (
            {"wheels[*].x": {"grid": [0.2, 0.3]}},
            {},
            r"parameters\.wheels\[\*\]\.x: a swerve "
            r"robot's module layout is not varied by a study",
        ),
        (
            {"motor_time_constant": {"grid": [0.01]}},
            {},
            r"parameters\.motor_time_constant: not "
            r"modelled for a swerve robot",
        ),
        (
            {"steering_rate_limit": {"grid": [0, 4]}},
            {},
            r"steering_rate_limit\.grid\[0\] = 0: "
            r"must be > 0",
        ),
        (
            {"controller.gain": {"grid": [1.0]}},
            {"plant": "physics"},
            r"plant: a swerve robot's "
            r"study runs on the ideal swerve plant",
        ),
    ],
    ids=["module-layout", "motor-lag", "zero-rate", "physics"],
)
def test_what_a_swerve_study_cannot_vary_is_refused(tmp_path, parameters, extra, message):
    from omnikin.errors import ConfigError
    from omnikin.study.spec import load_study

    with pytest.raises(ConfigError, match=message):
        load_study(_study(tmp_path, parameters, **extra))


def test_steering_rate_limit_is_only_for_swerve_robots(tmp_path):
    from omnikin.errors import ConfigError
    from omnikin.study.spec import load_study

    path = _study(
        tmp_path,
        {"steering_rate_limit": {"grid": [4.0]}},
        robot=str(omnikin.data.example_path("robots") / "four_mecanum.yaml"),
    )
    # the base scenario keeps its own steering_rate_limit key: refused for a mecanum robot
    with pytest.raises(ConfigError, match=r"steering_rate_limit: only for a robot of swerve"):
        load_study(path)
