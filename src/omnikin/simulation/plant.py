"""The paper's ideal plant (Sec IV: the internal robot controller realises the wheel speeds, and
the body moves with the least-squares twist ẋ = G†u of Eq.28) and its integrators."""

from __future__ import annotations

import math

import numpy as np

from dataclasses import dataclass

from .._checks import number, show
from ..errors import SimulationError
from ..geometry import body_to_world, integrate_body_twist

__all__ = ["INTEGRATORS", "step_pose", "MotorLag", "IdealPlant", "SlipEvent", "PlantImperfections"]

#: ``"euler"``: x_{k+1} = x_k + dt·G(θ_k)†u_k (the paper's).  ``"exact"``: zero-order hold — the
#: wheel speeds, hence the body twist G_b†u, are constant over the step, and the pose follows the
#: SE(2) exponential exactly.
INTEGRATORS = ("exact", "euler")


def _step_one(pose: np.ndarray, twist: np.ndarray, dt: float, exact: bool) -> np.ndarray:
    """:func:`step_pose` for a single pose, in scalar arithmetic (the same formulas as
    :func:`omnikin.geometry.se2_exp`, without the array overhead of one-element calls)."""
    x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
    vx, vy, w = float(twist[0]) * dt, float(twist[1]) * dt, float(twist[2])
    phi = w * dt
    if exact:
        if abs(phi) < 1e-4:
            p2 = phi * phi
            a = 1.0 - p2 / 6.0 + p2 * p2 / 120.0
            b = phi / 2.0 - phi * p2 / 24.0 + phi * p2 * p2 / 720.0
        else:
            a = math.sin(phi) / phi
            b = 2.0 * math.sin(0.5 * phi) ** 2 / phi
        vx, vy = a * vx - b * vy, b * vx + a * vy
    c, s = math.cos(th), math.sin(th)
    return np.array([x + (c * vx - s * vy), y + (s * vx + c * vy), th + phi])


def step_pose(pose, body_twist, dt: float, integrator: str) -> np.ndarray:
    """Pose after one step of ``dt`` with the body twist (v_x, v_y, ω) held constant."""
    if integrator in INTEGRATORS and np.ndim(pose) == 1 and np.ndim(body_twist) == 1:
        return _step_one(pose, body_twist, dt, integrator == "exact")
    if integrator == "exact":
        return integrate_body_twist(pose, body_twist, dt)
    if integrator == "euler":
        p = np.asarray(pose, dtype=float)
        return p + dt * body_to_world(body_twist, p[..., 2])
    raise SimulationError(
        f"integrator = {show(integrator)}: must be one of {', '.join(INTEGRATORS)}"
    )


class MotorLag:
    """First-order wheel-motor response τ·u̇_a = u − u_a, discretised exactly for a command held
    over each step: u_a ← u_a + (1 − e^{−dt/τ})(u − u_a).  The plant then uses u_a over the step."""

    __slots__ = ("blend",)

    def __init__(self, time_constant: float, dt: float) -> None:
        if not (math.isfinite(time_constant) and time_constant > 0):
            raise SimulationError(
                f"motor_time_constant = {show(time_constant)}: must be a finite "
                f"number > 0 [s] (or None for an ideal motor)"
            )
        self.blend = -math.expm1(-dt / time_constant)

    def __call__(self, actual: np.ndarray, command: np.ndarray) -> np.ndarray:
        return actual + self.blend * (command - actual)


