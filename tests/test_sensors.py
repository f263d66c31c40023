"""Sensors (:mod:`omnikin.sensing.sensors`): encoders count and quantise, the gyro integrates rate
noise and bias, the pose sensor samples at its rate and delivers late; noise is seeded and
reproducible; bad settings are refused naming the field."""

from __future__ import annotations

import math

import numpy as np
import pytest

from omnikin.errors import SimulationError
from omnikin.sensing import Gyro, PoseSensor, Sensors, SensorSuite, WheelEncoders

DT = 0.01


class FakePlant:
    """A plant that turns at a constant rate: pose (v·t, 0, ω·t), wheel i at rate i + 1."""

    def __init__(self, n=4, v=0.5, w=0.3):
        self.k, self.n, self.v, self.w = 0, n, v, w

    def pose(self):
        t = self.k * DT
        return np.array([self.v * t, 0.0, self.w * t])

    def wheel_angles(self):
        return (np.arange(self.n) + 1.0) * self.k * DT


def read_all(sensors, steps=300, n=4):
    plant, suite = FakePlant(n), SensorSuite(sensors, n, DT)
    out = []
    for k in range(steps):
        plant.k = k
        out.append(suite.read(k, plant))
    return out


def test_exact_encoders_read_the_plant_angles():
    readings = read_all(Sensors(encoders=WheelEncoders(None)))
    for k, r in enumerate(readings):
        np.testing.assert_array_equal(r.wheel_angles, (np.arange(4) + 1.0) * k * DT)
        assert r.gyro_angle is None and r.pose_fix is None and r.fix_step == -1


def test_quantised_encoders_count_whole_steps_below_the_angle():
    enc = WheelEncoders(counts_per_revolution=100)
    assert enc.resolution == pytest.approx(2 * math.pi / 100, rel=1e-15)
    for k, r in enumerate(read_all(Sensors(encoders=enc))):
        true = (np.arange(4) + 1.0) * k * DT
        counts = r.wheel_angles / enc.resolution
        np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)
        assert np.all(r.wheel_angles <= true + 1e-12)
        assert np.all(true - r.wheel_angles < enc.resolution)


def test_encoder_noise_is_a_random_walk_of_the_given_step():
    sigma = 1e-3
    runs = np.array(
        [
            read_all(Sensors(encoders=WheelEncoders(None, noise=sigma), seed=s), steps=101)[
                -1
            ].wheel_angles
            for s in range(200)
        ]
    )
    err = runs - (np.arange(4) + 1.0) * 100 * DT
    # 100 increments: standard deviation sigma·√100 (200 runs × 4 wheels: 5 % is ~4.5 sigmas)
    assert np.std(err) == pytest.approx(sigma * 10, rel=0.15)


def test_the_same_seed_reads_the_same_numbers_and_another_seed_does_not():
    cfg = dict(
        encoders=WheelEncoders(512, noise=1e-3),
        gyro=Gyro(1e-3, 0.01, 1e-4),
        pose=PoseSensor(10.0, latency=0.03),
    )
    a, b = read_all(Sensors(**cfg, seed=5)), read_all(Sensors(**cfg, seed=5))
    c = read_all(Sensors(**cfg, seed=6))
    assert all(
        np.array_equal(x.wheel_angles, y.wheel_angles) and x.gyro_angle == y.gyro_angle
        for x, y in zip(a, b)
    )
    assert any(x.gyro_angle != y.gyro_angle for x, y in zip(a, c))


def test_a_noise_free_gyro_integrates_the_heading_and_a_bias_adds_bias_times_t():
    plain = read_all(Sensors(gyro=Gyro()))
    biased = read_all(Sensors(gyro=Gyro(bias=0.02)))
    for k, (p, b) in enumerate(zip(plain, biased)):
        assert p.gyro_angle == pytest.approx(0.3 * k * DT, abs=1e-12)
        assert b.gyro_angle - p.gyro_angle == pytest.approx(0.02 * k * DT, abs=1e-12)


