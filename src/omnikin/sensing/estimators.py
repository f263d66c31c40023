"""State estimators: what the controller sees instead of the true pose.

Three estimators, each a frozen configuration whose :meth:`start` returns the running estimator
for one run (it reads a :class:`~omnikin.sensing.sensors.SensorReading` per sample and returns
the pose estimate and, for the Kalman filter, its covariance):

:class:`WheelOdometry`
    Dead reckoning from the encoder increments with the SE(2)-exact
    :class:`omnikin.kinematics.odometry.Odometry` (G_b†·Δφ, then the planar exponential).
:class:`GyroOdometry`
    The same, with the heading taken from the gyro, as WPILib's ``MecanumDriveOdometry`` does
    (the wheels give the translation only).
:class:`KalmanFilter`
    An extended Kalman filter on x = (x, y, θ) (and the gyro bias b):

    * *prediction* from the encoder increments Δφ and the gyro increment Δθ_g: the body twist
      increment ξ is their weighted least-squares fit ([G_b; 0 0 1]·ξ ≈ [Δφ; Δθ_g], weights the
      inverse variances below), with covariance Q_ξ = (AᵀWA)⁻¹; the pose moves by the planar
      exponential of ξ (as the odometry does) and P ← F·P·Fᵀ + L·Q_ξ·Lᵀ (F, L the Jacobians of
      the SE(2) step with respect to the pose and to ξ);
    * wheel increment variance: quantisation q²/6 (the difference of two readings, each off by
      a uniform error in [0, q)), the encoder's random walk σ², and unmodelled slip
      (``slip_std``·Δφ_i)²; on a step the slip detector flags, the named wheel's variance (every
      wheel's, when none is named) is multiplied by ``slip_inflation`` — the fit then leans on
      the other wheels and the gyro;
    * the gyro's bias b is a state (with a gyro): the gyro row of the fit is Δθ_g − b·dt with
      variance σ_g²·dt (the angle random walk); b starts at 0 with standard deviation
      ``Gyro.bias`` (the datasheet's size) and walks with ``Gyro.bias_drift`` — the fixes make
      it observable;
    * *update* with each absolute pose fix (h(x) = x, heading innovation wrapped, Joseph form).
      A fix that arrives ``latency`` steps late is applied at the step it was taken: the filter
      keeps the last posteriors and prediction inputs, rolls back, updates and re-propagates to
      now (buffering and re-propagation, exact for the linearised filter);
    * a filter whose state or covariance stops being finite, whose covariance stops being
      positive definite, or whose innovation is beyond ``divergence_nis`` is reported as a
      :class:`~omnikin.errors.SimulationError` naming the step — never silently continued.

    Paired with the LQR gains of :mod:`omnikin.control.design` (``lqr_pi``/``lqr_exponential``:
    the error model is linear per axis, so the separation principle applies to the linearised
    loop) this is the LQG controller the paper names as future work: the LQR law acting on the
    Kalman estimate.

>>> from omnikin import presets
>>> from omnikin.sensing import Sensors
>>> est = WheelOdometry().start(presets.four_mecanum(), 0.01, (0.0, 0.0, 0.0), Sensors())
>>> type(est).__name__
'OdometryEstimator'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import finite_array, number, show
from ..errors import SimulationError
from ..geometry import integrate_body_twist, wrap_scalar
from ..kinematics.odometry import Odometry
from .sensors import Sensors

__all__ = [
    "WheelOdometry",
    "GyroOdometry",
    "KalmanFilter",
    "ESTIMATORS",
    "register_estimator",
    "check_estimator",
    "OdometryEstimator",
    "KalmanEstimator",
]


def _needs(sensors, what: str, who: str) -> None:
    if not isinstance(sensors, Sensors):
        raise SimulationError(
            f"estimator = {who}: needs sensors (pass sensors=omnikin.sensing."
            f"Sensors(...); in a scenario file the key 'sensors:')"
        )
    if what == "gyro" and sensors.gyro is None:
        raise SimulationError(f"estimator = {who}: needs a gyro (sensors.gyro)")


@dataclass(frozen=True)
class WheelOdometry:
    """Wheel odometry (:class:`omnikin.kinematics.odometry.Odometry`) from the encoders."""

    def start(self, robot, dt: float, initial_pose, sensors: Sensors) -> OdometryEstimator:
        _needs(sensors, "encoders", "WheelOdometry")
        return OdometryEstimator(robot, initial_pose, use_gyro=False)


@dataclass(frozen=True)
class GyroOdometry:
    """Wheel odometry with the gyro's heading (WPILib's ``Odometry.update(gyroAngle, …)``)."""

    def start(self, robot, dt: float, initial_pose, sensors: Sensors) -> OdometryEstimator:
        _needs(sensors, "gyro", "GyroOdometry")
        return OdometryEstimator(robot, initial_pose, use_gyro=True)


class OdometryEstimator:
    """A running :class:`WheelOdometry` or :class:`GyroOdometry`."""

    def __init__(self, robot, initial_pose, *, use_gyro: bool) -> None:
        self.robot = robot
        self.initial_pose = tuple(
            finite_array(
                "initial_pose", initial_pose, 3, "coordinate (x, y, theta)", error=SimulationError
            ).tolist()
        )
        self.use_gyro = use_gyro
        self.odometry = None
        self.previous = None

    def update(self, k: int, reading, slip: int = 0):
        """The pose estimate after the reading of sample ``k``; returns (pose, None)."""
        if self.odometry is None:
            self.odometry = Odometry.start(
                self.robot,
                self.initial_pose,
                gyro_angle=(reading.gyro_angle if self.use_gyro else None),
            )
        else:
            delta = reading.wheel_angles - self.previous
            self.odometry = self.odometry.update(
                delta, gyro_angle=reading.gyro_angle if self.use_gyro else None
            )
        self.previous = reading.wheel_angles
        return np.array(self.odometry.pose), None


@dataclass(frozen=True)
class KalmanFilter:
    """An extended Kalman filter fusing encoders, gyro and absolute pose fixes (see the module
    documentation).

    Parameters
    ----------
    initial_position_std, initial_heading_std : float
        Standard deviation of the initial pose [m], [rad].
    slip_std : float
        Unmodelled slip as a fraction of each wheel increment (standard deviation).
    slip_inflation : float
        Factor (≥ 1) on the variance of the wheels the slip detector flags.
    divergence_nis : float
        A normalised innovation squared above this reports the filter as diverged.
    """

    initial_position_std: float = 0.01
    initial_heading_std: float = 0.01
    slip_std: float = 0.01
    slip_inflation: float = 1e4
    divergence_nis: float = 1e8

    def __post_init__(self) -> None:
        for name in ("initial_position_std", "initial_heading_std", "slip_std"):
            object.__setattr__(
                self,
                name,
                number(f"estimator.{name}", getattr(self, name), low=0.0, low_open=False),
            )
        object.__setattr__(
            self,
            "slip_inflation",
            number("estimator.slip_inflation", self.slip_inflation, low=1.0, low_open=False),
        )
        object.__setattr__(
            self, "divergence_nis", number("estimator.divergence_nis", self.divergence_nis, low=0.0)
        )

    def start(self, robot, dt: float, initial_pose, sensors: Sensors) -> KalmanEstimator:
        _needs(sensors, "encoders", "KalmanFilter")
        return KalmanEstimator(self, robot, dt, initial_pose, sensors)


#: ``estimator: {type: NAME, ...}`` in scenario files → the estimator class (fields read by their
#: annotated type, as for controllers).
ESTIMATORS = {"odometry": WheelOdometry, "gyro_odometry": GyroOdometry, "ekf": KalmanFilter}


def register_estimator(name: str, cls: type, *, replace: bool = False) -> None:
    """Make an estimator known to scenario files as ``estimator: {type: name, ...}``.

    Parameters
    ----------
    name : str
        Lower-case identifier (``[a-z][a-z0-9_]*``).
    cls : type
        A dataclass with ``start(robot, dt, initial_pose, sensors)``; its float fields are the keys
        a scenario may give.
    replace : bool
        Allow replacing a registered estimator of the same name.

    Raises
    ------
    SimulationError
        A bad name, a class without ``start``, or a name already taken.

    Examples
    --------
    >>> register_estimator("ekf", KalmanFilter)
    Traceback (most recent call last):
    ...
    omnikin.errors.SimulationError: estimator name 'ekf' is already registered (pass replace=True to replace it)
    """
    import dataclasses
    import re

    if not isinstance(name, str) or not re.fullmatch(r"[a-z][a-z0-9_]{0,39}", name):
        raise SimulationError(f"estimator name {show(name)}: must be a lower-case identifier")
    if not (
        isinstance(cls, type)
        and dataclasses.is_dataclass(cls)
        and callable(getattr(cls, "start", None))
    ):
        raise SimulationError(
            f"estimator {show(name)}: must be a dataclass with "
            f"start(robot, dt, initial_pose, sensors)"
        )
    if name in ESTIMATORS and not replace:
        raise SimulationError(
            f"estimator name {name!r} is already registered (pass replace=True to replace it)"
        )
    ESTIMATORS[name] = cls


def check_estimator(estimator) -> None:
    """Refuse an object without ``start(robot, dt, initial_pose, sensors)``."""
    if not callable(getattr(estimator, "start", None)):
        raise SimulationError(
            f"estimator = {type(estimator).__name__} object: must be an "
            f"estimator such as omnikin.sensing.KalmanFilter()"
        )


def _step_jacobians(x: np.ndarray, xi: np.ndarray):
    """Pose after the body increment ξ, and the Jacobians F = ∂x⁺/∂x, L = ∂x⁺/∂ξ."""
    new = integrate_body_twist(x, xi, 1.0)
    f = np.array([[1.0, 0.0, -(new[1] - x[1])], [0.0, 1.0, new[0] - x[0]], [0.0, 0.0, 1.0]])
    c, s = math.cos(x[2]), math.sin(x[2])
    dx, dy, dth = xi
    # body displacement of the planar exponential to second order: (dx − dy·dθ/2, dy + dx·dθ/2)
    jb = np.array([[1.0, -0.5 * dth, -0.5 * dy], [0.5 * dth, 1.0, 0.5 * dx], [0.0, 0.0, 1.0]])
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return new, f, rot @ jb


class KalmanEstimator:
    """A running :class:`KalmanFilter` (mutable; one per run).

    The state is (x, y, θ), plus the gyro's bias b [rad/s] when there is a gyro; the estimate
    and covariance it returns are those of the pose (the top-left 3 × 3 block).
    """

    def __init__(self, config: KalmanFilter, robot, dt: float, initial_pose, sensors: Sensors):
        self.config = config
        self.dt = float(dt)
        self.gb = robot.body_jacobian
        n = robot.n_wheels
        enc = sensors.encoders
        self.wheel_var = np.full(n, enc.resolution**2 / 6.0 + enc.noise**2 + 1e-18)
        g = sensors.gyro
        p0 = [config.initial_position_std**2] * 2 + [config.initial_heading_std**2]
        x0 = finite_array(
            "initial_pose", initial_pose, 3, "coordinate (x, y, theta)", error=SimulationError
        ).tolist()
        if g is None:
            self.gyro_var = self.bias_walk = None
        else:  # the bias is a state: prior N(0, bias²) (the datasheet's size), random walk
            self.gyro_var = g.noise_density**2 * self.dt + 1e-18
            self.bias_walk = g.bias_drift**2 * self.dt
            x0.append(0.0)
            p0.append(g.bias**2 + 1e-18)
        self.dim = len(x0)
        self.fix_cov = None if sensors.pose is None else np.diag(np.square(sensors.pose.noise))
        self.keep = 1 + (0 if sensors.pose is None else sensors.pose.latency_steps(self.dt))
        self.posterior = {0: (np.array(x0), np.diag(p0))}  # step -> (x, P), the last `keep`
        self.inputs: dict[int, tuple] = {}  # step j -> (Δφ, Δθ_g, slip flag) from j to j + 1
        self.previous = None
        self.k = 0
        self.nis = float("nan")

    # ------------------------------------------------------------------ the filter's steps
    def _twist(self, delta: np.ndarray, dgyro, slip: int, bias: float):
        """ξ, Q_ξ and ∂ξ/∂b of the weighted least-squares fit of the increments."""
        a, z, w = self.gb, delta, 1.0 / self._variances(delta, slip)
        if dgyro is not None:
            a = np.vstack([a, [0.0, 0.0, 1.0]])
            assert self.gyro_var is not None  # gyro readings come with Sensors.gyro
            z = np.append(z, dgyro - bias * self.dt)
            w = np.append(w, 1.0 / self.gyro_var)
        q = np.linalg.inv(a.T @ (w[:, None] * a))
        xi = q @ (a.T @ (w * z))
        dxi_db = None if dgyro is None else -q[:, 2] * (w[-1] * self.dt)
        return xi, 0.5 * (q + q.T), dxi_db

    def _variances(self, delta: np.ndarray, slip: int) -> np.ndarray:
        """The variance of each wheel increment (module documentation), slip inflated."""
        var = self.wheel_var + (self.config.slip_std * delta) ** 2
        if slip == -1:
            var = var * self.config.slip_inflation
        elif slip > 0:
            var = var.copy()
            var[slip - 1] *= self.config.slip_inflation
        return var

    def _predict(self, x, p, delta, dgyro, slip):
        bias = x[3] if self.dim == 4 else 0.0
        xi, q, dxi_db = self._twist(delta, dgyro, slip, bias)
        new, f3, l = _step_jacobians(x[:3], xi)
        f = np.eye(self.dim)
        f[:3, :3] = f3
        noise = np.zeros((self.dim, self.dim))
        noise[:3, :3] = l @ q @ l.T
        if self.dim == 4:
            f[:3, 3] = l @ dxi_db
            noise[3, 3] = self.bias_walk
        return np.concatenate([new, x[3:]]), f @ p @ f.T + noise

    def _update(self, x, p, z, k):
        y = z - x[:3]
        y[2] = wrap_scalar(y[2])
        s = p[:3, :3] + self.fix_cov
        try:
            s_inv_y = np.linalg.solve(s, y)
        except np.linalg.LinAlgError:
            self._diverged(k, "the innovation covariance is singular")
        self.nis = float(y @ s_inv_y)
        if not self.nis <= self.config.divergence_nis:
            self._diverged(
                k,
                f"a pose fix is {self.nis:.3g} standard units (NIS) from the "
                f"estimate, beyond divergence_nis = {self.config.divergence_nis:g}",
            )
        gain = np.linalg.solve(s, p[:3, :]).T  # P·Hᵀ·S⁻¹ with H = [I₃ 0]
        i_kh = np.eye(self.dim)
        i_kh[:, :3] -= gain
        return x + gain @ y, i_kh @ p @ i_kh.T + gain @ self.fix_cov @ gain.T

    def _diverged(self, k: int, why: str):
        raise SimulationError(
            f"the Kalman filter diverged at step {k} (t = {k * self.dt:g} s): {why}"
        )

    def _check(self, x, p, k):
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(p))):
            self._diverged(k, "its state or covariance is no longer finite")
        try:
            np.linalg.cholesky(0.5 * (p + p.T))
        except np.linalg.LinAlgError:
            self._diverged(k, "its covariance is no longer positive definite")

    @property
    def gyro_bias(self) -> float | None:
        """The current estimate of the gyro's bias [rad/s] (None without a gyro)."""
        return float(self.posterior[self.k][0][3]) if self.dim == 4 else None

    def update(self, k: int, reading, slip: int = 0):
        """The estimate and covariance after the reading of sample ``k`` (k = 0, 1, …)."""
        if self.previous is not None:
            delta = reading.wheel_angles - self.previous[0]
            dgyro = None if reading.gyro_angle is None else reading.gyro_angle - self.previous[1]
            if not (np.all(np.isfinite(delta)) and (dgyro is None or math.isfinite(dgyro))):
                self._diverged(k, "a sensor reading is not finite")
            self.inputs[k - 1] = (delta, dgyro, slip)
            self.posterior[k] = self._predict(*self.posterior[k - 1], *self.inputs[k - 1])
        self.previous = (reading.wheel_angles, reading.gyro_angle)
        if reading.pose_fix is not None and self.fix_cov is not None:
            m = reading.fix_step
            x, p = self.posterior[m]
            self.posterior[m] = self._update(x, p, reading.pose_fix, k)
            for j in range(m, k):  # re-propagate the delayed fix to now
                self.posterior[j + 1] = self._predict(*self.posterior[j], *self.inputs[j])
        old = k - self.keep
        self.posterior.pop(old, None)
        self.inputs.pop(old, None)
        x, p = self.posterior[k]
        self._check(x, p, k)
        self.k = k
        return x[:3].copy(), 0.5 * (p[:3, :3] + p[:3, :3].T)
