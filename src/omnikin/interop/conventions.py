"""Adapters to and from the conventions of the tools omnikin users come from.

Wheel order, sign and units are where omni/mecanum software goes wrong (see ``docs/conventions.md``).
omnikin's own convention is the paper's: world pose (x, y, θ) and world-frame rates (ẋ, ẏ, θ̇),
body twist (v_x, v_y, ω), REP-103 axes (x forward, y left, counter-clockwise positive), wheel
speeds u as wheel *spin* in rad/s, positive along the wheel's drive direction α_i, wheels in the
robot's own order (for four mecanum wheels the paper's W1..W4 = front-left, rear-left,
rear-right, front-right).  This module converts between that and:

=====================================  =====================  ==========  ====================
tool                                   wheel order            units       velocity given as
=====================================  =====================  ==========  ====================
WPILib ``MecanumDriveKinematics``      FL, FR, RL, RR         m/s (r·u)   body ``ChassisSpeeds``
ros2 ``mecanum_drive_controller``      FL, FR, RR, RL         rad/s       body twist
ros2 ``omni_wheel_drive_controller``   i = 0..n−1, CCW        rad/s       body twist
Modern Robotics ch. 13                 robot's own            rad/s       q̇ = (φ̇, ẋ, ẏ)
=====================================  =====================  ==========  ====================

WPILib's ``toWheelSpeeds(speeds, centerOfRotation)`` needs no adapter of its own: rotating about
another point c is the same robot with every wheel position shifted by −c, i.e.
``robot.shifted(c).body_wheel_speeds(twist)`` (:meth:`omnikin.Robot.shifted`).  WPILib's
``desaturate`` is :func:`omnikin.control.limits.desaturate` (apply it in either unit, with the
limit in the same unit).

Every function is pure: arrays in, new arrays (or a new :class:`~omnikin.Robot`) out.  Wheel-speed
and velocity arguments may carry leading batch axes (``(..., 4)``, ``(..., 3)``).  Bad inputs
raise :class:`~omnikin.errors.GeometryError` (a ``ValueError``) naming the argument, its value and
what was expected.  This module does not import wpimath or any ROS package.
"""

from __future__ import annotations

import math
import operator

import numpy as np

from .._checks import finite_angles as _angle, describe, show
from .._checks import finite_array as _array
from .._checks import number
from ..errors import GeometryError
from ..geometry import body_to_world, world_to_body, wrap_angle
from ..kinematics.robot import Robot
from ..kinematics.wheel import Wheel
from ..kinematics.presets import four_mecanum

__all__ = [
    # the paper
    "PAPER_MECANUM_ORDER",
    # WPILib
    "WPILIB_MECANUM_ORDER",
    "robot_from_wpilib_mecanum",
    "to_wpilib_order",
    "from_wpilib_order",
    "to_wpilib_wheel_speeds",
    "from_wpilib_wheel_speeds",
    "from_field_relative_speeds",
    "from_robot_relative_speeds",
    # ros2_controllers
    "ROS2_MECANUM_ORDER",
    "robot_from_ros2_mecanum",
    "to_ros2_mecanum_order",
    "from_ros2_mecanum_order",
    "robot_from_ros2_omni",
    "reverse_drive_directions",
    "flip_spin_sense",
    # Modern Robotics
    "modern_robotics_H",
    "modern_robotics_F",
    "to_modern_robotics_order",
    "from_modern_robotics_order",
]

#: The paper's four-mecanum order W1..W4 (Table I, Eq.40), omnikin's native order.
PAPER_MECANUM_ORDER = ("front_left", "rear_left", "rear_right", "front_right")
#: WPILib's ``MecanumDriveWheelSpeeds`` / ``MecanumDriveWheelPositions`` order.
WPILIB_MECANUM_ORDER = ("front_left", "front_right", "rear_left", "rear_right")
#: ros2_controllers ``mecanum_drive_controller`` command and state order.
ROS2_MECANUM_ORDER = ("front_left", "front_right", "rear_right", "rear_left")


def _permutation(to_order, from_order) -> tuple[int, ...]:
    """Indices p with ``values_in_to_order = values_in_from_order[p]``."""
    return tuple(from_order.index(w) for w in to_order)


