"""Scenario files whose robot has a ``drivetrain:`` section: the run drives the motors.

When the scenario's ``robot:`` (a robot file, or an inline robot mapping) has a ``drivetrain:``
section, :func:`omnikin.formats.scenario.load_scenario` builds the
:class:`~omnikin.motors.drivetrain.Drivetrain` and the run uses the dynamic plant
(``simulate(..., drivetrain=...)``, :mod:`omnikin.simulation.drivetrain_plant`).  The
drivetrain's limits then replace any hand-set ``wheel_speed_limit`` /
``wheel_acceleration_limit`` of the scenario (the command limiter, and the timing of a
``waypoints`` target):

* ``wheel_speed_limit``: the slowest wheel's no-load speed k_v(V₀ − R·I_f)/G [rad/s];
* ``wheel_acceleration_limit``: the largest bound A on every |u̇_i| that the robot reaches from
  rest in every one of 24 body directions, min over d of a*(0, d)·max_i|g_i·d| [rad/s²] (the
  numbers ``omnikin drivetrain`` prints as the implied limits).

``motor_time_constant`` and the ``slip:`` plant imperfections do not combine with a drivetrain
(the motors' own dynamics replace the lag; the dynamic plant counts traction violations) and
are refused, naming the field.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import OmnikinError
from ..files import read_yaml
from .schema import Field

if TYPE_CHECKING:
    from ..motors.drivetrain import Drivetrain

__all__ = ["DrivetrainLimits", "implied_limits", "scenario_drivetrain"]

#: Directions in which the acceleration from rest is found for ``wheel_acceleration_limit``.
LIMIT_DIRECTIONS = 24


@dataclass(frozen=True)
class DrivetrainLimits:
    """The limits a drivetrain implies [rad/s, rad/s²] and the hand-set ones they replace
    (``None`` where the scenario had none).

    Attributes
    ----------
    wheel_speed_limit, wheel_acceleration_limit : float
        From the motors (module docstring).
    replaced_speed_limit, replaced_acceleration_limit : float or None
        The scenario's own values, not used.
    """

    wheel_speed_limit: float
    wheel_acceleration_limit: float
    replaced_speed_limit: float | None = None
    replaced_acceleration_limit: float | None = None

    def describe(self) -> str:
        """One line for the CLI: the limits used and what they replace."""
        parts = [
            f"wheel_speed_limit {self.wheel_speed_limit:.4g} rad/s",
            f"wheel_acceleration_limit {self.wheel_acceleration_limit:.4g} rad/s^2",
        ]
        replaced = [
            f"{name} {value:g}"
            for name, value in (
                ("wheel_speed_limit", self.replaced_speed_limit),
                ("wheel_acceleration_limit", self.replaced_acceleration_limit),
            )
            if value is not None
        ]
        tail = f" (they replace the scenario's {', '.join(replaced)})" if replaced else ""
        return f"drivetrain limits: {', '.join(parts)}{tail}"


def implied_limits(dt) -> tuple[float, float]:
    """(wheel_speed_limit [rad/s], wheel_acceleration_limit [rad/s²]) of a drivetrain (module
    docstring).

    Parameters
    ----------
    dt : Drivetrain

    Returns
    -------
    tuple of float

    Examples
    --------
    >>> from omnikin import presets
    >>> from omnikin.motors import DCMotor, Drivetrain
    >>> dt = Drivetrain(presets.four_mecanum(l1=0.26, l2=0.28, radius=0.0762),
    ...                 DCMotor.from_name("kraken-x60"), mass=55.0, gearing=6.75, mu=1.1)
    >>> speed, acc = implied_limits(dt)
    >>> round(speed, 4)
    93.0842
    """
    from ..motors.dynamics import acceleration_limit

    ang = np.arange(LIMIT_DIRECTIONS) * (2.0 * np.pi / LIMIT_DIRECTIONS)
    rest = acceleration_limit(dt, ang, 0.0)
    d = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=-1)
    rate = np.max(np.abs(d @ dt.robot.body_jacobian.T), axis=1)
    return float(np.min(dt.wheel_free_speed)), float(np.min(rest.acceleration * rate))


def drivetrain_section(raw, f: Field, base_dir: Path | None = None) -> tuple[Mapping | None, Field]:
    """The ``drivetrain:`` section of a scenario's ``robot:`` entry ``raw`` (a robot file's
    path, relative to ``base_dir``, or an inline mapping), or None, and the field that names it
    in messages (the robot file's ``drivetrain``, or the scenario's ``robot.drivetrain``).

    Parameters
    ----------
    raw : str or Mapping
        The scenario's ``robot:`` value as written.
    f : Field
        The scenario file's field.
    base_dir : Path or None
        The folder a relative robot path starts from.

    Returns
    -------
    (Mapping or None, Field)

    Examples
    --------
    >>> section, field = drivetrain_section({"preset": "three_omni", "drivetrain": {"mass": 9}},
    ...                                     Field("s.yaml"))
    >>> section, str(field.path)
    ({'mass': 9}, 'robot.drivetrain')
    """
    if isinstance(raw, str):
        path = Path(raw)
        if not path.is_absolute():
            path = (base_dir or Path(".")) / path
        data = read_yaml(path)
        section = data.get("drivetrain") if isinstance(data, Mapping) else None
        return section, Field(str(path), "drivetrain")
    section = raw.get("drivetrain") if isinstance(raw, Mapping) else None
    return section, f / "robot" / "drivetrain"


def scenario_drivetrain(
    m, robot, f: Field, base_dir: Path | None = None
) -> tuple[Drivetrain, DrivetrainLimits] | tuple[None, None]:
    """The drivetrain of a scenario mapping ``m`` (its robot's ``drivetrain:`` section) and the
    limits it implies, or ``(None, None)`` when the robot has no such section.

    Parameters
    ----------
    m : Mapping
        The scenario's keys (already checked one by one).
    robot : Robot
        The scenario's robot, built from ``m["robot"]``.
    f : Field
        The scenario file's field (for messages).
    base_dir : Path or None
        The folder a relative robot path starts from.

    Returns
    -------
    (Drivetrain or None, DrivetrainLimits or None)

    Raises
    ------
    ConfigError
        A bad ``drivetrain:`` section (naming the robot file and field), or
        ``motor_time_constant`` / ``slip`` beside a drivetrain.
    """
    from .drivetrain_file import drivetrain_from_mapping

    raw = m["robot"]
    section, field = drivetrain_section(raw, f, base_dir)
    source = field.source
    if section is None:
        return None, None
    for key, why in (
        ("motor_time_constant", "the motors' own dynamics replace the first-order lag"),
        ("slip", "the dynamic plant counts traction violations; slip events are not modelled"),
        ("latency", "the dynamic plant has no command latency"),
    ):
        if m.get(key) is not None:
            raise (f / key).fail(f"not with a robot that has a drivetrain: section ({why})")
    try:
        dt = drivetrain_from_mapping(robot, section, source, field=field)
    except OmnikinError as exc:
        if isinstance(raw, str):
            raise type(exc)(f"{f.source}: robot: {exc}") from None
        raise
    speed, acc = implied_limits(dt)
    lim = DrivetrainLimits(
        speed,
        acc,
        m.get("wheel_speed_limit"),
        m.get("wheel_acceleration_limit"),
    )
    return dt, lim
