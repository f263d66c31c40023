"""Robot files (YAML) → :class:`~omnikin.Robot`, with errors that name the file and the field.

Schema (README, "Robot files")::

    name: my-robot            # optional
    wheels:                   # n >= 3 entries, W1 first
      - {x: 0.25, y: 0.10, alpha_deg: 0, beta_deg: -45, radius: 0.05}
      ...

or swerve modules (all wheels, n >= 2; see :mod:`omnikin.formats.swerve_file`)::

    wheels:
      - {type: swerve, x: 0.3, y: 0.3, radius: 0.05, steering_rate_limit: 20}   # rad/s

or a preset of the paper with optional parameters::

    preset: four_mecanum      # three_omni | four_mecanum | six_omni
    l1: 0.25
    l2: 0.1
    radius: 0.05

Lengths in metres; each angle as exactly one of ``<name>_deg`` / ``<name>_rad``.  Unknown keys
are errors.  An optional ``drivetrain:`` section (motors, gearing, mass, friction) is checked
here and read by :func:`omnikin.formats.drivetrain_file.load_drivetrain`.
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Literal, NamedTuple, overload

from .._checks import describe
from ..errors import GeometryError
from ..files import read_yaml
from .plausibility import check_wheel_lengths, check_wheel_radius
from ..kinematics.presets import PRESETS
from ..kinematics.robot import Robot
from ..kinematics.wheel import Wheel
from .schema import Field
from .swerve_file import is_swerve_entry, swerve_from_entries

if TYPE_CHECKING:
    from ..kinematics.swerve import SwerveRobot

__all__ = [
    "MAX_WHEELS",
    "load_robot",
    "robot_from_mapping",
    "counts_per_revolution_from_mapping",
    "load_counts_per_revolution",
    "tracker_from_mapping",
    "RobotFile",
    "load_robot_file",
]

#: The most wheels a robot file may list.
MAX_WHEELS = 64

#: Top-level keys beside the wheels that the robot does not hold but the tools read: the
#: encoders' counts per wheel revolution (logs of counts) and the pose of the tracked
#: (motion-capture) frame in the body frame (odometry replay, calibration).
_EXTRA_KEYS = ("name", "counts_per_revolution", "tracker", "drivetrain")

_WHEEL_KEYS = ("x", "y", "radius", "alpha_deg", "alpha_rad", "beta_deg", "beta_rad")


@overload
def robot_from_mapping(
    data: object,
    source: str = "<robot>",
    field: Field | None = None,
    *,
    swerve: Literal[False] = False,
) -> Robot: ...
@overload
def robot_from_mapping(
    data: object, source: str = "<robot>", field: Field | None = None, *, swerve: bool
) -> Robot | SwerveRobot: ...
def robot_from_mapping(
    data: object, source: str = "<robot>", field: Field | None = None, *, swerve: bool = False
) -> Robot | SwerveRobot:
    """Build a robot from the parsed contents of a robot file (see the module docstring).

    With ``swerve=True`` a file of swerve modules (``type: swerve``) gives a
    :class:`~omnikin.kinematics.swerve.SwerveRobot`; without, it is refused naming the field.

    Parameters
    ----------
    data : mapping
        The parsed file: ``{wheels: [...], name: ...}`` or ``{preset: ..., ...}``.
    source : str
        The file name the messages start with.
    field : Field, optional
        Where in a larger file the mapping sits (a scenario's inline robot).
    swerve : bool
        Accept a robot of swerve modules.

    Returns
    -------
    Robot

    Raises
    ------
    ConfigError
        A mapping that does not follow the schema.
    GeometryError
        A robot that cannot work.

    Examples
    --------
    >>> robot_from_mapping({"preset": "three_omni", "l": 0.5, "radius": 0.05}).n_wheels
    3
    """
    f = field or Field(source)
    if (
        isinstance(data, Mapping)
        and not {"wheels", "preset"} & set(data)
        and {"robot", "controller", "target"} <= set(data)
    ):
        raise f.fail(
            "this is a scenario file (it has robot, controller and target), not a robot "
            "file: run it with 'omnikin simulate' or omnikin.load_scenario; its robot: "
            "entry is the robot"
        )
    if isinstance(data, Mapping) and "preset" in data:
        name = (f / "preset").string(data["preset"], choices=tuple(PRESETS))
        factory = PRESETS[name]
        params = tuple(inspect.signature(factory).parameters)
        m = f.mapping(data, required=("preset",), optional=params + _EXTRA_KEYS)
        _check_drivetrain(m, f)
        kwargs = {k: (f / k).number(m[k], positive=True) for k in params if k in m}
        if "radius" in kwargs:
            check_wheel_radius(f / "radius", kwargs["radius"])
        try:
            robot = factory(**kwargs)
        except GeometryError as exc:
            raise GeometryError(f.fail(str(exc)).args[0]) from None
        check_wheel_lengths(f, robot.radii, robot.positions)
        return (
            robot if "name" not in m else Robot(robot.wheels, name=(f / "name").string(m["name"]))
        )
    if isinstance(data, Mapping) and "wheels" not in data:
        # a file of some other kind (credentials, /etc/...): no key or value of it is named
        raise f.fail(
            "not a robot file: expected a mapping with a 'wheels' list or a 'preset' "
            f"(it is {describe(data)})"
        )
    if not isinstance(data, Mapping):
        raise f.fail(
            f"not a robot file: expected a mapping with a 'wheels' list or a 'preset' "
            f"(it is {describe(data)})"
        )
    m = f.mapping(data, required=("wheels",), optional=_EXTRA_KEYS)
    _check_drivetrain(m, f)
    name = None if "name" not in m else (f / "name").string(m["name"], max_len=200)
    fw = f / "wheels"
    entries = fw.sequence(m["wheels"], max_len=MAX_WHEELS)
    kinds = [is_swerve_entry(fw / i, e) for i, e in enumerate(entries)]
    if any(kinds):
        swerve_at = kinds.index(True)
        if not swerve and all(kinds):
            raise (fw / swerve_at / "type").error(
                "swerve",
                "a swerve robot; this takes omni/mecanum robots only (swerve robots "
                "work with omnikin check, ik, fk, limits, physics, simulate, compare, study, "
                "animate, odometry, calibrate and export wpilib and c)",
            )
        return swerve_from_entries(fw, f, entries, name)
    entries = fw.sequence(entries, min_len=3)
    wheels = []
    for i, entry in enumerate(entries):
        fi = fw / i
        w = fi.mapping(entry, required=("x", "y", "radius"), optional=_WHEEL_KEYS)
        x = (fi / "x").number(w["x"], limit=1e3)
        y = (fi / "y").number(w["y"], limit=1e3)
        radius = check_wheel_radius(
            fi / "radius", (fi / "radius").number(w["radius"], positive=True, limit=1e3)
        )
        alpha = fi.angle(w, "alpha")
        beta = fi.angle(w, "beta")
        try:
            wheels.append(Wheel(x, y, alpha, beta, radius))
        except GeometryError as exc:
            raise GeometryError(fi.fail(str(exc)).args[0]) from None
    check_wheel_lengths(fw, [w.radius for w in wheels], [(w.x, w.y) for w in wheels])
    try:
        return Robot(wheels, name=name)
    except GeometryError as exc:
        raise GeometryError(f.fail(str(exc)).args[0]) from None


def _check_drivetrain(m, f: Field) -> None:
    """A ``drivetrain:`` section is checked here (keys, values) and built by
    :func:`omnikin.formats.drivetrain_file.load_drivetrain`."""
    if "drivetrain" in m:
        from .drivetrain_file import check_section

        check_section(m["drivetrain"], f / "drivetrain")


def counts_per_revolution_from_mapping(data, source: str = "<robot>", n_wheels: int | None = None):
    """The robot file's optional ``counts_per_revolution`` (encoder counts per wheel revolution,
    for logs of ``count_<i>`` columns): a float, a tuple of one float per wheel, or None.

    >>> counts_per_revolution_from_mapping({"preset": "three_omni", "counts_per_revolution": 2048})
    2048.0
    """
    if not isinstance(data, Mapping) or "counts_per_revolution" not in data:
        return None
    f = Field(source) / "counts_per_revolution"
    value = data["counts_per_revolution"]
    if isinstance(value, list):
        n = (
            n_wheels
            if n_wheels is not None
            else (len(data["wheels"]) if isinstance(data.get("wheels"), list) else None)
        )
        if n is not None and len(value) != n:
            raise f.error(value, f"must be one number or a list of {n} (one per wheel)")
        return tuple((f / i).number(v, positive=True, limit=1e12) for i, v in enumerate(value))
    return f.number(value, positive=True, limit=1e12)


def tracker_from_mapping(data, source: str = "<robot>") -> tuple[float, float, float]:
    """The robot file's optional ``tracker: {x, y, theta_deg}``: the pose of the tracked frame
    (the motion-capture marker body whose pose a log's ground truth is) in the body frame
    [m, m, rad]; (0, 0, 0) when absent.

    >>> tracker_from_mapping({"tracker": {"x": 0.01, "y": 0.0, "theta_deg": 1.5}})[2]
    0.02617993877991494
    """
    if not isinstance(data, Mapping) or "tracker" not in data:
        return (0.0, 0.0, 0.0)
    return (Field(source) / "tracker").pose(data["tracker"])


class RobotFile(NamedTuple):
    """A robot file's robot and the extra keys the log tools read."""

    robot: Robot | SwerveRobot
    counts_per_revolution: float | tuple | None
    tracker: tuple[float, float, float]


def load_robot_file(path, *, swerve: bool = False) -> RobotFile:
    """Read a robot file once: the robot, its ``counts_per_revolution`` and its ``tracker``
    (``swerve=True``: a robot of swerve modules is a :class:`~omnikin.kinematics.swerve.SwerveRobot`)."""
    data = read_yaml(path)
    source = str(Path(path))
    robot = robot_from_mapping(data, source, swerve=swerve)
    return RobotFile(
        robot,
        counts_per_revolution_from_mapping(data, source, robot.n_wheels),
        tracker_from_mapping(data, source),
    )


def load_counts_per_revolution(path):
    """``counts_per_revolution`` of a robot file (see :func:`counts_per_revolution_from_mapping`)."""
    return counts_per_revolution_from_mapping(read_yaml(path), str(Path(path)))


@overload
def load_robot(path: str | os.PathLike[str], *, swerve: Literal[False] = False) -> Robot: ...
@overload
def load_robot(path: str | os.PathLike[str], *, swerve: bool) -> Robot | SwerveRobot: ...
def load_robot(path: str | os.PathLike[str], *, swerve: bool = False) -> Robot | SwerveRobot:
    """Read a robot file (YAML, safe loading only).

    ``swerve=True``: a robot of swerve modules is returned as a
    :class:`~omnikin.kinematics.swerve.SwerveRobot` (refused otherwise: every caller that
    expects an omni/mecanum :class:`~omnikin.Robot` stays safe).

    Parameters
    ----------
    path : str or path-like
        The robot file (module documentation: wheels, presets, units).
    swerve : bool
        Accept a robot of swerve modules.

    Returns
    -------
    Robot
        The robot it describes.

    Raises
    ------
    ConfigError
        A file that cannot be read or does not follow the schema.
    GeometryError
        A valid file describing a robot that cannot work (degenerate layout, β = ±90°, ...);
        both messages start with the file name.

    Examples
    --------
    >>> from omnikin.data import example_path
    >>> load_robot(example_path("robots") / "four_mecanum.yaml").n_wheels
    4
    """
    data = read_yaml(path)  # checks the path's type first
    return robot_from_mapping(data, str(Path(path)), swerve=swerve)