_WPILIB_FROM_PAPER = _permutation(WPILIB_MECANUM_ORDER, PAPER_MECANUM_ORDER)
_PAPER_FROM_WPILIB = _permutation(PAPER_MECANUM_ORDER, WPILIB_MECANUM_ORDER)
_ROS2_FROM_PAPER = _permutation(ROS2_MECANUM_ORDER, PAPER_MECANUM_ORDER)
_PAPER_FROM_ROS2 = _permutation(PAPER_MECANUM_ORDER, ROS2_MECANUM_ORDER)
#: (ẋ, ẏ, θ̇) → Modern Robotics' (φ̇, ẋ, ẏ) and back.
_MR_FROM_PAPER = (2, 0, 1)
_PAPER_FROM_MR = (1, 2, 0)


# ----------------------------------------------------------------------------------- validation
def _scalar(name: str, value, *, positive: bool = False) -> float:
    v = number(name, value, error=GeometryError)
    if positive and v <= 0.0:
        raise GeometryError(f"{name} = {show(value)}: must be > 0")
    return v


def _radii(radius, n: int) -> np.ndarray:
    """A scalar radius or one per wheel (paper order), each finite and > 0 [m]."""
    if np.ndim(radius) == 0:
        return np.full(n, _scalar("radius", radius, positive=True))
    r = _array("radius", radius, n, "wheel (paper order)")
    if r.ndim != 1:
        raise GeometryError(f"radius has shape {r.shape}: expected a scalar or ({n},)")
    bad = np.flatnonzero(r <= 0.0)
    if bad.size:
        raise GeometryError(f"radius[{bad[0]}] = {float(r[bad[0]])!r}: must be > 0 (metres)")
    return r


def _point(name: str, value) -> tuple[float, float]:
    p = _array(name, value, 2, "coordinate (x, y) [m]")
    if p.ndim != 1:
        raise GeometryError(f"{name} has shape {p.shape}: expected (2,), an (x, y) point [m]")
    return float(p[0]), float(p[1])


def _mecanum_speeds(name: str, value, order: str) -> np.ndarray:
    return _array(name, value, 4, f"wheel in {order} order")


# --------------------------------------------------------------------------------------- WPILib
def robot_from_wpilib_mecanum(
    front_left,
    front_right,
    rear_left,
    rear_right,
    radius: float,
    *,
    name: str | None = "wpilib-mecanum",
) -> Robot:
    """The omnikin robot of a WPILib ``MecanumDriveKinematics(fl, fr, rl, rr)``.

    WPILib takes the wheel positions in its order FL, FR, RL, RR; the robot returned lists its
    wheels in the paper's order W1..W4 = FL, RL, RR, FR (:data:`PAPER_MECANUM_ORDER`) with
    α = 0 and the rollers of Table I, β = (−45°, +45°, −45°, +45°).  For any wheel positions
    (x_i, y_i) its body rows (Eq.25 at θ = 0) times r are WPILib's inverse-kinematics rows:
    FL (1, −1, −(x+y)), FR (1, 1, x−y), RL (1, 1, x−y), RR (1, −1, −(x+y)).

    Parameters
    ----------
    front_left, front_right, rear_left, rear_right : (x, y)
        Wheel centres in the body frame [m] (x forward, y left), e.g. ``Translation2d`` values or
        ``(t.x, t.y)`` tuples.  WPILib's formula is unit-agnostic; omnikin reads metres.
    radius : float
        Wheel radius r [m], > 0, the same for the four wheels (WPILib works in surface speed and
        never needs it; omnikin's wheel speeds are spin in rad/s = surface speed / r).
    name : str or None
        Name of the robot.

    Returns
    -------
    Robot
        Four wheels in paper order.

    Raises
    ------
    GeometryError
        A position that is not a finite (x, y) pair, a radius that is not finite and > 0, or a
        layout that is not omnidirectional (e.g. two wheels at one place).

    Examples
    --------
    >>> robot = robot_from_wpilib_mecanum((12, 12), (12, -12), (-12, 12), (-12, -12), radius=1.0)
    >>> to_wpilib_wheel_speeds(robot.body_wheel_speeds([2.0, 3.0, 1.0]), 1.0)
    array([-25.,  29., -19.,  23.])
    """
    r = _scalar("radius", radius, positive=True)
    pos = {
        "front_left": _point("front_left", front_left),
        "front_right": _point("front_right", front_right),
        "rear_left": _point("rear_left", rear_left),
        "rear_right": _point("rear_right", rear_right),
    }
    q = math.pi / 4
    beta = {"front_left": -q, "rear_left": q, "rear_right": -q, "front_right": q}  # Table I
    return Robot([Wheel(*pos[w], 0.0, beta[w], r) for w in PAPER_MECANUM_ORDER], name=name)