def test_gyro_noise_density_is_an_angle_random_walk():
    density, steps = 2e-3, 101
    ends = np.array(
        [
            read_all(Sensors(gyro=Gyro(noise_density=density), seed=s), steps=steps)[-1].gyro_angle
            for s in range(400)
        ]
    )
    t = (steps - 1) * DT
    assert np.std(ends - 0.3 * t) == pytest.approx(density * math.sqrt(t), rel=0.15)


def test_the_pose_sensor_samples_at_its_rate_and_arrives_late():
    readings = read_all(Sensors(pose=PoseSensor(rate=20.0, noise=(0, 0, 0), latency=0.03)))
    got = [(k, r.fix_step) for k, r in enumerate(readings) if r.pose_fix is not None]
    assert got[:3] == [(3, 0), (8, 5), (13, 10)]  # every 5 steps, 3 steps late
    for k, m in got:
        np.testing.assert_allclose(
            readings[k].pose_fix, [0.5 * m * DT, 0.0, 0.3 * m * DT], atol=1e-15
        )


def test_pose_sensor_noise_has_the_given_standard_deviations():
    readings = read_all(
        Sensors(pose=PoseSensor(rate=100.0, noise=(0.1, 0.2, 0.05)), seed=1), steps=4000
    )
    err = np.array([r.pose_fix - [0.5 * k * DT, 0, 0.3 * k * DT] for k, r in enumerate(readings)])
    np.testing.assert_allclose(err.std(axis=0), [0.1, 0.2, 0.05], rtol=0.05)


@pytest.mark.parametrize(
    "make, match",
    [
        (
            lambda: WheelEncoders(counts_per_revolution=0),
            r"encoders.counts_per_revolution = 0: must be a whole number >= 1",
        ),
        (lambda: WheelEncoders(counts_per_revolution=2.5), r"counts_per_revolution = 2.5"),
        (lambda: WheelEncoders(counts_per_revolution=True), r"counts_per_revolution = True"),
        (lambda: WheelEncoders(noise=-1e-3), r"encoders.noise = -0.001: must be >= 0"),
        (lambda: WheelEncoders(noise=float("nan")), r"encoders.noise = nan: must be a finite"),
        (lambda: Gyro(noise_density=-1.0), r"gyro.noise_density = -1.0: must be >= 0"),
        (lambda: Gyro(bias=float("inf")), r"gyro.bias = inf: must be a finite"),
        (lambda: Gyro(bias_drift=float("nan")), r"gyro.bias_drift = nan"),
        (lambda: PoseSensor(rate=0.0), r"pose.rate = 0.0: must be > 0"),
        (lambda: PoseSensor(noise=(0.1, 0.1)), r"pose.noise = \(0.1, 0.1\): must be 3"),
        (lambda: PoseSensor(noise=(0.1, -0.1, 0.1)), r"pose.noise\[1\] = -0.1: must be >= 0"),
        (lambda: PoseSensor(latency=-0.1), r"pose.latency = -0.1: must be >= 0"),
        (lambda: Sensors(seed=-1), r"seed = -1: must be a whole number >= 0"),
        (lambda: Sensors(gyro="fast"), r"sensors.gyro = 'fast': must be an omnikin.sensing.Gyro"),
        (lambda: Sensors(encoders=None), r"sensors.encoders = None: must be an"),
    ],
    ids=[
        "cpr-zero",
        "cpr-float",
        "cpr-bool",
        "enc-negative",
        "enc-nan",
        "gyro-negative",
        "gyro-bias-inf",
        "gyro-drift-nan",
        "rate-zero",
        "noise-length",
        "noise-negative",
        "latency-negative",
        "seed-negative",
        "gyro-type",
        "encoders-none",
    ],
)
def test_bad_settings_are_refused_naming_the_field(make, match):
    with pytest.raises(SimulationError, match=match):
        make()


def test_a_pose_sensor_faster_than_the_control_rate_is_refused():
    with pytest.raises(
        SimulationError,
        match=r"pose.rate = 200 Hz: must not exceed the control "
        r"rate 1/dt = 100 Hz",
    ):
        SensorSuite(Sensors(pose=PoseSensor(rate=200.0)), 4, DT)
