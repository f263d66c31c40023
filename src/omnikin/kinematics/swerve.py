"""Swerve drives: standard wheels on modules that steer about a vertical axis.

A swerve module i sits at (x_i, y_i) in the body frame {B}; its wheel (radius r_i) drives along
the module's steering angle a_i, measured counter-clockwise from the body x axis.  For a body
twist ξ = (v_x, v_y, ω) the contact point moves with the body velocity

    w_i = (v_x − ω·(y_i − c_y),  v_y + ω·(x_i − c_x))          [m/s, body axes]

(c the centre of rotation, WPILib's ``centerOfRotation``; (0, 0) by default), and a rolling,
non-slipping module must point along w_i and spin at u_i = |w_i| / r_i [rad/s].  Unlike an omni
or mecanum wheel, whose spin is a fixed linear function g_i·ξ of the twist (a fixed G_b), a
module's spin direction depends on its steering angle: the map ξ → (u_i, a_i) is not linear, but
the map ξ → w_i is (the 2n × 3 matrix :attr:`SwerveRobot.velocity_matrix`, two rows per module),
which is what forward kinematics inverts by least squares.

Mobility (Campion, Bastin & d'Andrea-Novel 1996): steered standard wheels add no-sideslip
constraints, so a swerve robot has degree of mobility δm = 1 and degree of steerability δs = 2
(type (1, 2), manoeuvrability δm + δs = 3): at any instant, with the modules where they point, it
can move in one way only (about the instantaneous centre of rotation its modules agree on), but
the modules can be steered to any such centre: *omnidirectional once the modules are steered*.

Units: module speeds are wheel spin in rad/s (WPILib's ``SwerveModuleState.speed`` is the
surface speed in m/s: r·u), angles in radians in (−π, π].

>>> robot = SwerveRobot.square(0.3, radius=0.05)
>>> states = robot.module_states([1.0, 0.0, 0.0])
>>> states.speeds.round(12).tolist(), states.angles.tolist()
([20.0, 20.0, 20.0, 20.0], [0.0, 0.0, 0.0, 0.0])
>>> robot.body_twist(states).round(12).tolist()
[1.0, 0.0, 0.0]
"""

from __future__ import annotations

import math
import struct
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._arrays import readonly
from .._checks import finite_angles, finite_array, number, show
from ..errors import GeometryError
from ..geometry import body_to_world, world_to_body
from .wheel import POSITION_LIMIT, RADIUS_RANGE

if TYPE_CHECKING:
    from typing_extensions import TypeIs  # typing.TypeIs from Python 3.13

__all__ = [
    "MAX_MODULES",
    "REST_SPEED",
    "Mobility",
    "ModuleRates",
    "ModuleStates",
    "SwerveModule",
    "SwerveRobot",
    "is_swerve",
]

