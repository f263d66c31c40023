"""A swerve robot in WPILib's form: ``SwerveDriveKinematics`` module translations (metres, x
forward, y left, the robot's module order), the wheel radius per module for the rad/s ↔ m/s
conversion (WPILib's ``SwerveModuleState.speed`` is the surface speed r·u), as JSON data or a Java
/ Python (robotpy) snippet.

WPILib's Python classes are fixed-size (``SwerveDrive2/3/4/6Kinematics``); Java and C++ take any
number of modules.  A Python snippet for another count is refused.

>>> from omnikin.kinematics.swerve import SwerveRobot
>>> w = to_wpilib_swerve(SwerveRobot.square(0.29, radius=0.0508, name="frc"))
>>> w.positions[1], w.surface_speeds([10.0, 10.0, 10.0, 10.0]).round(6).tolist()
((0.29, -0.29), [0.508, 0.508, 0.508, 0.508])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import show
from ..errors import GeometryError
from ..files import json_text
from ..formats.escaping import java_comment, python_comment
from ..kinematics.swerve import SwerveRobot
from .ros2 import NotExpressibleError

__all__ = ["PYTHON_MODULE_COUNTS", "WpilibSwerve", "to_wpilib_swerve"]

#: The module counts robotpy-wpimath has classes for.
PYTHON_MODULE_COUNTS = (2, 3, 4, 6)


def _num(v: float) -> str:
    return repr(float(v) + 0.0)


@dataclass(frozen=True)
class WpilibSwerve:
    """``positions[i]`` = (x, y) [m] and ``radius[i]`` [m] of module i (the robot's order)."""

    name: str | None
    positions: tuple
    radius: tuple
    steering_rate_limit: tuple

    def surface_speeds(self, wheel_speeds) -> np.ndarray:
        """omnikin module spin [rad/s] → WPILib ``SwerveModuleState.speed`` [m/s]."""
        u = np.asarray(wheel_speeds, dtype=float)
        if u.shape[-1:] != (len(self.radius),):
            raise GeometryError(
                f"wheel_speeds has shape {u.shape}: expected (..., "
                f"{len(self.radius)}), one per module"
            )
        return u * np.array(self.radius)

    def to_dict(self) -> dict:
        return {
            "class": "edu.wpi.first.math.kinematics.SwerveDriveKinematics",
            "robot": self.name,
            "module_translations_m": [list(p) for p in self.positions],
            "wheel_radius_m": list(self.radius),
            "steering_rate_limit_rad_per_s": list(self.steering_rate_limit),
            "conversion": (
                "SwerveModuleState.speed [m/s] = wheel_radius_m * module spin "
                "[rad/s]; angles are the same (radians, CCW from the robot's x axis)"
            ),
        }

    def to_json(self) -> str:
        return json_text(self.to_dict())

    def _comments(self) -> list[str]:
        return [
            f"omnikin robot {self.name or '(unnamed)'} as WPILib SwerveDriveKinematics.",
            "Module order as in the robot file (M1 first); translations in metres.",
            "SwerveModuleState.speed [m/s] = wheel radius [m] * module spin [rad/s].",
        ]

    def to_java(self) -> str:
        out = [
            "import edu.wpi.first.math.geometry.Translation2d;",
            "import edu.wpi.first.math.kinematics.SwerveDriveKinematics;",
            "",
        ]
        out += [f"// {java_comment(c)}" for c in self._comments()]
        out.append("public final class SwerveConstants {")
        for i, (x, y) in enumerate(self.positions):
            out.append(
                f"  public static final Translation2d kModule{i + 1}Location = "
                f"new Translation2d({_num(x)}, {_num(y)});"
            )
        args = ", ".join(f"kModule{i + 1}Location" for i in range(len(self.positions)))
        out.append("  public static final SwerveDriveKinematics kKinematics =")
        out.append(f"      new SwerveDriveKinematics({args});")
        for i, r in enumerate(self.radius):
            out.append(f"  public static final double kModule{i + 1}WheelRadiusMeters = {_num(r)};")
        out += ["", "  private SwerveConstants() {}", "}"]
        return "\n".join(out) + "\n"

    def to_python(self) -> str:
        n = len(self.positions)
        if n not in PYTHON_MODULE_COUNTS:
            raise NotExpressibleError(
                f"robotpy-wpimath has SwerveDrive{{2,3,4,6}}Kinematics only; "
                f"{self.name or 'the robot'} has {n} modules (use --format java or json)",
                [f"{n} modules"],
            )
        out = [f"# {python_comment(c)}" for c in self._comments()]
        out += [
            "from wpimath.geometry import Translation2d",
            f"from wpimath.kinematics import SwerveDrive{n}Kinematics",
            "",
        ]
        for i, (x, y) in enumerate(self.positions):
            out.append(f"MODULE_{i + 1} = Translation2d({_num(x)}, {_num(y)})  # metres")
        out.append(
            f"KINEMATICS = SwerveDrive{n}Kinematics("
            + ", ".join(f"MODULE_{i + 1}" for i in range(n))
            + ")"
        )
        out.append("WHEEL_RADIUS_M = (" + ", ".join(_num(r) for r in self.radius) + ")")
        return "\n".join(out) + "\n"


def to_wpilib_swerve(robot: SwerveRobot) -> WpilibSwerve:
    """The WPILib form of a swerve ``robot``."""
    if not isinstance(robot, SwerveRobot):
        raise GeometryError(f"robot = {show(robot)}: must be an omnikin SwerveRobot")
    return WpilibSwerve(
        robot.name,
        tuple((m.x, m.y) for m in robot.modules),
        tuple(m.radius for m in robot.modules),
        tuple(m.steering_rate_limit for m in robot.modules),
    )
