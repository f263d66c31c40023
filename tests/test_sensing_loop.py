"""Sensing in the closed loop: the controller sees the estimate, the plant slips and lags, the
result and its CSV carry the estimate and the slip flags, scenario files hold the new keys, and
every bad input is refused naming the field."""

from __future__ import annotations


import numpy as np
import pytest
import yaml

import omnikin
from omnikin import ConfigError, SimulationResult, presets
from omnikin.control import ExponentialController
from omnikin.errors import SimulationError
from omnikin.formats.scenario import load_scenario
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
from omnikin.simulation import csv_header
from omnikin.simulation.plant import IdealPlant, PlantImperfections, SlipEvent

DT = 0.01
TARGET = omnikin.TrajectoryTarget.from_expressions(x="0.5*sin(t)", y="0.5-0.5*cos(t)")
FULL = Sensors(
    encoders=WheelEncoders(1024, noise=1e-3),
    gyro=Gyro(1e-3, 0.001),
    pose=PoseSensor(rate=10.0, latency=0.05),
    seed=4,
)


def run(robot=None, **kw):
    kw.setdefault("duration", 1.0)
    return omnikin.simulate(
        robot or presets.four_mecanum(), ExponentialController(2.0), TARGET, (0, 0, 0), dt=DT, **kw
    )


class Recorder:
    """The model-based law, keeping the poses it was shown."""

    def __init__(self):
        self.inner, self.seen = ExponentialController(2.0), []

    def start(self, robot, dt):
        return self.inner.start(robot, dt)

    def step(self, s, state):
        self.seen.append((s.pose.copy(), s.error.copy(), s.reference.copy()))
        return self.inner.step(s, state)


def test_the_controller_sees_the_estimate_and_the_result_keeps_the_truth():
    rec = Recorder()
    res = omnikin.simulate(
        presets.four_mecanum(),
        rec,
        TARGET,
        (0, 0, 0),
        1.0,
        DT,
        sensors=FULL,
        estimator=KalmanFilter(),
    )
    seen = np.array([p for p, _, _ in rec.seen])
    np.testing.assert_array_equal(seen, res.estimate)
    np.testing.assert_allclose(
        [e for _, e, _ in rec.seen], res.estimate - res.reference, atol=1e-12
    )
    np.testing.assert_allclose(res.error, res.pose - res.reference, atol=1e-12)
    assert np.max(np.abs(res.estimate - res.pose)) > 1e-4
    assert res.estimate_covariance.shape == (res.t.size, 3, 3)
    assert res.slip.shape == (res.t.size,)


def test_without_sensing_nothing_changes():
    plain = run()
    assert plain.estimate is None and plain.estimate_covariance is None and plain.slip is None
    assert plain.to_csv_text().splitlines()[0] == ",".join(csv_header(4))
    odo = run(sensors=Sensors(), estimator=WheelOdometry())
    assert odo.estimate_covariance is None and odo.estimate.shape == (100, 3)


def test_the_same_seed_gives_the_same_run_and_another_seed_another():
    a = run(sensors=FULL, estimator=KalmanFilter())
    b = run(sensors=FULL, estimator=KalmanFilter())
    c = run(sensors=Sensors(FULL.encoders, FULL.gyro, FULL.pose, seed=5), estimator=KalmanFilter())
    np.testing.assert_array_equal(a.estimate, b.estimate)
    np.testing.assert_array_equal(a.pose, b.pose)
    assert np.max(np.abs(a.estimate - c.estimate)) > 1e-5