def to_wpilib_order(values) -> np.ndarray:
    """Reorder four per-wheel values from the paper's order (FL, RL, RR, FR) to WPILib's
    (FL, FR, RL, RR) along the last axis.  Units are left alone (see
    :func:`to_wpilib_wheel_speeds` for rad/s → m/s).
    """
    return _mecanum_speeds("values", values, "paper (FL, RL, RR, FR)")[..., _WPILIB_FROM_PAPER]


def from_wpilib_order(values) -> np.ndarray:
    """Reorder four per-wheel values from WPILib's order (FL, FR, RL, RR) to the paper's
    (FL, RL, RR, FR) along the last axis; the inverse of :func:`to_wpilib_order`."""
    return _mecanum_speeds("values", values, "WPILib (FL, FR, RL, RR)")[..., _PAPER_FROM_WPILIB]


def to_wpilib_wheel_speeds(wheel_speeds, radius) -> np.ndarray:
    """omnikin wheel spin → WPILib ``MecanumDriveWheelSpeeds`` values.

    Parameters
    ----------
    wheel_speeds : array_like, shape (..., 4)
        Wheel spin u [rad/s] in the paper's order FL, RL, RR, FR, positive along α = 0 (forward).
    radius : float or array_like, shape (4,)
        Wheel radius r [m], one for all or one per wheel in paper order (``robot.radii``).

    Returns
    -------
    ndarray, shape (..., 4)
        Wheel surface speeds r_i·u_i [m/s] in WPILib's order (frontLeft, frontRight, rearLeft,
        rearRight).  The same conversion takes wheel angles [rad] to WPILib's
        ``MecanumDriveWheelPositions`` distances [m].

    Examples
    --------
    >>> to_wpilib_wheel_speeds([10.0, 20.0, 30.0, 40.0], radius=0.05)
    array([0.5, 2. , 1. , 1.5])
    """
    u = _mecanum_speeds("wheel_speeds", wheel_speeds, "paper (FL, RL, RR, FR)")
    return (u * _radii(radius, 4))[..., _WPILIB_FROM_PAPER]


def from_wpilib_wheel_speeds(wheel_speeds, radius) -> np.ndarray:
    """WPILib ``MecanumDriveWheelSpeeds`` values → omnikin wheel spin; inverse of
    :func:`to_wpilib_wheel_speeds`.

    Parameters
    ----------
    wheel_speeds : array_like, shape (..., 4)
        Surface speeds [m/s] in WPILib's order (frontLeft, frontRight, rearLeft, rearRight), e.g.
        ``[s.frontLeft, s.frontRight, s.rearLeft, s.rearRight]``; or wheel distances [m] from
        ``MecanumDriveWheelPositions``.
    radius : float or array_like, shape (4,)
        Wheel radius r [m], one for all or one per wheel in **paper** order (``robot.radii``).

    Returns
    -------
    ndarray, shape (..., 4)
        Wheel spin u_i = s_i / r_i [rad/s] (or wheel angles [rad]) in the paper's order FL, RL,
        RR, FR.
    """
    s = _mecanum_speeds("wheel_speeds", wheel_speeds, "WPILib (FL, FR, RL, RR)")
    return s[..., _PAPER_FROM_WPILIB] / _radii(radius, 4)


def from_field_relative_speeds(velocity, theta) -> np.ndarray:
    """World-frame rates → body twist: WPILib's ``ChassisSpeeds.fromFieldRelativeSpeeds``.

    (v_x, v_y, ω) = diag(R(θ)ᵀ, 1)·(ẋ, ẏ, θ̇), the rotation that turns Eq.27's G(θ) into the body
    Jacobian: G(θ) = G_b·diag(R(θ)ᵀ, 1).

    Parameters
    ----------
    velocity : array_like, shape (..., 3)
        World-frame rates (ẋ, ẏ, θ̇) [m/s, m/s, rad/s] ("field relative").
    theta : float or array_like
        Heading θ [rad], counter-clockwise from the world x axis (WPILib's ``robotAngle``);
        broadcasts against ``velocity[..., 0]``.

    Returns
    -------
    ndarray, shape (..., 3)
        Body twist (v_x, v_y, ω) ("robot relative", a ``ChassisSpeeds(vx, vy, omega)``).
    """
    v = _array("velocity", velocity, 3, "rate (ẋ, ẏ, θ̇)")
    return world_to_body(v, _angle("theta", theta))


