"""A :class:`~omnikin.Robot` written as a robot file (README, "Robot files") that
:func:`omnikin.load_robot` reads back: positions rounded to 1e-14 of the robot's size, radii to
1e-14 of themselves, angles in degrees to 1e-11 deg (:mod:`omnikin.formats.rounding`), each
written as the shortest decimal of the rounded float (no ``0.19999999999999998``).

>>> from omnikin import presets
>>> from omnikin.formats.robot_file import robot_from_mapping
>>> from omnikin.files import parse_yaml
>>> robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
>>> print(robot_to_yaml(robot).splitlines()[2])
  - {x: 0.25, y: 0.1, alpha_deg: 0.0, beta_deg: -45.0, radius: 0.05}
>>> robot_from_mapping(parse_yaml(robot_to_yaml(robot))) == robot
True
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ..errors import GeometryError
from .escaping import yaml_comment, yaml_string
from ..files import atomic_write_text
from ..kinematics.robot import Robot
from .._checks import describe
from .rounding import robot_size, round_degrees, round_length

if TYPE_CHECKING:
    from ..kinematics.swerve import SwerveRobot

__all__ = ["robot_to_mapping", "robot_to_yaml", "write_robot_yaml"]


def _number(v: float) -> str:
    # repr is the shortest text that reads back as the same float; "-0.0" reads back as 0.0
    return repr(float(v) + 0.0)


def robot_to_mapping(robot: Robot | SwerveRobot) -> dict:
    """The robot file's contents as plain data: ``{name?, wheels: [{x, y, alpha_deg, beta_deg,
    radius}, ...]}`` (SI lengths, degrees); for a swerve robot ``{type: swerve, x, y, radius,
    steering_rate_limit?}`` per module."""
    from ..kinematics.swerve import SwerveRobot

    if isinstance(robot, SwerveRobot):
        data = {} if robot.name is None else {"name": robot.name}
        data["wheels"] = [
            {
                "type": "swerve",
                "x": m.x,
                "y": m.y,
                "radius": m.radius,
                **(
                    {}
                    if m.steering_rate_limit is None
                    else {"steering_rate_limit": m.steering_rate_limit}
                ),
            }
            for m in robot.modules
        ]
        return data
    if not isinstance(robot, Robot):
        raise GeometryError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    data: dict = {} if robot.name is None else {"name": robot.name}
    size = robot_size(robot)
    data["wheels"] = [
        {
            "x": round_length(w.x, size),
            "y": round_length(w.y, size),
            "alpha_deg": round_degrees(math.degrees(w.alpha)),
            "beta_deg": round_degrees(math.degrees(w.beta)),
            "radius": round_length(w.radius),
        }
        for w in robot.wheels
    ]
    return data


def robot_to_yaml(
    robot: Robot | SwerveRobot, comments=(), *, counts_per_revolution=None, tracker=None
) -> str:
    """The robot file's text; ``comments`` are written first, one ``# ...`` line each;
    ``counts_per_revolution`` (a number or one per wheel) and ``tracker`` ((x, y, θ) [m, m,
    rad], the tracked frame in the body frame) are written when given."""
    data = robot_to_mapping(robot)
    lines = [f"# {yaml_comment(' '.join(str(c).split()))}" for c in comments]
    if "name" in data:
        lines.append(f"name: {yaml_string(data['name'])}")
    if counts_per_revolution is not None:
        cpr = counts_per_revolution
        text = (
            _number(cpr)
            if isinstance(cpr, (int, float))
            else "[" + ", ".join(_number(v) for v in cpr) + "]"
        )
        lines.append(f"counts_per_revolution: {text}")
    if tracker is not None:
        x, y, th = (float(v) for v in tracker)
        lines.append(
            f"tracker: {{x: {_number(x)}, y: {_number(y)}, theta_deg: {_number(math.degrees(th))}}}"
        )
    lines.append("wheels:")
    for w in data["wheels"]:
        body = ", ".join(f"{k}: {v if isinstance(v, str) else _number(v)}" for k, v in w.items())
        lines.append(f"  - {{{body}}}")
    return "\n".join(lines) + "\n"


def write_robot_yaml(
    robot: Robot | SwerveRobot, path, comments=(), *, counts_per_revolution=None, tracker=None
):
    """Write :func:`robot_to_yaml` to ``path`` atomically; returns the path."""
    return atomic_write_text(
        path,
        robot_to_yaml(
            robot, comments, counts_per_revolution=counts_per_revolution, tracker=tracker
        ),
    )
