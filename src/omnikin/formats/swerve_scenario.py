"""Scenario files with a swerve robot (issue 22): what such a file may hold, and the command
form the scenario's checks see.

A scenario whose ``robot:`` is a robot of swerve modules (``type: swerve``), read with
``swerve=True`` (:func:`~omnikin.formats.scenario.load_scenario`), runs on the ideal
swerve plant (:mod:`omnikin.simulation.swerve_plant`, through :func:`omnikin.simulate`): the
robot, a controller, a static, trajectory or paper target, the initial pose, duration, dt,
integrator, ``wheel_speed_limit`` (each module's spin [rad/s]) and ``wheel_acceleration_limit``
(each module's change of command [rad/s²]), the sensing keys (``sensors``, ``estimator``,
``slip_detector``, ``seed``; slip ``events`` naming a module: :mod:`omnikin.sensing.swerve`), plus
one key only a swerve scenario has:

``steering_rate_limit``
    [rad/s] > 0: every module's steering rate limit, in place of the robot file's.

Everything the swerve plant does not model is refused with one line naming the field: the
motor lag, a command latency, a traction limit, planned targets (``waypoints``, ``recorded``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from .schema import Field

__all__ = [
    "SWERVE_ONLY_KEYS",
    "check_swerve_scenario",
    "command_model",
    "demand_model",
    "swerve_robot_for",
]

#: Scenario keys only a swerve robot's scenario takes.
SWERVE_ONLY_KEYS = ("steering_rate_limit",)
#: Scenario keys a swerve scenario refuses (the ideal swerve plant does not model them).
_REFUSED = ("motor_time_constant", "latency")


def check_swerve_scenario(m: Mapping, f: Field, swerve: bool) -> None:
    """Refuse what a scenario mapping ``m`` may not hold for its robot (``swerve``: the robot
    is a swerve robot): a swerve scenario's unmodelled keys, a swerve-only key elsewhere.

    Parameters
    ----------
    m : Mapping
        The scenario file's top-level mapping (keys already checked against the schema).
    f : Field
        The file's field (for the messages).
    swerve : bool
        Whether the scenario's robot is a :class:`~omnikin.kinematics.swerve.SwerveRobot`.

    Raises
    ------
    ConfigError
        One line naming the file and the field.

    Examples
    --------
    >>> check_swerve_scenario({"motor_time_constant": 0.05}, Field("s.yaml"), True)
    Traceback (most recent call last):
    ...
    omnikin.errors.ConfigError: s.yaml: motor_time_constant: not modelled for a swerve robot (the ideal swerve plant has its steering rate, wheel speed and acceleration limits; see docs/swerve.md)
    """
    if not swerve:
        for key in SWERVE_ONLY_KEYS:
            if key in m:
                raise (f / key).fail("only for a robot of swerve modules (type: swerve)")
        return
    for key in _REFUSED:
        if m.get(key) is not None:
            raise (f / key).fail(
                "not modelled for a swerve robot (the ideal swerve plant has its steering "
                "rate, wheel speed and acceleration limits; see docs/swerve.md)"
            )
    slip = m.get("slip")
    if isinstance(slip, Mapping) and slip.get("traction_limit") is not None:
        raise (f / "slip" / "traction_limit").fail(
            "not modelled for a swerve robot (the swerve plant takes slip events: "
            "{wheel: module number, start, duration, fraction})"
        )


def swerve_robot_for(robot, m: Mapping, f: Field):
    """``robot`` with the scenario's ``steering_rate_limit`` (if any) on every module.

    Parameters
    ----------
    robot : SwerveRobot
    m : Mapping
        The scenario mapping.
    f : Field

    Returns
    -------
    SwerveRobot

    Raises
    ------
    ConfigError
        A rate that is not a number > 0.

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> r = swerve_robot_for(SwerveRobot.square(0.3, radius=0.05), {"steering_rate_limit": 8},
    ...                      Field("s.yaml"))
    >>> r.steering_rate_limits.tolist()
    [8.0, 8.0, 8.0, 8.0]
    """
    from ..kinematics.swerve import SwerveRobot

    if m.get("steering_rate_limit") is None:
        return robot
    rate = (f / "steering_rate_limit").number(m["steering_rate_limit"], positive=True, limit=1e6)
    modules = [dataclasses.replace(mod, steering_rate_limit=rate) for mod in robot.modules]
    return SwerveRobot(modules, name=robot.name)


class _ModuleSpins:
    """A swerve robot as :func:`omnikin.targets.wheel_demand` sees it: world rates → the
    command, the stacked contact velocities (u_ix, u_iy) [rad/s]; its ``magnitudes`` are each
    module's spin |u_i| (what the wheel speed limit bounds) and, of a change of command, the
    disc the acceleration limit bounds (as the loop limits them)."""

    def __init__(self, robot) -> None:
        from ..kinematics.swerve_command import SwerveCommandModel

        self._model = SwerveCommandModel(robot)
        self.n_wheels = self._model.n_wheels

    def wheel_speeds(self, velocity, theta) -> np.ndarray:
        return self._model.wheel_speeds(velocity, theta)

    @staticmethod
    def magnitudes(u) -> np.ndarray:
        pairs = np.asarray(u, dtype=float)
        pairs = pairs.reshape(pairs.shape[:-1] + (-1, 2))
        return np.hypot(pairs[..., 0], pairs[..., 1])


def demand_model(robot):
    """What :func:`omnikin.targets.wheel_demand` takes for ``robot``: the robot itself, or for
    a swerve robot its command with the module spins as its ``magnitudes``.

    Parameters
    ----------
    robot : Robot or SwerveRobot

    Returns
    -------
    object with ``wheel_speeds(velocity, theta)`` (and, for a swerve robot, ``magnitudes(u)``)

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> model = demand_model(SwerveRobot.square(0.3, radius=0.05))
    >>> u = model.wheel_speeds([0.0, 1.0, 0.0], 0.0)   # 1 m/s sideways: (0, 20) per module
    >>> u.round(12).tolist()[:2], model.magnitudes(u).round(12).tolist()
    ([0.0, 20.0], [20.0, 20.0, 20.0, 20.0])
    """
    from ..kinematics.swerve import is_swerve

    return _ModuleSpins(robot) if is_swerve(robot) else robot


def command_model(robot):
    """The robot a controller starts with: ``robot`` itself, or for a swerve robot its
    :class:`~omnikin.kinematics.swerve_command.SwerveCommandModel` (what the swerve plant's
    loop hands the law).

    Parameters
    ----------
    robot : Robot or SwerveRobot

    Returns
    -------
    Robot or SwerveCommandModel

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> command_model(SwerveRobot.square(0.3, radius=0.05)).n_wheels
    8
    """
    from ..kinematics.swerve import is_swerve
    from ..kinematics.swerve_command import SwerveCommandModel

    return SwerveCommandModel(robot) if is_swerve(robot) else robot
