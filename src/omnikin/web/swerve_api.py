"""The designer page's swerve panel (issue 22 item 5): a swerve robot's modules, their states for
a body twist and the robot's limits, computed by the library.

The panel edits a swerve robot (the wheel table edits omni and mecanum wheels): the shipped
``examples/robots/swerve_*.yaml`` are offered by the server (read once, here), an uploaded
swerve robot file lands in it (:func:`omnikin.web.api.read_upload`), the user moves, adds and
removes modules, and the page sends back only the robot mapping, the twist and the wheel limit,
or asks for the robot file of what it shows (:func:`swerve_robot_yaml`).  Like the rest of the
page's API it knows nothing of HTTP and reads no file a request names.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..errors import OmnikinError
from ..formats.robot_file import load_robot, robot_from_mapping
from ..formats.schema import Field
from ..kinematics.swerve import SwerveRobot
from ..kinematics.swerve_limits import swerve_feasible_region
from .api import _HEADER_ROBOT, MAX_WHEEL_SPEED_LIMIT, MAX_WHEELS, SOURCE, _dump

__all__ = [
    "swerve_table",
    "swerve_presets",
    "swerve_analyse",
    "swerve_robot",
    "swerve_robot_yaml",
    "DIRECTIONS",
]

#: Directions of travel (ω = 0) whose top speed the panel lists.
DIRECTIONS = 8


def swerve_table(robot: SwerveRobot) -> dict:
    """The robot as a robot-file mapping of swerve modules (what the page sends back).

    Parameters
    ----------
    robot : SwerveRobot

    Returns
    -------
    dict
        ``{"name": ..., "wheels": [{"type": "swerve", "x", "y", "radius",
        "steering_rate_limit"}, ...]}`` [m, m, m, rad/s]; no ``steering_rate_limit`` for a
        module that steers at any rate.

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> swerve_table(SwerveRobot.square(0.3, radius=0.05))["wheels"][0]["x"]
    0.3
    """
    from ..formats.robot_yaml import robot_to_mapping

    return robot_to_mapping(robot)


def swerve_presets(examples_dir: Path | None) -> list[dict]:
    """The swerve robot files of ``examples_dir`` (``swerve_*.yaml``, the strict reader; a file
    that fails is left out) as ``{"id", "label", "robot"}``.

    Parameters
    ----------
    examples_dir : Path or None
        The folder of example robot files (the server's own, never one a request names).

    Returns
    -------
    list of dict

    Examples
    --------
    >>> import omnikin
    >>> [p["id"] for p in swerve_presets(omnikin.data.example_path("robots"))]
    ['swerve:swerve_six_long', 'swerve:swerve_square', 'swerve:swerve_three']
    """
    out = []
    if examples_dir is None or not Path(examples_dir).is_dir():
        return out
    for path in sorted(Path(examples_dir).glob("swerve_*.yaml")):
        try:
            robot = load_robot(path, swerve=True)
        except OmnikinError:
            continue
        if isinstance(robot, SwerveRobot):
            out.append(
                {
                    "id": f"swerve:{path.stem}",
                    "label": f"example: {path.name}",
                    "robot": swerve_table(robot),
                }
            )
    return out


def _number(f: Field, data: Mapping, key: str, default: float, **kw) -> float:
    return default if data.get(key) is None else (f / key).number(data[key], **kw)


def swerve_analyse(data) -> dict:
    """What the swerve panel shows for one robot, twist and wheel limit.

    Parameters
    ----------
    data : mapping
        ``{"robot": <robot-file mapping of swerve modules>, "twist": {"vx", "vy", "omega"}
        (body frame, m/s and rad/s), "wheel_speed_limit": L [rad/s]}`` (all but ``robot``
        optional; L default 60).

    Returns
    -------
    dict
        ``modules`` (the table), ``states`` (spin [rad/s] and angle [deg] per module, from an
        unsteered start, :meth:`~omnikin.kinematics.swerve.SwerveRobot.module_states`),
        ``peak`` and ``within_limit``, ``scale_to_limit`` (the factor by which the twist may
        grow before a module reaches L), ``mobility`` (Campion's words), and ``feasible``: the
        top spin, the top speed in :data:`DIRECTIONS` directions at ω = 0 and the exact boundary
        of the feasible translations at the twist's ω [m/s] (:func:`swerve_feasible_region`).

    Raises
    ------
    ConfigError
        A robot that is not a robot file of swerve modules, or a bad number (the message names
        ``page: robot.wheels[i].field`` as for a file).

    Examples
    --------
    >>> r = swerve_analyse({"robot": {"wheels": [
    ...     {"type": "swerve", "x": x, "y": y, "radius": 0.05, "steering_rate_limit": 10}
    ...     for x, y in ((0.3, 0.3), (0.3, -0.3), (-0.3, 0.3), (-0.3, -0.3))]},
    ...     "twist": {"vx": 0.0, "vy": 1.0, "omega": 0.0}, "wheel_speed_limit": 40})
    >>> [round(s["speed"], 9) for s in r["states"]], [s["angle_deg"] for s in r["states"]]
    ([20.0, 20.0, 20.0, 20.0], [90.0, 90.0, 90.0, 90.0])
    >>> round(r["feasible"]["top_speed"][0], 12)
    2.0
    """
    f = Field(SOURCE)
    m = f.mapping(data, required=("robot",), optional=("twist", "wheel_speed_limit"))
    tw = {} if m.get("twist") is None else m["twist"]
    ft = f / "twist"
    ft.mapping(tw, optional=("vx", "vy", "omega"))
    twist = np.array([_number(ft, tw, k, 0.0, limit=1e3) for k in ("vx", "vy", "omega")])
    limit = _number(f, m, "wheel_speed_limit", 60.0, positive=True, limit=MAX_WHEEL_SPEED_LIMIT)
    robot = swerve_robot(m["robot"], f / "robot")
    states = robot.module_states(twist)
    region = swerve_feasible_region(robot, limit)
    ratio = float(np.max(states.speeds)) / limit
    angles = np.linspace(0.0, 2 * math.pi, DIRECTIONS, endpoint=False)
    top_spin = region.max_rotation_rate
    omega = float(twist[2])
    boundary = (
        region.translation_boundary(omega, points=180).tolist()
        if abs(omega) <= top_spin * (1 - 1e-12)
        else []
    )
    return {
        "modules": swerve_table(robot),
        "n_modules": robot.n_modules,
        "mobility": robot.mobility.describe(),
        "twist": twist.tolist(),
        "limit": limit,
        "states": states.to_list(),
        "peak": float(np.max(states.speeds)),
        "within_limit": ratio <= 1.0 + 1e-12,
        "scale_to_limit": None if ratio == 0.0 else 1.0 / ratio,
        "feasible": {
            "omega": omega,
            "top_spin": top_spin,
            "directions_deg": np.degrees(angles).tolist(),
            "top_speed": [region.top_speed(a) for a in angles],
            "boundary": boundary,
        },
    }


def swerve_robot(raw, fr: Field | None = None, source: str = SOURCE) -> SwerveRobot:
    """The page's robot mapping of swerve modules as a :class:`SwerveRobot` (the robot file's
    rules, at most :data:`~omnikin.web.api.MAX_WHEELS` modules; errors name
    ``page: robot.wheels[i].field``).

    >>> swerve_robot({"wheels": [{"type": "swerve", "x": 0.0, "y": 0.0, "radius": 0.05}]})
    Traceback (most recent call last):
    ...
    omnikin.errors.ConfigError: page: robot.wheels: a swerve robot needs at least 2 modules; has 1
    """
    fr = Field(source) / "robot" if fr is None else fr
    if isinstance(raw, Mapping) and isinstance(raw.get("wheels"), list):
        if len(raw["wheels"]) > MAX_WHEELS:
            raise (fr / "wheels").fail(
                f"has {len(raw['wheels'])} modules: the page takes at most {MAX_WHEELS}"
            )
    robot = robot_from_mapping(raw, source, fr, swerve=True)
    if not isinstance(robot, SwerveRobot):
        raise fr.fail(
            "is not a swerve robot (every wheel {type: swerve, ...}): use the wheel table"
        )
    return robot


def swerve_robot_yaml(data) -> str:
    """The robot file of the swerve panel's robot (validated first), as YAML text the strict
    reader reads back: ``data`` is the robot mapping the page shows.

    >>> from omnikin.files import parse_yaml
    >>> robot = SwerveRobot.square(0.3, radius=0.05, steering_rate_limit=9.0)
    >>> back = swerve_robot(parse_yaml(swerve_robot_yaml(swerve_table(robot))))
    >>> bool(np.array_equal(back.positions, robot.positions)), back.steering_rate_limits.tolist()
    (True, [9.0, 9.0, 9.0, 9.0])
    """
    return _HEADER_ROBOT + _dump(swerve_table(swerve_robot(data)))
