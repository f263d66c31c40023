"""Dead reckoning of a whole log at once (vectorised), and its errors against ground truth.

:func:`dead_reckon` gives the same poses as a loop of :meth:`omnikin.Odometry.update` over the
samples (to rounding: a test checks 1e-12 m) without a Python call per sample:

1. the angle increments Δφ_k = φ_{k+1} − φ_k of every interval at once, and their least-squares
   body twist increments ξ_k = G_b†·Δφ_k (Eq.28 with erratum 2) — one matrix product;
2. the heading at the start of every interval, θ_k = θ_0 + Σ_{j<k} Δθ_j — a cumulative sum
   (or the measured heading, when one is given);
3. the exact SE(2) step of every interval in its own start frame, se2_exp(ξ_k) (the arc at
   constant twist), rotated by R(θ_k) into the world and summed: p_k = p_0 + Σ_{j<k} R(θ_j)·δ_j.

The sums are taken in the loop's order (p_0 first), so the result matches the loop to rounding.

The ground truth of a log is the pose of the *tracked* body (the motion-capture marker set),
which may sit off the body origin and turned against the body frame: ``tracker = (x, y, θ)``
[m, m, rad] is the tracked frame's pose in the body frame.  :func:`replay` starts the body from
the first ground-truth pose through that offset and reports the tracked frame's estimate, so
estimate and truth are the same point.

The same log can be fed to any estimator of :mod:`omnikin.sensing` (``start(robot, dt,
initial_pose, sensors)`` then ``update(k, reading)``): :func:`omnikin.sensing.replay.replay_estimator` builds the
readings (wheel angles, the gyro heading, pose fixes from the truth every ``fix_every`` samples)
and runs it sample by sample — estimators carry state, so that path is a Python loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from .._checks import finite_array, show
from ..errors import ConfigError, GeometryError
from ..geometry import se2_exp, wrap_angle
from .robot import Robot

__all__ = [
    "dead_reckon",
    "swerve_dead_reckon",
    "replay",
    "Replay",
    "tracker_to_body",
    "heading_of",
    "body_to_tracker",
    "HEADINGS",
]

#: Where :func:`replay` takes the heading from.
HEADINGS = ("wheels", "gyro", "truth")


def dead_reckon(robot: Robot, angles, pose0=(0.0, 0.0, 0.0), *, heading=None, pseudo_inverse=None):
    """Integrate cumulative wheel angles into world poses, exactly on SE(2), all at once.

    Parameters
    ----------
    robot : Robot
        The robot (wheel order and signs its own).
    angles : array_like, shape (N, n)
        Cumulative wheel angles [rad] (any offset: only increments are used).
    pose0 : (x, y, θ)
        World pose of the body at the first sample [m, m, rad].
    heading : array_like, shape (N,), optional
        A measured world heading [rad] (gyro plus offset, or the truth's); when given, the
        heading of every sample is it (as :meth:`omnikin.Odometry.update` with ``gyro_angle``:
        θ_{k+1} = θ_k + wrap(h_{k+1} − θ_k)) and the wheels give only the translation.
    pseudo_inverse : ndarray, shape (3, n), optional
        G_b† to use instead of the robot's (the calibration's fast path).

    Returns
    -------
    poses : ndarray, shape (N, 3)
        World poses of the body origin; θ continuous.
    twists : ndarray, shape (N − 1, 3)
        The body twist increments (Δx_b, Δy_b, Δθ) integrated per interval.
    residuals : ndarray, shape (N − 1, n)
        Δφ − G_b·G_b†·Δφ per interval [rad] (slip indicator).

    Examples
    --------
    >>> from omnikin import presets
    >>> robot = presets.four_mecanum(radius=0.05)
    >>> angles = np.outer(np.arange(3), [20.0, 20.0, 20.0, 20.0])   # 1 m forward per interval
    >>> dead_reckon(robot, angles)[0].round(12) + 0.0
    array([[0., 0., 0.],
           [1., 0., 0.],
           [2., 0., 0.]])
    """
    if not isinstance(robot, Robot):
        raise GeometryError(f"robot = {show(robot)}: must be an omnikin.Robot")
    phi = finite_array("angles", angles, robot.n_wheels, "wheel of the robot")
    if phi.ndim != 2 or phi.shape[0] < 1:
        raise GeometryError(f"angles has shape {phi.shape}: expected (N, {robot.n_wheels})")
    p0 = finite_array("pose0", pose0, 3, "coordinate (x, y, θ)")
    if p0.shape != (3,):
        raise GeometryError(f"pose0 has shape {p0.shape}: expected (3,)")
    pinv = robot.body_pseudo_inverse if pseudo_inverse is None else pseudo_inverse
    # wheels along the rows: a (3 × n)·(n × N) product is many times faster than (N × n)·(n × 3)
    delta = np.diff(np.ascontiguousarray(phi.T), axis=1)  # Δφ_k, shape (n, N − 1)
    twists = pinv @ delta  # ξ_k = G_b†·Δφ_k
    residuals = delta - robot.body_jacobian @ twists
    if heading is not None:
        h = finite_array("heading", heading, None, "sample", axis=0)
        if h.shape != (phi.shape[0],):
            raise GeometryError(f"heading has shape {h.shape}: expected ({phi.shape[0]},)")
        # θ_{k+1} = θ_k + wrap(h_{k+1} − θ_k) as the loop does; θ_k ≡ h_k (mod 2π) for k ≥ 1
        twists[2] = wrap_angle(np.diff(np.concatenate([p0[2:3], h[1:]])))
    return _integrate(p0, twists), twists.T, residuals.T


def swerve_dead_reckon(robot, angles, steering, pose0=(0.0, 0.0, 0.0), *, heading=None):
    """:func:`dead_reckon` for a swerve robot: each interval's module displacements
    Δd_i·(cos a_i, sin a_i), Δd_i = r_i·Δφ_i (the drive wheel's angle increment) and a_i the
    module angle at the *end* of the interval (as WPILib's ``SwerveDriveOdometry`` and
    :func:`~omnikin.kinematics.swerve_odometry.swerve_odometry_step` take it), their
    least-squares body twist increment A†·w, integrated exactly on SE(2) — a loop of
    ``swerve_odometry_step`` over the samples, to rounding, without a Python call per sample.

    Parameters
    ----------
    robot : SwerveRobot
    angles : array_like, shape (N, n)
        Cumulative drive wheel angles [rad], positive rolling along the module's direction.
    steering : array_like, shape (N, n)
        Module angles [rad] at every sample.
    pose0, heading
        As for :func:`dead_reckon`.

    Returns
    -------
    poses (N, 3), twists (N − 1, 3), residuals (N − 1, n): each module's displacement that no
    rigid motion explains, |w_i − (A·A†·w)_i| [m].

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> robot = SwerveRobot.square(0.3, radius=0.05)
    >>> phi = np.outer(np.arange(3), [20.0] * 4)          # 1 m per interval ...
    >>> steer = np.full((3, 4), np.pi / 2)                 # ... to the left
    >>> swerve_dead_reckon(robot, phi, steer)[0].round(12) + 0.0
    array([[0., 0., 0.],
           [0., 1., 0.],
           [0., 2., 0.]])
    """
    from .swerve import SwerveRobot

    if not isinstance(robot, SwerveRobot):
        raise GeometryError(f"robot = {show(robot)}: must be an omnikin SwerveRobot")
    n = robot.n_modules
    phi = finite_array("angles", angles, n, "module of the robot")
    a = finite_array("steering", steering, n, "module of the robot")
    if phi.ndim != 2 or phi.shape[0] < 1 or a.shape != phi.shape:
        raise GeometryError(
            f"angles has shape {phi.shape}, steering {a.shape}: expected both (N, {n})"
        )
    p0 = finite_array("pose0", pose0, 3, "coordinate (x, y, θ)")
    if p0.shape != (3,):
        raise GeometryError(f"pose0 has shape {p0.shape}: expected (3,)")
    d = np.diff(phi, axis=0) * robot.radii  # Δd_k [m], (N − 1, n)
    end = a[1:]
    w = np.stack([d * np.cos(end), d * np.sin(end)], axis=-1).reshape(d.shape[0], 2 * n)
    twists = robot.velocity_pseudo_inverse @ w.T  # (3, N − 1)
    left = (w - (robot.velocity_matrix @ twists).T).reshape(-1, n, 2)
    if heading is not None:
        h = finite_array("heading", heading, None, "sample", axis=0)
        if h.shape != (phi.shape[0],):
            raise GeometryError(f"heading has shape {h.shape}: expected ({phi.shape[0]},)")
        twists[2] = wrap_angle(np.diff(np.concatenate([p0[2:3], h[1:]])))
    return _integrate(p0, twists), twists.T, np.hypot(left[..., 0], left[..., 1])


def _integrate(p0: np.ndarray, twists: np.ndarray) -> np.ndarray:
    """Poses after the body increments ``twists`` (3, N − 1) from ``p0``: the SE(2) steps in
    closed form (:func:`omnikin.geometry.se2_exp`, the function the loop uses)."""
    n = twists.shape[1] + 1
    theta = np.empty(n)
    theta[0] = p0[2]
    theta[1:] = twists[2]
    np.cumsum(theta, out=theta)  # θ_k, summed in the loop's order
    local = se2_exp(twists.T, 1.0)  # δ_k in the frame at the start of step k
    c, s = np.cos(theta[:-1]), np.sin(theta[:-1])
    x = np.empty(n)
    y = np.empty(n)
    x[0], y[0] = p0[0], p0[1]
    lx, ly = local[:, 0], local[:, 1]
    x[1:] = c * lx - s * ly
    y[1:] = s * lx + c * ly
    poses = np.empty((n, 3))
    poses[:, 0] = np.cumsum(x)
    poses[:, 1] = np.cumsum(y)
    poses[:, 2] = theta
    return poses


def _tracker(tracker) -> np.ndarray:
    a = finite_array("tracker", tracker, 3, "coordinate (x, y, θ) of the tracked frame")
    if a.shape != (3,):
        raise GeometryError(f"tracker has shape {a.shape}: expected (3,)")
    return a


def body_to_tracker(poses, tracker) -> np.ndarray:
    """World poses of the tracked frame for world poses of the body: T_body·X (X = ``tracker``)."""
    p = np.asarray(poses, dtype=float)
    x = _tracker(tracker)
    c, s = np.cos(p[..., 2]), np.sin(p[..., 2])
    out = np.empty(np.broadcast_shapes(p.shape, (3,)))
    out[..., 0] = p[..., 0] + c * x[0] - s * x[1]
    out[..., 1] = p[..., 1] + s * x[0] + c * x[1]
    out[..., 2] = p[..., 2] + x[2]
    return out


def tracker_to_body(poses, tracker) -> np.ndarray:
    """World poses of the body for world poses of the tracked frame: T_tracked·X⁻¹."""
    p = np.asarray(poses, dtype=float)
    x = _tracker(tracker)
    theta = p[..., 2] - x[2]
    c, s = np.cos(theta), np.sin(theta)
    out = np.empty(np.broadcast_shapes(p.shape, (3,)))
    out[..., 0] = p[..., 0] - (c * x[0] - s * x[1])
    out[..., 1] = p[..., 1] - (s * x[0] + c * x[1])
    out[..., 2] = theta
    return out


@dataclass(frozen=True, eq=False)
class Replay:
    """A log dead-reckoned by a robot: the estimate of the tracked frame beside the truth.

    Attributes
    ----------
    t : (N,) [s]
    estimate : (N, 3) world pose estimate of the tracked frame [m, m, rad]
    truth : (N, 3) or None, the log's ground truth
    twists : (N − 1, 3) body twist increments; residuals : (N − 1, n) LS residuals [rad] (a
    swerve robot's: each module's unexplained displacement [m])
    source : str
    """

    t: np.ndarray
    estimate: np.ndarray
    truth: np.ndarray | None
    twists: np.ndarray
    residuals: np.ndarray
    source: str = "<log>"

    @property
    def position_error(self) -> np.ndarray:
        """‖p_true − p_est‖ per sample [m] (needs truth)."""
        d = self._truth()[:, :2] - self.estimate[:, :2]
        return np.hypot(d[:, 0], d[:, 1])

    @property
    def heading_error(self) -> np.ndarray:
        """wrap(θ_true − θ_est) per sample [rad], in (−π, π]."""
        return np.asarray(wrap_angle(self._truth()[:, 2] - self.estimate[:, 2]))

    def _truth(self) -> np.ndarray:
        if self.truth is None:
            raise ConfigError(
                f"{self.source}: no ground truth: errors need x_true, y_true, theta_true"
            )
        return self.truth

    @property
    def path_length(self) -> float:
        """Length of the path driven [m]: of the truth when there is one, else of the estimate."""
        p = (self.truth if self.truth is not None else self.estimate)[:, :2]
        return float(np.sum(np.hypot(*np.diff(p, axis=0).T)))

    def metrics(self) -> dict:
        """``final_position_error`` [m], ``final_heading_error`` [rad] (absolute, wrapped),
        ``max_position_error`` [m], ``max_heading_error`` [rad], ``path_length`` [m],
        ``duration`` [s], ``samples``."""
        out = {
            "samples": int(self.t.shape[0]),
            "duration": float(self.t[-1] - self.t[0]),
            "path_length": self.path_length,
        }
        if self.truth is not None:
            pe, he = self.position_error, np.abs(self.heading_error)
            out.update(
                final_position_error=float(pe[-1]),
                final_heading_error=float(he[-1]),
                max_position_error=float(pe.max()),
                max_heading_error=float(he.max()),
            )
        return out

    def table(self) -> np.ndarray:
        """Columns t, x_est, y_est, theta_est (, x_true, y_true, theta_true, position_error,
        heading_error) for a CSV."""
        cols = [self.t[:, None], self.estimate]
        if self.truth is not None:
            cols += [self.truth, self.position_error[:, None], self.heading_error[:, None]]
        return np.hstack(cols)

    def columns(self) -> list[str]:
        names = ["t", "x_est", "y_est", "theta_est"]
        if self.truth is not None:
            names += ["x_true", "y_true", "theta_true", "position_error", "heading_error"]
        return names


def heading_of(log, heading: str, tracker: np.ndarray) -> np.ndarray | None:
    if heading == "wheels":
        return None
    if heading == "truth":
        return log.require_truth("heading='truth' takes the heading from it")[:, 2] - tracker[2]
    if log.gyro_theta is not None:
        g = log.gyro_theta
    elif log.gyro_rate is not None:
        r = log.gyro_rate  # trapezoidal integral of the rate
        g = np.concatenate([[0.0], np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(log.t))])
    else:
        raise ConfigError(f"{log.source}: heading='gyro' needs a gyro_theta or gyro_rate column")
    return g


def replay(robot, log, *, tracker=(0.0, 0.0, 0.0), heading: str = "wheels", start=None) -> Replay:
    """Dead-reckon ``log`` (a :class:`~omnikin.formats.logs.WheelLog`) from its first
    ground-truth pose.

    Parameters
    ----------
    robot : Robot or SwerveRobot
    log : WheelLog
        Its wheel columns must match the robot's wheels (a swerve robot: drive wheel angles
        and the module angles ``steer_<i>``, :func:`swerve_dead_reckon`).
    tracker : (x, y, θ)
        The tracked frame's pose in the body frame [m, m, rad] (see the module docstring).
    heading : {"wheels", "gyro", "truth"}
        Where the heading comes from: the wheels (pure odometry), the log's gyro (gyro
        odometry) or the truth (isolates the translation).
    start : (x, y, θ), optional
        Start pose of the tracked frame; default the first ground-truth pose (the origin for a
        log without truth).

    Returns
    -------
    Replay

    Raises
    ------
    ConfigError
        Wheel count mismatch, a heading source the log does not have.
    """
    from ..formats.logs import WheelLog

    if not isinstance(log, WheelLog):
        raise ConfigError(f"log = {show(log)}: must be an omnikin WheelLog (read_log)")
    if heading not in HEADINGS:
        raise ConfigError(f"heading = {show(heading)}: expected one of {', '.join(HEADINGS)}")
    log.require_wheels(robot.n_wheels)
    from .swerve import SwerveRobot

    swerve = isinstance(robot, SwerveRobot)
    if swerve and log.steering is None:
        raise ConfigError(
            f"{log.source}: no module angle columns (steer_1 .. steer_{robot.n_wheels}): a "
            f"swerve robot's odometry needs each module's angle beside its drive wheel's"
        )
    x = _tracker(tracker)
    if start is None:
        start = log.truth[0] if log.truth is not None else (0.0, 0.0, 0.0)
    s0 = finite_array("start", start, 3, "coordinate (x, y, θ)")
    body0 = tracker_to_body(s0, x)
    h = heading_of(log, heading, x)
    if h is not None and heading == "gyro":
        h = h - h[0] + body0[2]
    if swerve:
        poses, twists, residuals = swerve_dead_reckon(
            robot, log.angles, log.steering, body0, heading=h
        )
    else:
        poses, twists, residuals = dead_reckon(robot, log.angles, body0, heading=h)
    est = body_to_tracker(poses, x)
    return Replay(
        t=log.t,
        estimate=readonly(est),
        truth=log.truth,
        twists=readonly(twists),
        residuals=readonly(residuals),
        source=log.source,
    )
