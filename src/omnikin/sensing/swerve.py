"""Sensing on a swerve robot: drive and steering encoders, swerve odometry, the EKF on the swerve
forward kinematics, and slip detection that names the module.

What a swerve module measures
    Its drive encoder reads the wheel's accumulated spin φ_i [rad] (as
    :class:`~omnikin.sensing.WheelEncoders` model it: random walk ``noise`` per sample, floor
    quantisation to ``counts_per_revolution``); its *absolute* steering encoder reads the
    module's angle a_i, quantised to the same resolution (to the nearest count: an absolute
    encoder does not drift, so the steering angle has no random walk).  The gyro and the pose
    sensor are those of :class:`~omnikin.sensing.Sensors`.

The contact path
    Over one sample module i rolls Δd_i = r_i·Δφ_i along (cos a_i, sin a_i), a_i the angle at the
    end of the interval (as WPILib's ``SwerveDriveOdometry``): in the command's units the 2n
    increments Δz = (Δφ_1 cos a_1, Δφ_1 sin a_1, …) [rad] satisfy Δz = G_b·ξ for a rolling robot,
    G_b the :class:`~omnikin.kinematics.swerve_command.SwerveCommandModel`'s body Jacobian (two
    equations per module).  Everything below is the omni/mecanum estimator on these increments:

* :class:`~omnikin.sensing.WheelOdometry` / :class:`~omnikin.sensing.GyroOdometry` — the swerve
  odometry (:func:`omnikin.kinematics.swerve_odometry.swerve_odometry_step`, least squares over
  2n equations, SE(2) exponential; the gyro's heading replaces Δθ);
* :class:`~omnikin.sensing.KalmanFilter` — the same EKF, its motion model the weighted
  least-squares twist of Δz (and the gyro); each component's variance is the drive encoder's
  (q²/6 + σ²), plus (``slip_std``² + q_a²/12)·Δφ_i² (unmodelled slip, and the steering
  encoder's quantisation q_a moving the increment sideways); a module the detector names has
  both its components' variances multiplied by ``slip_inflation``;
* :class:`~omnikin.sensing.SlipDetector` — the residual r = (I − G_b·G_b†)·Δz/(W·dt) of the
  windowed increments (the slip signal of the swerve forward kinematics, [rad/s]) must exceed
  ``threshold`` for ``hold_time``, as for wheels.  Any swerve robot has this residual (2n ≥ 4
  equations for 3 unknowns), three-module robots included.  Naming the module: a module whose
  wheel spins faster than its contact moves (it pushes δ less along its axis e_i than its wheel
  turns) drags the body, and on the plant's least-squares body (equal traction everywhere) every
  contact then moves off its push by (I − P)·E_i·δ (E_i: e_i in module i's two rows): the other
  modules slide, so r does not point at module i itself.  Their drive encoders read the
  along-axis parts of that and module i its full spin, so r = (I − P)·E·g_i·δ, g_i the
  along-axis parts Eᵀ·(I − P)·E_i with module i's own entry set to 0.  The module named is the
  one whose signature (I − P)·E·g_i matches r best (largest normalised |signatureᵀ·r|), −1 when
  the two best signatures are parallel (they cannot be told apart).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import SimulationError
from ..kinematics.swerve_command import SwerveCommandModel
from ..kinematics.swerve_odometry import swerve_odometry_step
from .estimators import GyroOdometry, KalmanEstimator, KalmanFilter, WheelOdometry
from .pipeline import Observation, check_sensing
from .sensors import Sensors, SensorSuite
from .slip import SlipDetector, SlipMonitor

__all__ = [
    "SwerveReading",
    "SwerveSensorSuite",
    "SwerveOdometryEstimator",
    "SwerveKalmanEstimator",
    "SwerveSlipMonitor",
    "SwerveSensingLoop",
]


class SwerveReading(NamedTuple):
    """What a swerve robot's sensors give at sample k.

    Attributes
    ----------
    wheel_angles : (n,) ndarray
        Drive encoders' accumulated angles [rad] (quantised, noisy).
    gyro_angle : float or None
        The integrated gyro heading since the start [rad].
    pose_fix : (3,) ndarray or None
        An absolute pose fix arriving now.
    fix_step : int
        The sample the fix was taken at (−1 without one).
    module_angles : (n,) ndarray
        Steering encoders' angles [rad] (quantised).
    contact_path : (2n,) ndarray
        Σ Δφ_i·(cos a_i, sin a_i) so far [rad] (module documentation).
    """

    wheel_angles: np.ndarray
    gyro_angle: float | None
    pose_fix: np.ndarray | None
    fix_step: int
    module_angles: np.ndarray
    contact_path: np.ndarray


class SwerveSensorSuite(SensorSuite):
    """:class:`~omnikin.sensing.SensorSuite` reading a swerve plant (``wheel_angles()`` and
    ``module_angles()``): drive encoders, steering encoders, gyro, pose fixes.

    Parameters
    ----------
    sensors : Sensors
    n_modules : int
    dt : float
        Control period [s].
    """

    def __init__(self, sensors: Sensors, n_modules: int, dt: float) -> None:
        super().__init__(sensors, n_modules, dt)
        self.path = np.zeros(2 * n_modules)
        self.last_spin = None

    def read(self, k: int, plant) -> SwerveReading:
        """The readings at sample ``k`` (once per sample, k = 0, 1, …)."""
        base = super().read(k, plant)
        a = np.asarray(plant.module_angles(), dtype=float)
        q = self.config.encoders.resolution
        if q > 0.0:
            a = np.round(a / q) * q
        if self.last_spin is not None:
            d = base.wheel_angles - self.last_spin
            self.path = self.path + np.stack([d * np.cos(a), d * np.sin(a)], axis=1).reshape(-1)
        self.last_spin = base.wheel_angles
        return SwerveReading(*base, a, self.path.copy())


class SwerveOdometryEstimator:
    """The swerve odometry as an estimator (:class:`~omnikin.sensing.WheelOdometry`, or with the
    gyro's heading :class:`~omnikin.sensing.GyroOdometry`).

    Parameters
    ----------
    model : SwerveCommandModel
    initial_pose : (x, y, θ)
    use_gyro : bool
    """

    def __init__(self, model: SwerveCommandModel, initial_pose, *, use_gyro: bool) -> None:
        self.robot = model.swerve
        self.pose = np.array(initial_pose, dtype=float)
        self.use_gyro = use_gyro
        self.previous = None

    def update(self, k: int, reading: SwerveReading, slip: int = 0):
        """The pose after sample ``k``'s reading; returns (pose, None)."""
        if self.previous is None:
            self.gyro0 = reading.gyro_angle
            self.heading0 = float(self.pose[2])
        else:
            d = (reading.wheel_angles - self.previous) * self.robot.radii
            heading = None
            if self.use_gyro and reading.gyro_angle is not None:
                assert self.gyro0 is not None  # every reading of a run with a gyro has an angle
                heading = self.heading0 + (reading.gyro_angle - self.gyro0)
            self.pose, _, _ = swerve_odometry_step(
                self.robot, self.pose, d, reading.module_angles, heading=heading
            )
        self.previous = reading.wheel_angles
        return self.pose.copy(), None


class SwerveKalmanEstimator(KalmanEstimator):
    """The :class:`~omnikin.sensing.KalmanFilter` on a swerve robot: the contact-path increments
    are its wheel increments (module documentation)."""

    def __init__(self, config: KalmanFilter, model: SwerveCommandModel, dt, initial_pose, sensors):
        super().__init__(config, model, dt, initial_pose, sensors)
        self.angle_var = sensors.encoders.resolution**2 / 12.0

    def _variances(self, delta: np.ndarray, slip: int) -> np.ndarray:
        pairs = delta.reshape(-1, 2)
        spin2 = np.repeat(pairs[:, 0] ** 2 + pairs[:, 1] ** 2, 2)
        var = self.wheel_var + (self.config.slip_std**2 + self.angle_var) * spin2
        if slip == -1:
            var = var * self.config.slip_inflation
        elif slip > 0:
            var = var.copy()
            var[2 * (slip - 1) : 2 * slip] *= self.config.slip_inflation
        return var

    def update(self, k: int, reading: SwerveReading, slip: int = 0):
        """The estimate and covariance after sample ``k``'s reading."""
        return super().update(k, reading._replace(wheel_angles=reading.contact_path), slip)


class SwerveSlipMonitor(SlipMonitor):
    """A :class:`~omnikin.sensing.SlipDetector` on a swerve robot's contact path; its flag names
    the module (module documentation)."""

    def __init__(self, config: SlipDetector, model: SwerveCommandModel, dt: float) -> None:
        super().__init__(config, model, dt)
        self.n_modules = model.swerve.n_modules

    def update(self, contact_path, module_angles=None) -> int:
        """Feed the contact path and the steering angles of the next sample; the step's flag
        (0, module i ≥ 1, or −1)."""
        flag = super().update(contact_path)
        if flag == 0:
            return 0
        a = np.asarray(module_angles, dtype=float)
        e = np.zeros((2 * self.n_modules, self.n_modules))
        idx = np.arange(self.n_modules)
        e[2 * idx, idx] = np.cos(a)
        e[2 * idx + 1, idx] = np.sin(a)
        # module i pushing δ less along e_i: the least-squares body leaves every contact off
        # its push by (I − P)·E_i·δ; the others' drive encoders read the along-axis parts of
        # that, the slipping one its full spin: r = (I − P)·E·(Eᵀ·(I − P)·E_i with entry i
        # zeroed)·δ
        c_all = self.projector @ e  # (2n, n): (I − P)·E_i
        along = e.T @ c_all  # (n, n): entry (j, i) the along-axis part at module j
        np.fill_diagonal(along, 0.0)
        c = self.projector @ (e @ along)
        r = self.residual
        norm = np.linalg.norm(c, axis=0)
        if np.any(norm < 1e-9):
            return -1
        score = np.abs(c.T @ r) / norm
        order = np.argsort(score)
        unit = c / norm
        best, second = order[-1], order[-2]
        if abs(float(unit[:, best] @ unit[:, second])) > 1.0 - 1e-6:
            return -1
        return int(best) + 1


def _estimator(estimator, model, dt, initial_pose, sensors):
    # (check_sensing has refused an estimator without Sensors)
    if isinstance(estimator, WheelOdometry):
        return SwerveOdometryEstimator(model, initial_pose, use_gyro=False)
    if isinstance(estimator, GyroOdometry):
        if sensors.gyro is None:
            raise SimulationError("estimator = GyroOdometry: needs a gyro (sensors.gyro)")
        return SwerveOdometryEstimator(model, initial_pose, use_gyro=True)
    if isinstance(estimator, KalmanFilter):
        return SwerveKalmanEstimator(estimator, model, dt, initial_pose, sensors)
    raise SimulationError(
        f"estimator = {type(estimator).__name__} object: a swerve robot takes "
        f"omnikin.sensing.WheelOdometry, GyroOdometry or KalmanFilter"
    )


class SwerveSensingLoop:
    """Sensors, slip detector and estimator of one swerve run: what
    :func:`omnikin.simulation.loop.run_closed_loop` calls each sample (as
    :class:`~omnikin.sensing.SensingLoop`).

    Parameters
    ----------
    model : SwerveCommandModel
    dt : float
    initial_pose : (x, y, θ)
    sensors : Sensors
    estimator : WheelOdometry, GyroOdometry or KalmanFilter
    slip_detector : SlipDetector or None

    Raises
    ------
    SimulationError
        An estimator without sensors, a detector without an estimator, an estimator a swerve
        robot does not take.
    """

    def __init__(self, model, dt, initial_pose, sensors, estimator, slip_detector=None) -> None:
        check_sensing(sensors, estimator, slip_detector)
        if estimator is None:
            raise SimulationError(
                "sensors/slip_detector given without an estimator: pass "
                "estimator= (e.g. omnikin.sensing.WheelOdometry())"
            )
        if not isinstance(model, SwerveCommandModel):
            raise SimulationError("model: must be a SwerveCommandModel")
        self.suite = SwerveSensorSuite(sensors, model.swerve.n_modules, dt)
        self.detector = (
            None if slip_detector is None else SwerveSlipMonitor(slip_detector, model, dt)
        )
        self.estimator = _estimator(estimator, model, dt, initial_pose, sensors)

    def observe(self, k: int, plant) -> Observation:
        """The controller's view of sample ``k`` (once per sample, in order)."""
        reading = self.suite.read(k, plant)
        slip = (
            0
            if self.detector is None
            else self.detector.update(reading.contact_path, reading.module_angles)
        )
        pose, cov = self.estimator.update(k, reading, slip)
        return Observation(np.asarray(pose, dtype=float), cov, slip)