def test_the_csv_gains_the_sensing_columns_and_reads_them_back(tmp_path):
    res = run(
        robot=presets.six_omni(),
        sensors=Sensors(),
        estimator=WheelOdometry(),
        slip_detector=SlipDetector(),
        imperfections=PlantImperfections(slip_events=(SlipEvent(6, 0.3, 0.4, 0.5),)),
    )
    assert np.any(res.slip == 6)  # wheel 6 runs at 20 rad/s here (wheel 2 stands still)
    path = tmp_path / "run.csv"
    res.to_csv(path)
    header = path.read_text().splitlines()[0].split(",")
    assert header == csv_header(6) + ["x_est", "y_est", "theta_est", "slip"]
    back = SimulationResult.from_csv(path)
    np.testing.assert_array_equal(back.estimate, res.estimate)
    np.testing.assert_array_equal(back.slip, res.slip)
    np.testing.assert_array_equal(back.wheel_speeds, res.wheel_speeds)
    np.testing.assert_array_equal(back.pose, res.pose)


def test_a_csv_with_a_bad_slip_column_is_refused(tmp_path):
    res = run(sensors=Sensors(), estimator=WheelOdometry())
    lines = res.to_csv_text().splitlines()
    lines[3] = lines[3].rsplit(",", 1)[0] + ",0.5"
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(
        ConfigError,
        match=r"bad.csv: column slip must hold whole numbers from "
        r"-1 to 4",
    ):
        SimulationResult.from_csv(path)


# ----------------------------------------------------------------------------- the plant
def test_a_slip_event_moves_the_body_less_and_the_wheel_spins_at_its_command():
    robot = presets.four_mecanum()
    u = robot.body_wheel_speeds([1.0, 0.0, 0.0])
    plain = IdealPlant(robot, (0, 0, 0), dt=DT)
    slipping = IdealPlant(
        robot,
        (0, 0, 0),
        dt=DT,
        imperfections=PlantImperfections(
            slip_events=(SlipEvent(wheel=1, start=0.0, duration=1.0, fraction=1.0),)
        ),
    )
    for _ in range(10):
        plain.apply(u)
        slipping.apply(u)
    # wheel 1 contributes nothing: the body moves with G_b†(u − u_1 e_1)
    expected = robot.body_pseudo_inverse @ (u - u[0] * np.eye(4)[0])
    np.testing.assert_allclose(slipping.pose(), omnikin.se2_exp(expected, 0.1), atol=1e-12)
    assert slipping.wheel_angles()[0] == pytest.approx(u[0] * 0.1, rel=1e-12)
    np.testing.assert_allclose(
        slipping.wheel_angles()[1:], (robot.body_jacobian @ expected)[1:] * 0.1, atol=1e-12
    )
    np.testing.assert_allclose(plain.wheel_angles(), u * 0.1, atol=1e-12)


def test_command_latency_delays_the_plant_by_whole_steps():
    robot = presets.four_mecanum()
    cmds = [robot.body_wheel_speeds([np.sin(k), np.cos(k), 0.3]) for k in range(20)]
    now, late = (
        IdealPlant(robot, (0, 0, 0), dt=DT),
        IdealPlant(robot, (0, 0, 0), dt=DT, imperfections=PlantImperfections(latency_steps=3)),
    )
    for _ in range(3):
        late.apply(np.full(4, 99.0))  # held back; the plant acts on zeros meanwhile
    np.testing.assert_array_equal(late.pose(), [0, 0, 0])
    for c in cmds[:-3]:
        now.apply(c)
    late2 = IdealPlant(robot, (0, 0, 0), dt=DT, imperfections=PlantImperfections(latency_steps=3))
    for c in cmds:
        late2.apply(c)
    np.testing.assert_allclose(late2.pose(), now.pose(), atol=1e-14)


