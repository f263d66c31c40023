"""A four-mecanum robot in WPILib's form: module positions for ``MecanumDriveKinematics``, the
wheel order and the rad/s ↔ m/s conversion, as JSON data or a Java / Python snippet.

WPILib's ``MecanumDriveKinematics(frontLeft, frontRight, rearLeft, rearRight)`` takes the four
wheel positions (``Translation2d``, metres, x forward, y left) and assumes the X pattern of
rollers; its ``MecanumDriveWheelSpeeds`` are wheel *surface* speeds in m/s in the order FL, FR,
RL, RR.  omnikin's wheel speeds are wheel spin u_i in rad/s in the robot's own order, so for the
wheel in WPILib slot j (robot wheel i): ``surface_j = sign_i · r_i · u_i`` with sign_i = −1 for a
wheel that drives along −x (α = 180°, its joint turned round) and +1 otherwise.  WPILib has no
omni-wheel kinematics; robots that are not four X-pattern mecanum wheels (one per corner, driving
along the body x axis) are refused with :class:`~omnikin.interop.ros2.NotExpressibleError`.
Radii may differ between wheels (WPILib never needs them; the conversion does).

>>> from omnikin import presets
>>> w = to_wpilib_mecanum(presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05))
>>> w.positions["front_right"], w.robot_wheel["front_right"]
((0.25, -0.1), 3)
>>> w.surface_speeds([10.0, 20.0, 30.0, 40.0])     # rad/s, paper order → m/s, FL FR RL RR
array([0.5, 2. , 1. , 1.5])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .conventions import WPILIB_MECANUM_ORDER, robot_from_wpilib_mecanum
from ..errors import GeometryError
from ..files import json_text
from ..formats.escaping import java_comment, python_comment
from ..kinematics.robot import Robot
from .ros2 import NotExpressibleError, mecanum_corners
from .._checks import describe
from ..formats.rounding import robot_size, round_length

__all__ = ["WpilibMecanum", "to_wpilib_mecanum"]

_JAVA_NAMES = {
    "front_left": "FrontLeft",
    "front_right": "FrontRight",
    "rear_left": "RearLeft",
    "rear_right": "RearRight",
}


def _num(v: float) -> str:
    return repr(float(v) + 0.0)


@dataclass(frozen=True)
class WpilibMecanum:
    """The WPILib form of a four-mecanum robot, keyed by WPILib's corner names.

    ``positions[c]`` = (x, y) [m]; ``radius[c]`` [m]; ``robot_wheel[c]`` the robot's wheel index
    (0-based); ``sign[c]`` = ±1, the sense of the robot's positive spin along WPILib's +x.
    """

    name: str | None
    positions: dict
    radius: dict
    robot_wheel: dict
    sign: dict

    @property
    def order(self) -> tuple[str, ...]:
        return WPILIB_MECANUM_ORDER

    def meters_per_second_per_radian_per_second(self) -> np.ndarray:
        """sign·r per WPILib slot (FL, FR, RL, RR): surface speed = this × spin."""
        return np.array([self.sign[c] * self.radius[c] for c in WPILIB_MECANUM_ORDER])

    def surface_speeds(self, wheel_speeds) -> np.ndarray:
        """omnikin wheel spin [rad/s] (robot order, shape (..., 4)) → WPILib surface speeds
        [m/s] in the order FL, FR, RL, RR."""
        u = np.asarray(wheel_speeds, dtype=float)
        if u.shape[-1:] != (4,):
            raise GeometryError(
                f"wheel_speeds has shape {u.shape}: expected (..., 4), one per "
                f"wheel in the robot's order"
            )
        idx = [self.robot_wheel[c] for c in WPILIB_MECANUM_ORDER]
        return u[..., idx] * self.meters_per_second_per_radian_per_second()

    def wheel_speeds(self, surface_speeds) -> np.ndarray:
        """WPILib surface speeds [m/s] (FL, FR, RL, RR) → omnikin wheel spin [rad/s] in the
        robot's order; the inverse of :meth:`surface_speeds`."""
        s = np.asarray(surface_speeds, dtype=float)
        if s.shape[-1:] != (4,):
            raise GeometryError(
                f"surface_speeds has shape {s.shape}: expected (..., 4) in the order FL, FR, RL, RR"
            )
        u = np.empty_like(s)
        scale = self.meters_per_second_per_radian_per_second()
        for j, c in enumerate(WPILIB_MECANUM_ORDER):
            u[..., self.robot_wheel[c]] = s[..., j] / scale[j]
        return u

    def to_dict(self) -> dict:
        """Plain data (the ``--format json`` output)."""
        return {
            "class": "edu.wpi.first.math.kinematics.MecanumDriveKinematics",
            "robot": self.name,
            "order": list(WPILIB_MECANUM_ORDER),
            "positions_m": {c: list(self.positions[c]) for c in WPILIB_MECANUM_ORDER},
            "wheel_radius_m": {c: self.radius[c] for c in WPILIB_MECANUM_ORDER},
            "robot_wheel": {c: f"W{self.robot_wheel[c] + 1}" for c in WPILIB_MECANUM_ORDER},
            "spin_sign": {c: self.sign[c] for c in WPILIB_MECANUM_ORDER},
            "conversion": (
                "surface speed [m/s] = spin_sign * wheel_radius_m * wheel spin "
                "[rad/s]; MecanumDriveWheelSpeeds(frontLeft, frontRight, rearLeft, "
                "rearRight) are surface speeds in m/s"
            ),
        }

    def to_json(self) -> str:
        return json_text(self.to_dict())

    def _comment_lines(self) -> list[str]:
        lines = [
            f"omnikin robot {self.name or '(unnamed)'} as WPILib MecanumDriveKinematics.",
            "Wheel order FL, FR, RL, RR = omnikin "
            + ", ".join(f"W{self.robot_wheel[c] + 1}" for c in WPILIB_MECANUM_ORDER)
            + ".",
            "Surface speed [m/s] = radius [m] * wheel spin [rad/s]"
            + (
                ""
                if all(s > 0 for s in self.sign.values())
                else " * spin sign (-1 where the wheel drives along -x)"
            )
            + ".",
        ]
        return lines

    def to_java(self) -> str:
        """A Java class of constants (WPILib)."""
        out = [
            "import edu.wpi.first.math.geometry.Translation2d;",
            "import edu.wpi.first.math.kinematics.MecanumDriveKinematics;",
            "",
        ]
        out += [f"// {java_comment(line)}" for line in self._comment_lines()]
        out.append("public final class MecanumConstants {")
        for c in WPILIB_MECANUM_ORDER:
            x, y = self.positions[c]
            out.append(
                f"  public static final Translation2d k{_JAVA_NAMES[c]}Location = "
                f"new Translation2d({_num(x)}, {_num(y)}); "
                f"// W{self.robot_wheel[c] + 1}, metres"
            )
        args = ", ".join(f"k{_JAVA_NAMES[c]}Location" for c in WPILIB_MECANUM_ORDER)
        out.append("  public static final MecanumDriveKinematics kKinematics =")
        out.append(f"      new MecanumDriveKinematics({args});")
        for c in WPILIB_MECANUM_ORDER:
            out.append(
                f"  public static final double k{_JAVA_NAMES[c]}MetersPerRadian = "
                f"{_num(self.sign[c] * self.radius[c])};"
            )
        out += ["", "  private MecanumConstants() {}", "}"]
        return "\n".join(out) + "\n"

    def to_python(self) -> str:
        """A robotpy (wpimath) snippet."""
        out = [f"# {python_comment(line)}" for line in self._comment_lines()]
        out += [
            "from wpimath.geometry import Translation2d",
            "from wpimath.kinematics import MecanumDriveKinematics",
            "",
        ]
        for c in WPILIB_MECANUM_ORDER:
            x, y = self.positions[c]
            out.append(
                f"{c.upper()} = Translation2d({_num(x)}, {_num(y)})  "
                f"# W{self.robot_wheel[c] + 1}, metres"
            )
        out.append(
            "KINEMATICS = MecanumDriveKinematics("
            + ", ".join(c.upper() for c in WPILIB_MECANUM_ORDER)
            + ")"
        )
        out.append("# surface speed [m/s] per wheel spin [rad/s], in the order FL, FR, RL, RR")
        out.append(
            "METERS_PER_RADIAN = ("
            + ", ".join(_num(self.sign[c] * self.radius[c]) for c in WPILIB_MECANUM_ORDER)
            + ")"
        )
        return "\n".join(out) + "\n"


