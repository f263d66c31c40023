"""Swerve robots through ``omnikin.simulate``, scenario files, ``omnikin simulate`` and
``omnikin compare`` (issue 22, item 5): the run is the swerve plant's, the result is a
SimulationResult with module angles, the CSV and metrics are written as for any robot, and bad
scenario files are refused in one line, exit 2, nothing written."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

import omnikin
from omnikin import ExponentialController, PIController, StaticTarget, TrajectoryTarget
from omnikin.cli import main
from omnikin.errors import ConfigError, SimulationError
from omnikin.formats.scenario import load_scenario
from omnikin.kinematics.swerve import SwerveRobot
from omnikin.simulation.result import SimulationResult
from omnikin.simulation.swerve_plant import simulate_swerve
from omnikin.simulation.swerve_result import SwerveSimulationResult, swerve_csv_header

ROOT = Path(__file__).resolve().parents[1]
EIGHT = ROOT / "examples" / "scenarios" / "swerve_square_eight.yaml"
ROBOTS = ROOT / "examples" / "robots"
SQUARE = SwerveRobot.square(0.29, radius=0.0508, steering_rate_limit=6.0)


def _run(capsys, *args):
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


# ------------------------------------------------------------------- omnikin.simulate dispatch
@pytest.mark.parametrize(
    "controller, limit",
    [
        (ExponentialController(1.5), None),
        (ExponentialController(1.5), 25.0),
        (PIController(0.8, 0.4), 25.0),
    ],
    ids=["exponential", "exponential-limited", "pi-limited"],
)
def test_simulate_on_a_swerve_robot_is_the_swerve_plant_run(controller, limit):
    target = TrajectoryTarget.from_expressions(x="cos(t)", y="0.5*sin(2*t)")
    args = (SQUARE, controller, target, (0.3, -0.2, 0.4), 6.0, 0.01)
    res = omnikin.simulate(*args, wheel_speed_limit=limit)
    run = simulate_swerve(*args, wheel_speed_limit=limit)
    assert isinstance(res, SwerveSimulationResult) and res.robot is SQUARE
    for name in ("t", "pose", "reference", "error", "command", "module_angles"):
        np.testing.assert_array_equal(getattr(res, name), getattr(run, name), err_msg=name)
    pairs = run.command.reshape(run.t.size, 4, 2)
    np.testing.assert_array_equal(res.wheel_speeds, np.hypot(pairs[..., 0], pairs[..., 1]))
    assert res.n_wheels == 4 and res.controller is controller
    np.testing.assert_allclose(res.reference_velocity, target.evaluate(res.t)[1], rtol=0, atol=0)
    if limit is None:
        assert np.all(res.saturation == 1.0)
    else:  # where the limit acted, the busiest module spins at the limit exactly
        hit = res.saturation < 1.0
        assert hit.any() and np.all(res.saturation > 0.0)
        np.testing.assert_allclose(res.wheel_speeds[hit].max(axis=1), limit, rtol=1e-12)
        assert np.all(res.wheel_speeds[~hit].max(axis=1) <= limit * (1 + 1e-12))
    assert res.controller_flags.shape == res.t.shape
    m = res.metrics()
    assert m.peak_wheel_speed == pytest.approx(float(res.wheel_speeds.max()), rel=1e-15)


def test_the_saturation_factor_is_the_loops_own():
    # a far static target: the exponential law asks for λ·e, the limit scales it by limit/peak
    robot = SwerveRobot.square(0.3, radius=0.05)  # no steering limit: aligned at once
    res = omnikin.simulate(
        robot,
        ExponentialController(1.0),
        (4.0, 0.0, 0.0),
        (0, 0, 0),
        0.02,
        0.01,
        wheel_speed_limit=10.0,
    )
    # step 0: e = (−4, 0, 0), v = (4, 0, 0) m/s → 80 rad/s per module → scale 1/8
    assert res.saturation[0] == pytest.approx(10.0 / 80.0, rel=1e-14)
    np.testing.assert_allclose(res.wheel_speeds[0], 10.0, rtol=1e-14)


def test_progress_is_reported_on_a_swerve_run():
    calls = []
    omnikin.simulate(
        SQUARE,
        ExponentialController(1.0),
        (1.0, 0.0, 0.0),
        (0, 0, 0),
        1.0,
        0.01,
        progress=lambda k, n: calls.append((k, n)),
    )
    assert calls[0] == (0, 100) and calls[-1] == (100, 100) and len(calls) == 101


def test_simulate_passes_the_acceleration_limit_and_sensing_to_the_swerve_plant():
    from omnikin.sensing import Sensors, WheelOdometry

    args = (SQUARE, ExponentialController(2.0), (1.0, 0.5, 0.3), (0, 0, 0), 2.0, 0.01)
    extra = {"wheel_acceleration_limit": 40.0, "sensors": Sensors(seed=3)}
    res = omnikin.simulate(*args, **extra, estimator=WheelOdometry())
    run = simulate_swerve(*args, **extra, estimator=WheelOdometry())
    np.testing.assert_array_equal(res.pose, run.pose)
    np.testing.assert_array_equal(res.estimate, run.estimate)
    assert np.abs(res.estimate - res.pose).max() < 0.05  # odometry follows the truth
    steps = np.diff(res.command.reshape(res.t.size, 4, 2), axis=0)
    assert np.hypot(steps[..., 0], steps[..., 1]).max() <= 40.0 * 0.01 * (1 + 1e-9)


@pytest.mark.parametrize("keyword, value", [("motor_time_constant", 0.05)])
def test_what_the_swerve_plant_does_not_model_is_refused(keyword, value):
    with pytest.raises(
        SimulationError, match=rf"^{keyword} = 0.05: the ideal swerve plant does not model"
    ):
        omnikin.simulate(
            SQUARE,
            ExponentialController(1.0),
            (1.0, 0.0, 0.0),
            (0, 0, 0),
            1.0,
            0.01,
            **{keyword: value},
        )


def test_a_swerve_result_csv_has_the_module_angles():
    res = omnikin.simulate(
        SQUARE, ExponentialController(1.0), (0.0, 1.0, 0.5), (0, 0, 0), 0.5, 0.01
    )
    lines = res.to_csv_text().splitlines()
    assert lines[0].split(",") == swerve_csv_header(4)
    assert lines[0].endswith("u_1,u_2,u_3,u_4,a_1,a_2,a_3,a_4")
    table = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    np.testing.assert_array_equal(table, res.table())
    np.testing.assert_array_equal(table[:, -4:], res.module_angles)
    np.testing.assert_array_equal(table[:, 10:14], res.wheel_speeds)


# ---------------------------------------------------------------------------- scenario files
def test_the_example_scenario_reads_as_written():
    sc = load_scenario(EIGHT, swerve=True)
    assert isinstance(sc.robot, SwerveRobot) and sc.robot.n_modules == 4
    np.testing.assert_array_equal(sc.robot.steering_rate_limits, [8.0] * 4)  # file says 12
    assert sc.wheel_speed_limit == 40.0 and sc.controller == ExponentialController(2.0)
    file_robot = omnikin.load_robot(ROBOTS / "swerve_square.yaml", swerve=True)
    np.testing.assert_array_equal(sc.robot.positions, file_robot.positions)


def test_the_example_scenario_follows_the_eight_within_its_limits():
    sc = load_scenario(EIGHT, swerve=True)
    res = sc.run()
    assert res.t.size == 1600
    # every module spins at most 40 rad/s, steers at most 8 rad/s
    assert res.wheel_speeds.max() <= 40.0 * (1 + 1e-12)
    turn = np.abs(np.angle(np.exp(1j * np.diff(res.module_angles, axis=0))))
    assert turn.max() <= 8.0 * sc.dt * (1 + 1e-12)
    assert turn.max() >= 8.0 * sc.dt * (1 - 1e-12)  # the limit was reached
    late = res.t >= 4.0
    assert np.max(np.hypot(res.error[late, 0], res.error[late, 1])) < 0.02
    # the demand check sees module spins: the eight asks at most about 1.4 m/s / 5.08 cm
    d = sc.wheel_demand
    assert d is not None and 20.0 < d.peak_speed < 40.0 and d.within_limits


def _scenario(tmp_path, **changes):
    data = yaml.safe_load(EIGHT.read_text())
    data["robot"] = str(ROBOTS / "swerve_square.yaml")
    for k, v in changes.items():
        if v is None:
            data.pop(k, None)
        else:
            data[k] = v
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


REFUSALS = {
    "motor-lag": (
        {"motor_time_constant": 0.05},
        "motor_time_constant: not modelled for a swerve robot (the ideal swerve plant has its "
        "steering rate, wheel speed and acceleration limits; see docs/swerve.md)",
    ),
    "latency": ({"latency": 2}, "latency: not modelled for a swerve robot"),
    "traction-limit": (
        {"slip": {"traction_limit": 30}},
        "slip.traction_limit: not modelled for a swerve robot (the swerve plant takes slip "
        "events: {wheel: module number, start, duration, fraction})",
    ),
    "slip-module": (
        {"slip": {"events": [{"wheel": 5, "start": 1, "duration": 1, "fraction": 0.5}]}},
        "slip.events[0].wheel = 5: the robot has 4 wheels",
    ),
    "waypoints-without-limit": (
        {
            "target": {"type": "waypoints", "points": [{"x": 0, "y": 0}, {"x": 1, "y": 0}]},
            "wheel_speed_limit": None,
        },
        "target: type waypoints is timed by the wheel limits: the scenario needs "
        "wheel_speed_limit [rad/s]",
    ),
    "zero-steering-rate": (
        {"steering_rate_limit": 0},
        "steering_rate_limit = 0: must be > 0",
    ),
    "text-steering-rate": (
        {"steering_rate_limit": "fast"},
        "steering_rate_limit = a string of 4 characters: must be a number",
    ),
    "omni-robot-steering-rate": (
        {"robot": str(ROBOTS / "three_omni.yaml")},
        "steering_rate_limit: only for a robot of swerve modules (type: swerve)",
    ),
}


@pytest.mark.parametrize("changes, message", REFUSALS.values(), ids=REFUSALS.keys())
def test_bad_swerve_scenarios_are_refused_in_one_line_and_nothing_is_written(
    capsys, tmp_path, changes, message
):
    path = _scenario(tmp_path, **changes)
    with pytest.raises(ConfigError, match="^" + __import__("re").escape(f"{path}: {message}")):
        load_scenario(path, swerve=True)
    out_dir = tmp_path / "out"
    for command in ("simulate", "compare"):
        status, out, err = _run(capsys, command, path, "--out", out_dir)
        assert status == 2 and out == "", command
        assert err.startswith(f"omnikin: error: {path}: {message}") and err.count("\n") == 1
        assert not out_dir.exists()


def test_the_gain_check_runs_on_the_swerve_command(tmp_path):
    path = _scenario(tmp_path, controller={"type": "exponential", "gain": 250.0})
    with pytest.raises(ConfigError, match=rf"^{path}: controller: .*gain"):
        load_scenario(path, swerve=True)


# ----------------------------------------------------------------------------- command line
def test_omnikin_simulate_writes_the_run_of_the_library(capsys, tmp_path):
    status, out, err = _run(capsys, "simulate", EIGHT, "--out", tmp_path)
    assert status == 0 and err == ""
    assert out.startswith("swerve_square_eight: 1600 steps; settling time ")
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "swerve_square_eight.csv",
        "swerve_square_eight.metrics.json",
    ]
    res = load_scenario(EIGHT, swerve=True).run()
    text = (tmp_path / "swerve_square_eight.csv").read_text()
    assert text == res.to_csv_text()
    header = text.split("\n", 1)[0].split(",")
    assert header[-8:] == ["u_1", "u_2", "u_3", "u_4", "a_1", "a_2", "a_3", "a_4"]
    doc = json.loads((tmp_path / "swerve_square_eight.metrics.json").read_text())
    assert doc["scenario"]["robot"] == "swerve-square" and doc["scenario"]["n_wheels"] == 4
    assert doc["metrics"] == json.loads(json.dumps(res.metrics(0.02, 1e-3).to_dict()))


def test_omnikin_compare_runs_the_papers_laws_on_a_swerve_robot(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    status, out, err = _run(
        capsys, "compare", EIGHT, "--controllers", "exponential,pi", "--out", tmp_path
    )
    assert status == 0 and err == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        f"swerve_square_eight.compare.{e}" for e in ("csv", "json", "png")
    ]
    doc = json.loads((tmp_path / "swerve_square_eight.compare.json").read_text())
    rows = {r["controller"]: r for r in doc["rows"]}
    sc = load_scenario(EIGHT, swerve=True)
    for name, law in (("exponential", sc.controller), ("pi", PIController(0.8, 0.4))):
        res = sc.with_controller(law).run()
        assert rows[name]["peak_wheel_speed"] == float(res.wheel_speeds.max()) <= 40.0
    assert rows["exponential"]["rms_position_error"] < 0.005  # the model-based law tracks
    assert rows["pi"]["rms_position_error"] > rows["exponential"]["rms_position_error"]


def test_a_static_swerve_scenario_gets_there(tmp_path):
    path = _scenario(
        tmp_path,
        target={"type": "static", "x": 1.0, "y": -0.5, "theta_deg": 90},
        duration=10,
    )
    res = load_scenario(path, swerve=True).run()
    assert isinstance(res.target, StaticTarget)
    assert np.linalg.norm(res.error[-1]) < 1e-6


def test_a_swerve_scenario_takes_a_wheel_acceleration_limit(tmp_path):
    sc = load_scenario(_scenario(tmp_path, wheel_acceleration_limit=150.0), swerve=True)
    assert sc.settings.wheel_acceleration_limit == 150.0
    res = sc.run()
    steps = np.diff(res.command.reshape(res.t.size, -1, 2), axis=0)
    change = np.hypot(steps[..., 0], steps[..., 1]).max()
    assert change <= 150.0 * sc.dt * (1 + 1e-9) and change >= 150.0 * sc.dt * (1 - 1e-9)


def test_omnikin_simulate_logs_a_swerve_run_as_mcap(capsys, tmp_path):
    pytest.importorskip("mcap")
    from mcap.reader import make_reader

    log = tmp_path / "run.mcap"
    status, out, err = _run(
        capsys, "simulate", EIGHT, "--out", tmp_path, "--log", log, "--log-every", 100
    )
    assert status == 0 and err == "" and log.exists()
    res = load_scenario(EIGHT, swerve=True).run()
    with open(log, "rb") as fh:
        summary = make_reader(fh).get_summary()
        counts = {
            c.topic: summary.statistics.channel_message_counts[i]
            for i, c in summary.channels.items()
        }
    assert counts["/omnikin/modules"] == counts["/omnikin/wheels"] == 17  # every 100th + last
    with open(log, "rb") as fh:
        msgs = [
            json.loads(m.data)
            for _, _, m in make_reader(fh).iter_messages(
                topics=["/omnikin/modules", "/omnikin/scene"]
            )
        ]
    scene = next(m for m in msgs if "entities" in m)
    assert [e["id"] for e in scene["entities"]][:5] == [
        "body",
        "module_1",
        "module_2",
        "module_3",
        "module_4",
    ]
    modules = [m for m in msgs if "angle" in m]
    assert modules[0]["name"] == ["M1", "M2", "M3", "M4"]
    assert len(modules) == 17
    for j, k in enumerate(list(range(0, 1600, 100)) + [1599]):
        assert modules[j]["angle"] == res.module_angles[k].tolist()
        assert modules[j]["speed"] == res.wheel_speeds[k].tolist()


def test_a_ros2_bag_of_a_swerve_run_has_each_module_s_drive_and_steering_joint(capsys, tmp_path):
    pytest.importorskip("rosbags")
    from rosbags.highlevel import AnyReader

    from omnikin.kinematics.swerve_command import SwerveCommandModel

    bag = tmp_path / "run.bag"
    status, out, err = _run(
        capsys, "simulate", EIGHT, "--out", tmp_path / "o", "--log", bag, "--log-every", "100"
    )
    assert status == 0, err
    res = load_scenario(EIGHT, swerve=True).run()
    logged = list(range(0, 1600, 100)) + [1599]
    joints, odom, cmd, static = [], [], [], []
    with AnyReader([bag / "run.bag.mcap"]) as reader:
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            {"/joint_states": joints, "/odom": odom, "/cmd_vel": cmd, "/tf_static": static}.get(
                conn.topic, []
            ).append(msg)
    assert len(joints) == len(odom) == len(cmd) == 17
    names = [f"M{i}_drive" for i in range(1, 5)] + [f"M{i}_steer" for i in range(1, 5)]
    assert list(joints[0].name) == names
    for msg, k in zip(joints, logged):
        np.testing.assert_array_equal(msg.position[4:], res.module_angles[k])  # steering
        np.testing.assert_array_equal(np.abs(msg.velocity[:4]), res.wheel_speeds[k])  # |spin|
    for msg, k in zip(odom, logged):
        p = msg.pose.pose.position
        assert (p.x, p.y) == (res.pose[k, 0], res.pose[k, 1])
    twist = SwerveCommandModel(res.robot).body_twist(res.command)
    for msg, k in zip(cmd, logged):
        assert (msg.linear.x, msg.linear.y, msg.angular.z) == tuple(twist[k])
    links = {
        tf.child_frame_id: (tf.transform.translation.x, tf.transform.translation.y)
        for tf in static[0].transforms
    }
    assert links == {f"M{i + 1}_link": tuple(p) for i, p in enumerate(res.robot.positions.tolist())}
    # a module pushing forward along where it points spins forward: the drive's sign
    k = 800
    pairs = res.command[k].reshape(4, 2)
    a = res.module_angles[k + 1]
    along = pairs[:, 0] * np.cos(a) + pairs[:, 1] * np.sin(a)
    j = logged.index(800)
    np.testing.assert_array_equal(np.sign(joints[j].velocity[:4]), np.sign(along))


def test_without_swerve_support_a_swerve_scenario_is_refused_naming_the_field(capsys, tmp_path):
    robot_file = EIGHT.parent / "../robots/swerve_square.yaml"  # as the scenario names it
    message = (
        f"{EIGHT}: robot: {robot_file}: wheels[0].type = 'swerve': a swerve robot; this takes "
        f"omni/mecanum robots only"
    )
    with pytest.raises(ConfigError, match="^" + __import__("re").escape(message)):
        load_scenario(EIGHT)
    # the commands that take omni/mecanum robots only refuse it the same way
    # (tests/test_swerve_cli.py: export ros2)


def test_a_swerve_csv_reads_back_bit_for_bit_and_plots(capsys, tmp_path):
    from omnikin.simulation.result import SimulationResult

    res = omnikin.simulate(
        SQUARE,
        ExponentialController(1.0),
        (0.5, 1.0, 0.5),
        (0, 0, 0),
        1.0,
        0.01,
        wheel_speed_limit=15.0,
    )
    path = tmp_path / "run.csv"
    res.to_csv(path)
    back = SimulationResult.from_csv(path)
    assert isinstance(back, SwerveSimulationResult)
    for name in ("t", "pose", "reference", "error", "wheel_speeds", "module_angles"):
        np.testing.assert_array_equal(getattr(back, name), getattr(res, name), err_msg=name)
    pytest.importorskip("matplotlib")
    status, out, err = _run(capsys, "plot", path, "--out", tmp_path / "run.png")
    assert status == 0 and err == "" and (tmp_path / "run.png").stat().st_size > 0
    # module angle columns that do not match the module spins are refused
    lines = path.read_text().splitlines()
    lines[0] = lines[0].rsplit(",", 1)[0]
    lines[1:] = [ln.rsplit(",", 1)[0] for ln in lines[1:]]
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError, match=r"header is not an omnikin result header"):
        SimulationResult.from_csv(bad)


# ----------------------------------------------------------------------------- sensing
SENSING = {
    "sensors": {
        "encoders": {"counts_per_revolution": 4096, "noise": 0.0005},
        "gyro": {"noise_density": 2.0e-4, "bias": 2.0e-3},
    },
    "estimator": {"type": "ekf"},
    "slip_detector": {"threshold": 0.15, "hold_time": 0.05, "window": 0.1},
    "slip": {"events": [{"wheel": 3, "start": 6.0, "duration": 1.0, "fraction": 0.4}]},
    "seed": 2,
}


def test_a_swerve_scenario_with_sensing_runs_the_swerve_ekf_and_names_the_module(tmp_path):
    from omnikin.sensing import KalmanFilter

    sc = load_scenario(_scenario(tmp_path, **SENSING), swerve=True)
    assert isinstance(sc.estimator, KalmanFilter) and sc.imperfections.slip_events[0].wheel == 3
    res = sc.run()
    # the same run as simulate_swerve with the same parts
    run = simulate_swerve(
        sc.robot,
        sc.controller,
        sc.target,
        sc.initial_pose,
        sc.duration,
        sc.dt,
        wheel_speed_limit=sc.wheel_speed_limit,
        sensors=sc.sensors,
        estimator=sc.estimator,
        slip_detector=sc.slip_detector,
        imperfections=sc.imperfections,
    )
    np.testing.assert_array_equal(res.estimate, run.estimate)
    np.testing.assert_array_equal(res.slip, run.slip)
    drift = np.hypot(*(res.estimate[:, :2] - res.pose[:, :2]).T)
    assert drift[res.t < 5.9].max() < 0.02  # encoders and gyro, no absolute sensor
    assert drift.max() < 0.1  # the 1 s slip of module 3 costs a few centimetres
    during = (res.t >= 6.0) & (res.t < 7.1)
    named, counts = np.unique(res.slip[during][res.slip[during] > 0], return_counts=True)
    assert named[np.argmax(counts)] == 3 and counts.max() > 50  # the slipping module, named
    assert not np.any(res.slip[(res.t > 0.5) & (res.t < 5.9)] != 0)  # after the start's turn


def test_omnikin_simulate_of_a_swerve_sensing_scenario_reports_the_estimate(capsys, tmp_path):
    path = _scenario(tmp_path, **SENSING)
    out_dir = tmp_path / "out"
    status, out, err = _run(capsys, "simulate", path, "--out", out_dir)
    assert status == 0 and err == "", err
    doc = json.loads((out_dir / "s.metrics.json").read_text())
    res = load_scenario(path, swerve=True).run()
    text = (out_dir / "s.csv").read_text()
    assert text == res.to_csv_text()
    header = text.split("\n", 1)[0].split(",")
    assert header[-4:] == ["a_1", "a_2", "a_3", "a_4"]
    assert {"x_est", "y_est", "theta_est", "slip"} <= set(header)
    back = SimulationResult.from_csv(out_dir / "s.csv")
    assert isinstance(back, SwerveSimulationResult)
    np.testing.assert_array_equal(back.module_angles, res.module_angles)
    np.testing.assert_array_equal(back.estimate, res.estimate)
    sensing = doc["sensing"]
    assert sensing["estimate_error"]["max_position"] < 0.1
    assert 3 in sensing["slip"]["wheels_named"] and sensing["slip"]["flagged_steps"] > 50


# ----------------------------------------------------------------------------- review fixes
def test_the_limited_law_runs_on_a_swerve_robot_and_in_compare(capsys, tmp_path):
    from omnikin import LimitedController
    from omnikin.control.twist_limiter import TwistLimiter

    lim = TwistLimiter.from_wheel_limits(SQUARE, 40.0, 400.0)
    # each axis alone, the busiest module at its limit: v = r·L, ω = r·L / (corner distance)
    r = float(SQUARE.radii[0])
    assert lim.linear_x.max_velocity == pytest.approx(r * 40.0, rel=1e-12)
    corner = float(np.hypot(*SQUARE.positions[0]))
    assert lim.angular_z.max_velocity == pytest.approx(r * 40.0 / corner, rel=1e-12)
    res = omnikin.simulate(
        SQUARE,
        LimitedController(ExponentialController(2.0), lim),
        (1.0, 0.5, 0.3),
        (0, 0, 0),
        4.0,
        0.01,
    )
    assert np.abs(res.error[-1]).max() < 1e-3
    status, out, err = _run(
        capsys, "compare", EIGHT, "--controllers", "exponential,limited", "--out", tmp_path
    )
    assert status == 0 and err == "", err
    assert "limiter(linear_x(max_velocity=2.032)" in out


def test_the_demand_check_sees_the_acceleration_disc(tmp_path):
    # heading held on a circle: the spins stay constant, the modules' command turns at 2 rad/s
    path = _scenario(
        tmp_path,
        target={"type": "trajectory", "x": "cos(2*t)", "y": "sin(2*t)", "theta": "0"},
        wheel_acceleration_limit=20.0,
    )
    d = load_scenario(path, swerve=True).wheel_demand
    v = 2.0  # m/s; the command (u_x, u_y) = v/r turns at 2 rad/s: |du/dt| = 2·v/r
    assert d.peak_acceleration == pytest.approx(2.0 * v / 0.0508, rel=1e-3)
    assert d.over_acceleration_fraction == 1.0 and d.peak_speed == pytest.approx(v / 0.0508)


def test_a_swerve_robot_with_a_drivetrain_section_is_refused(tmp_path):
    robot = tmp_path / "r.yaml"
    robot.write_text((ROBOTS / "swerve_square.yaml").read_text() + "drivetrain: {motor: neo}\n")
    path = _scenario(tmp_path, robot=str(robot))
    with pytest.raises(
        ConfigError,
        match=rf"^{__import__('re').escape(str(robot))}: drivetrain: not modelled for a swerve",
    ):
        load_scenario(path, swerve=True)


def test_a_swerve_result_has_the_one_line_repr_and_plain_csvs_read_back_plain(tmp_path):
    res = omnikin.simulate(SQUARE, ExponentialController(1.0), (0.5, 0, 0), (0, 0, 0), 0.5, 0.01)
    assert "\n" not in repr(res) and len(repr(res)) < 300
    plain = omnikin.simulate(
        omnikin.presets.three_omni(), ExponentialController(1.0), (0.5, 0, 0), (0, 0, 0), 0.5, 0.01
    )
    p = tmp_path / "plain.csv"
    p.write_text(plain.to_csv_text())
    back = SwerveSimulationResult.from_csv(p)
    assert type(back) is SimulationResult and back.to_csv_text() == plain.to_csv_text()


def test_a_swerve_study_has_small_chunks(tmp_path):
    from omnikin.study.spec import study_from_mapping

    study = study_from_mapping(
        {"scenario": str(EIGHT), "parameters": {"controller.gain": {"linspace": [1, 3, 40]}}},
        str(tmp_path / "s.yaml"),
        tmp_path,
    )
    assert study.engine == "swerve" and study.chunk_size == 16 and len(study.chunks) == 3


def test_a_swerve_study_varies_sensing_and_each_case_is_its_simulate(tmp_path):
    from omnikin.sensing import Gyro, KalmanFilter, Sensors, SlipDetector, WheelEncoders
    from omnikin.simulation.plant import PlantImperfections, SlipEvent
    from omnikin.study.run import run_study
    from omnikin.study.sensing import sensor_seed
    from omnikin.study.spec import study_from_mapping

    path = _scenario(tmp_path, **SENSING, duration=7)  # the slip of module 3 is at 6-7 s
    study = study_from_mapping(
        {
            "scenario": str(path),
            "parameters": {
                "sensors.encoders.noise": {"grid": [0.0, 2e-3]},
                "slip.events[0].fraction": {"grid": [0.2, 0.6]},
            },
            "seed": 4,
        },
        str(tmp_path / "s.yaml"),
        tmp_path,
    )
    assert study.engine == "swerve" and study.n_cases == 4
    t = run_study(study, tmp_path / "out").table
    assert t["status"].tolist() == ["ok"] * 4
    base = study.base
    for i, case in enumerate(study.cases):
        p = case.params
        res = omnikin.simulate(
            base.robot,
            base.controller,
            base.target,
            base.initial_pose,
            settings=base.settings,
            sensors=Sensors(
                encoders=WheelEncoders(4096, noise=p["sensors.encoders.noise"]),
                gyro=Gyro(noise_density=2.0e-4, bias=2.0e-3),
                seed=sensor_seed(4, case.id),
            ),
            estimator=KalmanFilter(),
            slip_detector=SlipDetector(0.15, 0.05, 0.1),
            imperfections=PlantImperfections(
                slip_events=(
                    SlipEvent(
                        wheel=3, start=6.0, duration=1.0, fraction=p["slip.events[0].fraction"]
                    ),
                )
            ),
        )
        d = np.hypot(*(res.estimate[:, :2] - res.pose[:, :2]).T)
        assert t["estimate_final_error"][i] == d[-1]
        assert t["iae"][i] == res.metrics().iae
    named = t["slip_detection_rate"]  # the 60 % slip is seen in both noise settings
    assert np.all(named[t["slip.events[0].fraction"] == 0.6] == 1.0)


@pytest.mark.parametrize(
    "name, spec",
    [("latency", {"grid": [0, 1]}), ("slip.traction_limit", {"grid": [10, 20]})],
)
def test_a_swerve_study_refuses_what_the_swerve_plant_does_not_model(tmp_path, name, spec):
    from omnikin.study.spec import study_from_mapping

    path = _scenario(tmp_path, **SENSING)
    with pytest.raises(ConfigError, match=rf"parameters\.{name}: not modelled for a swerve robot"):
        study_from_mapping(
            {"scenario": str(path), "parameters": {name: spec}}, str(tmp_path / "s.yaml"), tmp_path
        )


def test_waypoints_are_timed_for_the_swerve_modules(tmp_path):
    """Issue 22 item 5: a swerve scenario's waypoints are planned time-optimally under every
    module's spin, acceleration and steering rate limits (the scenario's 8 rad/s)."""
    from omnikin.planning.swerve_time_optimal import swerve_time_optimal_trajectory
    from omnikin import Trajectory

    points = [{"x": 0, "y": 0}, {"x": 1.5, "y": 0.5}, {"x": 2.5, "y": -0.5}, {"x": 3.5, "y": 0}]
    path = _scenario(
        tmp_path,
        target={"type": "waypoints", "points": points, "heading": "tangent"},
        initial_pose={"x": 0, "y": 0, "theta_deg": 0},
        wheel_acceleration_limit=200,
        duration=6,
    )
    sc = load_scenario(path, swerve=True)
    assert isinstance(sc.target, Trajectory)
    robot = sc.robot
    assert robot.steering_rate_limits.tolist() == [8.0] * 4
    direct = swerve_time_optimal_trajectory(
        robot,
        [(p["x"], p["y"]) for p in points],
        wheel_speed_limit=40.0,
        wheel_acceleration_limit=200.0,
        heading="tangent",
    )
    assert sc.target.duration == direct.duration
    res = sc.run()
    assert float(res.module_speeds.max()) <= 40.0 * (1 + 1e-9)
    assert np.hypot(*(res.pose[-1, :2] - [3.5, 0.0])) < 0.02


def test_a_recorded_target_drives_a_swerve_robot(tmp_path):
    csv = tmp_path / "lap.csv"
    t = np.arange(0.0, 4.01, 0.1)
    np.savetxt(
        csv,
        np.column_stack([t, 0.5 * t, 0.2 * np.sin(t), 0.1 * t]),
        delimiter=",",
        header="t,x,y,theta",
        comments="",
    )
    path = _scenario(
        tmp_path,
        target={"type": "recorded", "file": str(csv)},
        initial_pose={"x": 0, "y": 0, "theta_deg": 0},
        duration=4,
    )
    res = load_scenario(path, swerve=True).run()
    assert np.hypot(*res.error[-1, :2]) < 0.02