def test_a_traction_limit_lets_the_ground_speed_follow_at_the_limit():
    robot = presets.four_mecanum()
    u = robot.body_wheel_speeds([1.0, 0.0, 0.0])  # 20 rad/s on every wheel
    plant = IdealPlant(
        robot, (0, 0, 0), dt=DT, imperfections=PlantImperfections(traction_limit=100.0)
    )
    for _ in range(10):
        plant.apply(u)
    # ground speed 1, 2, …, 10 rad/s: the body moved Σ k·0.01·r·dt
    assert plant.pose()[0] == pytest.approx(
        sum(k * 1.0 for k in range(1, 11)) * 0.05 * DT, rel=1e-12
    )
    np.testing.assert_allclose(plant.wheel_angles(), 20.0 * 10 * DT)  # spinning at command


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: SlipEvent(0, 0.0, 1.0, 0.1), r"slip.events.wheel = 0: must be a wheel number"),
        (lambda: SlipEvent(1, -1.0, 1.0, 0.1), r"slip.events.start = -1.0: must be >= 0"),
        (lambda: SlipEvent(1, 0.0, 0.0, 0.1), r"slip.events.duration = 0.0: must be > 0"),
        (
            lambda: SlipEvent(1, 0.0, 1.0, 1.5),
            r"slip.events.fraction = 1.5: must be >= -1 and <= 1",
        ),
        (lambda: SlipEvent(1, 0.0, 1.0, 0.0), r"slip.events.fraction = 0: must be non-zero"),
        (
            lambda: PlantImperfections(traction_limit=-5.0),
            r"slip.traction_limit = -5.0: must be > 0",
        ),
        (lambda: PlantImperfections(latency_steps=1.5), r"latency = 1.5: must be a whole number"),
        (lambda: PlantImperfections(slip_events=("x",)), r"slip_events: 'x' is not"),
    ],
    ids=[
        "wheel",
        "start",
        "duration",
        "fraction",
        "fraction-zero",
        "traction",
        "latency",
        "event-type",
    ],
)
def test_bad_imperfections_are_refused(make, match):
    with pytest.raises(SimulationError, match=match):
        make()


def test_imperfections_that_do_not_fit_the_robot_are_refused():
    with pytest.raises(SimulationError, match=r"slip.events.wheel = 5: the robot has 4 wheels"):
        run(imperfections=PlantImperfections(slip_events=(SlipEvent(5, 0.0, 1.0, 0.1),)))
    with pytest.raises(SimulationError, match=r"slip.traction_limit has 2 entries"):
        run(imperfections=PlantImperfections(traction_limit=(1.0, 2.0)))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(estimator=KalmanFilter()), r"estimator = KalmanFilter: needs sensors"),
        (dict(sensors=Sensors()), r"sensors/slip_detector given without an estimator"),
        (
            dict(sensors=Sensors(), estimator=WheelOdometry(), slip_detector=0.1),
            r"slip_detector = float object: must be an omnikin.sensing.SlipDetector",
        ),
        (dict(sensors={"gyro": 1}, estimator=WheelOdometry()), r"sensors = dict object: must be"),
        (dict(sensors=Sensors(), estimator="ekf"), r"estimator = str object: must be an estimator"),
        (dict(sensors=Sensors(), estimator=GyroOdometry()), r"GyroOdometry: needs a gyro"),
        (
            dict(sensors=Sensors(pose=PoseSensor(rate=1000.0)), estimator=KalmanFilter()),
            r"pose.rate = 1000 Hz: must not exceed the control rate 1/dt = 100 Hz",
        ),
        (
            dict(
                sensors=Sensors(),
                estimator=WheelOdometry(),
                slip_detector=SlipDetector(),
                robot=presets.three_omni(),
            ),
            r"slip cannot be detected from the wheels alone",
        ),
        (dict(imperfections="slip"), r"imperfections = 'slip': must be an"),
    ],
    ids=[
        "estimator-no-sensors",
        "sensors-no-estimator",
        "detector-type",
        "sensors-type",
        "estimator-type",
        "no-gyro",
        "rate",
        "three-wheels",
        "imperfections-type",
    ],
)
def test_bad_sensing_arguments_are_refused_before_the_run(kwargs, match):
    with pytest.raises(SimulationError, match=match):
        run(**kwargs)


