"""Module optimisation for the whole robot: which modules to flip (angle + 180°, speed negated).

A module can reach any contact velocity two ways: point along it and spin forward, or point the
opposite way and spin backward.  WPILib's ``SwerveModuleState.optimize`` decides for each module
alone: flip when the turn exceeds 90°.  When the turns are all near 90° (a strafe from a forward
start: three modules need 88°, one 92°) the modules turn opposite ways — three by +88°, one by
−88° — and, pushing while they turn, yaw the robot (allwpilib #5313).

:func:`optimise_modules` decides for the robot.  Every flip leaves the commanded contact
velocity, and so the twist, unchanged; what it changes is the steering turn δ_i ∈ (−π, π] each
module makes.  Each moving module has one turn a_i ∈ (0, π] counter-clockwise and one a_i − π
clockwise.  The candidates are the n + 1 assignments "the k modules needing the smallest
counter-clockwise turn go counter-clockwise, the others clockwise" (k = 0..n); they include the
per-module choice.  omnikin picks the one that minimises

    J = max_i |δ_i| + (max_i δ_i − min_i δ_i) / 2

— the longest turn (the time to be aligned at a common steering rate) plus the largest departure
from a common turn (the split).  A split of 176° (+88°, −88°) costs 88° more than turning all
modules the same way by up to 92°.  Ties go to the smaller total turn Σ|δ_i|, then to WPILib's
per-module choice.  A module at rest keeps its angle (allwpilib #7175).

>>> import math
>>> from omnikin.kinematics.swerve import SwerveRobot, ModuleStates
>>> robot = SwerveRobot.square(0.3, radius=0.05)
>>> target = ModuleStates([20.0] * 4, [math.radians(a) for a in (88, 88, 88, 92)])
>>> out = optimise_modules(robot, target, current_angles=[0.0] * 4)
>>> out.angles_deg.round(9).tolist(), out.speeds.tolist()        # all turn the same way
([88.0, 88.0, 88.0, 92.0], [20.0, 20.0, 20.0, 20.0])
>>> wpi = optimise_modules(robot, target, current_angles=[0.0] * 4, method="module")
>>> wpi.angles_deg.round(9).tolist(), wpi.speeds.tolist()        # WPILib: one turns back
([88.0, 88.0, 88.0, -88.0], [20.0, 20.0, 20.0, -20.0])
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import finite_array, show
from ..errors import GeometryError
from .swerve import REST_SPEED, ModuleStates, SwerveRobot, _wrap

__all__ = ["METHODS", "optimise_modules", "split_cost", "steering_turns", "steer_towards"]

#: ``"robot"``: joint choice (this module); ``"module"``: WPILib's per-module rule.
METHODS = ("robot", "module")


def steering_turns(current_angles, target_angles) -> np.ndarray:
    """δ = wrap(target − current) ∈ (−π, π]: the shortest turn from each current angle."""
    return _wrap(np.asarray(target_angles, dtype=float) - np.asarray(current_angles, dtype=float))


def steer_towards(current_angles, target_angles, max_turn) -> np.ndarray:
    """Where each module points after one step of its steering: it turns the short way towards
    its target by at most ``max_turn`` [rad] (ρ_i·dt; ``inf``: there at once), the result in
    (−π, π] — the ideal swerve plant's steering
    (:class:`~omnikin.simulation.swerve_plant.SwervePlant`).

    >>> steer_towards([0.0, 3.0], [1.0, -3.0], [0.25, 1.0]).round(6).tolist()  # across ±π
    [0.25, -3.0]
    """
    cur = np.asarray(current_angles, dtype=float)
    step = np.clip(steering_turns(cur, target_angles), -np.asarray(max_turn), np.asarray(max_turn))
    return _wrap(cur + step)


def split_cost(turns) -> float:
    """J = max|δ| + (max δ − min δ)/2 [rad] of a set of turns (0 for none)."""
    d = np.asarray(turns, dtype=float)
    if d.size == 0:
        return 0.0
    return float(np.max(np.abs(d)) + 0.5 * (np.max(d) - np.min(d)))


def optimise_modules(
    robot: SwerveRobot,
    states: ModuleStates,
    current_angles,
    *,
    method: str = "robot",
    cosine_compensation: bool = False,
    rest_speed: float = REST_SPEED,
) -> ModuleStates:
    """Flip modules so that they reach ``states`` with the least and most coherent turning.

    Parameters
    ----------
    robot : SwerveRobot
    states : ModuleStates, shape (n,)
        The commanded states (any speeds' signs, any angles).
    current_angles : array_like, shape (n,)
        Where each module points now [rad].
    method : {"robot", "module"}
        ``"robot"`` the joint choice (module documentation); ``"module"`` WPILib's per-module
        ``optimize`` (flip when |δ| > 90°).
    cosine_compensation : bool
        Multiply each speed by cos(δ_i), the cosine of its remaining angle error: the part of the
        commanded contact velocity along the module's current direction (WPILib's
        ``cosineScale``).
    rest_speed : float
        Modules slower than this [m/s] at the contact keep their current angle, speed 0.

    Returns
    -------
    ModuleStates
        Angles in (−π, π], speeds negated where a module is flipped.  Every module's contact
        velocity (speed·direction) equals the command's: the twist is unchanged.

    Raises
    ------
    GeometryError
        Wrong shapes, or an unknown ``method``.
    """
    if not isinstance(robot, SwerveRobot):
        raise GeometryError(f"robot = {show(robot)}: must be an omnikin SwerveRobot")
    if not isinstance(states, ModuleStates) or states.speeds.shape != (robot.n_modules,):
        raise GeometryError(
            f"states: expected ModuleStates of shape ({robot.n_modules},), one per module"
        )
    if method not in METHODS:
        raise GeometryError(f"method = {show(method)}: must be one of {', '.join(METHODS)}")
    cur = _wrap(finite_array("current_angles", current_angles, robot.n_modules, "module"))
    speeds = states.speeds.copy()
    angles = states.angles.copy()
    # a negative speed is the same contact velocity as the positive one, turned round
    neg = speeds < 0
    speeds[neg] = -speeds[neg]
    angles[neg] = angles[neg] + math.pi
    moving = speeds * robot.radii > rest_speed
    d = steering_turns(cur, angles)
    d[~moving] = 0.0
    if method == "module":
        flip = moving & (np.abs(d) > math.pi / 2)
    else:
        flip = _joint_flips(d, moving)
    turns = np.where(flip, _wrap(d + math.pi), d)
    out_speed = np.where(flip, -speeds, speeds)
    out_speed[~moving] = 0.0
    out_angle = _wrap(cur + turns)
    if cosine_compensation:
        out_speed = out_speed * np.cos(turns)
    return ModuleStates(out_speed, out_angle)


def _joint_flips(d: np.ndarray, moving: np.ndarray) -> np.ndarray:
    """The flips of the least J over the n + 1 threshold assignments (module documentation)."""
    idx = np.flatnonzero(moving)
    flip = np.zeros(d.size, dtype=bool)
    if idx.size == 0:
        return flip
    dm = d[idx]
    ccw = np.where(dm > 0, dm, dm + math.pi)  # the counter-clockwise option, (0, π]
    order = np.argsort(ccw, kind="stable")
    per_module = np.abs(dm) > math.pi / 2  # WPILib's choice, as turns
    wpi_turns = np.where(per_module, _wrap(dm + math.pi), dm)
    best = (split_cost(wpi_turns), float(np.sum(np.abs(wpi_turns))), 0)
    best_turns = wpi_turns
    m = dm.size
    for k in range(m + 1):
        go_ccw = np.zeros(m, dtype=bool)
        go_ccw[order[:k]] = True
        turns = np.where(go_ccw, ccw, ccw - math.pi)
        key = (split_cost(turns), float(np.sum(np.abs(turns))), 1)
        if key < best and not _same(key, best):
            best, best_turns = key, turns
    flip[idx] = ~np.isclose(best_turns, dm, rtol=0.0, atol=1e-12)
    return flip


def _same(a, b) -> bool:
    """Two costs equal to rounding (then the earlier choice stays: WPILib's first)."""
    return abs(a[0] - b[0]) <= 1e-12 and abs(a[1] - b[1]) <= 1e-12
