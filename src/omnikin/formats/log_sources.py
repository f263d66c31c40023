"""What the ROS bag and WPILib log converters share: the robot (a Robot or a robot file), option
texts as the command line gives them (a joint map, a frame pair, a time offset), and the notes a
conversion leaves (:class:`LogNote` warnings: what the reader had to decide, the fitted clock
offset), which the CLI prints as one line each.
"""

from __future__ import annotations

import re
import warnings

from .._checks import number, printable
from ..errors import ConfigError, OmnikinWarning

__all__ = [
    "LogNote",
    "resolve_robot",
    "parse_joint_map",
    "parse_frames",
    "parse_offset",
    "emit_notes",
]

_NAME = re.compile(r"^[A-Za-z0-9_./:~-]{1,80}$")


class LogNote(OmnikinWarning):
    """Something a log converter decided or measured that the user should know (velocities
    integrated, receive times used, the fitted clock offset)."""


def resolve_robot(robot):
    """``robot`` if it is a :class:`~omnikin.Robot`, else the robot file it names."""
    from ..kinematics.robot import Robot
    from .robot_file import load_robot

    if isinstance(robot, Robot):
        return robot
    if robot is None:
        raise ConfigError(
            "--robot: the robot file is needed (wheel order, radii and the "
            "kinematics for the time offset)"
        )
    return load_robot(robot)


def parse_joint_map(text) -> dict | None:
    """``"fl_joint=1,rl_joint=2,rr_joint=-3"`` (or a mapping) → ``{"fl_joint": 1, ...}``: joint
    name → wheel number (negative: the joint's positive sense is the wheel's negative spin).

    >>> parse_joint_map("front_left=1, rear_left=-2")
    {'front_left': 1, 'rear_left': -2}
    """
    if text is None or isinstance(text, dict):
        return text
    out = {}
    for part in filter(None, (p.strip() for p in str(text).split(","))):
        name, sep, k = part.rpartition("=")
        if not sep or not _NAME.match(name.strip()) or not re.fullmatch(r"-?\d{1,3}", k.strip()):
            raise ConfigError(
                f"--joint-map {printable(part)[:60]}: expected JOINT=WHEEL (wheel "
                f"number 1..n, -k for a flipped joint)"
            )
        if name.strip() in out:
            raise ConfigError(f"--joint-map: joint {printable(name.strip())} is given twice")
        out[name.strip()] = int(k)
    if not out:
        raise ConfigError("--joint-map: empty (expected JOINT=WHEEL,...)")
    return out


def parse_frames(text) -> tuple[str, str] | None:
    """``"world:base_link"`` (or a pair) → ``("world", "base_link")`` (parent, child)."""
    if text is None or isinstance(text, tuple):
        return text
    parent, sep, child = str(text).partition(":")
    if not sep or not _NAME.match(parent) or not _NAME.match(child) or ":" in child:
        raise ConfigError(f"--truth-frames {printable(text)[:60]}: expected PARENT:CHILD frame ids")
    return parent, child


def parse_offset(text):
    """``"fit"`` or a number of seconds (text or number) → ``"fit"`` or a float."""
    if text is None or text == "fit":
        return "fit"
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise ConfigError(
            f"--time-offset {printable(text)[:40]}: expected 'fit' or a number of seconds"
        ) from None
    return number("--time-offset", value, low=-3600.0, high=3600.0, error=ConfigError)


def emit_notes(notes) -> None:
    """Each note as a :class:`LogNote` warning."""
    for note in notes:
        warnings.warn(note, LogNote, stacklevel=3)