# ----------------------------------------------------------------------------- scenarios
BASE = {
    "robot": {"preset": "four_mecanum"},
    "controller": {"type": "exponential", "gain": 2.0},
    "target": {"type": "trajectory", "x": "0.5*sin(t)", "y": "0.5-0.5*cos(t)"},
    "initial_pose": {"x": 0, "y": 0},
    "duration": 0.5,
    "dt": 0.01,
}
SENSING = {
    "sensors": {
        "encoders": {"counts_per_revolution": 1024, "noise": 0.001},
        "gyro": {"noise_density": 0.001, "bias": 0.001},
        "pose": {"rate": 10, "noise": {"x": 0.02, "y": 0.02, "theta": 0.01}, "latency": 0.05},
    },
    "estimator": {"type": "ekf", "slip_std": 0.02},
    "slip_detector": {"threshold": 0.2, "hold_time": 0.02},
    "slip": {
        "traction_limit": [500, 500, 500, 500],
        "events": [{"wheel": 2, "start": 0.1, "duration": 0.2, "fraction": 0.3}],
    },
    "latency": 1,
    "seed": 9,
}


def _write(tmp_path, data):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_scenario_with_the_sensing_keys_runs_as_the_api_does(tmp_path):
    sc = load_scenario(_write(tmp_path, {**BASE, **SENSING}))
    assert sc.sensors == Sensors(
        WheelEncoders(1024, 0.001),
        Gyro(0.001, 0.001),
        PoseSensor(10.0, (0.02, 0.02, 0.01), 0.05),
        seed=9,
    )
    assert sc.estimator == KalmanFilter(slip_std=0.02)
    assert sc.slip_detector == SlipDetector(threshold=0.2, hold_time=0.02)
    assert sc.imperfections == PlantImperfections((SlipEvent(2, 0.1, 0.2, 0.3),), (500.0,) * 4, 1)
    res = sc.run()
    api = omnikin.simulate(
        sc.robot,
        sc.controller,
        sc.target,
        sc.initial_pose,
        0.5,
        0.01,
        sensors=sc.sensors,
        estimator=sc.estimator,
        slip_detector=sc.slip_detector,
        imperfections=sc.imperfections,
    )
    np.testing.assert_array_equal(res.estimate, api.estimate)
    assert np.any(res.slip == -1)


