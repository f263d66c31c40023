"""Sensing on swerve robots (issue 22, item 5): drive + absolute steering encoders, the swerve
odometry, the EKF on the swerve forward kinematics, slip detection that names the module."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import omnikin
from omnikin.errors import SimulationError
from omnikin.formats.robot_file import load_robot
from omnikin.kinematics.swerve_command import SwerveCommandModel
from omnikin.kinematics.swerve_odometry import swerve_odometry_step
from omnikin.sensing import (
    Gyro,
    GyroOdometry,
    KalmanFilter,
    PoseSensor,
    Sensors,
    SlipDetector,
    WheelEncoders,
    WheelOdometry,
)
from omnikin.simulation.plant import PlantImperfections, SlipEvent
from omnikin.simulation.swerve_plant import SwervePlant, simulate_swerve
from omnikin.targets import StaticTarget, TrajectoryTarget

ROBOTS = Path(omnikin.__file__).parent / "data" / "examples" / "robots"
NAMES = ["swerve_square", "swerve_three", "swerve_six_long"]
EXAMPLES = {n: load_robot(ROBOTS / f"{n}.yaml", swerve=True) for n in NAMES}
CIRCLE = TrajectoryTarget.from_expressions("cos(0.5*t)", "sin(0.5*t)", theta="0.5*t")
#: the documented noise (docs/swerve.md): encoders 2048 counts, 1e-3 rad random walk per sample,
#: gyro 1e-3 rad/s/√Hz, pose fixes at 10 Hz with (1 cm, 1 cm, 5 mrad)
NOISY = dict(encoders=WheelEncoders(noise=1e-3), gyro=Gyro(noise_density=1e-3), pose=PoseSensor())


def _aligned_start(robot):
    """The circle's start pose and module angles that need no steering at t = 0."""
    model = SwerveCommandModel(robot)
    pose, vel = CIRCLE.evaluate(np.array([0.0]))
    angles = model.module_states(model.wheel_speeds(vel[0], pose[0][2])).angles
    return tuple(pose[0]), angles


def _run(robot, duration=8.0, dt=0.01, **kw):
    x0, a0 = _aligned_start(robot)
    return simulate_swerve(
        robot,
        omnikin.ExponentialController(1.0),
        CIRCLE,
        x0,
        duration,
        dt,
        module_angles=a0,
        **kw,
    )


# ------------------------------------------------------------------ the encoders of the plant
def test_the_drive_encoders_roll_with_the_ground():
    """Modules already aligned with a held command: each wheel turns by |w_i|·dt / r_i and the
    swerve odometry of the readings is the plant's pose to 1e-12."""
    robot = EXAMPLES["swerve_square"]
    model = SwerveCommandModel(robot)
    twist = np.array([0.6, -0.3, 0.8])
    states = robot.module_states(twist)
    plant = SwervePlant(robot, (0.2, -0.1, 0.3), dt=0.01, module_angles=states.angles)
    pose = np.array([0.2, -0.1, 0.3])
    for _ in range(50):
        before = plant.wheel_angles()
        plant.apply(model.body_wheel_speeds(twist))
        d = (plant.wheel_angles() - before) * robot.radii
        assert np.allclose(d, states.speeds * robot.radii * 0.01, atol=1e-15)
        pose, _, residual = swerve_odometry_step(robot, pose, d, plant.module_angles())
        assert np.abs(residual).max() < 1e-15
    assert np.allclose(pose, plant.pose(), atol=1e-12)


def test_exact_sensors_make_odometry_exact_on_a_rigid_strafe():
    """No noise, no quantisation, no steering: the estimate is the true pose to 1e-12."""
    robot = EXAMPLES["swerve_six_long"]
    res = simulate_swerve(
        robot,
        omnikin.ExponentialController(1.0),
        StaticTarget((0.0, 1.0, 0.0)),
        (0.0, 0.0, 0.0),
        3.0,
        0.01,
        module_angles=[math.pi / 2] * 6,
        sensors=Sensors(encoders=WheelEncoders(counts_per_revolution=None)),
        estimator=WheelOdometry(),
    )
    assert np.abs(res.estimate - res.pose).max() < 1e-12
    assert res.pose[-1, 1] > 0.9


def test_steering_encoders_are_absolute_and_quantised():
    robot = EXAMPLES["swerve_three"]
    res = _run(robot, 1.0, sensors=Sensors(**NOISY), estimator=WheelOdometry())
    assert res.estimate.shape == res.pose.shape and res.estimate_covariance is None
    from omnikin.sensing.swerve import SwerveSensorSuite

    suite = SwerveSensorSuite(Sensors(), robot.n_modules, 0.01)
    plant = SwervePlant(robot, (0, 0, 0), dt=0.01, module_angles=[0.1, -2.0, 3.0])
    reading = suite.read(0, plant)
    q = 2 * math.pi / 2048
    assert np.abs(reading.module_angles - [0.1, -2.0, 3.0]).max() <= q / 2 + 1e-15
    assert np.allclose(reading.module_angles / q, np.round(reading.module_angles / q))


# ------------------------------------------------------------------ the EKF
@pytest.mark.slow  # closed-loop runs with sensing
@pytest.mark.parametrize("name", NAMES)
def test_the_ekf_beats_dead_reckoning(name):
    """Two skids (module 1 slips 30 % for 1 s, module 2 skids 30 % for 1 s) at the documented
    noise: dead reckoning keeps the error they leave, the EKF's pose fixes take it out."""
    events = [
        SlipEvent(wheel=1, start=3.0, duration=1.0, fraction=0.3),
        SlipEvent(wheel=2, start=8.0, duration=1.0, fraction=-0.3),
    ]
    err = {}
    for label, est in (("odometry", WheelOdometry()), ("ekf", KalmanFilter())):
        res = _run(
            EXAMPLES[name],
            12.0,
            0.02,
            sensors=Sensors(**NOISY, seed=1),
            estimator=est,
            slip_events=events,
        )
        d = res.estimate - res.pose
        err[label] = float(np.sqrt(np.mean(d[:, 0] ** 2 + d[:, 1] ** 2)))
        if label == "ekf":
            assert res.estimate_covariance.shape == (res.t.size, 3, 3)
    assert err["ekf"] < 0.2 * err["odometry"]
    assert err["ekf"] < 0.015


