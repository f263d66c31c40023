"""Swerve odometry: module distance increments and angles → pose, integrated exactly on SE(2).

Over one interval module i rolls Δd_i [m] (its drive encoder's distance, r_i·Δφ_i) while pointing
at a_i (the angle at the end of the interval, as WPILib's ``SwerveDriveOdometry`` takes it).  The
body twist increment is the least-squares ξ = A†·(Δd_i cos a_i, Δd_i sin a_i)_i (two equations
per module, :attr:`~omnikin.kinematics.swerve.SwerveRobot.velocity_pseudo_inverse`), integrated
with the SE(2) exponential and rotated into the world frame at the start heading.  A measured
heading (a gyro) replaces Δθ by wrap(heading − θ), as WPILib does.  What no rigid motion explains
is left in the residual (slip).

>>> from omnikin.kinematics.swerve import SwerveRobot
>>> robot = SwerveRobot.square(0.3, radius=0.05)
>>> pose, twist, residual = swerve_odometry_step(robot, [0, 0, 0], [0.5] * 4, [0.0] * 4)
>>> pose.round(12) + 0.0
array([0.5, 0. , 0. ])
"""

from __future__ import annotations

import numpy as np

from .._checks import finite_angles, finite_array, show
from ..errors import GeometryError
from ..geometry import integrate_body_twist, wrap_angle
from .swerve import SwerveRobot

__all__ = ["swerve_odometry_step"]


def swerve_odometry_step(robot: SwerveRobot, pose, distance_deltas, angles, heading=None):
    """One odometry step of a swerve robot.

    Parameters
    ----------
    robot : SwerveRobot
    pose : array_like, shape (3,)
        World pose (x, y, θ) at the start of the interval [m, m, rad].
    distance_deltas : array_like, shape (n,)
        Δd_i: how far each module's wheel rolled over the interval [m] (from spin u [rad/s] over
        dt: r·u·dt).
    angles : array_like, shape (n,)
        Each module's angle a_i [rad] (WPILib: at the end of the interval).
    heading : float, optional
        Measured world heading at the end of the interval [rad]: replaces Δθ.

    Returns
    -------
    pose : ndarray, shape (3,)
        World pose at the end; θ continuous.
    twist : ndarray, shape (3,)
        The body twist increment integrated (Δx_b, Δy_b, Δθ).
    residual : ndarray, shape (n, 2)
        The module displacements no rigid motion explains [m].
    """
    if not isinstance(robot, SwerveRobot):
        raise GeometryError(f"robot = {show(robot)}: must be an omnikin SwerveRobot")
    p = finite_array("pose", pose, 3, "coordinate (x, y, θ)")
    d = finite_array("distance_deltas", distance_deltas, robot.n_modules, "module")
    a = finite_array("angles", angles, robot.n_modules, "module")
    w = np.stack([d * np.cos(a), d * np.sin(a)], axis=-1).reshape(d.shape[:-1] + (-1,))
    twist = w @ robot.velocity_pseudo_inverse.T
    residual = (w - twist @ robot.velocity_matrix.T).reshape(d.shape + (2,))
    if heading is not None:
        h = finite_angles("heading", heading)
        twist = twist.copy()
        twist[..., 2] = wrap_angle(h - p[..., 2])
    return integrate_body_twist(p, twist, 1.0), twist, residual
