"""A drivetrain: a robot with motors, gearing, battery, mass, inertia and friction.

Each wheel is driven by ``motors_per_wheel`` identical motors through a reduction G (motor turns
per wheel turn) of efficiency η.  With the wheel spinning at u [rad/s] the motors turn at G·u; at
duty d ∈ [−1, 1] of the bus voltage V_b each motor draws I = (d·V_b − G·u/k_v)/R and gives the
shaft torque k_t·(I − I_free·sgn u) (:meth:`DCMotor.shaft_torque`); the wheel gets

    τ = η · G · k · k_t · (I − I_free·sgn u),        k = motors per wheel.

A stator current limit bounds |I|; a supply current limit bounds the battery current d·I of each
motor.  The battery's bus voltage sags as V_b = V₀ − R_b·Σ(supply currents).

Normal forces: the weight m·g shared by the wheels so that they carry the centre of mass at
``com_offset`` (x, y) [m] in the body frame: the least-norm N with ΣN_i = m·g and
Σ N_i·(x_i, y_i) = m·g·(c_x, c_y) (exact for three wheels; the symmetric share for four wheels
at the corners of a rectangle).  The moment of inertia defaults to a uniform rectangular plate
spanning the wheel centres' bounding box: I_z = m·(L² + W²)/12 about the centre of mass.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._arrays import readonly
from .._checks import number
from ..errors import ConfigError
from ..kinematics.robot import Robot
from .battery import Battery
from .dc_motor import DCMotor

__all__ = [
    "CURRENT_LIMIT_KINDS",
    "DEFAULT_WHEEL_MASS",
    "GRAVITY",
    "MASS_ABSURD",
    "MASS_PLAUSIBLE",
    "Drivetrain",
    "WheelBounds",
    "check_mass",
    "check_mu",
]

#: Standard gravity [m/s²].
GRAVITY = 9.80665
#: The wheel inertia defaults to a uniform disc of this mass [kg] and the wheel's radius.
DEFAULT_WHEEL_MASS = 0.4
#: ``current_limit_kind`` values.
CURRENT_LIMIT_KINDS = ("stator", "supply")
#: Robot masses above this [kg] are refused as absurd for a wheeled robot of omnikin's kind.
MASS_ABSURD = 1000.0
#: Robot masses above this [kg] warn (ImplausibleValueWarning): perhaps typed in pounds.
MASS_PLAUSIBLE = 150.0
_LB = 0.45359237


@dataclass(frozen=True)
class WheelBounds:
    """Each wheel's torque range [N·m] at given wheel speeds and bus voltage, shape (..., n)."""

    low: np.ndarray
    high: np.ndarray


def _check(name: str, value, **kw) -> float:
    return number(name, value, error=ConfigError, **kw)