def to_wpilib_mecanum(robot: Robot) -> WpilibMecanum:
    """The WPILib form of a four-mecanum ``robot`` (see the module docstring).

    The result is checked against :func:`omnikin.interop.conventions.robot_from_wpilib_mecanum`: the
    kinematics WPILib builds from these positions equal the robot's, wheel by wheel (times
    sign·r), to 1e-2 relative (the conditions hold within the measurement tolerance of
    :mod:`omnikin.interop.ros2`: 0.05 deg on the roller angles; 1e-7 for an exact robot).

    Raises
    ------
    NotExpressibleError
        Naming each condition broken (four wheels, 45° rollers in the X pattern, one per corner,
        driving along the body x axis).
    """
    if not isinstance(robot, Robot):
        raise GeometryError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    pattern = mecanum_corners(robot, "MecanumDriveKinematics")
    broken, corners, flipped = pattern.broken, pattern.corners, pattern.flipped
    if broken:
        raise NotExpressibleError(
            f"{robot.name or 'the robot'} cannot be expressed by WPILib's "
            f"MecanumDriveKinematics: {'; '.join(broken)}",
            broken,
        )
    wheels = robot.wheels
    size = robot_size(robot)  # written numbers rounded to 1e-14 of the robot's size
    positions = {
        c: (round_length(wheels[corners[c]].x, size), round_length(wheels[corners[c]].y, size))
        for c in WPILIB_MECANUM_ORDER
    }
    radius = {c: round_length(wheels[corners[c]].radius) for c in WPILIB_MECANUM_ORDER}
    sign = {c: -1 if corners[c] in flipped else 1 for c in WPILIB_MECANUM_ORDER}
    result = WpilibMecanum(
        robot.name, positions, radius, {c: corners[c] for c in WPILIB_MECANUM_ORDER}, sign
    )
    # WPILib's own rows (radius 1: surface speed) against ours times sign·r
    fl, fr, rl, rr = (positions[c] for c in WPILIB_MECANUM_ORDER)
    reference = robot_from_wpilib_mecanum(fl, fr, rl, rr, 1.0)
    # the adapter lists the wheels in paper order FL, RL, RR, FR
    paper = ("front_left", "rear_left", "rear_right", "front_right")
    ours = np.stack([robot.body_jacobian[corners[c]] * radius[c] * sign[c] for c in paper])
    # 1e-2: the rollers may be 45 deg within the measurement tolerance (0.05 deg)
    if np.abs(ours - reference.body_jacobian).max() > 1e-2 * np.abs(ours).max():
        raise GeometryError(
            "internal check failed: WPILib's kinematics from these positions "
            "differ from the robot's"
        )  # pragma: no cover - a bug, not input
    return result
