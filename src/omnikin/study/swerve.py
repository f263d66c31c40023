"""Studies of a swerve robot (issue 22): what such a study may vary and measure.

A study whose base scenario (or ``robot:``) is a robot of swerve modules runs its cases through
:func:`omnikin.simulate_batch` on the ideal swerve plant (run by run:
:mod:`omnikin.simulation.swerve_batch`), each case the run :func:`omnikin.simulate` does.  It may
vary the controller's numbers (``controller.gain``, ``controller.kp``, ``controller.ki``, …),
``initial_pose.*``, ``target.*`` (static targets), ``wheel_speed_limit`` and one parameter only a
swerve study has:

``steering_rate_limit``
    [rad/s] > 0, every module's steering rate limit (cases differing in it are different
    robots).

The module layout (``wheels[*]``), the sensing families, ``motor_time_constant`` and the physics
plant are refused for a swerve robot, naming the parameter.  Design metrics: ``top_speed_slowest``
is the top translation speed at ω = 0 under the wheel speed limit (the same in every direction for
a swerve robot: min_i r_i·L), ``condition_number`` that of the velocity matrix A.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..kinematics.swerve import SwerveRobot

__all__ = [
    "STEERING_RATE",
    "swerve_case_robot",
    "swerve_design_metrics",
    "refusal",
]

#: The parameter name (and family) of the modules' steering rate limit.
STEERING_RATE = "steering_rate_limit"


def swerve_case_robot(base: SwerveRobot, params: Mapping[str, float], parameters) -> SwerveRobot:
    """The base swerve robot with the case's ``steering_rate_limit`` (if varied).

    Parameters
    ----------
    base : SwerveRobot
    params : Mapping[str, float]
        The case's values by parameter name.
    parameters : sequence of Parameter

    Returns
    -------
    SwerveRobot

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> from omnikin.study.parameters import Parameter
    >>> p = Parameter(STEERING_RATE, STEERING_RATE, STEERING_RATE, None, None, "grid", (4.0,))
    >>> r = swerve_case_robot(SwerveRobot.square(0.3, radius=0.05), {STEERING_RATE: 4.0}, [p])
    >>> r.steering_rate_limits.tolist()
    [4.0, 4.0, 4.0, 4.0]
    """
    from ..kinematics.swerve import SwerveRobot

    if not any(p.family == STEERING_RATE and p.name in params for p in parameters):
        return base
    rate = float(params[STEERING_RATE])
    modules = [dataclasses.replace(m, steering_rate_limit=rate) for m in base.modules]
    return SwerveRobot(modules, name=base.name)


def swerve_design_metrics(robot, wheel_speed_limit, names) -> dict[str, float]:
    """The design metrics among ``names`` for one swerve robot (module documentation).

    Parameters
    ----------
    robot : SwerveRobot
    wheel_speed_limit : float or None
        [rad/s]; ``top_speed_slowest`` is NaN without one.
    names : collection of str

    Returns
    -------
    dict

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> out = swerve_design_metrics(SwerveRobot.square(0.3, radius=0.05), 40.0,
    ...                             ["top_speed_slowest"])
    >>> round(out["top_speed_slowest"], 12)     # 40 rad/s at a 5 cm wheel
    2.0
    """
    from ..kinematics.swerve_limits import swerve_feasible_region

    out = {}
    if "top_speed_slowest" in names:
        out["top_speed_slowest"] = (
            math.nan
            if wheel_speed_limit is None
            else swerve_feasible_region(robot, wheel_speed_limit).top_speed(0.0, 0.0)
        )
    if "condition_number" in names:
        sv = np.linalg.svd(robot.velocity_matrix, compute_uv=False)
        out["condition_number"] = float(sv[0] / sv[-1])
    return out


def refusal(family: str, plant: str, field: str = "") -> str | None:
    """Why a swerve study may not vary a parameter of ``family`` on ``plant`` (None: it may).

    Parameters
    ----------
    family : str
        The parameter's family (``wheels``, ``controller``, ``steering_rate_limit``, …).
    plant : str
        ``"ideal"`` or ``"physics"``.
    field : str
        The field within the family (``traction_limit`` of ``slip``, …).

    Returns
    -------
    str or None

    Examples
    --------
    >>> refusal("controller", "ideal") is None
    True
    >>> refusal("wheels", "ideal")
    "a swerve robot's module layout is not varied by a study (vary steering_rate_limit, controller.*, initial_pose.*, target.*, wheel_speed_limit)"
    """
    if plant != "ideal":
        return "a swerve robot's study runs on the ideal swerve plant (plant: ideal)"
    if family == "wheels":
        return (
            "a swerve robot's module layout is not varied by a study (vary "
            "steering_rate_limit, controller.*, initial_pose.*, target.*, wheel_speed_limit)"
        )
    if family in ("controller", "initial_pose", "target", "wheel_speed_limit", STEERING_RATE):
        return None
    if family in ("sensors", "estimator", "slip_detector", "replicate") or (
        family == "slip" and field != "traction_limit"
    ):  # the swerve sensing of omnikin.sensing.swerve; slip events name a module
        return None
    return (
        "not modelled for a swerve robot (the ideal swerve plant: steering, wheel speed and "
        "acceleration limits, sensing and slip events; no latency or traction limit)"
    )
