"""Dead reckoning from wheel angle increments, integrated exactly on SE(2).

Over one sampling interval the wheels turn by Δφ (rad, one entry per wheel, positive along α_i).
If the body twist was constant over the interval, Δφ = G_b·ξ with ξ = (Δx_b, Δy_b, Δθ) the twist
times the interval (the body Jacobian G_b of Eq.25 at θ = 0 does not depend on the heading).  The
odometry

1. takes the least-squares twist increment ξ = G_b†·Δφ (Eq.28 with erratum 2: G_b† =
   (G_bᵀG_b)⁻¹G_bᵀ; Modern Robotics' V_b = F·Δθ with F = H(0)†),
2. integrates it exactly with the SE(2) exponential (:func:`omnikin.geometry.se2_exp`: the arc
   the robot drives at constant twist, not a straight chord),
3. rotates that displacement into the world frame at the heading of the start of the interval.

What no rigid motion explains is left in the residual Δφ − G_b·ξ (:meth:`omnikin.Robot.residual`):
zero (to rounding) for rolling wheels, non-zero when a wheel slips or its encoder disagrees with the
others.  A robot with exactly three wheels has no residual: its G_b is square, so it explains any
Δφ and cannot detect slip.

A measured heading (a gyro) may replace the wheels' Δθ, as WPILib's ``MecanumDriveOdometry`` does:
Δθ = wrap(θ_gyro − θ), the translation still comes from the wheels, and the new heading is the
gyro's.  Headings are not wrapped, so a pose history stays continuous.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .._checks import finite_array as _finite_array
from .._checks import finite_angles, number, show
from ..errors import GeometryError
from ..geometry import integrate_body_twist, wrap_angle
from .robot import Robot

__all__ = ["Odometry", "odometry_step"]


def _check_robot(robot) -> Robot:
    if not isinstance(robot, Robot):
        raise GeometryError(f"robot = {show(robot)}: must be an omnikin.Robot")
    return robot


def odometry_step(robot: Robot, pose, wheel_angle_deltas, heading=None):
    """One step of wheel odometry (the function under :meth:`Odometry.update`).

    Parameters
    ----------
    robot : Robot
        The robot; wheel order and signs are its own (positive along α_i).
    pose : array_like, shape (..., 3)
        World pose (x, y, θ) at the start of the interval [m, m, rad].
    wheel_angle_deltas : array_like, shape (..., n)
        Δφ: how far each wheel turned over the interval [rad].  From wheel speeds u [rad/s] held
        for dt seconds, pass u·dt.
    heading : float or array_like, optional
        Measured world heading θ at the end of the interval [rad] (gyro plus offset).  When given
        it replaces the wheels' Δθ by wrap(heading − θ) ∈ (−π, π].

    Returns
    -------
    pose : ndarray, shape (..., 3)
        World pose at the end of the interval; θ is continuous (not wrapped).
    twist : ndarray, shape (..., 3)
        The body twist increment that was integrated, (Δx_b, Δy_b, Δθ) [m, m, rad] in the body
        frame at the start of the interval: G_b†·Δφ, with Δθ from ``heading`` if given.
    residual : ndarray, shape (..., n)
        Δφ − G_b·G_b†·Δφ [rad]: the wheel motion no rigid motion explains (slip indicator).

    Examples
    --------
    >>> from omnikin import presets
    >>> robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
    >>> pose, twist, residual = odometry_step(robot, [0, 0, 0], [20.0, 20.0, 20.0, 20.0])
    >>> pose.round(12) + 0.0                              # 20 rad on 5 cm wheels: 1 m forward
    array([1., 0., 0.])
    """
    _check_robot(robot)
    p = _finite_array("pose", pose, 3, "coordinate (x, y, θ)")
    d = _finite_array(
        "wheel_angle_deltas",
        wheel_angle_deltas,
        robot.n_wheels,
        f"wheel of the robot ({robot.n_wheels} wheels)",
    )
    twist = robot.body_twist(d)  # G_b†·Δφ (Eq.28, erratum 2)
    residual = robot.residual(d)
    if heading is not None:
        h = finite_angles("heading", heading)
        twist = np.array(np.broadcast_to(twist, np.broadcast_shapes(twist.shape, h.shape + (3,))))
        twist[..., 2] = wrap_angle(h - p[..., 2])
    return integrate_body_twist(p, twist, 1.0), twist, residual


@dataclass(frozen=True, slots=True)
class Odometry:
    """Wheel odometry as a value: each :meth:`update` returns a new ``Odometry``.

    Parameters
    ----------
    robot : Robot
        The robot whose wheels are read.
    pose : (x, y, θ)
        World pose [m, m, rad]; default the origin.
    gyro_offset : float
        Added to every ``gyro_angle`` passed to :meth:`update` to give the world heading [rad];
        :meth:`start` sets it so that the gyro's reading at the start means ``pose``'s heading.
    twist : (Δx_b, Δy_b, Δθ)
        Body twist increment integrated by the last update [m, m, rad] (zeros at the start).
    residual : tuple of n floats or None
        Least-squares residual of the last update [rad] (zeros at the start; None means zeros).

    Examples
    --------
    >>> from omnikin import presets
    >>> odo = Odometry.start(presets.four_mecanum(radius=0.05))
    >>> odo = odo.update([20.0, 20.0, 20.0, 20.0])       # every wheel turned 20 rad
    >>> round(odo.x, 12), round(odo.y, 12), round(odo.theta, 12)
    (1.0, 0.0, 0.0)
    """

    robot: Robot
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gyro_offset: float = 0.0
    twist: tuple[float, float, float] = (0.0, 0.0, 0.0)
    residual: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        robot = _check_robot(self.robot)
        for name in ("pose", "twist"):
            a = _finite_array(name, getattr(self, name), 3, "coordinate (x, y, θ)")
            if a.ndim != 1:
                raise GeometryError(f"{name} has shape {a.shape}: expected (3,)")
            object.__setattr__(self, name, tuple(float(v) for v in a))
        object.__setattr__(
            self, "gyro_offset", number("gyro_offset", self.gyro_offset, error=GeometryError)
        )
        res = (
            np.zeros(robot.n_wheels)
            if self.residual is None
            else _finite_array("residual", self.residual, robot.n_wheels, "wheel of the robot")
        )
        if res.ndim != 1:
            raise GeometryError(f"residual has shape {res.shape}: expected ({robot.n_wheels},)")
        object.__setattr__(self, "residual", tuple(float(v) for v in res))

    @classmethod
    def start(
        cls, robot: Robot, pose=(0.0, 0.0, 0.0), *, gyro_angle: float | None = None
    ) -> Odometry:
        """Odometry at ``pose``; with ``gyro_angle`` (the gyro's reading now) later gyro readings
        are taken relative to it, as WPILib's ``MecanumDriveOdometry(kinematics, gyroAngle, …,
        initialPose)`` does."""
        odometry = cls(robot, pose)
        if gyro_angle is None:
            return odometry
        return replace(
            odometry,
            gyro_offset=odometry.theta - number("gyro_angle", gyro_angle, error=GeometryError),
        )

    def update(self, wheel_angle_deltas, *, gyro_angle: float | None = None) -> Odometry:
        """The odometry after the wheels turned by ``wheel_angle_deltas`` (Δφ [rad], shape (n,),
        the robot's wheel order).  With ``gyro_angle`` [rad] the heading is the gyro's (plus
        :attr:`gyro_offset`) and only the translation comes from the wheels."""
        heading = (
            None
            if gyro_angle is None
            else (number("gyro_angle", gyro_angle, error=GeometryError) + self.gyro_offset)
        )
        pose, twist, residual = odometry_step(self.robot, self.pose, wheel_angle_deltas, heading)
        if pose.ndim != 1:
            raise GeometryError(
                f"wheel_angle_deltas has shape {np.shape(wheel_angle_deltas)}: expected "
                f"({self.robot.n_wheels},); use odometry_step for batches"
            )
        return Odometry(
            self.robot,
            tuple(pose.tolist()),
            self.gyro_offset,
            tuple(twist.tolist()),
            tuple(residual.tolist()),
        )

    @property
    def x(self) -> float:
        """World x [m]."""
        return self.pose[0]

    @property
    def y(self) -> float:
        """World y [m]."""
        return self.pose[1]

    @property
    def theta(self) -> float:
        """World heading θ [rad], continuous (not wrapped)."""
        return self.pose[2]

    @property
    def residual_norm(self) -> float:
        """‖Δφ − G_b·G_b†·Δφ‖₂ of the last update [rad]: 0 when the wheels agree (slip)."""
        residual = self.residual
        assert residual is not None  # __post_init__ always sets it
        return float(np.linalg.norm(residual))