@pytest.mark.parametrize(
    "change, match",
    [
        (
            {"sensors": {"encoders": {"counts_per_revolution": 0}}},
            r"s.yaml: sensors.encoders.counts_per_revolution = 0: must be a whole number >= 1",
        ),
        (
            {"sensors": {"encoders": {"noise": -1}}},
            r"s.yaml: sensors.encoders.noise = -1: must be >= 0",
        ),
        (
            {"sensors": {"encoders": {"noise": float("nan")}}},
            r"s.yaml: sensors.encoders.noise = nan: must be a finite number",
        ),
        (
            {"sensors": {"gyro": {"noise_density": -0.1}}},
            r"s.yaml: sensors.gyro.noise_density = -0.1: must be >= 0",
        ),
        ({"sensors": {"gyro": {"colour": 1}}}, r"s.yaml: sensors.gyro.colour: unknown key"),
        (
            {"sensors": {"pose": {"rate": 500}}},
            r"s.yaml: sensors.pose.rate = 500: must not exceed the control rate 1/dt = 100 Hz",
        ),
        ({"sensors": {"pose": {"rate": 0}}}, r"s.yaml: sensors.pose.rate = 0: must be > 0"),
        (
            {"sensors": {"pose": {"noise": {"x": 0.1, "y": 0.1}}}},
            r"s.yaml: sensors.pose.noise: missing required key 'theta'",
        ),
        ({"sensors": {}, "seed": -2}, r"s.yaml: seed = -2: must be a whole number >= 0"),
        ({"seed": 1}, r"s.yaml: seed: a seed needs sensors"),
        ({"estimator": {"type": "ekf"}}, r"s.yaml: estimator: needs sensors"),
        (
            {"sensors": {}, "estimator": {"type": "kalman"}},
            r"s.yaml: estimator.type = 'kalman': must be one of: odometry, gyro_odometry, ekf",
        ),
        (
            {"sensors": {}, "estimator": {"type": "ekf", "slip_std": -1}},
            r"s.yaml: estimator.slip_std = -1.0: must be >= 0",
        ),
        (
            {"sensors": {}, "estimator": {"type": "gyro_odometry"}},
            r"s.yaml: estimator: estimator = GyroOdometry: needs a gyro",
        ),
        ({"sensors": {}, "slip_detector": {}}, r"s.yaml: slip_detector: needs an estimator"),
        (
            {
                "robot": {"preset": "three_omni"},
                "sensors": {},
                "estimator": {"type": "odometry"},
                "slip_detector": {},
            },
            r"s.yaml: slip_detector: .*identically zero",
        ),
        (
            {"slip": {"events": [{"wheel": 9, "start": 0, "duration": 1, "fraction": 0.1}]}},
            r"s.yaml: slip.events\[0\].wheel = 9: the robot has 4 wheels",
        ),
        (
            {"slip": {"events": [{"wheel": 1, "start": 0, "duration": 1}]}},
            r"s.yaml: slip.events\[0\]: missing required key 'fraction'",
        ),
        (
            {"slip": {"events": [{"wheel": 1, "start": 0, "duration": 1, "fraction": 2}]}},
            r"s.yaml: slip.events.fraction = 2.0: must be >= -1 and <= 1",
        ),
        ({"slip": {"traction_limit": -3}}, r"s.yaml: slip.traction_limit = -3: must be > 0"),
        ({"latency": 0.5}, r"s.yaml: latency = 0.5: must be a whole number >= 0"),
    ],
    ids=[
        "cpr",
        "enc-noise",
        "enc-nan",
        "gyro-noise",
        "gyro-key",
        "rate-high",
        "rate-zero",
        "pose-noise",
        "seed",
        "seed-alone",
        "estimator-no-sensors",
        "estimator-type",
        "ekf-field",
        "no-gyro",
        "detector-alone",
        "three-wheels",
        "event-wheel",
        "event-key",
        "fraction",
        "traction",
        "latency",
    ],
)
def test_scenario_sensing_mistakes_name_the_file_and_field(tmp_path, change, match):
    with pytest.raises(ConfigError, match=match):
        load_scenario(_write(tmp_path, {**BASE, **change}))


def test_plot_estimate_draws_truth_against_estimate():
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from omnikin.figures.run import plot_estimate, plot_result

    res = run(
        robot=presets.six_omni(),
        sensors=FULL,
        estimator=KalmanFilter(),
        slip_detector=SlipDetector(),
        imperfections=PlantImperfections(slip_events=(SlipEvent(1, 0.3, 0.4, 0.5),)),
    )
    axes = Figure().subplots(1, 4)
    plot_result(res, axes[:3])
    labels = [a.get_label() for a in plot_estimate(res, axes[3])]
    assert "3σ position bound" in labels and "slip flagged" in labels
    assert "estimate x̂" in [line.get_label() for line in axes[0].get_lines()]
    with pytest.raises(ValueError, match="the result has no estimate"):
        plot_estimate(run(), axes[3])


def test_the_mujoco_plant_reads_its_encoders_from_the_hub_joints():
    pytest.importorskip("mujoco")
    from omnikin.physics import closed_loop, load_model

    robot = presets.four_mecanum()
    res = closed_loop(
        load_model(robot),
        ExponentialController(2.0),
        TARGET,
        (0, 0, 0),
        0.5,
        DT,
        sensors=Sensors(encoders=WheelEncoders(None)),
        estimator=WheelOdometry(),
    )
    # the physics' own slip: the wheels spin up against the floor in the first 0.1 s (a step
    # command from rest), then the odometry error stops growing
    err = np.hypot(*(res.estimate[:, :2] - res.pose[:, :2]).T)
    assert 1e-3 < err.max() < 0.05
    assert err[-1] - err[25] < 0.2 * err[25]
    assert res.integrator == "mujoco" and res.slip.shape == (50,)
