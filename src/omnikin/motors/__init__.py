"""Motors, mass and traction: what a robot can do from the motors a user bought.

* :class:`~omnikin.motors.dc_motor.DCMotor` — WPILib's DC-motor constants and curves, with the
  catalogue ``DCMotor.from_name("kraken-x60")`` (:mod:`~omnikin.motors.catalogue`);
* :class:`~omnikin.motors.battery.Battery` — open-circuit voltage and internal resistance;
* :class:`~omnikin.motors.drivetrain.Drivetrain` — a robot with motors, gearing, mass, inertia
  and friction, and each wheel's torque bounds;
* :mod:`~omnikin.motors.dynamics` — rigid-body dynamics of any layout, M·ξ̇ + c(ξ) = G_bᵀ·τ;
* :mod:`~omnikin.motors.performance` — top speed, acceleration, sprints in every direction;
* :mod:`~omnikin.motors.time_optimal` and :mod:`~omnikin.motors.path_time_optimal` — the fastest
  straight-line and curved moves under the torque-speed lines and traction;
* :mod:`~omnikin.motors.sysid` — k_S, k_V, k_A from logged SysId tests.

Only numpy is imported with this package; scipy loads when a sprint is integrated.
"""

from __future__ import annotations

from .battery import Battery
from .catalogue import MOTORS, motor_names
from .dc_motor import DCMotor

__all__ = ["MOTORS", "Battery", "DCMotor", "Drivetrain", "motor_names"]


def __getattr__(name: str):
    if name == "Drivetrain":
        from .drivetrain import Drivetrain

        return Drivetrain
    raise AttributeError(f"module 'omnikin.motors' has no attribute {name!r}")