@dataclass(frozen=True, eq=False)
class Drivetrain:
    """A robot, its motors and what it weighs.  SI units throughout.

    Parameters
    ----------
    robot : Robot
        The wheel layout (any omni/mecanum layout).
    motor : DCMotor
        One motor (e.g. ``DCMotor.from_name("kraken-x60")``).
    mass : float
        Robot mass with battery and bumpers [kg], 0 < m ≤ :data:`MASS_ABSURD`.
    gearing : float
        Reduction G from motor to wheel (motor turns per wheel turn), > 0 (default 1).
    motors_per_wheel : int
        k identical motors on each wheel (default 1).
    efficiency : float
        Gearbox efficiency η in (0, 1] (default 1): multiplies the wheel torque.
    current_limit : float or None
        Per-motor current limit [A] (default none).
    current_limit_kind : str
        ``"stator"`` (motor current |I|, default) or ``"supply"`` (battery current d·I).
    battery : Battery
        Open-circuit voltage and internal resistance (default 12 V, 0.015 Ω).
    moment_of_inertia : float or None
        I_z of the robot about its centre of mass [kg·m²]; None: m·(L² + W²)/12 of the wheel
        centres' bounding box L × W.
    wheel_inertia : float or sequence or None
        J_i of each wheel and everything turning with it, reflected to the wheel [kg·m²];
        None: a uniform :data:`DEFAULT_WHEEL_MASS` kg disc, 0.5·m_w·r_i².
    mu : float
        Friction coefficient μ between rollers and floor, 0 < μ ≤ 3 (default 1).
    com_offset : (float, float)
        Centre of mass in the body frame [m] (default the body origin).
    com_height : float
        Height h ≥ 0 of the centre of mass above the floor [m] (default 0: no load transfer).
        Accelerating the centre of mass at a = (a_x, a_y) moves weight off the leading wheels:
        N(a) = N_static − m·h·K·a (:meth:`normal_forces_at`).
    rolling_resistance : float
        Coefficient c_rr ≥ 0: each wheel loses the torque c_rr·N_i·r_i against its spin
        (default 0).

    Examples
    --------
    >>> from omnikin import presets
    >>> dt = Drivetrain(presets.four_mecanum(l1=0.3, l2=0.3, radius=0.0762),
    ...                 DCMotor.from_name("kraken-x60"), mass=55.0, gearing=6.75)
    >>> dt.normal_forces.round(4).tolist()
    [134.8414, 134.8414, 134.8414, 134.8414]
    >>> round(float(dt.wheel_free_speed[0]), 4)     # rad/s at the wheel, 12 V, no load
    93.0842
    """

    robot: Robot
    motor: DCMotor
    mass: float
    gearing: float = 1.0
    motors_per_wheel: int = 1
    efficiency: float = 1.0
    current_limit: float | None = None
    current_limit_kind: str = "stator"
    battery: Battery = field(default_factory=Battery)
    moment_of_inertia: float | None = None
    wheel_inertia: object = None
    mu: float = 1.0
    com_offset: tuple = (0.0, 0.0)
    rolling_resistance: float = 0.0
    com_height: float = 0.0
    _normal: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        s = object.__setattr__
        if not isinstance(self.robot, Robot):
            raise ConfigError(f"robot = {type(self.robot).__name__}: must be an omnikin.Robot")
        if not isinstance(self.motor, DCMotor):
            raise ConfigError(
                f"motor = {type(self.motor).__name__}: must be an "
                f"omnikin.motors.DCMotor (DCMotor.from_name(...))"
            )
        s(self, "mass", check_mass("mass", self.mass))
        s(self, "gearing", _check("gearing", self.gearing, low=0.0, high=1e4))
        k = self.motors_per_wheel
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= k <= 16:
            raise ConfigError(f"motors_per_wheel = {k!r}: must be a whole number from 1 to 16")
        s(self, "motors_per_wheel", int(k))
        s(
            self,
            "efficiency",
            _check("efficiency", self.efficiency, low=0.0, high=1.0, high_open=False),
        )
        if self.current_limit is not None:
            s(self, "current_limit", _check("current_limit", self.current_limit, low=0.0, high=1e4))
        if self.current_limit_kind not in CURRENT_LIMIT_KINDS:
            raise ConfigError(
                f"current_limit_kind = {self.current_limit_kind!r}: must be one "
                f"of {', '.join(CURRENT_LIMIT_KINDS)}"
            )
        if not isinstance(self.battery, Battery):
            raise ConfigError(
                f"battery = {type(self.battery).__name__}: must be an omnikin.motors.Battery"
            )
        s(self, "mu", check_mu("mu", self.mu))
        s(
            self,
            "rolling_resistance",
            _check(
                "rolling_resistance", self.rolling_resistance, low=0.0, low_open=False, high=1.0
            ),
        )
        com = (
            np.asarray(self.com_offset, dtype=float)
            if not isinstance(self.com_offset, (str, bytes))
            else np.array([np.nan])
        )
        if com.shape != (2,) or not np.all(np.isfinite(com)):
            raise ConfigError("com_offset: must be two finite numbers (x, y) [m]")
        s(self, "com_offset", (float(com[0]), float(com[1])))
        s(
            self,
            "com_height",
            _check("com_height", self.com_height, low=0.0, low_open=False, high=10.0),
        )
        pos = self.robot.positions
        if self.moment_of_inertia is None:
            ext = pos.max(axis=0) - pos.min(axis=0)
            s(self, "moment_of_inertia", self.mass * float(ext @ ext) / 12.0)
        else:
            s(
                self,
                "moment_of_inertia",
                _check("moment_of_inertia", self.moment_of_inertia, low=0.0, high=1e6),
            )
        r = self.robot.radii
        if self.wheel_inertia is None:
            j = 0.5 * DEFAULT_WHEEL_MASS * r**2
        else:
            raw = (
                np.atleast_1d(np.asarray(self.wheel_inertia, dtype=float))
                if not isinstance(self.wheel_inertia, (str, bytes, bool))
                else np.array([np.nan])
            )
            if (
                raw.ndim != 1
                or raw.size not in (1, self.robot.n_wheels)
                or not np.all(np.isfinite(raw))
                or np.any(raw < 0)
                or np.any(raw > 1e3)
            ):
                raise ConfigError(
                    f"wheel_inertia: must be one number or {self.robot.n_wheels} "
                    f"numbers >= 0 [kg m^2]"
                )
            j = np.broadcast_to(raw, (self.robot.n_wheels,)).astype(float)
        s(self, "wheel_inertia", readonly(j, copy=True))
        s(
            self,
            "_normal",
            readonly(_normal_forces(pos, self.mass, self.com_offset, self.robot.name)),
        )

    # ------------------------------------------------------------------------- derived values
    @property
    def wheel_motor(self) -> DCMotor:
        """The motors of one wheel seen at the wheel: ``motor.with_count(k).with_gearing(G)``."""
        return self.motor.with_count(self.motors_per_wheel).with_gearing(self.gearing)

    @property
    def normal_forces(self) -> np.ndarray:
        """N_i [N], shape (n,): the weight shared by the wheels (see the module docstring)."""
        return self._normal

    @property
    def load_transfer(self) -> np.ndarray:
        """K·m·h, shape (n, 2) [kg·m]: N(a) = N_static − (K·m·h)·a for a centre-of-mass
        acceleration a = (a_x, a_y) [m/s²] in the body frame.  The moments of the inertial force
        −m·a at height h about the floor are carried by the wheels: ΣN_i = m·g and
        ΣN_i·(x_i, y_i) = m·(g·c − h·a); K is the least-norm solution's map of the moment rows,
        the same share as the static one (zero when ``com_height`` is 0)."""
        pos = self.robot.positions
        a = np.vstack([np.ones(len(pos)), pos[:, 0], pos[:, 1]])
        return np.linalg.pinv(a)[:, 1:] * (self.mass * self.com_height)

    def normal_forces_at(self, acceleration) -> np.ndarray:
        """N_i [N] with the centre of mass accelerating at ``acceleration`` (..., 2) [m/s²]
        (body frame), shape (..., n); negative entries mean a wheel would lift.

        Examples
        --------
        >>> from omnikin import presets
        >>> dt = Drivetrain(presets.four_mecanum(l1=0.3, l2=0.3, radius=0.0762),
        ...                 DCMotor.from_name("kraken-x60"), mass=55.0, gearing=6.75,
        ...                 com_height=0.3)
        >>> dt.robot.positions[:, 0].round(2).tolist()
        [0.3, -0.3, -0.3, 0.3]
        >>> dt.normal_forces_at([2.0, 0.0]).round(4).tolist()   # front wheels lighter
        [107.3414, 162.3414, 162.3414, 107.3414]
        """
        a = np.asarray(acceleration, dtype=float)
        return self._normal - a @ self.load_transfer.T

    @property
    def traction_torque(self) -> np.ndarray:
        """T_i = μ·N_i·r_i·cos β_i [N·m]: the largest transmitted torque before wheel i slips.

        A Swedish wheel's contact force is normal to its rollers' free direction, i.e. along
        (cos β, sin β) in the wheel frame; a torque w at the wheel needs the force
        w/(r·cos β) (docs/drivetrain.md)."""
        r = self.robot.radii
        cb = np.cos([w.beta for w in self.robot.wheels])
        return self.mu * self._normal * r * cb

    @property
    def wheel_free_speed(self) -> np.ndarray:
        """Wheel speed [rad/s] where the motors' shaft torque is zero at the battery's
        open-circuit voltage (no sag, no load), shape (n,): k_v(V₀ − R·I_free)/G."""
        m = self.motor
        w = m.k_v * (self.battery.voltage - m.R * m.free_current) / self.gearing
        return np.full(self.robot.n_wheels, max(w, 0.0))

    @property
    def rolling_torque(self) -> np.ndarray:
        """c_rr·N_i·r_i [N·m]: each wheel's rolling-resistance torque while it turns."""
        return self.rolling_resistance * self._normal * self.robot.radii

    # ------------------------------------------------------------------------- torque bounds
    def current_range(self, wheel_speeds, bus_voltage):
        """Per-motor current range (I_low, I_high) [A] at full reverse / forward duty within the
        current limit, for wheel speeds u (..., n) and bus voltage V_b (..., 1 or scalar)."""
        m = self.motor
        e = self.gearing * np.asarray(wheel_speeds, dtype=float) / m.k_v  # back-EMF [V]
        vb = np.asarray(bus_voltage, dtype=float)
        hi = (vb - e) / m.R
        lo = (-vb - e) / m.R
        lim = self.current_limit
        if lim is not None:
            if self.current_limit_kind == "stator":
                hi = np.minimum(hi, lim)
                lo = np.maximum(lo, -lim)
            else:  # battery current d·I ≤ lim: the duty that reaches it
                root = np.sqrt(e * e + 4.0 * vb * m.R * lim)
                d_hi = np.minimum((e + root) / (2.0 * vb), 1.0)
                d_lo = np.minimum((-e + root) / (2.0 * vb), 1.0)
                hi = np.minimum(hi, (d_hi * vb - e) / m.R)
                lo = np.maximum(lo, (-d_lo * vb - e) / m.R)
        return lo, hi

    def torque_bounds(self, wheel_speeds, bus_voltage) -> WheelBounds:
        """Each wheel's torque range [N·m] (``low`` at full reverse duty, ``high`` at full
        forward), within the current limit, at wheel speeds u [rad/s] and bus voltage [V]."""
        u = np.asarray(wheel_speeds, dtype=float)
        lo, hi = self.current_range(u, bus_voltage)
        m = self.motor
        gain = self.efficiency * self.gearing * self.motors_per_wheel * m.k_t
        f = m.free_current
        moving = u != 0.0
        high = np.where(moving, hi - f * np.sign(u), np.maximum(hi - f, 0.0))
        low = np.where(moving, lo - f * np.sign(u), np.minimum(lo + f, 0.0))
        return WheelBounds(gain * low, gain * high)

    def motor_currents(self, wheel_torques, wheel_speeds, bus_voltage):
        """(stator current, battery current) [A] of each motor that gives ``wheel_torques`` at
        ``wheel_speeds``, shapes (..., n).  The battery current is duty × stator current."""
        m = self.motor
        u = np.asarray(wheel_speeds, dtype=float)
        tau = np.asarray(wheel_torques, dtype=float)
        gain = self.efficiency * self.gearing * self.motors_per_wheel * m.k_t
        sgn = np.where(u != 0.0, np.sign(u), np.sign(tau))
        i = tau / gain + m.free_current * sgn
        v_motor = m.R * i + self.gearing * u / m.k_v
        return i, v_motor / np.asarray(bus_voltage, dtype=float) * i

    def battery_current(self, wheel_torques, wheel_speeds, bus_voltage):
        """Total battery current [A] of all motors, shape (...)."""
        _, supply = self.motor_currents(wheel_torques, wheel_speeds, bus_voltage)
        return self.motors_per_wheel * np.sum(supply, axis=-1)

    def __repr__(self) -> str:
        lim = (
            ""
            if self.current_limit is None
            else f", {self.current_limit:g} A {self.current_limit_kind} limit"
        )
        return (
            f"Drivetrain({self.robot!r}, {self.motors_per_wheel} x "
            f"{self.motor.name or 'motor'} per wheel, {self.gearing:g}:1, "
            f"{self.mass:g} kg, mu {self.mu:g}{lim})"
        )


