"""ros2_control parameter files: export a robot to ``omni_wheel_drive_controller`` or
``mecanum_drive_controller``, and read those controllers' parameter files back into a robot.

Each controller can express only some robots (their parameter definitions in ros2_controllers):

* ``omni_wheel_drive_controller`` — n ≥ 3 omni wheels (β = 0) of one radius, equally spaced by
  360°/n on one circle about the body origin, each driving along the tangent.  The controller's
  wheel i sits at θ_i = ``wheel_offset`` + 2πi/n and drives along θ_i − 90° (clockwise round the
  body).  A wheel that drives along θ_i + 90° (the paper's omni presets do) is the same wheel
  with its positive spin the other way round: the export goes ahead and says that each such wheel
  joint's axis must be flipped (or its command and feedback negated).
* ``mecanum_drive_controller`` — exactly four 45° mecanum wheels of one radius, one per corner,
  driving along the body x axis, rollers in the X pattern of Table I (β = −45° front-left and
  rear-right, +45° front-right and rear-left), and the same |x_i| + |y_i| = k for all four (its
  one geometry parameter ``sum_of_robot_center_projection_on_X_Y_axis``).

Everything else is refused with :class:`NotExpressibleError`, whose message names each condition
broken.  The parameters are checked against omnikin's adapters
(:func:`omnikin.interop.conventions.robot_from_ros2_omni`,
:func:`~omnikin.interop.conventions.robot_from_ros2_mecanum`):
the exported controller's inverse kinematics equals the robot's, row by row up to the flipped
wheels.  The layout conditions are judged with a measurement tolerance (0.1 % on distances,
0.05° on angles, :data:`LENGTH_TOLERANCE`, :data:`ANGLE_TOLERANCE`): a robot typed to four
decimals is accepted, the export writes the fitted ideal values (mean distance, mean offset,
mean radius) and a NOTE saying how far its inverse kinematics is from the robot's; an exact robot
matches to 1e-7 relative.

Examples
--------
>>> from omnikin import presets
>>> ctrl = to_ros2_control(presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05))
>>> ctrl.kind, ctrl.parameters["kinematics"]["sum_of_robot_center_projection_on_X_Y_axis"]
('mecanum', 0.35)
>>> ctrl = to_ros2_control(presets.three_omni(l=0.5, radius=0.05))
>>> ctrl.parameters["wheel_offset"], ctrl.flipped          # the paper's omni drive the other way
(1.0471975511965976, (0, 1, 2))
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .conventions import (
    PAPER_MECANUM_ORDER,
    ROS2_MECANUM_ORDER,
    robot_from_ros2_mecanum,
    robot_from_ros2_omni,
)
from ..errors import ConfigError, GeometryError, OmnikinWarning
from ..files import read_yaml
from ..geometry import wrap_angle
from ..kinematics.robot import Robot
from ..formats.escaping import yaml_comment, yaml_string
from ..formats.robot_file import MAX_WHEELS
from ..formats.schema import Field
from .._checks import apart as _apart, describe, show
from ..formats.rounding import round_length, round_radians

__all__ = [
    "OMNI_TYPE",
    "MECANUM_TYPE",
    "NotExpressibleError",
    "Ros2Controller",
    "Ros2Import",
    "ros2_conditions",
    "to_ros2_control",
    "read_ros2_parameters",
    "robot_from_ros2_parameters",
]

#: pluginlib types of the two controllers.
OMNI_TYPE = "omni_wheel_drive_controller/OmniWheelDriveController"
MECANUM_TYPE = "mecanum_drive_controller/MecanumDriveController"
_TYPES = {"omni": OMNI_TYPE, "mecanum": MECANUM_TYPE}
_DEFAULT_NAMES = {"omni": "omni_wheel_drive_controller", "mecanum": "mecanum_drive_controller"}
#: Geometry tolerance of the conditions (relative to the robot's size, or radians): how exactly
#: the robot's numbers are read (a wheel at x = 0 or 45 deg rollers).
TOLERANCE = 1e-9
#: Measurement tolerance of the layout conditions: distances (wheel radii, distances from the
#: body origin, |x| + |y|) may differ by this fraction of their largest value ...
LENGTH_TOLERANCE = 1e-3
#: ... and angles (gaps between the wheels, drive directions, roller angles) by 0.05 deg: a robot
#: measured or typed to four decimals (0.1732 m for 0.2 sin 60 deg) is the controller's ideal
#: robot, and the export writes the fitted ideal values (a NOTE says by how much they differ).
ANGLE_TOLERANCE = math.radians(0.05)
_TOLERANCE_TEXT = "tolerance: 0.1 % on distances, angles 0.05 deg"
#: Largest |angle| [rad] accepted in a parameter file (wheel_offset, base_frame_offset.theta).
MAX_ROS2_ANGLE = 1e3
_CORNER_SIGNS = {
    "front_left": (1, 1),
    "front_right": (1, -1),
    "rear_right": (-1, -1),
    "rear_left": (-1, 1),
}
#: The X pattern (Table I): tan β per corner for a wheel driving along +x.
_CORNER_TAN_BETA = {"front_left": -1.0, "front_right": 1.0, "rear_right": -1.0, "rear_left": 1.0}

#: Parameters each controller declares (generate_parameter_library files, ros2_controllers).
_OMNI_KEYS = frozenset(
    {
        "wheel_offset",
        "wheel_names",
        "robot_radius",
        "wheel_radius",
        "tf_frame_prefix_enable",
        "tf_frame_prefix",
        "odom_frame_id",
        "base_frame_id",
        "diagonal_covariance",
        "open_loop",
        "position_feedback",
        "enable_odom_tf",
        "cmd_vel_timeout",
        "use_sim_time",
    }
)
_MECANUM_KEYS = frozenset(
    {f"{c}_wheel_command_joint_name" for c in _CORNER_SIGNS}
    | {f"{c}_wheel_state_joint_name" for c in _CORNER_SIGNS}
    | {
        "reference_timeout",
        "kinematics",
        "tf_frame_prefix_enable",
        "tf_frame_prefix",
        "base_frame_id",
        "odom_frame_id",
        "enable_odom_tf",
        "twist_covariance_diagonal",
        "pose_covariance_diagonal",
        "linear",
        "angular",
        "use_sim_time",
    }
)


class NotExpressibleError(GeometryError):
    """A robot that a ros2 controller (or WPILib's kinematics) cannot express.

    ``conditions`` lists each condition broken, one short sentence each.
    """

    def __init__(self, message: str, conditions=()) -> None:
        super().__init__(message)
        self.conditions = tuple(conditions)


@dataclass(frozen=True)
class Ros2Controller:
    """A robot as a ros2_control controller: ``parameters`` are the controller's
    ``ros__parameters``; ``wheel_order[j]`` is the robot wheel (0-based) in the controller's
    slot j (``joint_names[j]``); ``flipped`` are the robot wheels whose positive spin is the
    controller's negative spin (their joint axes must be flipped)."""

    kind: str
    controller_name: str
    parameters: dict[str, Any]  # the ros__parameters mapping (nested, YAML-like)
    joint_names: tuple[str, ...]
    wheel_order: tuple[int, ...]
    flipped: tuple[int, ...]
    update_rate: int = 100
    source_name: str | None = field(default=None, compare=False)
    #: Set when the robot matches the controller only within the measurement tolerances.
    fitted: str | None = field(default=None, compare=False)

    @property
    def type(self) -> str:
        return _TYPES[self.kind]

    def notes(self) -> tuple[str, ...]:
        """What a user must know about the export (the spin-sense flip, the wheel order)."""
        notes = []
        n = len(self.wheel_order)
        if self.flipped:
            which = (
                "every wheel joint's axis"
                if len(self.flipped) == n
                else "the axes of the joints "
                + ", ".join(self.joint_names[self.wheel_order.index(i)] for i in self.flipped)
            )
            why = (
                " (the paper's omni presets drive the other way round)"
                if self.kind == "omni"
                else ""
            )
            notes.append(
                f"the spin sense differs{why}: {which} must be flipped in the URDF "
                f"(or the command and feedback negated) for {self.controller_name}"
            )
        order = ", ".join(
            f"{name} = W{i + 1}" for name, i in zip(self.joint_names, self.wheel_order)
        )
        notes.append(f"controller wheel order: {order}")
        if self.fitted:
            notes.append(self.fitted)
        return tuple(notes)

    def to_mapping(self) -> dict:
        """The parameter file as plain data (controller_manager block and controller block)."""
        return {
            "controller_manager": {
                "ros__parameters": {
                    "update_rate": self.update_rate,
                    self.controller_name: {"type": self.type},
                }
            },
            self.controller_name: {"ros__parameters": self.parameters},
        }

    def to_yaml(self) -> str:
        """The parameter file's text, with the notes as comments at the top."""
        header = f"{self.controller_name} ({self.type}) written by omnikin" + (
            f" from {self.source_name}" if self.source_name else ""
        )
        lines = [f"# {yaml_comment(' '.join(header.split()))}"]  # one line, whatever names hold
        lines += [f"# NOTE: {yaml_comment(' '.join(n.split()))}" for n in self.notes()]
        lines += _yaml_lines(self.to_mapping(), 0)
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Ros2Import:
    """A ros2 parameter file read back: the robot, which controller, its name, and the wheel
    joints in the robot's order (W1 first)."""

    robot: Robot
    kind: str
    controller_name: str
    joint_names: tuple[str, ...]


def _scalar_text(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v + 0.0)
    if isinstance(v, int):
        return str(v)
    return yaml_string(str(v))


def _yaml_lines(data: Mapping, depth: int) -> list[str]:
    pad = "  " * depth
    out = []
    for key, value in data.items():
        if isinstance(value, Mapping):
            out.append(f"{pad}{key}:")
            out += _yaml_lines(value, depth + 1)
        elif isinstance(value, (list, tuple)):
            out.append(f"{pad}{key}: [{', '.join(_scalar_text(v) for v in value)}]")
        else:
            out.append(f"{pad}{key}: {_scalar_text(value)}")
    return out


# ------------------------------------------------------------------------------------ export
def _deg(a: float) -> str:
    return f"{math.degrees(a):.6g}"


def _one_radius(robot: Robot) -> list[str]:
    r = robot.radii
    if np.ptp(r) > LENGTH_TOLERANCE * r.max():
        return [f"the radii differ ({', '.join(_apart(r))} m): the controller has one wheel radius"]
    return []


@dataclass(frozen=True)
class _Layout:
    """What a controller's conditions found: the conditions broken (empty: expressible), the
    robot wheel in each controller slot, the wheels spinning the other way, and the geometry
    parameters (omni: wheel_offset, robot_radius; mecanum: k = |x| + |y|)."""

    broken: list
    order: list
    flipped: list
    offset: float = 0.0
    robot_radius: float = 0.0
    k: float = 0.0
    wheel_radius: float = 0.0


def _omni_layout(robot: Robot) -> _Layout:
    """The omni controller's conditions, wheel order (counter-clockwise from W1) and geometry."""
    broken = []
    n = robot.n_wheels
    mecanum = [i for i, w in enumerate(robot.wheels) if abs(w.beta) > ANGLE_TOLERANCE]
    if mecanum:
        broken.append(
            f"{_ws(mecanum)} {'has' if len(mecanum) == 1 else 'have'} rollers at beta "
            f"!= 0 (omni wheels, beta = 0, needed)"
        )
    broken += _one_radius(robot)
    pos = robot.positions
    rho = np.hypot(pos[:, 0], pos[:, 1])
    scale = max(float(rho.max()), 1e-300)
    if np.ptp(rho) > LENGTH_TOLERANCE * scale:
        broken.append(
            f"the wheels are not on one circle about the body origin (distances "
            f"{', '.join(_apart(rho))} m)"
        )
    theta = np.arctan2(pos[:, 1], pos[:, 0])
    rel = np.mod(theta - theta[0], 2 * math.pi)
    rel[0] = 0.0
    order = [int(i) for i in np.argsort(rel, kind="stable")]
    gaps = np.diff(np.append(rel[order], 2 * math.pi))
    if np.max(np.abs(gaps - 2 * math.pi / n)) > ANGLE_TOLERANCE:
        broken.append(
            f"the wheels are not equally spaced by 360/{n} = {360 / n:.6g} deg (gaps "
            f"{', '.join(_apart(np.degrees(gaps), 360 / n))} deg going "
            f"counter-clockwise from W1)"
        )
    flipped, skew = [], []
    for i, w in enumerate(robot.wheels):
        d = wrap_angle(w.alpha - theta[i])
        if abs(d + math.pi / 2) <= ANGLE_TOLERANCE:
            continue
        if abs(d - math.pi / 2) <= ANGLE_TOLERANCE:
            flipped.append(i)
        else:
            skew.append(i)
    if skew:
        devs = [math.degrees(wrap_angle(robot.wheels[i].alpha - theta[i])) for i in skew]
        off = ", ".join(_apart(devs, 90.0 if devs[0] > 0 else -90.0))
        broken.append(
            f"{_ws(skew)} {'does' if len(skew) == 1 else 'do'} not drive along the "
            f"tangent of the circle (alpha = angle of the wheel +- 90 deg needed; "
            f"alpha - angle = {off} deg)"
        )
    # the fitted ideal layout: mean distance, mean offset of the wheels from their ideal angles
    ideal = 2 * math.pi * np.arange(n) / n
    dev = np.array([wrap_angle(rel[order[j]] - ideal[j]) for j in range(n)])
    return _Layout(
        broken,
        order,
        flipped,
        offset=float(wrap_angle(theta[0] + dev.mean())),
        robot_radius=float(np.mean(rho)),
        wheel_radius=float(np.mean(robot.radii)),
    )


def _corner(x: float, y: float, scale: float) -> str | None:
    if abs(x) <= TOLERANCE * scale or abs(y) <= TOLERANCE * scale:
        return None
    signs = (1 if x > 0 else -1, 1 if y > 0 else -1)
    return next(c for c, s in _CORNER_SIGNS.items() if s == signs)


@dataclass(frozen=True)
class MecanumCorners:
    """The four-corner X pattern that WPILib's ``MecanumDriveKinematics`` and ros2's
    ``mecanum_drive_controller`` share: the conditions broken (empty: the robot has it), the
    robot wheel at each corner (``front_left`` ...), and the wheels driving along −x."""

    broken: list
    corners: dict
    flipped: list


def mecanum_corners(robot: Robot, what: str) -> MecanumCorners:
    """Check ``robot`` for the four-corner X pattern (``what`` names the tool in messages)."""
    broken = []
    if robot.n_wheels != 4:
        return MecanumCorners(
            [f"it has {robot.n_wheels} wheels ({what} needs exactly four)"], {}, []
        )
    wrong_beta = [
        i for i, w in enumerate(robot.wheels) if abs(abs(w.beta) - math.pi / 4) > ANGLE_TOLERANCE
    ]
    if wrong_beta:
        broken.append(
            f"{_ws(wrong_beta)}: rollers at beta = "
            f"{', '.join(_deg(robot.wheels[i].beta) for i in wrong_beta)} deg (45 deg "
            f"mecanum rollers needed)"
        )
    off_axis = [
        i for i, w in enumerate(robot.wheels) if abs(math.sin(w.alpha)) > math.sin(ANGLE_TOLERANCE)
    ]
    if off_axis:
        broken.append(
            f"{_ws(off_axis)} {'drives' if len(off_axis) == 1 else 'drive'} at alpha "
            f"= {', '.join(_deg(robot.wheels[i].alpha) for i in off_axis)} deg (along "
            f"the body x axis, alpha = 0 or 180 deg, needed)"
        )
    scale = robot.characteristic_length
    corners: dict[str, int] = {}
    for i, w in enumerate(robot.wheels):
        c = _corner(w.x, w.y, scale)
        if c is None or c in corners:
            broken.append(
                "the wheels are not one per corner (front-left x > 0, y > 0; "
                "front-right; rear-right; rear-left)"
            )
            return MecanumCorners(broken, {}, [])
        corners[c] = i
    flipped = []
    if not off_axis:
        for c, i in corners.items():
            w = robot.wheels[i]
            sense = 1 if math.cos(w.alpha) > 0 else -1
            if sense < 0:
                flipped.append(i)
            if not wrong_beta and math.tan(w.beta) * np.sign(_CORNER_TAN_BETA[c]) < 0:
                broken.append(
                    f"W{i + 1} ({c.replace('_', '-')}) has its rollers mirrored: the "
                    f"X pattern needs beta = "
                    f"{'-45' if _CORNER_TAN_BETA[c] < 0 else '+45'} deg there "
                    f"(Table I)"
                )
    return MecanumCorners(broken, corners, sorted(flipped))


def _ws(indices) -> str:
    return ", ".join(f"W{i + 1}" for i in indices)


def _mecanum_layout(robot: Robot) -> _Layout:
    """The mecanum controller's conditions, wheel order (FL, FR, RR, RL) and k."""
    pattern = mecanum_corners(robot, "mecanum_drive_controller")
    broken, corners, flipped = list(pattern.broken), pattern.corners, pattern.flipped
    if robot.n_wheels == 4:
        broken += _one_radius(robot)
    k = 0.0
    if corners:
        sums = np.array([abs(w.x) + abs(w.y) for w in robot.wheels])
        k = float(np.mean(sums))
        if np.ptp(sums) > LENGTH_TOLERANCE * k:
            broken.append(
                f"|x| + |y| differs between the wheels "
                f"({', '.join(_apart(sums))} m): the controller has one "
                f"sum_of_robot_center_projection_on_X_Y_axis"
            )
    order = [corners[c] for c in ROS2_MECANUM_ORDER] if corners else []
    return _Layout(broken, order, flipped, k=k, wheel_radius=float(np.mean(robot.radii)))


def ros2_conditions(robot: Robot, kind: str) -> list[str]:
    """The conditions ``robot`` breaks for ``kind`` = ``"omni"`` or ``"mecanum"`` (empty: the
    controller can express it)."""
    if not isinstance(robot, Robot):
        raise GeometryError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    if kind == "omni":
        return _omni_layout(robot).broken
    if kind == "mecanum":
        return _mecanum_layout(robot).broken
    raise GeometryError(f"kind = {show(kind)}: must be 'omni' or 'mecanum'")


#: Largest relative difference between the robot's and the exported controller's inverse
#: kinematics that the measurement tolerances allow (with margin): a larger one is a bug.
_ROWS_BOUND = 1e-2


def _check_rows(robot: Robot, reference: Robot, order, flipped) -> float:
    """Our rows (robot order) must be ± the reference's (controller order); returns the largest
    difference relative to the largest entry (at most 1e-7 for an exact robot; within the
    measurement tolerances otherwise)."""
    ours = robot.body_jacobian[list(order)]
    signs = np.array([-1.0 if i in flipped else 1.0 for i in order])[:, None]
    ref = reference.body_jacobian
    scale = np.abs(ref).max()
    diff = float(np.abs(ours - signs * ref).max() / scale)
    if diff > _ROWS_BOUND:  # pragma: no cover - a bug, not input
        raise GeometryError(
            "internal check failed: the exported controller's kinematics differ from the robot's"
        )
    return diff


def _fitted_note(diff: float) -> str | None:
    """The note of an export whose robot matches the controller's ideal layout only within the
    measurement tolerances (None when it matches to 1e-7)."""
    if diff <= 1e-7:
        return None
    return (
        f"the robot matches the controller's ideal layout within the measurement tolerance "
        f"({_TOLERANCE_TEXT}): the parameters are the fitted ideal values, whose inverse "
        f"kinematics differ from the robot's by {diff:.2g} of the largest entry"
    )


def _joint_names(
    joint_names: Iterable[str] | None,
    robot: Robot,
    kind: str,
    corners: Mapping[str, int] | None = None,
) -> list[str]:
    n = robot.n_wheels
    if joint_names is None:
        if kind == "mecanum":
            assert corners is not None  # the mecanum branch always passes its corners
            by_wheel = {i: f"{c}_wheel_joint" for c, i in corners.items()}
            return [by_wheel[i] for i in range(n)]
        return [f"wheel_{i + 1}_joint" for i in range(n)]
    names = (
        list(joint_names)
        if isinstance(joint_names, Iterable) and not isinstance(joint_names, str)
        else None
    )
    if (
        names is None
        or len(names) != n
        or not all(isinstance(s, str) and s and s.isprintable() and len(s) <= 200 for s in names)
    ):
        raise GeometryError(
            f"joint_names = {show(joint_names)}: expected {n} joint names, one per "
            f"wheel in the robot's order (W1 first)"
        )
    if len(set(names)) != n:
        raise GeometryError(f"joint_names = {joint_names!r}: a joint name is repeated")
    return names


def to_ros2_control(
    robot: Robot,
    kind: str = "auto",
    *,
    joint_names: Iterable[str] | None = None,
    controller_name: str | None = None,
    update_rate: int = 100,
    source_name: str | None = None,
) -> Ros2Controller:
    """The ros2_control parameters of ``robot``, or :class:`NotExpressibleError`.

    Parameters
    ----------
    robot : Robot
    kind : {"auto", "omni", "mecanum"}
        Which controller; ``"auto"`` takes the one that can express the robot.
    joint_names : sequence of str, optional
        The wheel joints in the robot's order (W1 first); default ``wheel_<i>_joint`` (omni) or
        ``front_left_wheel_joint`` … (mecanum).
    controller_name : str, optional
        Default ``omni_wheel_drive_controller`` / ``mecanum_drive_controller``.
    update_rate : int
        controller_manager ``update_rate`` [Hz] (an integer parameter in ROS 2).
    source_name : str, optional
        Where the robot came from (written in the header comment).

    Raises
    ------
    NotExpressibleError
        Naming each condition broken (for ``"auto"``: those of both controllers).
    """
    if not isinstance(robot, Robot):
        raise GeometryError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    if kind not in ("auto", "omni", "mecanum"):
        raise GeometryError(f"kind = {show(kind)}: must be 'auto', 'omni' or 'mecanum'")
    if isinstance(update_rate, bool) or not isinstance(update_rate, int) or update_rate <= 0:
        raise GeometryError(f"update_rate = {show(update_rate)}: must be an integer > 0 (Hz)")
    rate = int(update_rate)
    label = robot.name or "the robot"
    omni = _omni_layout(robot) if kind in ("auto", "omni") else None
    mec = _mecanum_layout(robot) if kind in ("auto", "mecanum") else None
    if omni is not None and not omni.broken:
        kind = "omni"
    elif mec is not None and not mec.broken:
        kind = "mecanum"
    else:
        parts = []
        if omni is not None:
            parts.append(f"omni_wheel_drive_controller: {'; '.join(omni.broken)}")
        if mec is not None:
            parts.append(f"mecanum_drive_controller: {'; '.join(mec.broken)}")
        raise NotExpressibleError(
            f"{label} cannot be expressed by {' nor by '.join(parts)} ({_TOLERANCE_TEXT})",
            (omni.broken if omni else []) + (mec.broken if mec else []),
        )
    name = controller_name or _DEFAULT_NAMES[kind]
    if not (isinstance(name, str) and name.replace("_", "").isalnum()):
        raise GeometryError(
            f"controller_name = {show(name)}: must be a ROS name (letters, digits, _)"
        )
    if kind == "omni":
        layout = omni
        assert layout is not None  # kind is "omni" only when its layout was made, unbroken
        r = round_length(layout.wheel_radius)
        order = layout.order
        names = _joint_names(joint_names, robot, kind)
        reference = robot_from_ros2_omni(layout.robot_radius, r, robot.n_wheels, layout.offset)
        diff = _check_rows(robot, reference, order, layout.flipped)
        params: dict[str, Any] = {
            "wheel_names": [names[i] for i in order],
            "wheel_offset": round_radians(layout.offset),
            "robot_radius": round_length(layout.robot_radius),
            "wheel_radius": r,
            "base_frame_id": "base_link",
            "odom_frame_id": "odom",
            "open_loop": False,
            "position_feedback": True,
            "enable_odom_tf": True,
            "cmd_vel_timeout": 0.5,
        }
        slot_names = [names[i] for i in order]
    else:
        layout = mec
        assert layout is not None  # kind is "mecanum" only when its layout was made, unbroken
        r = round_length(layout.wheel_radius)
        order = layout.order
        corners: dict[str, int] = dict(zip(ROS2_MECANUM_ORDER, order))
        names = _joint_names(joint_names, robot, kind, corners)
        # the adapter lists its wheels in paper order; put them in the controller's
        ref_paper = robot_from_ros2_mecanum(layout.k, r)
        perm = [PAPER_MECANUM_ORDER.index(c) for c in ROS2_MECANUM_ORDER]
        reference = Robot([ref_paper.wheels[p] for p in perm])
        diff = _check_rows(robot, reference, order, layout.flipped)
        params = {f"{c}_wheel_command_joint_name": names[corners[c]] for c in ROS2_MECANUM_ORDER}
        params.update(
            {
                "kinematics": {
                    "base_frame_offset": {"x": 0.0, "y": 0.0, "theta": 0.0},
                    "wheels_radius": r,
                    "sum_of_robot_center_projection_on_X_Y_axis": round_length(layout.k),
                },
                "reference_timeout": 0.5,
                "base_frame_id": "base_link",
                "odom_frame_id": "odom",
                "enable_odom_tf": True,
            }
        )
        slot_names = [names[i] for i in order]
    return Ros2Controller(
        kind=kind,
        controller_name=name,
        parameters=params,
        joint_names=tuple(slot_names),
        wheel_order=tuple(order),
        flipped=tuple(sorted(layout.flipped)),
        update_rate=rate,
        source_name=source_name,
        fitted=_fitted_note(diff),
    )


# ------------------------------------------------------------------------------------ import
def _controller_blocks(data, f: Field) -> dict[str, tuple[Mapping, str | None]]:
    """{controller name: (ros__parameters, declared type or None)}."""
    top = data
    types: dict[str, str] = {}
    cm = top.get("controller_manager")
    if isinstance(cm, Mapping) and isinstance(cm.get("ros__parameters"), Mapping):
        for key, value in cm["ros__parameters"].items():
            if isinstance(value, Mapping) and isinstance(value.get("type"), str):
                types[key] = value["type"]
    blocks = {}
    for key, value in top.items():
        if (
            key == "controller_manager"
            or not isinstance(key, str)
            or not isinstance(value, Mapping)
        ):
            continue
        params = value.get("ros__parameters")
        if isinstance(params, Mapping):
            blocks[key] = (params, types.get(key))
    return blocks


def _kind_of(params: Mapping, declared: str | None) -> str | None:
    if declared == OMNI_TYPE:
        return "omni"
    if declared == MECANUM_TYPE:
        return "mecanum"
    if declared is not None:
        return None
    if "wheel_names" in params and "robot_radius" in params:
        return "omni"
    if any(f"{c}_wheel_command_joint_name" in params for c in _CORNER_SIGNS):
        return "mecanum"
    return None


def _warn_unknown(params: Mapping, known, f: Field, controller: str) -> None:
    unknown = sorted(str(k) for k in params if k not in known)
    if unknown:
        shown = ", ".join(
            k if k.isprintable() and len(k) <= 60 else repr(k)[:60] for k in unknown[:10]
        )
        warnings.warn(
            f"{f.source}: {controller}: ignored parameters that {controller} does not "
            f"declare: {shown}",
            OmnikinWarning,
            stacklevel=3,
        )


def _joint(value, f: Field) -> str:
    name = f.string(value, max_len=200)
    if not name:
        raise f.error(value, "must be a joint name (not empty)")
    return name


def read_ros2_parameters(path_or_mapping, *, controller: str | None = None) -> Ros2Import:
    """Read an ``omni_wheel_drive_controller`` or ``mecanum_drive_controller`` parameter file.

    The file is read with omnikin's strict YAML reader.  The controller block is the one named
    ``controller``, or else the only block (``<name>: {ros__parameters: ...}``) whose type (from
    ``controller_manager``) or parameters say it is one of the two.  Parameters the controller
    does not declare are ignored with an :class:`~omnikin.OmnikinWarning`.

    Returns
    -------
    Ros2Import
        For omni: the controller's robot (:func:`omnikin.interop.conventions.robot_from_ros2_omni`, wheels
        in ``wheel_names`` order); for mecanum: :func:`~omnikin.interop.conventions.robot_from_ros2_mecanum`
        (wheels in the paper's order FL, RL, RR, FR, half of k along x and half along y — the
        controller's kinematics do not depend on the split).

    Raises
    ------
    ConfigError
        A file that does not parse, has no (or more than one) such controller, or a parameter
        missing or out of range; the message names the file and the parameter.
    """
    if isinstance(path_or_mapping, Mapping):
        data, source = path_or_mapping, "<ros2 parameters>"
    else:
        data, source = read_yaml(path_or_mapping), str(Path(path_or_mapping))
    f = Field(source)
    if not isinstance(data, Mapping):
        raise f.error(data, "must be a ros2 parameter file (a mapping of node names)")
    blocks = _controller_blocks(data, f)
    if controller is not None:
        if controller not in blocks:
            raise f.fail(
                f"no controller {controller!r} with ros__parameters (found: "
                f"{', '.join(blocks) or 'none'})"
            )
        chosen = {controller: blocks[controller]}
    else:
        chosen = {k: v for k, v in blocks.items() if _kind_of(*v) is not None}
        if len(chosen) != 1:
            found = ", ".join(chosen) if chosen else "none"
            raise f.fail(
                f"expected one omni_wheel_drive_controller or mecanum_drive_controller "
                f"block (<name>: {{ros__parameters: ...}}); found {found}"
            )
    name, (params, declared) = next(iter(chosen.items()))
    kind = _kind_of(params, declared)
    fp = f / name / "ros__parameters"
    if kind is None:
        raise (f / name).fail(f"type {declared!r} is neither {OMNI_TYPE} nor {MECANUM_TYPE}")
    robot_name = name if name.isprintable() and len(name) <= 200 else None
    try:
        if kind == "omni":
            _warn_unknown(params, _OMNI_KEYS, f, name)
            m = fp.mapping(
                params,
                required=("wheel_names", "wheel_offset", "robot_radius", "wheel_radius"),
                optional=tuple(params),
            )
            names = [
                _joint(v, fp / "wheel_names" / i)
                for i, v in enumerate(
                    (fp / "wheel_names").sequence(m["wheel_names"], min_len=3, max_len=MAX_WHEELS)
                )
            ]
            if len(set(names)) != len(names):
                raise (fp / "wheel_names").fail("a joint name is repeated")
            offset = (fp / "wheel_offset").number(m["wheel_offset"], limit=MAX_ROS2_ANGLE)
            big_r = (fp / "robot_radius").number(m["robot_radius"], positive=True, limit=1e3)
            r = (fp / "wheel_radius").number(m["wheel_radius"], positive=True, limit=1e3)
            robot = robot_from_ros2_omni(big_r, r, len(names), offset, name=robot_name)
            return Ros2Import(robot, kind, name, tuple(names))
        _warn_unknown(params, _MECANUM_KEYS, f, name)
        required = tuple(f"{c}_wheel_command_joint_name" for c in ROS2_MECANUM_ORDER)
        m = fp.mapping(params, required=required + ("kinematics",), optional=tuple(params))
        by_corner = {
            c: _joint(m[f"{c}_wheel_command_joint_name"], fp / f"{c}_wheel_command_joint_name")
            for c in ROS2_MECANUM_ORDER
        }
        if len(set(by_corner.values())) != 4:
            raise fp.fail("the four *_wheel_command_joint_name values must be four joints")
        fk = fp / "kinematics"
        kin = fk.mapping(
            m["kinematics"],
            required=("wheels_radius", "sum_of_robot_center_projection_on_X_Y_axis"),
            optional=("base_frame_offset",),
        )
        r = (fk / "wheels_radius").number(kin["wheels_radius"], positive=True, limit=1e3)
        k = (fk / "sum_of_robot_center_projection_on_X_Y_axis").number(
            kin["sum_of_robot_center_projection_on_X_Y_axis"], positive=True, limit=1e3
        )
        if "base_frame_offset" in kin:
            fo = fk / "base_frame_offset"
            off = fo.mapping(kin["base_frame_offset"], optional=("x", "y", "theta"))
            values = [
                (fo / a).number(off.get(a, 0.0), limit=MAX_ROS2_ANGLE if a == "theta" else 1e3)
                for a in ("x", "y", "theta")
            ]
            if any(values):
                raise fo.fail(
                    "a non-zero base frame offset is not modelled by omnikin; the "
                    "robot's kinematic centre must be base_link (offset 0)"
                )
        robot = robot_from_ros2_mecanum(k, r, name=robot_name)
        return Ros2Import(robot, kind, name, tuple(by_corner[c] for c in PAPER_MECANUM_ORDER))
    except GeometryError as exc:
        raise ConfigError(f"{source}: {name}: {exc}") from None


def robot_from_ros2_parameters(path_or_mapping, *, controller: str | None = None) -> Robot:
    """The robot of a ros2 parameter file (:func:`read_ros2_parameters` without the rest)."""
    return read_ros2_parameters(path_or_mapping, controller=controller).robot