def test_gyro_odometry_takes_the_gyro_heading():
    robot = EXAMPLES["swerve_square"]
    res = _run(
        robot,
        2.0,
        sensors=Sensors(encoders=WheelEncoders(counts_per_revolution=None), gyro=Gyro()),
        estimator=GyroOdometry(),
    )
    assert np.abs(res.estimate[:, 2] - res.pose[:, 2]).max() < 1e-12


# ------------------------------------------------------------------ slip detection
CASES = [(n, m) for n in NAMES for m in range(1, EXAMPLES[n].n_modules + 1)]


@pytest.mark.slow  # closed-loop runs with sensing
@pytest.mark.parametrize("name,module", CASES, ids=[f"{n}-{m}" for n, m in CASES])
def test_a_slipping_module_is_detected_and_named(name, module):
    """Module `module` slips 30 % for 1 s from t = 4 s: the first flag names it; the modules
    that spin fast enough for the slip to pass the threshold are named within hold time +
    window + one step; 90 % of the flags in the slip name it; nothing before it."""
    robot = EXAMPLES[name]
    det = SlipDetector()
    res = _run(
        robot,
        6.0,
        sensors=Sensors(**NOISY),
        estimator=KalmanFilter(),
        slip_detector=det,
        slip_events=[SlipEvent(wheel=module, start=4.0, duration=1.0, fraction=0.3)],
    )
    flagged = np.flatnonzero(res.slip)
    assert flagged.size and res.t[flagged[0]] >= 4.0
    assert res.slip[flagged[0]] == module
    inside = res.slip[(res.t >= 4.0) & (res.t < 5.0)]
    assert np.mean(inside[inside != 0] == module) >= 0.9
    slow = name == "swerve_six_long" and module in (3, 6)  # rear modules spin at 3.1 rad/s
    bound = 0.3 if slow else det.hold_time + det.window + 0.01
    assert res.t[flagged[0]] - 4.0 <= bound + 1e-9
    assert not np.any(res.slip[res.t > 5.0 + det.window + 0.01])


@pytest.mark.slow  # closed-loop runs with sensing
@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_no_false_alarm_on_a_clean_run(name, seed):
    res = _run(
        EXAMPLES[name],
        8.0,
        sensors=Sensors(**NOISY, seed=seed),
        estimator=KalmanFilter(),
        slip_detector=SlipDetector(),
    )
    assert not np.any(res.slip)


def test_a_steering_transient_is_real_slip():
    """From modules at 90° to their command the module pushes disagree while they turn: the
    residual flags it (the plant's modules do slide), and stops once they are aligned."""
    robot = EXAMPLES["swerve_square"]
    x0, _ = _aligned_start(robot)
    res = simulate_swerve(
        robot,
        omnikin.ExponentialController(1.0),
        CIRCLE,
        x0,
        3.0,
        0.01,
        module_angles=[0.0, math.pi / 2, 0.0, math.pi / 2],
        sensors=Sensors(encoders=WheelEncoders(counts_per_revolution=None)),
        estimator=WheelOdometry(),
        slip_detector=SlipDetector(),
    )
    assert np.any(res.slip[:30]) and not np.any(res.slip[100:])


# ------------------------------------------------------------------ refusals
def test_sensing_refusals():
    robot = EXAMPLES["swerve_square"]
    with pytest.raises(SimulationError, match="needs sensors"):
        _run(robot, 0.1, estimator=KalmanFilter())
    with pytest.raises(SimulationError, match="without an estimator"):
        _run(robot, 0.1, sensors=Sensors())
    with pytest.raises(SimulationError, match="needs a gyro"):
        _run(robot, 0.1, sensors=Sensors(), estimator=GyroOdometry())

    class Mine:
        def start(self, robot, dt, pose, sensors):
            return None

    with pytest.raises(SimulationError, match="a swerve robot takes"):
        _run(robot, 0.1, sensors=Sensors(), estimator=Mine())
    with pytest.raises(SimulationError, match="the robot has 4 modules"):
        _run(robot, 0.1, slip_events=[SlipEvent(wheel=5, start=0.0, duration=1.0, fraction=0.1)])
    with pytest.raises(SimulationError, match="slip events only"):
        _run(robot, 0.1, imperfections=PlantImperfections(latency_steps=2))
    with pytest.raises(SimulationError, match="must be an omnikin.simulation.plant.Plant"):
        _run(robot, 0.1, imperfections={"slip_events": []})


def test_imperfections_carry_slip_events_as_simulate_takes_them():
    robot = EXAMPLES["swerve_square"]
    event = SlipEvent(wheel=2, start=1.0, duration=0.5, fraction=0.3)
    kw = dict(sensors=Sensors(**NOISY), estimator=KalmanFilter(), slip_detector=SlipDetector())
    a = _run(robot, 2.0, slip_events=[event], **kw)
    b = _run(robot, 2.0, imperfections=PlantImperfections(slip_events=(event,)), **kw)
    assert np.array_equal(a.pose, b.pose) and np.array_equal(a.slip, b.slip)
    assert np.any(a.slip == 2)
