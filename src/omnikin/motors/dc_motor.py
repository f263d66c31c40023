"""A brushed or brushless DC motor as a linear model: the constants of WPILib's ``DCMotor``.

The model is the usual one (WPILib ``DCMotor.java``, Modern Robotics §8.9.1): the winding is a
resistance R in series with a back-EMF ω/k_v, and the torque is k_t·I,

    I = (V − ω/k_v) / R,        τ = k_t·I,

with R, k_v and k_t derived from the four data-sheet numbers at the nominal voltage V_n:

    R = V_n / I_stall,   k_v = ω_free / (V_n − R·I_free),   k_t = τ_stall / I_stall.

Every formula uses WPILib's arithmetic in WPILib's order, so the constants and curves equal
robotpy-wpimath's ``wpimath.system.plant.DCMotor`` bit for bit (a test checks 1e-12).  The
drivetrain (:mod:`omnikin.motors.drivetrain`) uses in addition the torque that reaches the shaft,
:meth:`DCMotor.shaft_torque`, which takes the free current as the motor's own friction, so that
the shaft torque is zero exactly at the free speed.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .._checks import number
from ..errors import ConfigError

__all__ = ["DCMotor"]


def _out(a: np.ndarray):
    """A float for a 0-d result, else the array."""
    return a if a.ndim else float(a)


def _positive(name: str, value) -> float:
    return number(name, value, low=0.0, error=ConfigError)


@dataclass(frozen=True, slots=True)
class DCMotor:
    """The constants of one DC motor (or of ``count`` identical motors on one shaft), SI units.

    Parameters
    ----------
    nominal_voltage : float
        V_n, the voltage the other four numbers were measured at [V].
    stall_torque : float
        τ_stall, torque at zero speed and V_n [N·m].
    stall_current : float
        I_stall, current at zero speed and V_n [A].
    free_current : float
        I_free, current at the free speed, no load [A]; 0 ≤ I_free < I_stall.
    free_speed : float
        ω_free, speed with no load at V_n [rad/s].
    name : str, optional
        A label (the catalogue name); not compared.

    Examples
    --------
    >>> m = DCMotor.from_name("kraken-x60")
    >>> round(m.free_speed, 6), round(m.R, 6), round(m.k_t, 6)
    (628.318531, 0.032787, 0.019372)
    >>> two = m.with_count(2).with_gearing(6.75)
    >>> round(two.stall_torque, 4), round(two.free_speed, 4)
    (95.715, 93.0842)
    """

    nominal_voltage: float
    stall_torque: float
    stall_current: float
    free_current: float
    free_speed: float
    name: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        for f in ("nominal_voltage", "stall_torque", "stall_current", "free_speed"):
            object.__setattr__(self, f, _positive(f, getattr(self, f)))
        object.__setattr__(
            self,
            "free_current",
            number("free_current", self.free_current, low=0.0, low_open=False, error=ConfigError),
        )
        if self.free_current >= self.stall_current:
            raise ConfigError(
                f"free_current = {self.free_current!r} A: must be below "
                f"stall_current = {self.stall_current!r} A"
            )

    # --------------------------------------------------------------------------- catalogue
    @classmethod
    def from_name(cls, name: str, count: int = 1) -> DCMotor:
        """A motor of the catalogue (:data:`omnikin.motors.catalogue.MOTORS`) by its name.

        Names are WPILib's factory names in lower case with dashes (``"kraken-x60"``,
        ``"neo-550"``, ``"falcon-500-foc"``) and hobby gear motors (``"gobilda-5203-312"``).

        Raises
        ------
        ConfigError
            An unknown name; the message lists the known ones.
        """
        from .catalogue import motor_spec

        spec = motor_spec(name)
        motor = cls(
            spec.nominal_voltage,
            spec.stall_torque,
            spec.stall_current,
            spec.free_current,
            spec.free_speed,
            name=spec.name,
        )
        return motor if count == 1 else motor.with_count(count)

    # --------------------------------------------------------------------------- derived
    @property
    def R(self) -> float:
        """Winding resistance R = V_n / I_stall [Ω]."""
        return self.nominal_voltage / self.stall_current

    @property
    def k_v(self) -> float:
        """Velocity constant k_v = ω_free / (V_n − R·I_free) [rad/s per V]."""
        return self.free_speed / (self.nominal_voltage - self.R * self.free_current)

    @property
    def k_t(self) -> float:
        """Torque constant k_t = τ_stall / I_stall [N·m/A]."""
        return self.stall_torque / self.stall_current

    # --------------------------------------------------------------------------- curves
    def current(self, speed, voltage):
        """Current I = (V − ω/k_v)/R [A] at shaft speed ω [rad/s] and applied voltage V [V]
        (WPILib ``Current(speed, voltage)``; arrays broadcast)."""
        kv, r = self.k_v, self.R
        return _out(
            -1.0 / kv / r * np.asarray(speed, dtype=float)
            + 1.0 / r * np.asarray(voltage, dtype=float)
        )

    def current_for_torque(self, torque):
        """Current I = τ/k_t [A] for a torque [N·m] (WPILib ``Current(torque)``)."""
        return _out(np.asarray(torque, dtype=float) / self.k_t)

    def torque(self, current):
        """Torque τ = k_t·I [N·m] for a current [A] (WPILib ``Torque(current)``)."""
        return _out(np.asarray(current, dtype=float) * self.k_t)

    def voltage(self, torque, speed):
        """Voltage V = ω/k_v + R·τ/k_t [V] that gives ``torque`` at ``speed`` (WPILib
        ``Voltage(torque, speed)``)."""
        t, w = np.asarray(torque, dtype=float), np.asarray(speed, dtype=float)
        return _out(1.0 / self.k_v * w + 1.0 / self.k_t * self.R * t)

    def speed(self, torque, voltage):
        """Speed ω = V·k_v − τ·R·k_v/k_t [rad/s] at ``torque`` and ``voltage`` (WPILib
        ``Velocity(torque, voltage)``)."""
        t, v = np.asarray(torque, dtype=float), np.asarray(voltage, dtype=float)
        return _out(v * self.k_v - 1.0 / self.k_t * t * self.R * self.k_v)

    def shaft_torque(self, speed, voltage):
        """Torque at the shaft [N·m]: k_t·(I − I_free·sgn ω), the free current taken as the
        motor's own friction (it opposes the motion; at rest it holds until |I| > I_free).

        Zero at the free speed and V_n, k_t·(I_stall − I_free) at stall: the line through the
        data sheet's free speed, which WPILib's k_t·I (:meth:`torque`) overshoots by
        k_t·I_free.
        """
        w = np.asarray(speed, dtype=float)
        i = -1.0 / self.k_v / self.R * w + 1.0 / self.R * np.asarray(voltage, dtype=float)
        loss = self.free_current * np.where(w != 0.0, np.sign(w), np.sign(i))
        return _out(
            self.k_t * np.where((w == 0.0) & (np.abs(i) <= self.free_current), 0.0, i - loss)
        )

    @property
    def zero_torque_speed(self) -> float:
        """Speed [rad/s] where :meth:`shaft_torque` is zero at V_n: the free speed."""
        return self.free_speed

    # --------------------------------------------------------------------------- copies
    def with_gearing(self, reduction: float) -> DCMotor:
        """This motor behind a reduction G (G > 1 slows it): τ_stall·G, ω_free/G
        (WPILib ``withReduction``; efficiency is the drivetrain's, not applied here)."""
        g = number("reduction", reduction, low=0.0, error=ConfigError)
        return DCMotor(
            self.nominal_voltage,
            self.stall_torque * g,
            self.stall_current,
            self.free_current,
            self.free_speed / g,
            name=self.name,
        )

    def with_count(self, count: int) -> DCMotor:
        """``count`` of these motors on one shaft: τ_stall, I_stall and I_free times ``count``
        (WPILib's ``numMotors``)."""
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
            raise ConfigError(f"count = {count!r}: must be a whole number >= 1 (motors)")
        n = int(count)
        return replace(
            self,
            stall_torque=self.stall_torque * n,
            stall_current=self.stall_current * n,
            free_current=self.free_current * n,
        )

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        return (
            f"DCMotor({label}{self.nominal_voltage:g} V, stall {self.stall_torque:.4g} N·m "
            f"{self.stall_current:.4g} A, free {self.free_speed:.4g} rad/s "
            f"{self.free_current:.4g} A)"
        )
