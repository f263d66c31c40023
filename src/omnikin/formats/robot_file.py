"""Robot files (YAML) → :class:`~omnikin.Robot`, with errors that name the file and the field.

Schema (README, "Robot files")::

    name: my-robot            # optional
    wheels:                   # n >= 3 entries, W1 first
      - {x: 0.25, y: 0.10, alpha_deg: 0, beta_deg: -45, radius: 0.05}
      ...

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
from collections.abc import Mapping
from pathlib import Path

from .._checks import describe
from ..errors import GeometryError
from ..files import read_yaml
from .plausibility import check_wheel_lengths, check_wheel_radius
from ..kinematics.presets import PRESETS
from ..kinematics.robot import Robot
from ..kinematics.wheel import Wheel
from .schema import Field

__all__ = ["MAX_WHEELS", "load_robot", "robot_from_mapping"]

#: The most wheels a robot file may list.
MAX_WHEELS = 64

_WHEEL_KEYS = ("x", "y", "radius", "alpha_deg", "alpha_rad", "beta_deg", "beta_rad")


def robot_from_mapping(data, source: str = "<robot>", field: Field | None = None) -> Robot:
    """Build a robot from the parsed contents of a robot file (see the module docstring)."""
    f = field or Field(source)
    if (isinstance(data, Mapping) and not {"wheels", "preset"} & set(data)
            and {"robot", "controller", "target"} <= set(data)):
        raise f.fail("this is a scenario file (it has robot, controller and target), not a robot "
                     "file: run it with 'omnikin simulate' or omnikin.load_scenario; its robot: "
                     "entry is the robot")
    if isinstance(data, Mapping) and "preset" in data:
        name = (f / "preset").string(data["preset"], choices=tuple(PRESETS))
        factory = PRESETS[name]
        params = tuple(inspect.signature(factory).parameters)
        m = f.mapping(data, required=("preset",), optional=params + ("name", "drivetrain"))
        _check_drivetrain(m, f)
        kwargs = {k: (f / k).number(m[k], positive=True) for k in params if k in m}
        if "radius" in kwargs:
            check_wheel_radius(f / "radius", kwargs["radius"])
        try:
            robot = factory(**kwargs)
        except GeometryError as exc:
            raise GeometryError(f.fail(str(exc)).args[0]) from None
        check_wheel_lengths(f, robot.radii, robot.positions)
        return robot if "name" not in m else Robot(robot.wheels, name=(f / "name").string(m["name"]))
    if isinstance(data, Mapping) and "wheels" not in data:
        # a file of some other kind (credentials, /etc/...): no key or value of it is named
        raise f.fail("not a robot file: expected a mapping with a 'wheels' list or a 'preset' "
                     f"(it is {describe(data)})")
    if not isinstance(data, Mapping):
        raise f.fail(f"not a robot file: expected a mapping with a 'wheels' list or a 'preset' "
                     f"(it is {describe(data)})")
    m = f.mapping(data, required=("wheels",), optional=("name", "drivetrain"))
    _check_drivetrain(m, f)
    name = None if "name" not in m else (f / "name").string(m["name"], max_len=200)
    fw = f / "wheels"
    entries = fw.sequence(m["wheels"], min_len=3, max_len=MAX_WHEELS)
    wheels = []
    for i, entry in enumerate(entries):
        fi = fw / i
        w = fi.mapping(entry, required=("x", "y", "radius"), optional=_WHEEL_KEYS)
        x = (fi / "x").number(w["x"], limit=1e3)
        y = (fi / "y").number(w["y"], limit=1e3)
        radius = check_wheel_radius(fi / "radius",
                                    (fi / "radius").number(w["radius"], positive=True, limit=1e3))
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


def load_robot(path) -> Robot:
    """Read a robot file (YAML, safe loading only).

    Raises :class:`~omnikin.ConfigError` for a file that cannot be read or does not follow the
    schema, and :class:`~omnikin.GeometryError` for a valid file describing a robot that cannot
    work (degenerate layout, β = ±90°, ...); both messages start with the file name.
    """
    data = read_yaml(path)            # checks the path's type first
    return robot_from_mapping(data, str(Path(path)))
