"""Odometry replay of whole logs (kinematics/replay.py) and ``omnikin odometry``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import Odometry, presets
from omnikin.cli import main
from omnikin.data import example_path
from omnikin.errors import ConfigError, GeometryError
from omnikin.formats.logs import WheelLog, read_log
from omnikin.formats.robot_file import load_robot_file
from omnikin.geometry import wrap_angle
from omnikin.interop.optiodom import optiodom_robot, read_optiodom_metadata, read_optiodom_run
from omnikin.sensing.replay import replay_estimator
from omnikin.kinematics.replay import body_to_tracker, dead_reckon, replay, tracker_to_body
from omnikin.sensing import GyroOdometry, KalmanFilter, WheelOdometry

from strategies import robots

LOGS = example_path("logs")
ROBOTS = example_path("robots")
ROBOTS_UNDER_TEST = {
    "three_omni": presets.three_omni(),
    "four_mecanum": presets.four_mecanum(),
    "optiodom_omni4": load_robot_file(ROBOTS / "optiodom_omni4.yaml").robot,
}


def _random_angles(robot, n=3000, seed=0):
    rng = np.random.default_rng(seed)
    twist = np.cumsum(rng.normal(0, 0.02, (n, 3)), axis=0) * [0.01, 0.01, 0.05]
    return np.vstack([np.zeros(robot.n_wheels), np.cumsum(robot.body_wheel_speeds(twist), axis=0)])


@pytest.mark.parametrize("name", ROBOTS_UNDER_TEST, ids=str)
def test_equals_the_odometry_loop(name):
    robot = ROBOTS_UNDER_TEST[name]
    angles = _random_angles(robot)
    poses, twists, residuals = dead_reckon(robot, angles, (0.3, -1.2, 2.9))
    odo = Odometry.start(robot, (0.3, -1.2, 2.9))
    worst = 0.0
    for k in range(1, angles.shape[0]):
        odo = odo.update(angles[k] - angles[k - 1])
        worst = max(worst, float(np.max(np.abs(np.array(odo.pose) - poses[k]))))
        if k == 1:
            np.testing.assert_allclose(twists[0], odo.twist, rtol=0, atol=1e-15)
    assert worst <= 1e-12
    assert np.allclose(residuals, 0.0, atol=1e-12)  # the wheels agree: no slip


def test_gyro_heading_equals_the_loop():
    robot = presets.four_mecanum()
    angles = _random_angles(robot, 2000, seed=3)
    gyro = np.cumsum(np.random.default_rng(4).normal(0, 0.01, angles.shape[0])) + 5.0
    poses, _, _ = dead_reckon(robot, angles, (1.0, 2.0, 0.5), heading=gyro - gyro[0] + 0.5)
    odo = Odometry.start(robot, (1.0, 2.0, 0.5), gyro_angle=gyro[0])
    for k in range(1, angles.shape[0]):
        odo = odo.update(angles[k] - angles[k - 1], gyro_angle=gyro[k])
    np.testing.assert_allclose(odo.pose, poses[-1], rtol=0, atol=1e-12)


def test_physical_scenarios():
    robot = presets.three_omni(l=0.5, radius=0.05)
    # spin in place: one turn, no translation
    spin = np.outer(np.linspace(0, 1, 101), robot.body_wheel_speeds([0, 0, 2 * math.pi]))
    poses = dead_reckon(robot, spin)[0]
    np.testing.assert_allclose(poses[-1], [0, 0, 2 * math.pi], atol=1e-12)
    # a circle of radius 1 m driven forward while turning, in one interval or in 1000
    arc = robot.body_wheel_speeds([2 * math.pi, 0, 2 * math.pi])
    for steps in (1, 1000):
        a = np.outer(np.linspace(0, 1, steps + 1), arc)
        np.testing.assert_allclose(dead_reckon(robot, a)[0][-1], [0, 0, 2 * math.pi], atol=1e-11)
    quarter = np.outer([0, 0.25], arc)
    np.testing.assert_allclose(dead_reckon(robot, quarter)[0][-1], [1, 1, math.pi / 2], atol=1e-12)


def test_tracker_frames_are_inverse():
    x = (0.03, -0.02, 0.02)
    pose = np.array([[1.0, 2.0, 0.7], [-3.0, 0.5, -2.0]])
    np.testing.assert_allclose(tracker_to_body(body_to_tracker(pose, x), x), pose, atol=1e-15)


def _synthetic(robot, tracker, n=2500, dt=0.02, seed=5):
    """A log of ``robot`` driving with a known tracker offset: the truth is exact."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    twist = np.stack([0.3 + 0.1 * np.sin(t / 3), 0.1 * np.cos(t / 2), 0.4 * np.sin(t / 5)], 1)
    angles = np.vstack(
        [np.zeros(robot.n_wheels), np.cumsum(robot.body_wheel_speeds(twist[:-1]) * dt, axis=0)]
    )
    body = dead_reckon(robot, angles, (rng.normal(), rng.normal(), 1.0))[0]
    return WheelLog(t=t, angles=angles, truth=body_to_tracker(body, tracker), source="syn")