def check_mass(name: str, value) -> float:
    """A robot mass [kg]: > 0 and at most :data:`MASS_ABSURD`; the message of a refused large
    value says what it would be in kg if it was typed in pounds."""
    m = number(name, value, low=0.0, error=ConfigError)
    kg = m * _LB
    if m > MASS_ABSURD:
        raise ConfigError(
            f"{name} = {m:g}: no wheeled robot of this kind weighs more than "
            f"{MASS_ABSURD:g} kg (masses are in kg; {m:g} lb would be "
            f"{kg:.4g} kg)"
        )
    if m > MASS_PLAUSIBLE:
        import warnings

        from ..errors import ImplausibleValueWarning

        warnings.warn(
            f"{name} = {m:g} kg is heavy for a robot of this kind; if it is in "
            f"pounds, write {name}: {kg:.4g} (kg)",
            ImplausibleValueWarning,
            stacklevel=3,
        )
    return m


def check_mu(name: str, value) -> float:
    """A friction coefficient in (0, 3]."""
    return number(name, value, low=0.0, high=3.0, high_open=False, error=ConfigError)


def _normal_forces(pos: np.ndarray, mass: float, com, label) -> np.ndarray:
    a = np.vstack([np.ones(len(pos)), pos[:, 0], pos[:, 1]])
    b = mass * GRAVITY * np.array([1.0, com[0], com[1]])
    n = np.linalg.lstsq(a, b, rcond=None)[0]
    if np.any(n < -1e-9 * mass * GRAVITY) or not np.allclose(
        a @ n, b, rtol=1e-9, atol=1e-9 * mass * GRAVITY
    ):
        raise ConfigError(
            f"com_offset = ({com[0]:g}, {com[1]:g}) m: the centre of mass lies "
            f"outside the wheels' support (a wheel would have to pull the floor)"
        )
    return np.maximum(n, 0.0)