@dataclass(frozen=True)
class SlipEvent:
    """An injected slip: from ``start`` for ``duration`` seconds wheel ``wheel`` (1-based, the
    robot's order) spins at its command while its contact moves the floor at only
    (1 − ``fraction``) of that speed (``fraction`` = 0.1: a 10 % slip; negative: the wheel skids,
    its contact moving faster than it spins).

    >>> SlipEvent(wheel=2, start=1.0, duration=0.5, fraction=0.2).active(1.2)
    True
    """

    wheel: int
    start: float
    duration: float
    fraction: float

    def __post_init__(self) -> None:
        if (
            isinstance(self.wheel, bool)
            or not isinstance(self.wheel, (int, np.integer))
            or self.wheel < 1
        ):
            raise SimulationError(
                f"slip.events.wheel = {show(self.wheel)}: must be a wheel number >= 1"
            )
        object.__setattr__(self, "wheel", int(self.wheel))
        object.__setattr__(
            self, "start", number("slip.events.start", self.start, low=0.0, low_open=False)
        )
        object.__setattr__(self, "duration", number("slip.events.duration", self.duration, low=0.0))
        fraction = number(
            "slip.events.fraction",
            self.fraction,
            low=-1.0,
            high=1.0,
            low_open=False,
            high_open=False,
        )
        if fraction == 0.0:
            raise SimulationError(
                "slip.events.fraction = 0: must be non-zero (a fraction of "
                "the wheel's speed, in [-1, 1])"
            )
        object.__setattr__(self, "fraction", fraction)

    def active(self, t: float) -> bool:
        """Whether the slip acts over the step starting at ``t``."""
        return self.start <= t < self.start + self.duration


@dataclass(frozen=True)
class PlantImperfections:
    """What the ideal plant gets wrong on purpose: slip and late commands.

    Parameters
    ----------
    slip_events : tuple of SlipEvent
        Injected slips.
    traction_limit : float or tuple of n floats or None
        Largest change of a wheel's ground speed per second [rad/s²]: a wheel commanded to
        change faster spins up (or down) ahead of its contact, which follows at the limit.
    latency_steps : int
        Whole control steps between a command and the plant acting on it (zeros before).

    A wheel that slips spins at its command (the encoder reads it); the body moves with the
    least-squares twist G_b†·g of the contacts' ground speeds g (Eq.28), and the wheels that
    grip roll with the body (their spin is G_b·ξ).  Without imperfections the spins are the
    command (for a command a rigid motion explains), as in the paper.
    """

    slip_events: tuple = ()
    traction_limit: float | tuple | None = None
    latency_steps: int = 0

    def __post_init__(self) -> None:
        events = tuple(self.slip_events)
        for e in events:
            if not isinstance(e, SlipEvent):
                raise SimulationError(
                    f"slip_events: {show(e)} is not an omnikin.simulation.plant.SlipEvent"
                )
        object.__setattr__(self, "slip_events", events)
        tl = self.traction_limit
        if tl is not None:
            if isinstance(tl, (int, float)) or np.ndim(tl) == 0:
                tl = number("slip.traction_limit", tl, low=0.0)
            else:
                tl = tuple(
                    number(f"slip.traction_limit[{i}]", v, low=0.0) for i, v in enumerate(tl)
                )
            object.__setattr__(self, "traction_limit", tl)
        lat = self.latency_steps
        if isinstance(lat, bool) or not isinstance(lat, (int, np.integer)) or lat < 0:
            raise SimulationError(
                f"latency = {show(lat)}: must be a whole number of control steps >= 0"
            )
        object.__setattr__(self, "latency_steps", int(lat))

    def check(self, n_wheels: int) -> None:
        """Refuse wheel numbers and traction limits that do not fit a robot of ``n_wheels``."""
        for e in self.slip_events:
            if e.wheel > n_wheels:
                raise SimulationError(
                    f"slip.events.wheel = {e.wheel}: the robot has {n_wheels} wheels"
                )
        tl = self.traction_limit
        if isinstance(tl, tuple) and len(tl) != n_wheels:
            raise SimulationError(
                f"slip.traction_limit has {len(tl)} entries: expected one "
                f"per wheel ({n_wheels}) or a single number"
            )