def from_robot_relative_speeds(twist, theta) -> np.ndarray:
    """Body twist → world-frame rates: WPILib's ``ChassisSpeeds.fromRobotRelativeSpeeds``.

    (ẋ, ẏ, θ̇) = diag(R(θ), 1)·(v_x, v_y, ω); the inverse of :func:`from_field_relative_speeds`.

    Parameters
    ----------
    twist : array_like, shape (..., 3)
        Body twist (v_x, v_y, ω) [m/s, m/s, rad/s] (a ``ChassisSpeeds``).
    theta : float or array_like
        Heading θ [rad]; broadcasts against ``twist[..., 0]``.

    Returns
    -------
    ndarray, shape (..., 3)
        World-frame rates (ẋ, ẏ, θ̇).
    """
    v = _array("twist", twist, 3, "component (v_x, v_y, ω)")
    return body_to_world(v, _angle("theta", theta))


# ----------------------------------------------------------------------------- ros2_controllers
def robot_from_ros2_mecanum(
    sum_of_robot_center_projection_on_X_Y_axis: float,
    wheels_radius: float,
    *,
    half_wheelbase: float | None = None,
    name: str | None = "ros2-mecanum",
) -> Robot:
    """The omnikin robot of a ros2_controllers ``mecanum_drive_controller``.

    The controller knows its geometry only through
    k = ``kinematics.sum_of_robot_center_projection_on_X_Y_axis`` = l1 + l2 and
    r = ``kinematics.wheels_radius``, and commands ω_FL = (v_x − v_y − kω)/r,
    ω_FR = (v_x + v_y + kω)/r, ω_RR = (v_x − v_y + kω)/r, ω_RL = (v_x + v_y − kω)/r for the body
    twist (v_x, v_y, ω): WPILib's formulas divided by r.  That is
    :func:`omnikin.kinematics.presets.four_mecanum` (Table I, Eq.40) with l1 + l2 = k.  How k splits into l1
    and l2 changes the wheel positions but not one entry of G(θ).  The controller's
    ``kinematics.base_frame_offset`` is not modelled (it is taken as zero).

    Parameters
    ----------
    sum_of_robot_center_projection_on_X_Y_axis : float
        k = l1 + l2 [m], > 0 (the ROS parameter's own name).
    wheels_radius : float
        Wheel radius r [m], > 0.
    half_wheelbase : float, optional
        l1 [m], 0 < l1 < k; default k/2.  l2 = k − l1.
    name : str or None
        Name of the robot.

    Returns
    -------
    Robot
        Four wheels in the paper's order FL, RL, RR, FR; reorder commands with
        :func:`to_ros2_mecanum_order`.

    Raises
    ------
    GeometryError
        A parameter that is not finite and > 0, or ``half_wheelbase`` outside (0, k).

    Examples
    --------
    >>> robot = robot_from_ros2_mecanum(0.35, 0.05)
    >>> to_ros2_mecanum_order(robot.body_wheel_speeds([0.0, 0.0, 1.0]))   # spin: FL, FR, RR, RL
    array([-7.,  7.,  7., -7.])
    """
    k = _scalar(
        "kinematics.sum_of_robot_center_projection_on_X_Y_axis",
        sum_of_robot_center_projection_on_X_Y_axis,
        positive=True,
    )
    r = _scalar("kinematics.wheels_radius", wheels_radius, positive=True)
    l1 = k / 2.0 if half_wheelbase is None else _scalar("half_wheelbase", half_wheelbase)
    if not 0.0 < l1 < k:
        raise GeometryError(
            f"half_wheelbase = {show(half_wheelbase)}: must lie strictly between 0 and "
            f"sum_of_robot_center_projection_on_X_Y_axis = {k!r} (l1 + l2 = k, both > 0)"
        )
    return Robot(four_mecanum(l1=l1, l2=k - l1, radius=r).wheels, name=name)


def to_ros2_mecanum_order(wheel_speeds) -> np.ndarray:
    """Paper order (FL, RL, RR, FR) → ``mecanum_drive_controller`` order (FL, FR, RR, RL).

    Commands and feedback are both wheel spin in rad/s with the same sign as omnikin's, so only
    the order changes (last axis).  Works for wheel angles [rad] alike.
    """
    u = _mecanum_speeds("wheel_speeds", wheel_speeds, "paper (FL, RL, RR, FR)")
    return u[..., _ROS2_FROM_PAPER]


