"""Swerve logs replayed (issue 22 items 5 and the real-data direction): a log's drive wheel
angles (``angle_<i>``) and module angles (``steer_<i>``) dead-reckoned at once
(``kinematics.replay.swerve_dead_reckon``), equal to a loop of ``swerve_odometry_step`` and to
robotpy-wpimath's ``SwerveDrive4Odometry``; ``omnikin odometry`` on a swerve robot's logs."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import omnikin
from omnikin.cli import main
from omnikin.errors import ConfigError
from omnikin.formats.logs import WheelLog, read_log, write_log
from omnikin.kinematics.replay import replay, swerve_dead_reckon
from omnikin.kinematics.swerve import SwerveRobot
from omnikin.kinematics.swerve_odometry import swerve_odometry_step
from omnikin.simulation.swerve_plant import SwervePlant
from omnikin.kinematics.swerve_command import SwerveCommandModel

EXAMPLES = omnikin.data.example_path("robots")
SQUARE = EXAMPLES / "swerve_square.yaml"


def _random_log(rng, robot, n=400):
    phi = np.cumsum(rng.uniform(-2, 2, (n, robot.n_modules)), axis=0)
    steer = rng.uniform(-math.pi, math.pi, (n, robot.n_modules))
    return phi, steer


@pytest.mark.parametrize("gyro", [False, True], ids=["wheels", "gyro"])
def test_the_vectorised_replay_is_a_loop_of_odometry_steps(gyro):
    rng = np.random.default_rng(7)
    robot = omnikin.load_robot(EXAMPLES / "swerve_six_long.yaml", swerve=True)
    phi, steer = _random_log(rng, robot)
    heading = np.cumsum(rng.uniform(-0.1, 0.1, phi.shape[0])) if gyro else None
    start = np.array([1.0, -2.0, 0.4])
    poses, twists, residuals = swerve_dead_reckon(robot, phi, steer, start, heading=heading)
    pose = start.copy()
    for k in range(1, phi.shape[0]):
        dd = (phi[k] - phi[k - 1]) * robot.radii
        h = None if heading is None else heading[k]
        pose, twist, left = swerve_odometry_step(robot, pose, dd, steer[k], heading=h)
        np.testing.assert_allclose(poses[k], pose, rtol=0, atol=1e-12)
        np.testing.assert_allclose(twists[k - 1], twist, rtol=0, atol=1e-13)
        np.testing.assert_allclose(residuals[k - 1], np.hypot(*left.T), rtol=0, atol=1e-13)


def test_the_replay_equals_wpilibs_swerve_odometry():
    wpimath = pytest.importorskip("wpimath")
    from wpimath.geometry import Pose2d, Rotation2d, Translation2d
    from wpimath.kinematics import (
        SwerveDrive4Kinematics,
        SwerveDrive4Odometry,
        SwerveModulePosition,
    )

    del wpimath
    rng = np.random.default_rng(8)
    robot = omnikin.load_robot(SQUARE, swerve=True)
    phi, steer = _random_log(rng, robot, n=1000)
    phi = phi * 0.05  # 0.1 rad steps at most: a 50 Hz log
    gyro = np.cumsum(rng.uniform(-0.05, 0.05, phi.shape[0]))
    kin = SwerveDrive4Kinematics(*(Translation2d(float(x), float(y)) for x, y in robot.positions))
    dist = phi * robot.radii

    def positions(k):
        return tuple(
            SwerveModulePosition(float(d), Rotation2d(float(a))) for d, a in zip(dist[k], steer[k])
        )

    odo = SwerveDrive4Odometry(kin, Rotation2d(float(gyro[0])), positions(0), Pose2d())
    want = [(0.0, 0.0, 0.0)]
    for k in range(1, phi.shape[0]):
        p = odo.update(Rotation2d(float(gyro[k])), positions(k))
        want.append((p.X(), p.Y(), p.rotation().radians()))
    want = np.array(want)
    log = WheelLog(t=np.arange(phi.shape[0]) * 0.02, angles=phi, steering=steer, gyro_theta=gyro)
    got = replay(robot, log, heading="gyro").estimate
    np.testing.assert_allclose(got[:, :2], want[:, :2], rtol=0, atol=1e-12)
    assert np.max(np.abs(np.angle(np.exp(1j * (got[:, 2] - want[:, 2]))))) <= 1e-12


def _plant_log(path, duration=4.0, dt=0.02):
    """A log of the ideal swerve plant driven by a turning strafe: its drive encoders, its
    steering encoders and the truth."""
    robot = omnikin.load_robot(SQUARE, swerve=True)
    plant = SwervePlant(robot, (0.5, 0.2, 0.3), dt=dt)
    model = SwerveCommandModel(robot)
    rows = []
    for k in range(round(duration / dt) + 1):
        rows.append((k * dt, plant.wheel_angles(), plant.module_angles(), plant.pose().copy()))
        plant.apply(model.body_wheel_speeds([0.6, 0.4 * math.sin(k * dt), 0.5]))
    t = np.array([r[0] for r in rows])
    log = WheelLog(
        t=t,
        angles=np.array([r[1] for r in rows]),
        steering=np.array([r[2] for r in rows]),
        truth=np.array([r[3] for r in rows]),
        source=str(path),
    )
    write_log(path, log)
    return robot, log


def test_omnikin_odometry_replays_a_swerve_robot_s_log(capsys, tmp_path):
    path = tmp_path / "drive.csv"
    robot, log = _plant_log(path)
    back = read_log(path, n_wheels=4)
    np.testing.assert_array_equal(back.steering, log.steering)
    status = main(
        ["odometry", str(SQUARE), str(path), "--out", str(tmp_path / "o"), "--no-figures"]
    )
    out = capsys.readouterr().out
    assert status == 0
    assert out.startswith("robot: swerve-square (4 swerve modules), heading from the wheels")
    report = json.loads((tmp_path / "o" / "odometry.json").read_text())
    m = report["logs"][str(path)]
    # the plant's encoders read the ground along each module (steering at 12 rad/s): the
    # odometry of the end-of-interval angles follows the truth to millimetres over 4 m
    assert m["path_length"] > 2.5
    assert m["final_position_error"] < 5e-3 and m["final_heading_error"] < 5e-3
    assert m["final_position_error"] > 0  # not the truth copied


def test_a_swerve_log_without_module_angles_is_refused_in_one_line(capsys, tmp_path):
    path = tmp_path / "plain.csv"
    write_log(path, WheelLog(t=[0.0, 0.1], angles=np.zeros((2, 4)), source=str(path)))
    status = main(["odometry", str(SQUARE), str(path), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert status == 2 and not (tmp_path / "o" / "odometry.json").exists()
    assert err == (
        f"omnikin: error: {path}: no module angle columns (steer_1 .. steer_4): a swerve "
        f"robot's odometry needs each module's angle beside its drive wheel's\n"
    )
    with pytest.raises(ConfigError, match=r"header: steer_4 is missing"):
        bad = tmp_path / "bad.csv"
        bad.write_text(
            "t,angle_1,angle_2,angle_3,angle_4,steer_1,steer_2,steer_3\n0,0,0,0,0,0,0,0\n1,0,0,0,0,0,0,0\n"
        )
        read_log(bad)


def test_swerve_dead_reckon_refuses_mismatched_columns():
    robot = SwerveRobot.square(0.3, radius=0.05)
    with pytest.raises(
        omnikin.OmnikinError,
        match=r"steering has shape \(3, 3\): expected \(\.\.\., 4\), one entry per module",
    ):
        swerve_dead_reckon(robot, np.zeros((3, 4)), np.zeros((3, 3)))