class IdealPlant:
    """The paper's ideal plant as the closed loop drives it (see
    :class:`omnikin.simulation.loop.Plant`): the wheels realise the command (through the
    optional first-order motor lag), and the body moves with the least-squares twist G_b†u
    (Eq.28) held over the step, integrated with ``integrator``.

    >>> import numpy as np
    >>> from omnikin import presets
    >>> robot = presets.four_mecanum()
    >>> plant = IdealPlant(robot, (0.0, 0.0, 0.0), dt=0.1)
    >>> plant.apply(robot.wheel_speeds([1.0, 0.0, 0.0], 0.0))
    >>> plant.pose().round(12)
    array([0.1, 0. , 0. ])
    """

    __slots__ = (
        "_pinv",
        "_x",
        "_exact",
        "_dt",
        "_lag",
        "_u",
        "_gb",
        "_phi",
        "_imp",
        "_queue",
        "_t",
        "_ground",
    )

    @classmethod
    def from_settings(cls, robot, pose, settings, *, imperfections=None) -> IdealPlant:
        """The plant of a run with ``settings`` (a :class:`~omnikin.RunSettings`: its dt,
        integrator and motor time constant)."""
        return cls(
            robot,
            pose,
            dt=settings.dt,
            integrator=settings.integrator,
            motor_time_constant=settings.motor_time_constant,
            imperfections=imperfections,
        )

    def __init__(
        self,
        robot,
        pose,
        *,
        dt: float,
        integrator: str = "exact",
        motor_time_constant: float | None = None,
        imperfections: PlantImperfections | None = None,
    ) -> None:
        if integrator not in INTEGRATORS:
            raise SimulationError(
                f"integrator = {show(integrator)}: must be one of {', '.join(INTEGRATORS)}"
            )
        self._pinv = robot.body_pseudo_inverse
        self._x = np.array(pose, dtype=float)
        self._exact = integrator == "exact"
        self._dt = float(dt)
        self._lag = None if motor_time_constant is None else MotorLag(motor_time_constant, dt)
        self._u = np.zeros(self._pinv.shape[1])
        self._gb = robot.body_jacobian
        self._phi = np.zeros(robot.n_wheels)
        if imperfections is not None:
            if not isinstance(imperfections, PlantImperfections):
                raise SimulationError(
                    f"imperfections = {show(imperfections)}: must be an "
                    f"omnikin.simulation.plant.PlantImperfections"
                )
            imperfections.check(robot.n_wheels)
            if not (
                imperfections.slip_events
                or imperfections.traction_limit is not None
                or imperfections.latency_steps
            ):
                imperfections = None
        self._imp = imperfections
        lat = 0 if imperfections is None else imperfections.latency_steps
        self._queue = [np.zeros(robot.n_wheels) for _ in range(lat)]
        self._t = 0.0
        self._ground = np.zeros(robot.n_wheels)

    def wheel_angles(self) -> np.ndarray:
        """The hub angles φ_i [rad] turned since the start (what an encoder counts)."""
        return self._phi.copy()

    def pose(self) -> np.ndarray:
        """The pose x_k (x, y, θ) [m, m, rad], θ continuous."""
        return self._x

    def apply(self, wheel_speeds) -> None:
        """Hold the wheel command u_k [rad/s] over one step: x_{k+1}."""
        imp = self._imp
        if imp is not None and imp.latency_steps:
            self._queue.append(np.array(wheel_speeds, dtype=float))
            wheel_speeds = self._queue.pop(0)
        if self._lag is not None:
            self._u = self._lag(self._u, wheel_speeds)
            wheel_speeds = self._u
        if imp is None:
            twist = self._pinv @ wheel_speeds
            self._phi = self._phi + self._dt * wheel_speeds
        else:
            twist = self._slipping_step(np.asarray(wheel_speeds, dtype=float))
        self._x = _step_one(self._x, twist, self._dt, self._exact)
        self._t += self._dt

    def _slipping_step(self, spin: np.ndarray) -> np.ndarray:
        """Ground speeds g, body twist G_b†g, and the spins the encoders see (see
        :class:`PlantImperfections`); returns the body twist."""
        imp, t = self._imp, self._t
        assert imp is not None  # apply() steps here only with imperfections
        ground = spin.copy()
        slipping = np.zeros(spin.size, dtype=bool)
        if imp.traction_limit is not None:
            step = np.asarray(imp.traction_limit, dtype=float) * self._dt
            ground = np.clip(ground, self._ground - step, self._ground + step)
            slipping |= ground != spin
        for e in imp.slip_events:
            if e.active(t):
                ground[e.wheel - 1] *= 1.0 - e.fraction
                slipping[e.wheel - 1] = True
        twist = self._pinv @ ground
        rolling = self._gb @ twist
        self._ground = rolling
        self._phi = self._phi + self._dt * np.where(slipping, spin, rolling)
        return twist