def from_ros2_mecanum_order(wheel_speeds) -> np.ndarray:
    """``mecanum_drive_controller`` order (FL, FR, RR, RL) → paper order (FL, RL, RR, FR);
    the inverse of :func:`to_ros2_mecanum_order` (the permutation is its own inverse)."""
    u = _mecanum_speeds("wheel_speeds", wheel_speeds, "ros2 mecanum (FL, FR, RR, RL)")
    return u[..., _PAPER_FROM_ROS2]


def robot_from_ros2_omni(
    robot_radius: float,
    wheel_radius: float,
    n_wheels: int,
    wheel_offset: float = 0.0,
    *,
    name: str | None = "ros2-omni",
) -> Robot:
    """The omnikin robot of a ros2_controllers ``omni_wheel_drive_controller``.

    Wheel i (i = 0..n−1, the order of ``wheel_names``) sits at θ_i = ``wheel_offset`` + 2πi/n
    on a circle of radius R = ``robot_radius`` and is commanded
    ω_i = (sin θ_i·v_x − cos θ_i·v_y − R·ω)/r.  In the paper's model (Eq.25) that is an omni
    wheel (β_i = 0) at R(cos θ_i, sin θ_i) driving along α_i = θ_i − 90° (clockwise around the
    body).

    The paper's own omni robots (:func:`omnikin.kinematics.presets.three_omni`, ``six_omni``) drive along
    α_i = θ_i + 90° instead, so each wheel's positive spin is the **opposite** sense: the same
    physical motion has u_ros2 = −u_paper.  :func:`reverse_drive_directions` maps one robot to
    the other and :func:`flip_spin_sense` maps the wheel speeds.  ``three_omni(l, r)`` has the G(θ)
    of ``reverse_drive_directions(robot_from_ros2_omni(l, r, 3, wheel_offset=π/3))`` (to
    rounding); ``six_omni`` is not equally spaced and has no ros2 omni counterpart.

    Parameters
    ----------
    robot_radius : float
        R [m], > 0.
    wheel_radius : float
        r [m], > 0.
    n_wheels : int
        n ≥ 3 (the controller refuses fewer).
    wheel_offset : float
        θ_0 [rad], angle of wheel 0 counter-clockwise from the body x axis.
    name : str or None
        Name of the robot.

    Returns
    -------
    Robot
        n omni wheels in the controller's order.

    Raises
    ------
    GeometryError
        A radius that is not finite and > 0, ``n_wheels`` not an integer ≥ 3, or a non-finite
        ``wheel_offset``.

    Examples
    --------
    >>> robot = robot_from_ros2_omni(0.2, 0.05, 4)
    >>> robot.body_wheel_speeds([1.0, 0.0, 0.0]).round(12) + 0.0   # forward at 1 m/s
    array([  0.,  20.,   0., -20.])
    """
    big_r = _scalar("robot_radius", robot_radius, positive=True)
    r = _scalar("wheel_radius", wheel_radius, positive=True)
    try:
        n = operator.index(n_wheels)
    except TypeError:
        n = None
    if n is None or isinstance(n_wheels, bool) or n < 3:
        raise GeometryError(
            f"n_wheels = {show(n_wheels)}: must be an integer >= 3 "
            f"(omni_wheel_drive_controller needs at least 3 wheels)"
        )
    offset = _scalar("wheel_offset", wheel_offset)
    theta = offset + 2.0 * math.pi * np.arange(n) / n
    return Robot(
        [Wheel(big_r * math.cos(t), big_r * math.sin(t), t - math.pi / 2, 0.0, r) for t in theta],
        name=name,
    )


def reverse_drive_directions(robot: Robot, *, name: str | None = None) -> Robot:
    """The same wheels with every drive direction reversed: α_i → α_i + 180° (wrapped).

    Rollers, positions and radii stay; each row of G(θ) changes sign, so the reversed robot's
    wheel speeds are ``flip_spin_sense`` of the original's.  Use it to go between the paper's omni
    convention (α_i = θ_i + 90°) and ros2's ``omni_wheel_drive_controller`` (α_i = θ_i − 90°), or
    for motors mounted the other way round.  For a mecanum wheel the roller angle β is measured
    in the wheel frame, which turns with α, so the sliding direction is unchanged too.

    Parameters
    ----------
    robot : Robot
        Any robot.
    name : str or None
        Name of the new robot; default: the original's.

    Returns
    -------
    Robot
        A new robot, wheels in the same order.
    """
    if not isinstance(robot, Robot):
        raise GeometryError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    wheels = [
        Wheel(w.x, w.y, wrap_angle(w.alpha + math.pi), w.beta, w.radius) for w in robot.wheels
    ]
    return Robot(wheels, name=robot.name if name is None else name)