def test_replay_reports_the_tracked_point():
    robot = presets.four_mecanum()
    tracker = (0.04, -0.03, math.radians(2.0))
    log = _synthetic(robot, tracker)
    r = replay(robot, log, tracker=tracker)
    assert np.max(r.position_error) < 1e-12 and np.max(np.abs(r.heading_error)) < 1e-12
    off = replay(robot, log)  # ignoring the tracker: the offset shows as error
    assert off.metrics()["max_position_error"] > 0.01
    m = r.metrics()
    assert set(m) == {
        "samples",
        "duration",
        "path_length",
        "final_position_error",
        "final_heading_error",
        "max_position_error",
        "max_heading_error",
    }
    assert m["path_length"] == pytest.approx(
        float(np.sum(np.hypot(*np.diff(log.truth[:, :2], axis=0).T)))
    )
    # the truth's heading: only the translation comes from the wheels
    np.testing.assert_allclose(
        replay(robot, log, tracker=tracker, heading="truth").estimate, log.truth, atol=1e-10
    )


def _upstream_omni3(log, meta):
    """simulateRobot_omni3.m as published (a loop; its step rotates the exact arc by θ + Δθ/2)."""
    length = meta.lengths[0]
    s3 = math.sqrt(3.0)
    j = np.array([[-s3 / 3, s3 / 3, 0], [-1 / 3, -1 / 3, 2 / 3], [-1 / (3 * length)] * 3])
    d = np.diff(log.angles, axis=0) * (np.array(meta.diameters) / 2)
    x = np.array(log.truth[0], dtype=float)
    for dd in d:
        dx, dy, dth = j @ dd
        if abs(dth) / 0.04 < 1e-5:  # upstream's straight-line branch
            c, s = math.cos(x[2]), math.sin(x[2])
            x = x + [dx * c - dy * s, dx * s + dy * c, dth]
            continue
        c, s = math.cos(x[2] + dth / 2), math.sin(x[2] + dth / 2)
        u = (dx * math.sin(dth) + dy * (math.cos(dth) - 1)) / dth
        v = (dx * (1 - math.cos(dth)) + dy * math.sin(dth)) / dth
        x = x + [u * c - v * s, u * s + v * c, dth]
    return x


@pytest.mark.parametrize(
    "run", ["221220201934_run-01", "221220201934_run-02", "221220201643_run-01"]
)
def test_real_runs_reproduce_optiodoms_before(run):
    meta = read_optiodom_metadata(LOGS / f"{run.split('_')[0]}_metadata.csv")
    log = read_optiodom_run(LOGS / f"{run}.csv", meta)
    r = replay(optiodom_robot(meta), log)
    ref = _upstream_omni3(log, meta)
    ours = r.estimate[-1]
    assert math.hypot(*(ours[:2] - ref[:2])) < 0.02  # the 2 cm
    assert abs(wrap_angle(ours[2] - ref[2])) < 1e-9  # heading: the same sum
    m = r.metrics()
    assert 0.05 < m["final_position_error"] < 0.4 and m["final_heading_error"] > math.radians(5)


def test_shipped_square_run_numbers():
    """The shipped omni3 square run: its final errors (README's table)."""
    spec = load_robot_file(ROBOTS / "optiodom_omni3.yaml")
    m = replay(spec.robot, read_log(LOGS / "omni3_square_run-01.csv", n_wheels=3)).metrics()
    assert m["final_position_error"] == pytest.approx(0.2672, abs=5e-4)
    assert math.degrees(m["final_heading_error"]) == pytest.approx(13.898, abs=5e-3)
    assert m["path_length"] == pytest.approx(6.348, abs=5e-3)


def test_estimators_fed_by_a_log():
    robot = presets.four_mecanum()
    log = _synthetic(robot, (0.0, 0.0, 0.0), n=600)
    est, flags = replay_estimator(robot, log, WheelOdometry())
    np.testing.assert_allclose(est, replay(robot, log).estimate, atol=1e-12)
    assert not flags.any()
    noisy = WheelLog(
        t=log.t,
        angles=log.angles * 1.03,
        truth=log.truth,
        gyro_theta=log.truth[:, 2] + 4.0,
        source="g",
    )
    gyro, _ = replay_estimator(robot, noisy, GyroOdometry())
    np.testing.assert_allclose(gyro[:, 2], log.truth[:, 2], atol=1e-9)  # heading is the gyro's
    odo_err = replay(robot, noisy).metrics()["final_position_error"]
    ekf, _ = replay_estimator(robot, noisy, KalmanFilter(), fix_every=25)
    assert np.hypot(*(ekf[-1, :2] - log.truth[-1, :2])) < 0.6 * odo_err
    with pytest.raises(ConfigError, match=r"g: heading='gyro' needs|no ground"):
        replay_estimator(
            robot, WheelLog(t=log.t, angles=log.angles, source="g"), WheelOdometry(), fix_every=10
        )


