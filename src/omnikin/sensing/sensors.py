"""What a robot measures: wheel encoders, a gyro and an optional absolute pose sensor.

The configurations are frozen values, checked when built (negative or non-finite noise, zero
counts per revolution are refused with a message naming the field).  :class:`SensorSuite` turns
them into readings of a plant, with one seeded ``numpy.random.Generator``, so a run with the same
``seed`` reads the same numbers.

Noise models (SI units, angles in radians):

* :class:`WheelEncoders` — the accumulated hub angle φ_i, plus a random walk whose increments
  have standard deviation ``noise`` per sample (tread compliance and micro-slip: the error of an
  increment does not cancel at the next one), then quantised to ``counts_per_revolution``
  (floor of φ·cpr/2π, as a counter does); ``counts_per_revolution=None`` is a perfect angle.
* :class:`Gyro` — a rate gyro integrated into a heading: over each step the reading gains the
  true heading change, ``bias``·dt, and white rate noise of density ``noise_density``
  [rad/s/√Hz] (an angle random walk of σ·√dt per step); the bias itself walks with density
  ``bias_drift`` [rad/s²/√Hz].  The reading starts at 0 (the estimator adds the initial heading).
* :class:`PoseSensor` — a camera/AprilTag or beacon fix of the whole pose (x, y, θ), taken every
  1/``rate`` seconds with Gaussian noise ``noise`` = (σ_x, σ_y, σ_θ) and delivered ``latency``
  seconds later (both rounded to whole control steps).

>>> s = Sensors(gyro=Gyro(noise_density=1e-3), pose=PoseSensor(rate=10.0), seed=7)
>>> s.encoders.counts_per_revolution, s.pose.noise
(2048, (0.01, 0.01, 0.005))
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .._checks import number, show
from ..errors import SimulationError

__all__ = [
    "WheelEncoders",
    "Gyro",
    "PoseSensor",
    "Sensors",
    "SensorReading",
    "SensorSuite",
    "DEFAULT_COUNTS_PER_REVOLUTION",
]

#: Counts per wheel revolution of the default encoder (a 512-line quadrature encoder, ×4).
DEFAULT_COUNTS_PER_REVOLUTION = 2048


def _noise(name: str, value) -> float:
    return number(name, value, low=0.0, low_open=False)


@dataclass(frozen=True)
class WheelEncoders:
    """Incremental encoders on every hub.

    Parameters
    ----------
    counts_per_revolution : int or None
        Resolution; ``None`` reads the angle exactly (no quantisation).
    noise : float
        Standard deviation [rad] of the random-walk error each sample adds to a wheel's angle.
    """

    counts_per_revolution: int | None = DEFAULT_COUNTS_PER_REVOLUTION
    noise: float = 0.0

    def __post_init__(self) -> None:
        cpr = self.counts_per_revolution
        if cpr is not None:
            if isinstance(cpr, bool) or not isinstance(cpr, (int, np.integer)) or cpr < 1:
                raise SimulationError(
                    f"encoders.counts_per_revolution = {show(cpr)}: must be a "
                    f"whole number >= 1 (or None for an exact angle)"
                )
            object.__setattr__(self, "counts_per_revolution", int(cpr))
        object.__setattr__(self, "noise", _noise("encoders.noise", self.noise))

    @property
    def resolution(self) -> float:
        """One count [rad] (0 for an exact encoder)."""
        cpr = self.counts_per_revolution
        return 0.0 if cpr is None else 2.0 * math.pi / cpr


@dataclass(frozen=True)
class Gyro:
    """A yaw-rate gyro integrated into a heading (see the module documentation).

    Parameters
    ----------
    noise_density : float
        White rate noise [rad/s/√Hz] (an angle random walk [rad/√s]).
    bias : float
        Constant rate bias at the start [rad/s].
    bias_drift : float
        Random-walk density of the bias [rad/s²/√Hz].
    """

    noise_density: float = 0.0
    bias: float = 0.0
    bias_drift: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "noise_density", _noise("gyro.noise_density", self.noise_density))
        object.__setattr__(self, "bias", number("gyro.bias", self.bias))
        object.__setattr__(self, "bias_drift", _noise("gyro.bias_drift", self.bias_drift))


@dataclass(frozen=True)
class PoseSensor:
    """An absolute pose fix (camera + AprilTag, beacons).

    Parameters
    ----------
    rate : float
        Fixes per second [Hz]; at most the control rate 1/dt.
    noise : (σ_x, σ_y, σ_θ)
        Standard deviations of a fix [m, m, rad].
    latency : float
        Age of a fix when it arrives [s], rounded to whole control steps.
    """

    rate: float = 10.0
    noise: tuple = (0.01, 0.01, 0.005)
    latency: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "rate", number("pose.rate", self.rate, low=0.0))
        try:
            noise = tuple(self.noise)
        except TypeError:
            noise = ()
        if len(noise) != 3:
            raise SimulationError(
                f"pose.noise = {show(self.noise)}: must be 3 standard "
                f"deviations (x [m], y [m], theta [rad])"
            )
        object.__setattr__(
            self, "noise", tuple(_noise(f"pose.noise[{i}]", v) for i, v in enumerate(noise))
        )
        object.__setattr__(
            self, "latency", number("pose.latency", self.latency, low=0.0, low_open=False)
        )

    def period_steps(self, dt: float) -> int:
        """Control steps between fixes: round(1/(rate·dt)) ≥ 1; a rate above 1/dt is refused."""
        if self.rate > 1.0 / dt * (1.0 + 1e-9):
            raise SimulationError(
                f"pose.rate = {self.rate:g} Hz: must not exceed the control "
                f"rate 1/dt = {1.0 / dt:g} Hz"
            )
        return max(1, int(round(1.0 / (self.rate * dt))))

    def latency_steps(self, dt: float) -> int:
        """The latency in whole control steps (rounded)."""
        return int(round(self.latency / dt))


@dataclass(frozen=True)
class Sensors:
    """The sensors of a run and the seed of their noise.

    ``encoders`` are always there (the default :class:`WheelEncoders`); ``gyro`` and ``pose`` are
    optional.  ``seed`` seeds one ``numpy.random.Generator`` for all of them.
    """

    encoders: WheelEncoders = WheelEncoders()
    gyro: Gyro | None = None
    pose: PoseSensor | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        for name, cls in (("encoders", WheelEncoders), ("gyro", Gyro), ("pose", PoseSensor)):
            value = getattr(self, name)
            if not isinstance(value, cls) and not (value is None and name != "encoders"):
                raise SimulationError(
                    f"sensors.{name} = {show(value)}: must be an "
                    f"omnikin.sensing.{cls.__name__}" + ("" if name == "encoders" else " or None")
                )
        if (
            isinstance(self.seed, bool)
            or not isinstance(self.seed, (int, np.integer))
            or self.seed < 0
        ):
            raise SimulationError(f"seed = {show(self.seed)}: must be a whole number >= 0")


class SensorReading(NamedTuple):
    """What the sensors give at sample k.

    Attributes
    ----------
    wheel_angles : (n,) accumulated encoder angles [rad] (quantised, noisy)
    gyro_angle : float or None, the integrated gyro heading since the start [rad]
    pose_fix : (3,) ndarray or None, an absolute pose fix arriving now
    fix_step : int, the sample the fix was taken at (k − latency), −1 without a fix
    """

    wheel_angles: np.ndarray
    gyro_angle: float | None
    pose_fix: np.ndarray | None
    fix_step: int


class SensorSuite:
    """The sensors of :class:`Sensors` reading one plant at every sample (mutable: it holds the
    random generator, the encoder random walk, the gyro's integral and the fixes in flight).

    The plant must have ``pose()`` (the true pose) and ``wheel_angles()`` (the true hub angles
    [rad]), as :class:`~omnikin.simulation.plant.IdealPlant` and
    :class:`~omnikin.physics.MujocoPlant` do.
    """

    def __init__(self, sensors: Sensors, n_wheels: int, dt: float) -> None:
        self.config = sensors
        self.dt = float(dt)
        self.rng = np.random.default_rng(sensors.seed)
        self.walk = np.zeros(n_wheels)
        self.gyro_angle = 0.0
        self.bias = 0.0 if sensors.gyro is None else sensors.gyro.bias
        self.last_heading = None
        p = sensors.pose
        self.period = None if p is None else p.period_steps(self.dt)
        self.delay = 0 if p is None else p.latency_steps(self.dt)
        self.in_flight: dict[int, np.ndarray] = {}

    def read(self, k: int, plant) -> SensorReading:
        """The readings at sample k (call once per sample, k = 0, 1, …)."""
        cfg, rng, dt = self.config, self.rng, self.dt
        truth = np.asarray(plant.pose(), dtype=float)
        phi = np.asarray(plant.wheel_angles(), dtype=float)
        enc = cfg.encoders
        if enc.noise > 0.0 and k > 0:
            self.walk = self.walk + rng.normal(0.0, enc.noise, phi.size)
        angles = phi + self.walk
        if enc.counts_per_revolution is not None:
            angles = np.floor(angles / enc.resolution) * enc.resolution
        gyro_angle = None
        if cfg.gyro is not None:
            g = cfg.gyro
            if self.last_heading is not None:
                self.gyro_angle += (truth[2] - self.last_heading) + self.bias * dt
                if g.noise_density > 0.0:
                    self.gyro_angle += rng.normal(0.0, g.noise_density * math.sqrt(dt))
                if g.bias_drift > 0.0:
                    self.bias += rng.normal(0.0, g.bias_drift * math.sqrt(dt))
            self.last_heading = float(truth[2])
            gyro_angle = self.gyro_angle
        fix, fix_step = None, -1
        if self.period is not None:
            if k % self.period == 0:
                assert cfg.pose is not None  # period is set only with a pose sensor
                sd = np.asarray(cfg.pose.noise)
                self.in_flight[k] = truth + rng.normal(0.0, 1.0, 3) * sd
            due = k - self.delay
            if due in self.in_flight:
                fix, fix_step = self.in_flight.pop(due), due
        return SensorReading(angles, gyro_angle, fix, fix_step)