#: A module whose contact moves slower than this [m/s] is at rest: it keeps its previous angle
#: (WPILib's threshold in ``toSwerveModuleStates``).
REST_SPEED = 1e-6
#: The most modules a swerve robot may have.
MAX_MODULES = 1024
#: The containers and number types the one-command fast path accepts (else: the general path).
_SEQUENCES = frozenset({list, tuple})
_new = object.__new__
_ENTRIES = frozenset({float, int})
#: Two module centres closer than this [m] are one place.
COINCIDENT_TOLERANCE = 1e-6


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to (−π, π] (elementwise; −π becomes π; angles inside stay bit for bit)."""
    a = np.asarray(a, dtype=float)
    w = np.pi - np.mod(np.pi - a, 2.0 * np.pi)
    w = np.where(w <= -np.pi, np.pi, w)
    return np.where((a > -np.pi) & (a <= np.pi), a, w)


@dataclass(frozen=True, slots=True)
class SwerveModule:
    """A swerve module: a standard wheel that steers about a vertical axis through its contact.

    Parameters
    ----------
    x, y : float
        Steering axis (and wheel contact) in the body frame [m] (x forward, y left).
    radius : float
        Wheel radius r [m], in :data:`omnikin.kinematics.wheel.RADIUS_RANGE`.
    steering_rate_limit : float or None
        Largest steering rate [rad/s], > 0; ``None``: not limited (the ideal plant then steers
        in one step).

    The steering axis passes through the contact point (no castor offset): with an offset the
    contact velocity would depend on the steering rate, which this model does not include.

    Examples
    --------
    >>> SwerveModule(0.3, 0.3, radius=0.05, steering_rate_limit=20.0).kind
    'swerve'
    """

    x: float
    y: float
    radius: float
    steering_rate_limit: float | None = None

    def __post_init__(self) -> None:
        for name in ("x", "y", "radius"):
            object.__setattr__(self, name, number(name, getattr(self, name), error=GeometryError))
        if self.radius <= 0.0:
            raise GeometryError(f"radius = {self.radius!r}: must be > 0 (metres)")
        if not RADIUS_RANGE[0] <= self.radius <= RADIUS_RANGE[1]:
            raise GeometryError(
                f"radius = {self.radius!r}: must lie between {RADIUS_RANGE[0]:g} "
                f"and {RADIUS_RANGE[1]:g} m"
            )
        for name in ("x", "y"):
            if abs(getattr(self, name)) > POSITION_LIMIT:
                raise GeometryError(
                    f"{name} = {getattr(self, name)!r}: must be at most "
                    f"{POSITION_LIMIT:g} m from the body origin"
                )
        if self.steering_rate_limit is not None:
            object.__setattr__(
                self,
                "steering_rate_limit",
                number(
                    "steering_rate_limit", self.steering_rate_limit, low=0.0, error=GeometryError
                ),
            )

    @property
    def kind(self) -> str:
        return "swerve"


@dataclass(frozen=True)
class ModuleStates:
    """Module states: wheel spin ``speeds`` [rad/s] (may be negative after a flip) and steering
    ``angles`` [rad] in (−π, π], one per module in the robot's order (shape (..., n))."""

    speeds: np.ndarray
    angles: np.ndarray

    def __post_init__(self) -> None:
        s = finite_array("speeds", self.speeds, None, "module")
        a = finite_array("angles", self.angles, None, "module")
        if s.shape != a.shape:
            raise GeometryError(
                f"speeds has shape {s.shape} and angles {a.shape}: expected one of each per module"
            )
        object.__setattr__(self, "speeds", readonly(s, copy=True))
        object.__setattr__(self, "angles", readonly(a, copy=True))

    @property
    def angles_deg(self) -> np.ndarray:
        return np.degrees(self.angles)

    def vectors(self, radii) -> np.ndarray:
        """The contact velocities r·u·(cos a, sin a) [m/s], shape (..., n, 2), body axes."""
        v = self.speeds * np.asarray(radii, dtype=float)
        return np.stack([v * np.cos(self.angles), v * np.sin(self.angles)], axis=-1)

    def to_list(self) -> list[dict]:
        """``[{"speed": rad/s, "angle_deg": deg}, ...]`` (one command; the CLI's JSON form)."""
        if self.speeds.ndim != 1:
            raise GeometryError("to_list: one set of module states expected (shape (n,))")
        return [
            {"speed": float(s), "angle_deg": float(math.degrees(a))}
            for s, a in zip(self.speeds, self.angles)
        ]


@dataclass(frozen=True)
class ModuleRates:
    """Second-order module kinematics for a twist and its rate (shape (..., n) per field).

    ``drive_accelerations`` [rad/s²]: d u_i / dt, the wheel's spin acceleration;
    ``steering_rates`` [rad/s]: d a_i / dt relative to the body; ``accelerations`` [m/s²],
    shape (..., n, 2): the contact point's acceleration in body axes (the world acceleration
    rotated into {B}, centripetal term included: WPILib's ``SwerveModuleAcceleration`` vector).
    """

    drive_accelerations: np.ndarray
    steering_rates: np.ndarray
    accelerations: np.ndarray


@dataclass(frozen=True)
class Mobility:
    """Campion's classification of a wheeled robot (δm degree of mobility, δs steerability)."""

    degree_of_mobility: int
    degree_of_steerability: int

    @property
    def degree_of_maneuverability(self) -> int:
        return self.degree_of_mobility + self.degree_of_steerability

    def describe(self) -> str:
        return (
            f"Campion type ({self.degree_of_mobility}, {self.degree_of_steerability}): degree "
            f"of mobility {self.degree_of_mobility}, steerability "
            f"{self.degree_of_steerability}, manoeuvrability "
            f"{self.degree_of_maneuverability}: omnidirectional once the modules are steered"
        )