def test_bad_input():
    robot = presets.four_mecanum()
    log = WheelLog(t=[0, 1], angles=np.zeros((2, 3)), source="three.csv")
    with pytest.raises(ConfigError, match=r"three.csv: 3 wheel columns .* but the robot has 4"):
        replay(robot, log)
    with pytest.raises(ConfigError, match=r"heading = 'compass': expected one of wheels, gyro"):
        replay(presets.three_omni(), log, heading="compass")
    with pytest.raises(ConfigError, match=r"three.csv: heading='gyro' needs a gyro_theta"):
        replay(presets.three_omni(), log, heading="gyro")
    with pytest.raises(ConfigError, match=r"three.csv: no ground truth: errors need"):
        _ = replay(presets.three_omni(), log).position_error
    with pytest.raises(GeometryError, match=r"angles has shape \(2, 3\): expected \(\.\.\., 4\)"):
        dead_reckon(robot, np.zeros((2, 3)))
    with pytest.raises(GeometryError, match=r"tracker has shape"):
        replay(presets.three_omni(), log, tracker=np.zeros((2, 3)))


def test_cli_odometry(tmp_path, capsys):
    out = tmp_path / "odo"
    assert (
        main(
            [
                "odometry",
                str(ROBOTS / "optiodom_omni3.yaml"),
                str(LOGS / "omni3_square_run-01.csv"),
                "--out",
                str(out),
            ]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "omni3_square_run-01" in text and "0.2672" in text and "13.898" in text
    report = json.loads((out / "odometry.json").read_text())
    m = report["logs"][str(LOGS / "omni3_square_run-01.csv")]
    assert m["final_position_error"] == pytest.approx(0.2672, abs=5e-4)
    assert {"final_heading_error", "max_position_error", "path_length"} <= set(m)
    table = np.loadtxt(out / "omni3_square_run-01.odometry.csv", delimiter=",", skiprows=1)
    assert table.shape == (1284, 9)
    assert (out / "omni3_square_run-01.odometry.png").stat().st_size > 10_000


def test_cli_odometry_bad_input_writes_nothing(tmp_path, capsys):
    out = tmp_path / "odo"
    assert (
        main(
            [
                "odometry",
                str(ROBOTS / "optiodom_omni4.yaml"),
                str(LOGS / "omni3_square_run-01.csv"),
                "--out",
                str(out),
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "3 wheel columns" in err and "the robot has 4 wheels" in err and "Traceback" not in err
    assert not out.exists()
    counts = tmp_path / "counts.csv"
    counts.write_text("t,count_1,count_2,count_3\n0,0,0,0\n1,10,10,10\n")
    assert main(["odometry", str(ROBOTS / "three_omni.yaml"), str(counts), "--out", str(out)]) == 2
    assert "need the encoder counts per wheel revolution" in capsys.readouterr().err
    assert not out.exists()
    # the counts from the robot file or the option
    assert (
        main(
            [
                "odometry",
                str(ROBOTS / "optiodom_omni3.yaml"),
                str(counts),
                "--out",
                str(out),
                "--no-figures",
            ]
        )
        == 0
    )
    assert sorted(p.name for p in out.iterdir()) == ["counts.odometry.csv", "odometry.json"]


@settings(max_examples=60, deadline=None)
@given(robot=robots(), seed=st.integers(0, 2**31 - 1))
def test_any_robot_replays_as_its_odometry_loop(robot, seed):
    """Property: for any valid robot and any wheel motion, the vectorised replay is the loop."""
    rng = np.random.default_rng(seed)
    angles = np.vstack(
        [np.zeros(robot.n_wheels), np.cumsum(rng.normal(0.0, 0.2, (40, robot.n_wheels)), axis=0)]
    )
    poses = dead_reckon(robot, angles, (0.5, -0.5, 1.0))[0]
    odo = Odometry.start(robot, (0.5, -0.5, 1.0))
    for k in range(1, angles.shape[0]):
        odo = odo.update(angles[k] - angles[k - 1])
    scale = 1.0 + float(np.max(np.abs(poses[:, :2])))
    np.testing.assert_allclose(odo.pose, poses[-1], rtol=0, atol=1e-12 * scale)


def test_cli_odometry_log_without_truth(tmp_path, capsys):
    log = tmp_path / "free.csv"
    log.write_text("t,angle_1,angle_2,angle_3,gyro_rate\n0,0,0,0,0\n1,2,2,2,-0.5\n2,4,4,4,-0.5\n")
    out = tmp_path / "odo"
    assert (
        main(
            [
                "odometry",
                str(ROBOTS / "optiodom_omni3.yaml"),
                str(log),
                "--out",
                str(out),
                "--heading",
                "gyro",
            ]
        )
        == 0
    )
    assert "(no truth)" in capsys.readouterr().out
    m = json.loads((out / "odometry.json").read_text())["logs"][str(log)]
    assert m["samples"] == 3 and "final_position_error" not in m
    assert (out / "free.odometry.png").is_file()
