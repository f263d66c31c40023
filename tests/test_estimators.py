"""Estimators (:mod:`omnikin.sensing.estimators`): noise-free odometry is the true pose to 1e-9
over the paper's Fig. 10 run, the gyro odometry is WPILib's, the Kalman filter is consistent
(NEES), handles late fixes by re-propagation exactly, beats odometry when it has fixes, and
reports divergence naming the step."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import omnikin
from omnikin import presets
from omnikin.errors import SimulationError
from omnikin.kinematics.odometry import Odometry
from omnikin.sensing import (
    Gyro,
    GyroOdometry,
    KalmanFilter,
    PoseSensor,
    SensorReading,
    Sensors,
    SlipDetector,
    WheelEncoders,
    WheelOdometry,
)
from omnikin.simulation.plant import PlantImperfections, SlipEvent

FIG10 = dict(duration=12.0, dt=0.01)
X0 = (0.2, 0.2, math.radians(-30))
EXACT = Sensors(encoders=WheelEncoders(counts_per_revolution=None), gyro=Gyro())


def fig10(estimator, sensors=EXACT, **kw):
    return omnikin.simulate(
        presets.three_omni(),
        omnikin.ExponentialController(0.8),
        omnikin.paper_moving_target("three_omni"),
        X0,
        sensors=sensors,
        estimator=estimator,
        **FIG10,
        **kw,
    )


@pytest.mark.parametrize(
    "estimator",
    [WheelOdometry(), GyroOdometry(), KalmanFilter()],
    ids=["odometry", "gyro-odometry", "ekf"],
)
def test_noise_free_estimators_equal_the_true_pose_over_the_fig10_run(estimator):
    res = fig10(estimator)  # the 2 m circle at 12.6 m/s, exact (zero-order-hold) plant
    assert np.max(np.abs(res.estimate - res.pose)) < 1e-9
    ideal = omnikin.simulate(
        presets.three_omni(),
        omnikin.ExponentialController(0.8),
        omnikin.paper_moving_target("three_omni"),
        X0,
        **FIG10,
    )
    assert np.max(np.abs(res.pose - ideal.pose)) < 1e-9  # so the run is the paper's run


def test_wheel_odometry_is_omnikin_odometry_on_the_readings():
    robot = presets.four_mecanum()
    sensors = Sensors(encoders=WheelEncoders(256, noise=1e-3), seed=2)
    res = omnikin.simulate(
        robot,
        omnikin.ExponentialController(1.0),
        omnikin.StaticTarget((1.0, 0.5, 0.7)),
        (0, 0, 0),
        2.0,
        0.01,
        sensors=sensors,
        estimator=WheelOdometry(),
    )
    # replay: the same readings through Odometry by hand (the suite is seeded)
    from omnikin.sensing import SensorSuite
    from omnikin.simulation.plant import IdealPlant

    plant = IdealPlant(robot, (0, 0, 0), dt=0.01)
    suite = SensorSuite(sensors, 4, 0.01)
    odo, prev = Odometry.start(robot), None
    for k in range(res.t.size):
        r = suite.read(k, plant)
        if prev is not None:
            odo = odo.update(r.wheel_angles - prev)
        prev = r.wheel_angles
        np.testing.assert_allclose(odo.pose, res.estimate[k], atol=1e-12)
        plant.apply(res.wheel_speeds[k])
    assert np.max(np.abs(res.estimate - res.pose)) > 1e-4  # the noise did something


def test_gyro_odometry_takes_the_heading_from_the_gyro():
    res = fig10(
        GyroOdometry(), Sensors(encoders=WheelEncoders(None, noise=1e-3), gyro=Gyro(bias=0.01))
    )
    # the heading error is the gyro's bias·t alone; the wheels' noise does not reach it
    np.testing.assert_allclose(res.estimate[:, 2] - res.pose[:, 2], 0.01 * res.t, atol=1e-9)


def _nees_runs(seeds, steps=300):
    robot = presets.four_mecanum()
    sensors = dict(
        encoders=WheelEncoders(None, noise=2e-3),
        gyro=Gyro(noise_density=2e-3),
        pose=PoseSensor(rate=5.0, noise=(0.02, 0.02, 0.01), latency=0.04),
    )
    target = omnikin.TrajectoryTarget.from_expressions(x="0.5*sin(t)", y="0.5-0.5*cos(t)")
    out = []
    for s in seeds:
        res = omnikin.simulate(
            robot,
            omnikin.ExponentialController(2.0),
            target,
            (0, 0, 0),
            steps * 0.01,
            0.01,
            sensors=Sensors(**sensors, seed=s),
            estimator=KalmanFilter(
                initial_position_std=1e-6, initial_heading_std=1e-6, slip_std=0.0
            ),
        )
        d = res.estimate - res.pose
        out.append(np.einsum("ki,kij,kj->k", d, np.linalg.inv(res.estimate_covariance), d))
    return np.array(out)


def test_the_kalman_filter_is_consistent_nees():
    nees = _nees_runs(range(24))  # (runs, K): 3 dof each
    later = nees[:, 50:]
    # the mean over 24 runs of a chi2(3) has a 99 % interval of about [2.2, 3.9]
    assert 2.0 < later.mean() < 4.2
    per_step = later.mean(axis=0)  # 24 runs: chi2(72)/24 within [1.9, 4.3] at 99.9 %
    assert np.mean((per_step > 1.6) & (per_step < 4.7)) > 0.95


def _reading(angles, gyro=None, fix=None, step=-1):
    return SensorReading(
        np.asarray(angles, float), gyro, None if fix is None else np.asarray(fix, float), step
    )


def test_a_late_fix_is_applied_where_it_was_taken_and_re_propagated():
    robot = presets.four_mecanum()
    late = Sensors(gyro=Gyro(1e-3), pose=PoseSensor(rate=10.0, latency=0.04))
    now = Sensors(gyro=Gyro(1e-3), pose=PoseSensor(rate=10.0, latency=0.0))
    a = KalmanFilter().start(robot, 0.01, (0, 0, 0), late)
    b = KalmanFilter().start(robot, 0.01, (0, 0, 0), now)
    rng = np.random.default_rng(0)
    angles, gyro = np.zeros(4), 0.0
    fix = np.array([0.03, -0.02, 0.01])
    for k in range(12):
        angles = angles + 0.2 + 0.01 * rng.normal(size=4)
        gyro += 0.001
        ra = _reading(angles, gyro, fix if k == 9 else None, 5 if k == 9 else -1)
        rb = _reading(angles, gyro, fix if k == 5 else None, 5 if k == 5 else -1)
        xa, pa = a.update(k, ra)
        xb, pb = b.update(k, rb)
        if k >= 9:  # once the late fix has arrived, the two filters agree
            np.testing.assert_allclose(xa, xb, atol=1e-12)
            np.testing.assert_allclose(pa, pb, atol=1e-15)
        elif k >= 5:
            assert np.max(np.abs(xa - xb)) > 1e-4


def test_with_fixes_and_the_slip_detector_the_kalman_filter_beats_gyro_odometry_under_slip():
    robot = presets.four_mecanum()
    target = omnikin.TrajectoryTarget.from_expressions(x="sin(t)", y="1-cos(t)")
    slips = PlantImperfections(
        slip_events=tuple(SlipEvent(w, 1.0 + w, 0.5, 0.3) for w in (1, 2, 3))
    )
    sensors = Sensors(gyro=Gyro(1e-3), pose=PoseSensor(rate=5.0, latency=0.05), seed=1)
    errors = {}
    for est in (GyroOdometry(), KalmanFilter()):
        res = omnikin.simulate(
            robot,
            omnikin.ExponentialController(2.0),
            target,
            (0, 0, 0),
            5.0,
            0.01,
            sensors=sensors,
            estimator=est,
            imperfections=slips,
            slip_detector=SlipDetector(),
        )
        errors[type(est).__name__] = np.hypot(*(res.estimate[-1, :2] - res.pose[-1, :2]))
    assert errors["KalmanFilter"] < 0.5 * errors["GyroOdometry"]


def test_a_fix_far_beyond_the_covariance_reports_divergence_naming_the_step():
    est = KalmanFilter(divergence_nis=100.0).start(
        presets.four_mecanum(), 0.01, (0, 0, 0), Sensors(pose=PoseSensor())
    )
    est.update(0, _reading(np.zeros(4)))
    with pytest.raises(
        SimulationError,
        match=r"Kalman filter diverged at step 1 \(t = 0.01 s\)"
        r": a pose fix is .* beyond divergence_nis = 100",
    ):
        est.update(1, _reading(np.zeros(4), fix=[50.0, 0, 0], step=1))


def test_a_non_finite_reading_reports_divergence_naming_the_step():
    est = KalmanFilter().start(presets.four_mecanum(), 0.01, (0, 0, 0), Sensors())
    est.update(0, _reading(np.zeros(4)))
    est.update(1, _reading(np.full(4, 0.1)))
    with pytest.raises(
        SimulationError, match=r"diverged at step 2 .*a sensor reading is not finite"
    ):
        est.update(2, _reading([np.inf, 0.1, 0.1, 0.1]))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(initial_position_std=-1.0), r"estimator.initial_position_std = -1.0: must be >= 0"),
        (dict(slip_std=float("nan")), r"estimator.slip_std = nan: must be a finite"),
        (dict(slip_inflation=0.5), r"estimator.slip_inflation = 0.5: must be >= 1"),
        (dict(divergence_nis=0.0), r"estimator.divergence_nis = 0.0: must be > 0"),
    ],
    ids=["std-negative", "slip-nan", "inflation", "nis"],
)
def test_bad_filter_settings_are_refused(kwargs, match):
    with pytest.raises(SimulationError, match=match):
        KalmanFilter(**kwargs)


def test_gyro_odometry_without_a_gyro_is_refused():
    with pytest.raises(SimulationError, match=r"estimator = GyroOdometry: needs a gyro"):
        fig10(GyroOdometry(), Sensors())


@settings(max_examples=60)
@given(
    robot=st.sampled_from([presets.three_omni(), presets.four_mecanum(), presets.six_omni()]),
    twists=st.lists(
        st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-6, 6)), min_size=1, max_size=30
    ),
)
def test_noise_free_odometry_follows_the_ideal_plant_for_any_commands(robot, twists):
    """Property: exact encoders on the exact plant — odometry is the pose (algebra, 1e-9)."""
    from omnikin.sensing import SensorSuite
    from omnikin.simulation.plant import IdealPlant

    plant = IdealPlant(robot, (0.3, -0.2, 1.0), dt=0.01)
    sensors = Sensors(encoders=WheelEncoders(None))
    suite, est = (
        SensorSuite(sensors, robot.n_wheels, 0.01),
        WheelOdometry().start(robot, 0.01, (0.3, -0.2, 1.0), sensors),
    )
    for k, xi in enumerate(twists + [(0.0, 0.0, 0.0)]):
        pose, cov = est.update(k, suite.read(k, plant))
        np.testing.assert_allclose(pose, plant.pose(), atol=1e-9)
        plant.apply(robot.body_wheel_speeds(xi))
    assert cov is None


def test_with_fixes_the_kalman_filter_learns_the_gyro_bias():
    from omnikin.sensing import SensorSuite
    from omnikin.simulation.plant import IdealPlant

    robot = presets.four_mecanum()
    sensors = Sensors(
        encoders=WheelEncoders(2048, noise=1e-3),
        gyro=Gyro(noise_density=1e-4, bias=0.02),
        pose=PoseSensor(rate=10.0, latency=0.05),
        seed=3,
    )
    plant, suite = IdealPlant(robot, (0, 0, 0), dt=0.01), SensorSuite(sensors, 4, 0.01)
    est = KalmanFilter().start(robot, 0.01, (0, 0, 0), sensors)
    u = robot.body_wheel_speeds([0.5, 0.2, 0.4])
    for k in range(1000):
        est.update(k, suite.read(k, plant))
        plant.apply(u)
    assert est.gyro_bias == pytest.approx(0.02, rel=0.1)
    no_gyro = KalmanFilter().start(robot, 0.01, (0, 0, 0), Sensors())
    assert no_gyro.gyro_bias is None
