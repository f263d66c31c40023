"""A roller-level MuJoCo model of any :class:`~omnikin.Robot`, generated as MJCF text.

Geometry (paper Fig.4, one wheel, in its hub frame: x = drive direction α_i, y = axle, z up):

* the hub turns on a hinge about its axle y, the wheel frame's y axis, perpendicular to α_i in
  the plane; positive spin drives the wheel centre along +x (u_i > 0 along α_i, as in Eq.21);
* N passive rollers sit on a circle of radius ρ = (1 − k)·r_i about the axle (k =
  ``roller_radius_ratio``), roller j centred at the angle φ_j = −π/2 + 2πj/N (roller 0 at the
  bottom);
* roller j turns freely about the axis c_j = cos β_i · t_j + sin β_i · y, with t_j the rim tangent
  at φ_j (t = +x at the bottom).  Where a roller touches the floor its axis is then
  (cos β_i, sin β_i) in the wheel frame and the contact slides freely along the axis turned by
  +90°, s = (−sin β_i, cos β_i) = the wheel frame's y axis turned by β_i.  Requiring the hub's
  contact-point slip (v_x − r·u, v_y) to lie along s gives r·u = v_x + tan β_i · v_y: Eq.19–21.
  β = 0 (omni): the roller axis is the rim tangent; β = ±45° (mecanum): ±45° from it;
* each roller is a spheroid (ellipsoid with semi-axes b, b along its radial directions and a along
  c) with b = k·r_i and a² = b² + ρ·b / cos²β_i.  Its lowest point then lies r_i below the axle
  when the roller is centred under it and stays within ρ(1 + ρ/b)γ⁴/8 of it when the hub has
  turned by γ (|γ| ≤ π/N) — the rollers' outline follows the wheel's cylinder of radius r_i, so the
  rolling radius is r_i, not the larger radius a row of capsules would give.  Only rollers collide,
  and only with the floor (contype 2 / conaffinity 1 against the floor's 1 / 1).

The chassis is one free body: ``chassis_mass`` at the centroid of the wheel centres (at axle
height), with the inertia of a uniform box spanning the wheel footprint and 0.05 m thick.  Each
wheel weighs ``wheel_mass``: half in the hub (a disc of radius ρ), half shared by its rollers
(solid spheroids).  A velocity actuator per hub applies τ = k_v(u_cmd − u) with no control or force
limit; traction is limited only by friction.

Solver settings (see ``docs/physics.md`` for the measurements behind them): ``implicitfast``
integration (the actuator damping k_v is integrated implicitly, so a stiff speed loop is stable
at a 2 ms step), Newton solver with a sparse Jacobian, elliptic friction cones, condim 3
(sliding friction only), contact solref (2·timestep, 1) and solimp (0.95, 0.99, 0.001), and a
reflected motor inertia of 0.01 kg m² on every hub (``hub_armature``; a bare hub is so light that
the implicit damping h·k_v dwarfs it, and the chassis then runs ahead of changing commands).

mujoco is imported only by :func:`compile_model` / :func:`load_model`, never by ``import omnikin``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, TypedDict

import numpy as np
import numpy.typing as npt

from .._checks import number as _number, describe, show
from ..errors import MissingDependencyError, OmnikinWarning, SimulationError, install_hint
from ..formats.escaping import xml_attribute
from ..kinematics.robot import Robot
from ..kinematics.wheel import Wheel

if TYPE_CHECKING:
    from mujoco import MjData, MjModel

__all__ = [
    "DEFAULT_ROLLERS",
    "MIN_ROLLERS",
    "MAX_ROLLERS",
    "PhysicsOptions",
    "PhysicsModel",
    "PhysicsUnavailableError",
    "build_model",
    "compile_model",
    "load_model",
    "roller_axis",
    "roller_gain",
    "corrected_robot",
    "SOLIMP",
    "CONE",
    "INTEGRATOR",
    "ITERATIONS",
    "TOLERANCE",
    "RESOLVED_PITCH_FRACTION",
    "MAX_DAMPING_TO_INERTIA",
    "hub_inertia",
    "body_twists",
]

#: Rollers per wheel unless told otherwise (lateral gain of a mecanum wheel sinc(π/12) = 0.989).
DEFAULT_ROLLERS = 12
#: Fewer rollers than this do not make a wheel (each would span more than 120° of the rim).
MIN_ROLLERS = 3
#: More rollers than this only slow the model down.
MAX_ROLLERS = 64

#: Contact impedance (d0, d_width, width): stiff from the first 1 mm of penetration.
SOLIMP = (0.95, 0.99, 0.001)
#: Friction cone: the elliptic (true Coulomb) cone.  The pyramidal one steps ~10 % faster with the
#: same twist errors at 0.5 m/s, but it caps friction at μ/√2 along its diagonals and loses
#: traction early (2 m/s arcs of the four-mecanum: 62 % error against 16 %).
CONE = "elliptic"
#: Integrator: implicit in the actuator and joint damping (k_v is stiff), explicit elsewhere.
INTEGRATOR = "implicitfast"
#: Newton iterations per step (it converges in 1–3) and the tolerance that stops them.
ITERATIONS = 50
TOLERANCE = 1e-10
#: Implicit actuator damping h·k_v may be at most this multiple of the hub's inertia about its axle;
#: beyond it the soft contacts let the chassis velocity run ahead of changing wheel commands (see
#: docs/physics.md, "the light-hub artifact") and :func:`build_model` warns.
MAX_DAMPING_TO_INERTIA = 5.0
#: Chassis thickness used for its inertia [m].
CHASSIS_THICKNESS = 0.05
#: The hub may turn at most this fraction of a roller pitch 2π/N per physics step for the contact
#: to follow the rollers (beyond it the twist errors grow; see ``PhysicsModel.max_wheel_speed``).
RESOLVED_PITCH_FRACTION = 0.3


class PhysicsUnavailableError(MissingDependencyError):
    """MuJoCo is not installed (``pip install "omnikin[physics]"``)."""


def _mujoco():
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise PhysicsUnavailableError(
            f"the physics model needs MuJoCo, which cannot be imported ({exc}); install it with "
            f"{install_hint('physics')}"
        ) from None
    return mujoco


class _Bounds(TypedDict, total=False):
    """The range keywords of :func:`omnikin._checks.number` for one option."""

    low: float
    high: float
    low_open: bool
    high_open: bool


@dataclass(frozen=True)
class PhysicsOptions:
    """Everything that shapes the MuJoCo model besides the robot.  SI units.

    Parameters
    ----------
    rollers : int
        N passive rollers per wheel, ``MIN_ROLLERS`` ≤ N ≤ ``MAX_ROLLERS`` (default 12).
    roller_radius_ratio : float
        k = b/r: roller radius at its middle over the wheel radius, 0.1 ≤ k ≤ 0.9 (default 0.5).
        The roller axes lie ρ = (1 − k)·r from the axle.
    chassis_mass : float
        Chassis mass [kg] (default 10), at the centroid of the wheel centres.
    wheel_mass : float
        Mass of one wheel [kg] (default 0.4): half hub, half rollers.
    friction : float
        Sliding friction coefficient μ of roller–floor contacts (default 1.0).
    kv : float
        Velocity gain of each hub actuator [N·m·s/rad] (default 20): τ = k_v(u_cmd − u).
    timestep : float
        Physics step [s] (default 0.002).
    contact_timeconst : float or None
        solref time constant [s] of the contacts; None (default) = 2·timestep, the stiffest
        MuJoCo integrates stably.  Must be ≥ 2·timestep.
    roller_damping : float
        Viscous friction of each roller bearing [N·m·s/rad] (default 0: free rollers, the
        kinematic model's assumption).
    roller_armature : float
        Rotor inertia added on each roller hinge [kg m²] (default 1e-6, ~20 % of a roller's own).
    hub_armature : float
        Reflected inertia of the motor and gearbox on each hub hinge [kg m²] (default 0.01, e.g.
        a 2.5e-5 kg m² rotor behind a 20:1 gear).  Keep timestep·k_v ≤ 5·(hub inertia): a much
        lighter hub lets the chassis velocity lead accelerating commands (a soft-contact
        artifact, ``docs/physics.md``).
    """

    rollers: int = DEFAULT_ROLLERS
    roller_radius_ratio: float = 0.5
    chassis_mass: float = 10.0
    wheel_mass: float = 0.4
    friction: float = 1.0
    kv: float = 20.0
    timestep: float = 0.002
    contact_timeconst: float | None = None
    roller_damping: float = 0.0
    roller_armature: float = 1e-6
    hub_armature: float = 0.01

    def __post_init__(self) -> None:
        n = self.rollers
        if (
            isinstance(n, bool)
            or not isinstance(n, (int, np.integer))
            or not (MIN_ROLLERS <= int(n) <= MAX_ROLLERS)
        ):
            raise SimulationError(
                f"rollers = {show(n)}: must be a whole number from {MIN_ROLLERS} "
                f"to {MAX_ROLLERS} (rollers per wheel)"
            )
        object.__setattr__(self, "rollers", int(n))
        checks: dict[str, _Bounds] = {
            "roller_radius_ratio": {"low": 0.1, "high": 0.9, "low_open": False, "high_open": False},
            "chassis_mass": {"low": 0.0},
            "wheel_mass": {"low": 0.0},
            "friction": {"low": 0.0},
            "kv": {"low": 0.0},
            "timestep": {"low": 0.0, "high": 0.05},
            "roller_damping": {"low": 0.0, "low_open": False},
            "roller_armature": {"low": 0.0, "low_open": False},
            "hub_armature": {"low": 0.0, "low_open": False},
        }
        for name, kw in checks.items():
            object.__setattr__(self, name, _number(name, getattr(self, name), **kw))
        if self.contact_timeconst is not None:
            tc = _number("contact_timeconst", self.contact_timeconst, low=0.0)
            if tc < 2.0 * self.timestep * (1 - 1e-12):
                raise SimulationError(
                    f"contact_timeconst = {tc!r} s: must be >= 2*timestep = "
                    f"{2 * self.timestep:g} s (MuJoCo cannot integrate a stiffer contact)"
                )
            object.__setattr__(self, "contact_timeconst", tc)

    @classmethod
    def from_settings(cls, rollers=DEFAULT_ROLLERS, **settings) -> PhysicsOptions:
        """Options from keyword settings; an unknown name is a :class:`SimulationError`."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(settings) - known)
        if unknown:
            raise SimulationError(
                f"unknown physics setting(s) {', '.join(unknown)}; known: "
                f"{', '.join(sorted(known - {'rollers'}))}"
            )
        return cls(rollers=rollers, **settings)

    @property
    def solref(self) -> tuple[float, float]:
        """Contact (time constant [s], damping ratio): critically damped."""
        tc = 2.0 * self.timestep if self.contact_timeconst is None else self.contact_timeconst
        return (tc, 1.0)


# ----------------------------------------------------------------------------- roller geometry
def roller_axis(wheel: Wheel, angle: float) -> np.ndarray:
    """Unit axis c of the roller centred at hub angle ``angle`` (φ, rad; −π/2 = bottom), in the
    hub frame (x = drive direction, y = axle, z up): c = cos β·t(φ) + sin β·y with t(φ) =
    (−sin φ, 0, cos φ) the rim tangent.  At the bottom c = (cos β, sin β, 0)."""
    cb, sb = math.cos(wheel.beta), math.sin(wheel.beta)
    return np.array([-cb * math.sin(angle), sb, cb * math.cos(angle)])


def _spheroid(wheel: Wheel, ratio: float) -> tuple[float, float, float]:
    """(ρ, b, a): axis distance from the axle, equatorial and polar semi-axes of one roller."""
    r = wheel.radius
    b = ratio * r
    rho = r - b
    a = math.sqrt(b * b + rho * b / math.cos(wheel.beta) ** 2)
    return rho, b, a


def roller_gain(rollers: int) -> float:
    """sinc(π/N) = sin(π/N)/(π/N): the mean lateral gain of a wheel with N rollers.

    A roller's axis turns with the hub: γ away from the bottom (|γ| ≤ π/N) its floor projection is
    (cos β cos γ, sin β), so the contact obeys r·u = v_x + v_y·tan β / cos γ.  At a steady wheel
    spin γ sweeps [−π/N, π/N] evenly and the mean of cos γ, the factor on the lateral velocity the
    wheel produces, is sinc(π/N).  Omni wheels (β = 0) are unaffected.
    """
    n = int(rollers)
    if n < MIN_ROLLERS:
        raise SimulationError(f"rollers = {show(rollers)}: must be >= {MIN_ROLLERS}")
    x = math.pi / n
    return math.sin(x) / x


def corrected_robot(robot: Robot, rollers: int) -> Robot:
    """The robot as a wheel of N finite rollers really drives: every β_i replaced by the effective
    roller angle atan(tan β_i / sinc(π/N)) (see :func:`roller_gain`).

    Use its :attr:`~omnikin.Robot.body_jacobian` for the wheel commands (and its forward kinematics
    for odometry): the mecanum lateral and rotational gains then match the roller-level model
    (measured: the four-mecanum's max twist error falls from 1.2 % to 0.3 % at N = 12).  Omni
    wheels are returned unchanged.
    """
    g = roller_gain(rollers)
    wheels = [
        w if w.beta == 0.0 else Wheel(w.x, w.y, w.alpha, math.atan(math.tan(w.beta) / g), w.radius)
        for w in robot.wheels
    ]
    name = None if robot.name is None else f"{robot.name} (N={int(rollers)} rollers)"
    return Robot(wheels, name=name)


# ----------------------------------------------------------------------------- MJCF
def _f(v: float) -> str:
    return f"{float(v):.12g}"


def _vec(v) -> str:
    return " ".join(_f(x) for x in v)


def _quat_from_axes(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of the rotation whose columns are the given frame axes."""
    m = np.column_stack([x, y, z])
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0] * 4
        q[0] = (m[k, j] - m[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (m[j, i] + m[i, j]) / s
        q[1 + k] = (m[k, i] + m[i, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q)


def _chassis_geometry(robot: Robot):
    pos = robot.positions
    centre = pos.mean(axis=0)
    half = np.maximum(np.abs(pos - centre).max(axis=0), 0.05)
    return centre, half


def build_model(robot: Robot, rollers: int = DEFAULT_ROLLERS, **settings) -> str:
    """MJCF text of a roller-level MuJoCo model of ``robot`` (see the module docstring).

    Names: body/joint ``chassis``/``root`` (free), ``hub{i}`` (hinge about the axle, i = 1…n in
    the robot's wheel order), ``hub{i}_roller{j}`` (j = 1…N), actuators ``motor{i}``, site
    ``origin`` at the robot's body origin at axle height.  ``settings`` are the fields of
    :class:`PhysicsOptions` besides ``rollers``.

    Examples
    --------
    >>> from omnikin import presets
    >>> xml = build_model(presets.four_mecanum(), rollers=10)
    >>> xml.count('type="ellipsoid"'), xml.count("<velocity ")
    (40, 4)
    """
    if not isinstance(robot, Robot):
        raise SimulationError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    opt = PhysicsOptions.from_settings(rollers, **settings)
    _check_damping(robot, opt)
    return _mjcf(robot, opt)


def hub_inertia(wheel: Wheel, options: PhysicsOptions) -> float:
    """Moment of inertia [kg m²] of one wheel about its axle: hub disc, rollers at ρ (with their
    own inertia about the axle direction) and the hub armature."""
    rho, b, a = _spheroid(wheel, options.roller_radius_ratio)
    hub = 0.5 * options.wheel_mass
    rollers = 0.5 * options.wheel_mass
    sb2 = math.sin(wheel.beta) ** 2  # (c·y)²: the roller axis against the axle
    own = 0.4 * b * b * sb2 + 0.2 * (a * a + b * b) * (1.0 - sb2)  # per kg, about y
    return hub * rho**2 / 2 + rollers * (rho**2 + own) + options.hub_armature


def _check_damping(robot: Robot, opt: PhysicsOptions) -> None:
    worst = min(hub_inertia(w, opt) for w in robot.wheels)
    if opt.timestep * opt.kv > MAX_DAMPING_TO_INERTIA * worst:
        warnings.warn(
            f"timestep*kv = {opt.timestep * opt.kv:.3g} kg m^2 exceeds {MAX_DAMPING_TO_INERTIA:g}x "
            f"the lightest hub's inertia {worst:.3g} kg m^2: the chassis velocity will lead "
            f"changing wheel commands (a soft-contact artifact); raise hub_armature or lower kv "
            f"or the timestep",
            OmnikinWarning,
            stacklevel=3,
        )


def _mjcf(robot: Robot, opt: PhysicsOptions) -> str:
    n_r = opt.rollers
    solref = _vec(opt.solref)
    solimp = _vec(SOLIMP)
    contact = f'condim="3" friction="{_f(opt.friction)} 0 0" solref="{solref}" solimp="{solimp}"'
    z0 = float(robot.radii.max())
    centre, half = _chassis_geometry(robot)
    m = opt.chassis_mass
    t = CHASSIS_THICKNESS
    inertia = (
        m / 12.0 * (4 * half[1] ** 2 + t**2),
        m / 12.0 * (4 * half[0] ** 2 + t**2),
        m / 12.0 * (4 * half[0] ** 2 + 4 * half[1] ** 2),
    )
    name = xml_attribute(robot.name or "omnikin-robot")
    out = [
        f"<mujoco model={name}>",
        "  <!-- generated by omnikin.physics.build_model; units SI, angles in radians -->",
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        f'  <option timestep="{_f(opt.timestep)}" integrator="{INTEGRATOR}" solver="Newton" '
        f'jacobian="sparse" cone="{CONE}" iterations="{ITERATIONS}" tolerance="{TOLERANCE:g}"/>',
        "  <visual><global offwidth=\"1280\" offheight=\"960\"/></visual>",
        "  <worldbody>",
        '    <light pos="0 0 4" dir="0 0 -1" directional="true"/>',
        f'    <geom name="floor" type="plane" size="0 0 0.1" contype="1" conaffinity="1" '
        f'rgba="0.8 0.8 0.8 1" {contact}/>',
        f'    <body name="chassis" pos="0 0 {_f(z0)}">',
        '      <freejoint name="root"/>',
        f'      <inertial pos="{_f(centre[0])} {_f(centre[1])} 0" mass="{_f(m)}" '
        f'diaginertia="{_vec(inertia)}"/>',
        '      <site name="origin" pos="0 0 0" size="0.01"/>',
        f'      <geom name="chassis" type="box" pos="{_f(centre[0])} {_f(centre[1])} 0" '
        f'size="{_f(half[0])} {_f(half[1])} {_f(t / 2)}" contype="0" conaffinity="0" '
        f'group="1" rgba="0.3 0.4 0.6 0.5"/>',
    ]
    hub_mass = 0.5 * opt.wheel_mass
    roller_mass = 0.5 * opt.wheel_mass / n_r
    for i, w in enumerate(robot.wheels, start=1):
        rho, b, a = _spheroid(w, opt.roller_radius_ratio)
        i_disc = hub_mass * rho**2 / 2  # a disc of radius ρ about its axle
        ha = 0.5 * w.alpha
        out += [
            f'      <body name="hub{i}" pos="{_f(w.x)} {_f(w.y)} {_f(w.radius - z0)}" '
            f'quat="{_f(math.cos(ha))} 0 0 {_f(math.sin(ha))}">',
            f'        <joint name="hub{i}" type="hinge" axis="0 1 0" '
            f'armature="{_f(opt.hub_armature)}"/>',
            f'        <inertial pos="0 0 0" mass="{_f(hub_mass)}" diaginertia="'
            f'{_vec((i_disc / 2, i_disc, i_disc / 2))}"/>',
            f'        <geom name="hub{i}" type="cylinder" fromto="0 {_f(-0.3 * b)} 0 0 '
            f'{_f(0.3 * b)} 0" size="{_f(rho)}" contype="0" conaffinity="0" group="1" '
            f'rgba="0.2 0.2 0.2 1"/>',
        ]
        i_axial = 0.4 * roller_mass * b * b
        i_perp = 0.2 * roller_mass * (a * a + b * b)
        for j in range(n_r):
            phi = -math.pi / 2 + 2 * math.pi * j / n_r
            radial = np.array([math.cos(phi), 0.0, math.sin(phi)])
            c = roller_axis(w, phi)
            q = _quat_from_axes(radial, np.cross(c, radial), c)
            out += [
                f'        <body name="hub{i}_roller{j + 1}" pos="{_vec(rho * radial)}" '
                f'quat="{_vec(q)}">',
                f'          <joint name="hub{i}_roller{j + 1}" type="hinge" axis="0 0 1" '
                f'damping="{_f(opt.roller_damping)}" armature="{_f(opt.roller_armature)}"/>',
                f'          <inertial pos="0 0 0" mass="{_f(roller_mass)}" '
                f'diaginertia="{_vec((i_perp, i_perp, i_axial))}"/>',
                f'          <geom name="hub{i}_roller{j + 1}" type="ellipsoid" '
                f'size="{_vec((b, b, a))}" contype="2" conaffinity="1" {contact} '
                f'rgba="{"0.9 0.5 0.1 1" if j % 2 else "0.1 0.5 0.9 1"}"/>',
                "        </body>",
            ]
        out.append("      </body>")
    out += ["    </body>", "  </worldbody>", "  <actuator>"]
    for i in range(1, robot.n_wheels + 1):
        out.append(f'    <velocity name="motor{i}" joint="hub{i}" kv="{_f(opt.kv)}"/>')
    out += ["  </actuator>", "</mujoco>", ""]
    return "\n".join(out)


def compile_model(xml_text: str) -> MjModel:
    """Compile MJCF text to a ``mujoco.MjModel``; a MuJoCo error becomes a SimulationError."""
    mujoco = _mujoco()
    try:
        return mujoco.MjModel.from_xml_string(xml_text)
    except ValueError as exc:
        raise SimulationError(f"MuJoCo cannot compile the model: {exc}") from None


# ----------------------------------------------------------------------------- compiled model
@dataclass(frozen=True, eq=False)
class PhysicsModel:
    """A compiled roller-level model of one robot, with the addresses needed to drive and read it.

    Build it with :func:`load_model`.  The state lives in a ``mujoco.MjData`` from
    :meth:`make_data`; the methods read and write that state in the paper's terms (pose
    (x, y, θ), body twist (v_x, v_y, ω), wheel spin u [rad/s] in the robot's wheel order).
    """

    robot: Robot
    options: PhysicsOptions
    xml: str = field(repr=False)
    model: MjModel = field(repr=False)
    hub_qpos: np.ndarray = field(repr=False)
    hub_dof: np.ndarray = field(repr=False)
    rest_height: float = field(repr=False)

    @property
    def rollers(self) -> int:
        return self.options.rollers

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    @property
    def max_wheel_speed(self) -> float:
        """Fastest hub spin [rad/s] the model resolves: ``RESOLVED_PITCH_FRACTION`` of a roller
        pitch 2π/N per physics step (78.5 rad/s for N = 12 at 2 ms).  Faster, the contact skips
        along the rollers and the twist errors grow; use a smaller ``timestep``."""
        return RESOLVED_PITCH_FRACTION * (2.0 * math.pi / self.rollers) / self.timestep

    def make_data(self, pose: Sequence[float] = (0.0, 0.0, 0.0)) -> MjData:
        """A new ``mujoco.MjData`` at rest at ``pose``."""
        d = _mujoco().MjData(self.model)
        self.reset(d, pose)
        return d

    def reset(self, data: MjData, pose: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        """Put the robot at rest at ``pose`` (x, y, θ): wheels on the floor, every joint at 0."""
        mujoco = _mujoco()
        x, y, th = (float(v) for v in pose)
        mujoco.mj_resetData(self.model, data)
        data.qpos[0:3] = (x, y, self.rest_height)
        data.qpos[3:7] = (math.cos(th / 2), 0.0, 0.0, math.sin(th / 2))
        mujoco.mj_forward(self.model, data)

    def pose(self, data: MjData) -> np.ndarray:
        """(x, y, θ) of the body origin in the world frame, θ = yaw in (−π, π]."""
        w, qx, qy, qz = data.qpos[3:7]
        yaw = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return np.array([data.qpos[0], data.qpos[1], yaw])

    def body_twist(self, data: MjData) -> np.ndarray:
        """(v_x, v_y, ω) from the free joint: its linear velocity (world frame) turned into the
        heading frame, and the yaw rate (the world-z part of its body-frame angular velocity)."""
        return body_twists(data.qpos[None, 3:7], data.qvel[None, 0:6])[0]

    def wheel_speeds(self, data: MjData) -> np.ndarray:
        """Measured hub spin u_i [rad/s], shape (n,)."""
        return data.qvel[self.hub_dof].copy()

    def command(self, data: MjData, wheel_speeds: npt.ArrayLike) -> None:
        """Set the actuators' target hub spin u [rad/s], shape (n,)."""
        u = np.asarray(wheel_speeds, dtype=float)
        if u.shape != (self.robot.n_wheels,):
            raise SimulationError(
                f"wheel_speeds has shape {u.shape}; expected ({self.robot.n_wheels},)"
            )
        data.ctrl[:] = u

    def step(self, data: MjData, nstep: int = 1) -> None:
        """Advance ``nstep`` physics steps; a diverged state is a SimulationError."""
        mujoco = _mujoco()
        bad = int(mujoco.mjtWarning.mjWARN_BADQACC)
        before, t0 = data.warning[bad].number, data.time
        mujoco.mj_step(self.model, data, nstep=int(nstep))
        if data.warning[bad].number != before or not np.all(np.isfinite(data.qvel[:6])):
            raise SimulationError(
                f"the MuJoCo simulation diverged (bad accelerations) after "
                f"t = {t0:g} s; try a smaller timestep"
            )

    def counts(self) -> dict[str, int]:
        """Numbers of wheels, rollers, hinges, collision geoms and actuators in the model."""
        mujoco = _mujoco()
        mdl = self.model
        hinges = int(np.sum(mdl.jnt_type == mujoco.mjtJoint.mjJNT_HINGE))
        free = int(np.sum(mdl.jnt_type == mujoco.mjtJoint.mjJNT_FREE))
        ell = int(np.sum(mdl.geom_type == mujoco.mjtGeom.mjGEOM_ELLIPSOID))
        return {
            "wheels": self.robot.n_wheels,
            "rollers_per_wheel": self.rollers,
            "roller_geoms": ell,
            "hinges": hinges,
            "free_joints": free,
            "actuators": int(mdl.nu),
            "dof": int(mdl.nv),
        }


def body_twists(quat: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """Vectorised :meth:`PhysicsModel.body_twist` for rows of free-joint quaternions (w, x, y, z)
    and velocities (linear world frame, angular body frame)."""
    w, x, y, z = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    c, s = np.cos(yaw), np.sin(yaw)
    vx, vy = qvel[:, 0], qvel[:, 1]
    # third row of the body-to-world rotation matrix: world z component of a body vector
    r20, r21, r22 = 2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)
    omega = r20 * qvel[:, 3] + r21 * qvel[:, 4] + r22 * qvel[:, 5]
    return np.column_stack([c * vx + s * vy, -s * vx + c * vy, omega])


def load_model(robot: Robot, rollers: int = DEFAULT_ROLLERS, **settings) -> PhysicsModel:
    """Build (:func:`build_model`) and compile the model of ``robot``: a :class:`PhysicsModel`."""
    if not isinstance(robot, Robot):
        raise SimulationError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    opt = PhysicsOptions.from_settings(rollers, **settings)
    _check_damping(robot, opt)
    text = _mjcf(robot, opt)
    mdl = compile_model(text)
    mujoco = _mujoco()
    ids = [
        mujoco.mj_name2id(mdl, mujoco.mjtObj.mjOBJ_JOINT, f"hub{i}")
        for i in range(1, robot.n_wheels + 1)
    ]
    return PhysicsModel(
        robot=robot,
        options=opt,
        xml=text,
        model=mdl,
        hub_qpos=np.array([mdl.jnt_qposadr[j] for j in ids]),
        hub_dof=np.array([mdl.jnt_dofadr[j] for j in ids]),
        rest_height=float(robot.radii.max()),
    )