def _one_command_kernel(modules):
    """A plain-Python function twist → array (u_1 … u_n, a_1 … a_n) for these modules, with their
    positions and 1/r written in as exact float literals (``repr`` round-trips), or ``None`` when
    ``twist`` is not three finite plain numbers.  The source is built from fixed text and the
    reprs of finite floats only.  An angle of −π is returned as π (angles in (−π, π]); a module slower than REST_SPEED at the contact gets angle 0 (the
    fast path runs only without previous angles)."""
    lines = [
        "def kernel(twist):",
        "    if len(twist) != 3:",
        "        return None",
        "    vx, vy, w = twist",
        "    if type(vx) not in _E or type(vy) not in _E or type(w) not in _E:",
        "        return None",
        "    t = vx + vy + w",
        "    if t - t != 0.0:",
        "        return None",
    ]
    speeds, angles = [], []
    for i, m in enumerate(modules):
        x, y, k = (f"({float(v)!r})" for v in (m.x, m.y, 1.0 / m.radius))
        lines += [
            f"    cx{i} = vx - w * {y}",
            f"    cy{i} = vy + w * {x}",
            f"    v{i} = _hypot(cx{i}, cy{i})",
            f"    a{i} = _atan2(cy{i}, cx{i}) if v{i} > {REST_SPEED!r} else 0.0",
            f"    if a{i} == _MPI:",
            f"        a{i} = _PI",
        ]
        speeds.append(f"v{i} * {k}")
        angles.append(f"a{i}")
    # a read-only float64 array straight from the packed bytes (no copy, no flag to set)
    lines.append(f"    return _frombuffer(_pack({', '.join(speeds + angles)}))")
    namespace = {
        "_hypot": math.hypot,
        "_atan2": math.atan2,
        "_frombuffer": np.frombuffer,
        "_pack": struct.Struct(f"={2 * len(modules)}d").pack,
        "_E": _ENTRIES,
        "_PI": math.pi,
        "_MPI": -math.pi,
    }
    exec(compile("\n".join(lines), "<omnikin.kinematics.swerve.kernel>", "exec"), namespace)
    return namespace["kernel"]


def is_swerve(robot: object) -> TypeIs[SwerveRobot]:
    """Whether ``robot`` is a :class:`SwerveRobot`."""
    return isinstance(robot, SwerveRobot)