def flip_spin_sense(wheel_speeds) -> np.ndarray:
    """u → −u: wheel speeds between two conventions whose positive spins are opposite.

    The paper's omni presets and ros2's ``omni_wheel_drive_controller`` number the wheels alike
    but choose opposite drive directions (α_i = θ_i ± 90°), so ``flip_spin_sense`` turns omnikin
    commands for ``three_omni`` into that controller's commands and its feedback back into
    omnikin's (the map is its own inverse).

    Parameters
    ----------
    wheel_speeds : array_like, shape (..., n)
        Wheel spin [rad/s] (or wheel angles [rad]) in one convention.

    Returns
    -------
    ndarray, shape (..., n)
        The same in the other convention.
    """
    return -_array("wheel_speeds", wheel_speeds, None, "wheel")


# ------------------------------------------------------------------------------ Modern Robotics
def to_modern_robotics_order(values, axis: int = -1) -> np.ndarray:
    """omnikin order (x, y, θ) → Modern Robotics' (φ, x, y) along ``axis``.

    Reorders world rates (ẋ, ẏ, θ̇) → q̇ = (φ̇, ẋ, ẏ), body twists (v_x, v_y, ω) → V_b =
    (ω, v_bx, v_by), the columns of G(θ) (``axis=-1``) or the rows of G† (``axis=-2``).
    """
    a = _array("values", values, 3, "component in (x, y, θ) order", axis=axis)
    return np.take(a, _MR_FROM_PAPER, axis=axis)


def from_modern_robotics_order(values, axis: int = -1) -> np.ndarray:
    """Modern Robotics order (φ, x, y) → omnikin's (x, y, θ) along ``axis``; the inverse of
    :func:`to_modern_robotics_order`."""
    a = _array("values", values, 3, "component in (φ, x, y) order", axis=axis)
    return np.take(a, _PAPER_FROM_MR, axis=axis)


def modern_robotics_H(robot: Robot, phi) -> np.ndarray:
    """H(φ) of Modern Robotics §13.2: u = H(φ)·q̇ with q̇ = (φ̇, ẋ, ẏ).

    Row i is h_i(φ) = (1/r_i)[1, tan γ_i] R(β_i)ᵀ [[−y_i, 1, 0], [x_i, 0, 1]] diag(1, R(φ)ᵀ),
    with MR's β_i = our α_i (drive direction) and MR's γ_i = our β_i (roller angle).  It is the
    paper's G(φ) (Eq.25–27) with its columns reordered from (ẋ, ẏ, θ̇) to (φ̇, ẋ, ẏ).

    Parameters
    ----------
    robot : Robot
        Any robot.
    phi : float or array_like
        Heading φ [rad].

    Returns
    -------
    ndarray, shape (n, 3) or (*phi.shape, n, 3)
        H(φ); u in rad/s.

    Examples
    --------
    >>> from omnikin import presets
    >>> robot = presets.three_omni(l=0.5, radius=0.05)
    >>> modern_robotics_H(robot, 0.0)[:, 0].round(12)   # the φ̇ column: every wheel, l/r
    array([10., 10., 10.])
    """
    if not isinstance(robot, Robot):
        raise GeometryError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    return np.take(robot.inverse_jacobian(_angle("phi", phi)), _MR_FROM_PAPER, axis=-1)


def modern_robotics_F(robot: Robot) -> np.ndarray:
    """F = H(0)† of Modern Robotics §13.4: body twist V_b = (ω, v_bx, v_by) = F·Δθ from wheel
    speeds (or, per interval, wheel angle increments).

    It is the paper's least-squares G_b† (Eq.28 with erratum 2) with its rows reordered; for
    n > 3 it is the least-squares body twist and a slipping wheel leaves a residual
    (:meth:`omnikin.Robot.residual`).

    Returns
    -------
    ndarray, shape (3, n)
        F; rows (ω, v_bx, v_by), columns the robot's wheels.
    """
    if not isinstance(robot, Robot):
        raise GeometryError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    return np.take(robot.body_pseudo_inverse, _MR_FROM_PAPER, axis=-2)
