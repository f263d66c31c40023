"""What a swerve robot can do under a module speed limit, exactly, and limiting a command.

Module i spins at u_i = |w_i| / r_i with w_i = (v_x − ω·y_i, v_y + ω·x_i).  With a limit
L_i [rad/s] per module (c_i = r_i·L_i [m/s] at the contact) the feasible body twists are

    F = {ξ : |w_i(ξ)| ≤ c_i for every module}

an intersection of n second-order cones (elliptic cylinders in (v_x, v_y, ω)): convex and
centrally symmetric, but not a polytope, so nothing here samples or linearises:

* along a twist direction d the top scale is s* = min_i c_i / |w_i(d)|;
* at a yaw rate ω the translations allowed are the intersection of the discs of radius c_i
  centred at −ω·J·p_i; the top speed along the unit direction e is the smallest positive root
  over modules of |s·e + ω·J·p_i| = c_i:  s_i = −e·(ωJp_i) + sqrt((e·ωJp_i)² − |ωJp_i|² + c_i²);
* the top rotation rate is min_i c_i / |p_i| (a module on the axis of rotation does not limit it).

At ω = 0 every direction has the same top speed min_i c_i: a swerve robot translates equally fast
every way (omni and mecanum robots do not).

Limiting a command.  Scaling the twist by s scales every w_i by s, so WPILib's
``desaturateWheelSpeeds`` (every module speed times limit / the largest) is the twist scaled by
s = min(1, s*): :func:`limit_twist`.  After ``discretize``, though, WPILib scales the discretised
twist, and s·discretize(ξ) is not discretize(s·ξ): held over dt it no longer reaches a pose along
the command's direction (allwpilib #7332).  :func:`limit_discrete_twist` finds the largest
s ∈ [0, 1] with discretize(s·ξ, dt) feasible, so the pose after dt is (s·v_x·dt, s·v_y·dt,
s·ω·dt): the command's direction exactly.

>>> from omnikin.kinematics.swerve import SwerveRobot
>>> robot = SwerveRobot.square(0.3, radius=0.05)
>>> region = swerve_feasible_region(robot, 80.0)          # 4 m/s at the contact
>>> round(region.top_speed(0.0), 12), round(region.max_rotation_rate, 9)
(4.0, 9.428090416)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from .._checks import finite_array, number, show
from ..errors import GeometryError
from .discretize import discretize
from .feasibility import wheel_limits
from .swerve import ModuleStates, SwerveRobot

__all__ = [
    "SwerveFeasibleRegion",
    "desaturate_states",
    "limit_discrete_twist",
    "limit_twist",
    "peak_ratio",
    "swerve_feasible_region",
]


def _check(robot) -> SwerveRobot:
    if not isinstance(robot, SwerveRobot):
        raise GeometryError(f"robot = {show(robot)}: must be an omnikin SwerveRobot")
    return robot


def peak_ratio(robot: SwerveRobot, twist, limit) -> np.ndarray:
    """max_i |w_i(ξ)| / c_i for body twists ``twist`` (..., 3): ≤ 1 is feasible."""
    _check(robot)
    c = wheel_limits(limit, robot.n_modules) * robot.radii
    w = robot.module_velocities(twist)
    return np.max(np.hypot(w[..., 0], w[..., 1]) / c, axis=-1)


@dataclass(frozen=True)
class SwerveFeasibleRegion:
    """The exact feasible set of body twists of a swerve robot (module documentation).

    ``wheel_speed_limit``: L_i [rad/s] per module; ``contact_speed_limit``: c_i = r_i·L_i [m/s].
    """

    robot: SwerveRobot
    wheel_speed_limit: np.ndarray
    contact_speed_limit: np.ndarray

    @property
    def max_rotation_rate(self) -> float:
        """Top |ω| [rad/s] spinning in place: min_i c_i / |p_i|."""
        dist = np.hypot(self.robot.positions[:, 0], self.robot.positions[:, 1])
        far = dist > 0.0
        return float(np.min(self.contact_speed_limit[far] / dist[far]))

    def max_speed(self, direction) -> np.ndarray | float:
        """Largest s ≥ 0 with s·``direction`` (a body twist, any non-zero length) feasible."""
        d = finite_array("direction", direction, 3, "body twist component (v_x, v_y, ω)")
        w = self.robot.module_velocities(d)
        speed = np.hypot(w[..., 0], w[..., 1])
        if np.any(np.all(speed == 0.0, axis=-1)):
            raise GeometryError("direction must be a non-zero twist")
        with np.errstate(divide="ignore"):
            s = np.min(
                np.where(
                    speed > 0, self.contact_speed_limit / np.where(speed > 0, speed, 1), np.inf
                ),
                axis=-1,
            )
        return float(s) if s.ndim == 0 else s

    def top_speed(self, angle: float, omega: float = 0.0) -> float:
        """Top translation speed [m/s] along the body direction ``angle`` [rad] while turning at
        ``omega`` [rad/s] (|omega| ≤ :attr:`max_rotation_rate`)."""
        ang = number("angle", angle, error=GeometryError)
        om = number("omega", omega, error=GeometryError)
        top = self.max_rotation_rate
        if abs(om) > top * (1.0 + 1e-12):
            raise GeometryError(
                f"omega = {om!r} rad/s: beyond the top rotation rate "
                f"{top:.6g} rad/s, no translation is feasible"
            )
        e = np.array([math.cos(ang), math.sin(ang)])
        p = self.robot.positions
        wx, wy = -om * p[:, 1], om * p[:, 0]  # ω·J·p_i
        b = e[0] * wx + e[1] * wy
        disc = np.maximum(b * b - (wx * wx + wy * wy) + self.contact_speed_limit**2, 0.0)
        return float(np.min(-b + np.sqrt(disc)))

    def translation_boundary(self, omega: float = 0.0, points: int = 360) -> np.ndarray:
        """The boundary of the feasible translations at ``omega``: (points, 2) [m/s], one per
        direction 2πk/points (exact at each direction)."""
        angles = 2.0 * np.pi * np.arange(int(points)) / int(points)
        s = np.array([self.top_speed(a, omega) for a in angles])
        return np.stack([s * np.cos(angles), s * np.sin(angles)], axis=1)

    def contains(self, twist) -> np.ndarray | bool:
        """Whether each body twist (..., 3) keeps every module within its limit."""
        r = peak_ratio(self.robot, twist, self.wheel_speed_limit) <= 1.0 + 1e-12
        return bool(r) if np.ndim(r) == 0 else r


def swerve_feasible_region(robot: SwerveRobot, wheel_speed_limit) -> SwerveFeasibleRegion:
    """The exact feasible region of ``robot`` under ``wheel_speed_limit`` [rad/s] (a scalar or one
    per module)."""
    _check(robot)
    lim = wheel_limits(wheel_speed_limit, robot.n_modules)
    return SwerveFeasibleRegion(robot, readonly(lim, copy=True), readonly(lim * robot.radii))


def limit_twist(robot: SwerveRobot, twist, wheel_speed_limit) -> tuple[np.ndarray, float]:
    """(s·ξ, s) with s = min(1, s*): the twist scaled into the feasible set, direction kept —
    the same module states as WPILib's ``desaturateWheelSpeeds`` of ``toSwerveModuleStates(ξ)``.
    """
    xi = finite_array("twist", twist, 3, "body twist component (v_x, v_y, ω)")
    if xi.shape != (3,):
        raise GeometryError(f"twist has shape {xi.shape}: expected one body twist (3,)")
    ratio = float(peak_ratio(robot, xi, wheel_speed_limit))
    s = 1.0 if ratio <= 1.0 else 1.0 / ratio
    return xi * s, s


def limit_discrete_twist(
    robot: SwerveRobot, twist, dt: float, wheel_speed_limit
) -> tuple[np.ndarray, float]:
    """(discretize(s·ξ, dt), s) with s ∈ [0, 1] the largest scale whose discretised twist keeps
    every module within its limit (module documentation): held for dt it reaches
    (s·v_x·dt, s·v_y·dt, s·ω·dt), the command's direction, where WPILib's desaturate-after-
    discretize drifts (allwpilib #7332).

    The peak ratio of discretize(s·ξ) grows with s except in contrived cases; the first crossing
    of 1 is bracketed on a grid of 64 steps in s and bisected to 1e-15, then s is nudged down
    until the ratio is ≤ 1.
    """
    xi = finite_array("twist", twist, 3, "body twist component (v_x, v_y, ω)")
    if xi.shape != (3,):
        raise GeometryError(f"twist has shape {xi.shape}: expected one body twist (3,)")
    lim = wheel_limits(wheel_speed_limit, robot.n_modules)

    def ratio(s):
        return peak_ratio(robot, discretize(np.multiply.outer(s, xi), dt), lim)

    if ratio(1.0) <= 1.0 and np.all(ratio(np.linspace(0.0, 1.0, 65)) <= 1.0):
        return discretize(xi, dt), 1.0
    grid = np.linspace(0.0, 1.0, 65)
    over = np.flatnonzero(ratio(grid) > 1.0)
    lo, hi = float(grid[over[0] - 1]), float(grid[over[0]])
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if ratio(mid) <= 1.0:
            lo = mid
        else:
            hi = mid
    return discretize(lo * xi, dt), lo


def desaturate_states(robot: SwerveRobot, states: ModuleStates, wheel_speed_limit) -> ModuleStates:
    """Every speed times min(1, min_i L_i/|u_i|): WPILib's ``desaturateWheelSpeeds`` (angles
    kept)."""
    _check(robot)
    lim = wheel_limits(wheel_speed_limit, robot.n_modules)
    u = np.abs(states.speeds)
    with np.errstate(divide="ignore"):
        k = np.min(np.where(u > 0, lim / np.where(u > 0, u, 1.0), np.inf))
    return ModuleStates(states.speeds * min(1.0, float(k)), states.angles)


def desaturate_joystick(
    states: ModuleStates,
    twist,
    module_speed_limit: float,
    translation_limit: float,
    rotation_limit: float,
) -> ModuleStates:
    """WPILib's ``desaturateWheelSpeeds`` overload with attainable maxima, for joystick input
    scaled to the robot's translation and rotation maxima: k = max(|(v_x, v_y)|/v_max,
    |ω|/ω_max), every speed times min(k·u_max/max_i|u_i|, 1) (units: ``module_speed_limit`` in
    the states' own, rad/s for omnikin's).  Nothing changes when a maximum or every speed is 0.
    A heuristic, not an exact limit: use :func:`limit_twist` for that."""
    xi = finite_array("twist", twist, 3, "body twist component (v_x, v_y, ω)")
    u_max = number(
        "module_speed_limit", module_speed_limit, low=0.0, low_open=False, error=GeometryError
    )
    v_max = number(
        "translation_limit", translation_limit, low=0.0, low_open=False, error=GeometryError
    )
    w_max = number("rotation_limit", rotation_limit, low=0.0, low_open=False, error=GeometryError)
    real = float(np.max(np.abs(states.speeds)))
    if v_max == 0.0 or w_max == 0.0 or real == 0.0:
        return ModuleStates(states.speeds, states.angles)
    k = max(math.hypot(xi[0], xi[1]) / v_max, abs(xi[2]) / w_max)
    return ModuleStates(states.speeds * min(k * u_max / real, 1.0), states.angles)