class SwerveRobot:
    """A robot of n ≥ 2 swerve modules in any layout (see the module documentation).

    Everything that does not depend on the twist is computed once here: the 2n × 3 matrix A
    (:attr:`velocity_matrix`, rows (1, 0, −y_i) and (0, 1, x_i)) that maps the body twist to the
    stacked contact velocities, and its least-squares pseudo-inverse A† (forward kinematics).

    Raises
    ------
    GeometryError
        Fewer than two modules, two modules at one place, or more than :data:`MAX_MODULES`.

    Examples
    --------
    >>> robot = SwerveRobot.square(0.3, radius=0.05)
    >>> robot.module_states([0.0, 0.0, 1.0]).angles_deg.round(9).tolist()   # spin in place
    [135.0, 45.0, -135.0, -45.0]
    """

    __slots__ = (
        "__weakref__",
        "_a",
        "_a_pinv",
        "_fast_rows",
        "_fast_tuple",
        "_modules",
        "_n",
        "_name",
    )

    def __init__(self, modules: Iterable[SwerveModule], *, name: str | None = None) -> None:
        modules = tuple(modules)
        if len(modules) > MAX_MODULES:
            raise GeometryError(
                f"a swerve robot of {len(modules)} modules: at most {MAX_MODULES} are accepted"
            )
        for i, m in enumerate(modules):
            if not isinstance(m, SwerveModule):
                raise GeometryError(
                    f"modules[{i}] = {show(m)}: must be an omnikin.kinematics.swerve.SwerveModule"
                )
        if len(modules) < 2:
            raise GeometryError(
                f"a swerve robot needs at least 2 modules (one module cannot "
                f"resist a rotation about its own axis); got {len(modules)}"
            )
        pos = np.array([(m.x, m.y) for m in modules])
        d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1)
        i, j = np.nonzero(np.triu(d < COINCIDENT_TOLERANCE, k=1))
        if i.size:
            a, b = int(i[0]), int(j[0])
            raise GeometryError(
                f"modules M{a + 1} and M{b + 1} are both at ({pos[a, 0]:.6g}, {pos[a, 1]:.6g}) "
                f"m: two modules cannot occupy one place"
            )
        if name is not None and not isinstance(name, str):
            raise GeometryError(f"name = {show(name)}: must be a string")
        self._modules = modules
        self._name = name
        self._a = readonly(self._matrix(pos))
        self._a_pinv = readonly(np.linalg.pinv(self._a))
        self._fast_rows = None  # the one-command kernel, built on first use
        self._fast_tuple = None  # module_states_tuple's kernel (kinematics/swerve_fast.py)
        self._n = len(modules)

    @staticmethod
    def _matrix(rel: np.ndarray) -> np.ndarray:
        n = rel.shape[0]
        a = np.zeros((2 * n, 3))
        a[0::2, 0] = 1.0
        a[1::2, 1] = 1.0
        a[0::2, 2] = -rel[:, 1]
        a[1::2, 2] = rel[:, 0]
        return a

    @classmethod
    def square(
        cls,
        half_side: float,
        radius: float,
        *,
        steering_rate_limit: float | None = None,
        name: str | None = None,
    ) -> SwerveRobot:
        """Four modules at (±h, ±h) in WPILib's usual order FL, FR, RL, RR."""
        h = half_side
        return cls(
            [
                SwerveModule(x, y, radius, steering_rate_limit)
                for x, y in ((h, h), (h, -h), (-h, h), (-h, -h))
            ],
            name=name,
        )

    # ----------------------------------------------------------------------------- description
    @property
    def modules(self) -> tuple[SwerveModule, ...]:
        return self._modules

    @property
    def wheels(self) -> tuple[SwerveModule, ...]:
        """The modules (the name every robot kind shares)."""
        return self._modules

    @property
    def name(self) -> str | None:
        return self._name

    @property
    def kind(self) -> str:
        return "swerve"

    @property
    def n_modules(self) -> int:
        return len(self._modules)

    @property
    def n_wheels(self) -> int:
        return len(self._modules)

    @property
    def radii(self) -> np.ndarray:
        return np.array([m.radius for m in self._modules])

    @property
    def positions(self) -> np.ndarray:
        """Module centres (x_i, y_i) [m], shape (n, 2)."""
        return np.array([(m.x, m.y) for m in self._modules])

    @property
    def steering_rate_limits(self) -> np.ndarray:
        """Per-module steering rate limit [rad/s] (``inf`` where none is given)."""
        return np.array(
            [
                math.inf if m.steering_rate_limit is None else m.steering_rate_limit
                for m in self._modules
            ]
        )

    @property
    def characteristic_length(self) -> float:
        """RMS distance of the module centres from the body origin [m]."""
        return float(np.sqrt(np.mean(np.sum(self.positions**2, axis=1))))

    @property
    def velocity_matrix(self) -> np.ndarray:
        """A, shape (2n, 3): (w_1x, w_1y, w_2x, ...) = A·(v_x, v_y, ω) [m/s].  Read-only."""
        return self._a

    @property
    def velocity_pseudo_inverse(self) -> np.ndarray:
        """A†, shape (3, 2n): the least-squares body twist from stacked contact velocities."""
        return self._a_pinv

    @property
    def mobility(self) -> Mobility:
        """Campion's degrees: δm = 3 − rank C1(β) = 1 and δs = 2 for any n ≥ 2 modules at
        distinct places (two no-sideslip rows of independent modules have rank 2)."""
        return Mobility(1, 2)

    # ------------------------------------------------------------------------------ kinematics
    def _rel(self, center) -> np.ndarray:
        pos = self.positions
        if center is None:
            return pos
        c = finite_array("center", center, 2, "coordinate (x, y) [m]")
        if c.shape != (2,):
            raise GeometryError(f"center has shape {c.shape}: expected one (x, y) point [m]")
        return pos - c

    def module_velocities(self, twist, *, center=None) -> np.ndarray:
        """Contact velocities w_i [m/s] in body axes for a body twist, shape (..., n, 2).

        ``center``: the centre of rotation (x, y) [m] in the body frame (WPILib's
        ``centerOfRotation``): the twist's ω turns the robot about it and (v_x, v_y) is that
        point's velocity.
        """
        xi = finite_array("twist", twist, 3, "body twist component (v_x, v_y, ω)")
        rel = self._rel(center)
        vx, vy, w = xi[..., 0, None], xi[..., 1, None], xi[..., 2, None]
        return np.stack([vx - w * rel[:, 1], vy + w * rel[:, 0]], axis=-1)

    def module_states(
        self,
        twist,
        *,
        theta=None,
        center=None,
        previous_angles=None,
        rest_speed: float = REST_SPEED,
    ) -> ModuleStates:
        """Module states (spin [rad/s] ≥ 0, angle in (−π, π]) for a twist.

        Parameters
        ----------
        twist : array_like, shape (3,) or (..., 3)
            Body twist (v_x, v_y, ω) [m/s, m/s, rad/s]; with ``theta`` world rates (ẋ, ẏ, θ̇).
        theta : float, optional
            Heading [rad]: ``twist`` is then a world-frame velocity, rotated into {B}.
        center : (float, float), optional
            Centre of rotation in {B} [m] (default the body origin).
        previous_angles : array_like, shape (n,), optional
            Each module's angle now [rad] (default 0: unsteered).  A module whose contact moves
            slower than ``rest_speed`` [m/s] keeps it (a module never swings round to point
            nowhere: allwpilib #7175).

        Returns
        -------
        ModuleStates

        Examples
        --------
        >>> robot = SwerveRobot.square(0.3, radius=0.05)
        >>> s = robot.module_states([0.0, 1.0, 0.0])
        >>> s.speeds.round(12).tolist(), s.angles_deg.tolist()
        ([20.0, 20.0, 20.0, 20.0], [90.0, 90.0, 90.0, 90.0])
        """
        if (
            type(twist) in _SEQUENCES
            and theta is None
            and center is None
            and previous_angles is None
            and rest_speed == REST_SPEED
        ):
            fast = self._one_command(twist)
            if fast is not None:
                return fast
        xi = finite_array("twist", twist, 3, "body twist component (v_x, v_y, ω)")
        if theta is not None:
            xi = world_to_body(xi, finite_angles("theta", theta))
        w = self.module_velocities(xi, center=center)
        surface = np.hypot(w[..., 0], w[..., 1])
        prev = (
            np.zeros(self.n_modules)
            if previous_angles is None
            else finite_array("previous_angles", previous_angles, self.n_modules, "module")
        )
        angles = _wrap(np.arctan2(w[..., 1], w[..., 0]))
        moving = surface > rest_speed
        angles = np.where(moving, angles, _wrap(prev))
        return ModuleStates(surface / self.radii, angles)

    def module_states_tuple(
        self, vx: float, vy: float, omega: float, previous_angles=None
    ) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The control-loop form of :meth:`module_states`: one body twist as three numbers in,
        ``(speeds, angles)`` out — two tuples of n floats, no array made.

        Meant for a robot program's loop (robotpy's ``robotPeriodic``, 50–250 times a second):
        faster than robotpy-wpimath's ``toSwerveModuleStates`` (``python
        benchmarks/bench_swerve.py``).  The inputs are checked (plain real and finite numbers;
        else :meth:`module_states`' error); the arithmetic is :meth:`module_states`'.

        Parameters
        ----------
        vx, vy : float
            Body velocity (v_x, v_y) [m/s].
        omega : float
            Rotation rate ω [rad/s].
        previous_angles : tuple or list of float, optional
            Each module's angle now [rad]; a module at rest keeps it (default: 0).

        Returns
        -------
        speeds : tuple of float
            Wheel spin |w_i|/r_i ≥ 0 [rad/s], in the robot's module order.
        angles : tuple of float
            Module angles [rad] in (−π, π].

        Raises
        ------
        GeometryError
            An input that is not a finite real number, or previous angles of the wrong size.

        Examples
        --------
        >>> robot = SwerveRobot.square(0.3, radius=0.05)
        >>> speeds, angles = robot.module_states_tuple(0.0, 1.0, 0.0)
        >>> [round(s, 9) for s in speeds], [round(math.degrees(a), 9) for a in angles]
        ([20.0, 20.0, 20.0, 20.0], [90.0, 90.0, 90.0, 90.0])
        >>> robot.module_states_tuple(0.0, 0.0, 0.0, (0.5, 0.5, -1.0, 1.0))[1]   # at rest: kept
        (0.5, 0.5, -1.0, 1.0)
        """
        f = self._fast_tuple
        if f is None:
            from .swerve_fast import tuple_module_states

            f = self._fast_tuple = tuple_module_states(self._modules, REST_SPEED)
        out = f(vx, vy, omega, previous_angles)
        if out is None:  # the general path: its checks and errors
            s = self.module_states(
                [vx, vy, omega],
                previous_angles=None if previous_angles is None else list(previous_angles),
            )
            return tuple(s.speeds.tolist()), tuple(s.angles.tolist())
        return out

    def _one_command(self, twist) -> ModuleStates | None:
        """The fast path of :meth:`module_states` for one body twist given as a list or tuple
        of three plain numbers (a robot program's call per cycle): the same arithmetic in scalar
        ``math`` (code generated once per robot with the module positions as float literals),
        checked against the general path in the tests; ``None`` for anything else."""
        kernel = self._fast_rows
        if kernel is None:
            kernel = self._fast_rows = _one_command_kernel(self._modules)
        flat = kernel(twist)
        if flat is None:
            return None
        out = _new(ModuleStates)
        d = out.__dict__
        d["speeds"] = flat[: self._n]
        d["angles"] = flat[self._n :]
        return out

    def body_twist(self, states: ModuleStates) -> np.ndarray:
        """Least-squares body twist A†·w (2 equations per module) for module states."""
        return self._stacked(states) @ self._a_pinv.T

    def world_velocity(self, states: ModuleStates, theta) -> np.ndarray:
        """World-frame rates (ẋ, ẏ, θ̇) of the least-squares body twist at heading θ."""
        return body_to_world(self.body_twist(states), theta)

    def residual(self, states: ModuleStates) -> np.ndarray:
        """w − A·A†·w, shape (..., n, 2) [m/s]: the part of the modules' contact velocities no
        rigid motion explains (slip, a module pointing the wrong way).  Zero to rounding for
        consistent states; with 2n ≥ 4 equations for 3 unknowns every swerve robot can see
        slip, even one of two modules."""
        w = self._stacked(states)
        r = w - (w @ self._a_pinv.T) @ self._a.T
        return r.reshape(w.shape[:-1] + (self.n_modules, 2))

    def _stacked(self, states: ModuleStates) -> np.ndarray:
        if not isinstance(states, ModuleStates):
            raise GeometryError(
                f"states = {show(states)}: must be omnikin.kinematics.swerve.ModuleStates"
            )
        if states.speeds.shape[-1:] != (self.n_modules,):
            raise GeometryError(
                f"module states have shape {states.speeds.shape}: the robot has "
                f"{self.n_modules} modules"
            )
        v = states.vectors(self.radii)
        return v.reshape(v.shape[:-2] + (2 * self.n_modules,))

    def module_rates(
        self, twist, twist_rate, *, center=None, rest_speed: float = REST_SPEED
    ) -> ModuleRates:
        """Second-order kinematics: wheel spin accelerations and steering rates.

        ``twist`` = (v_x, v_y, ω) and ``twist_rate`` = (v̇_x, v̇_y, ω̇), the time derivative of
        the body twist's components [m/s², m/s², rad/s²].  The contact velocity in body axes is
        w = v + ω·J·p (J the 90° rotation) so ẇ = v̇ + ω̇·J·p, and

        * spin acceleration u̇ = (ŵ·ẇ) / r  [rad/s²],
        * steering rate ȧ = (w × ẇ) / |w|²  [rad/s] (relative to the body),
        * contact acceleration in body axes ẇ + ω·J·w = v̇ + ω·J·v + ω̇·J·p − ω²·p [m/s²]
          (WPILib's second-order form, whose chassis acceleration is a = v̇ + ω·J·v).

        A module at rest (|w| ≤ ``rest_speed``) has no defined direction: its steering rate is 0
        and its spin acceleration |ẇ|/r (it must first point along ẇ).
        """
        xi = finite_array("twist", twist, 3, "body twist component (v_x, v_y, ω)")
        dxi = finite_array("twist_rate", twist_rate, 3, "body twist rate (v̇_x, v̇_y, ω̇)")
        rel = self._rel(center)
        w = self.module_velocities(xi, center=center)
        dx, dy, dw = dxi[..., 0, None], dxi[..., 1, None], dxi[..., 2, None]
        dwv = np.stack([dx - dw * rel[:, 1], dy + dw * rel[:, 0]], axis=-1)
        speed = np.hypot(w[..., 0], w[..., 1])
        moving = speed > rest_speed
        safe = np.where(moving, speed, 1.0)
        along = (w[..., 0] * dwv[..., 0] + w[..., 1] * dwv[..., 1]) / safe
        cross = (w[..., 0] * dwv[..., 1] - w[..., 1] * dwv[..., 0]) / (safe * safe)
        drive = np.where(moving, along, np.hypot(dwv[..., 0], dwv[..., 1])) / self.radii
        steer = np.where(moving, cross, 0.0)
        om = xi[..., 2, None]
        acc = np.stack([dwv[..., 0] - om * w[..., 1], dwv[..., 1] + om * w[..., 0]], axis=-1)
        return ModuleRates(
            readonly(drive, copy=True), readonly(steer, copy=True), readonly(acc, copy=True)
        )

    def chassis_acceleration(self, accelerations, *, center=None) -> np.ndarray:
        """Least-squares chassis acceleration (a_x, a_y, α) from module contact accelerations
        [m/s²] in body axes, shape (..., n, 2): WPILib's ``toChassisAccelerations``, which solves
        the 2n equations A_i = a + α·J·p_i − ω²·p_i for (a_x, a_y, ω², α) and reports a and α
        (a = v̇ + ω·J·v, the origin's acceleration in body axes; see :meth:`module_rates`)."""
        acc = finite_array("accelerations", accelerations, 2, "component (x, y) [m/s²]")
        if acc.shape[-2:] != (self.n_modules, 2):
            raise GeometryError(
                f"accelerations has shape {acc.shape}: expected (..., "
                f"{self.n_modules}, 2), one (x, y) per module"
            )
        rel = self._rel(center)
        m = np.zeros((2 * self.n_modules, 4))
        m[0::2, 0] = 1.0
        m[1::2, 1] = 1.0
        m[0::2, 2], m[0::2, 3] = -rel[:, 0], -rel[:, 1]
        m[1::2, 2], m[1::2, 3] = -rel[:, 1], rel[:, 0]
        sol = acc.reshape(acc.shape[:-2] + (-1,)) @ np.linalg.pinv(m).T
        return sol[..., [0, 1, 3]]

    def shifted(self, center) -> SwerveRobot:
        """The same robot with its body origin moved to ``center`` (x, y) [m]."""
        c = finite_array("center", center, 2, "coordinate (x, y) [m]")
        return SwerveRobot(
            [
                SwerveModule(m.x - float(c[0]), m.y - float(c[1]), m.radius, m.steering_rate_limit)
                for m in self._modules
            ],
            name=self._name,
        )

    # ------------------------------------------------------------------------------ dunder
    def __eq__(self, other: object) -> bool:
        return isinstance(other, SwerveRobot) and self._modules == other._modules

    def __hash__(self) -> int:
        return hash(self._modules)

    def __repr__(self) -> str:
        label = "" if self._name is None else f"{self._name!r}, "
        return f"SwerveRobot({label}{self.n_modules} modules)"
