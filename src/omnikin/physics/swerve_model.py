"""A MuJoCo model of any :class:`~omnikin.kinematics.swerve.SwerveRobot`, generated as MJCF text,
and its open-loop validation against the kinematics.

Per module i (at (x_i, y_i), wheel radius r_i):

* body ``steer{i}`` on the chassis at axle height, a hinge ``steer{i}`` about the vertical z axis
  through the wheel's contact point (no castor), driven by a position actuator ``steer{i}``
  (τ = k_p(a_cmd − a) − k_d·ȧ): the module angle a_i;
* body ``wheel{i}`` in it, a hinge ``wheel{i}`` about the module's y axis (the axle), driven by a
  velocity actuator ``drive{i}`` (τ = k_v(u_cmd − u)); positive spin rolls the contact along the
  module's +x, the direction a_i;
* the wheel is a sphere of radius r_i (one contact point straight below the steering axis, so
  the rolling radius is r_i at every steering angle) with Coulomb friction μ (condim 3: sliding
  friction in the plane, none about the vertical): a standard wheel, which rolls along its
  direction and resists sliding across it by friction alone.

The chassis is one free body (``chassis_mass`` at the centroid of the module centres, the inertia
of a 0.05 m thick box spanning them).  Solver settings follow the roller-level models
(:mod:`omnikin.physics.model`): implicitfast, Newton, elliptic cones, contact solref 2·timestep.

:func:`swerve_open_loop` commands each test twist ξ as module states (angles set at the start,
spins ramped up), holds it, and compares the chassis' mean body twist with ξ:
ε = ‖(Δv_x, Δv_y, L·Δω)‖/‖(v_x, v_y, L·ω)‖ (:func:`omnikin.physics.twist_error`).

mujoco is imported only when a model is compiled or run.
"""

from __future__ import annotations

import math
import time
import xml.sax.saxutils
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .._checks import describe, number
from ..errors import SimulationError, install_hint
from ..kinematics.swerve import SwerveRobot
from .model import (
    INTEGRATOR,
    SOLIMP,
    PhysicsUnavailableError,
    body_twists,
    compile_model,
)
from .validate import twist_error

if TYPE_CHECKING:
    from mujoco import MjData, MjModel

__all__ = [
    "SwerveOpenLoopReport",
    "SwervePhysicsModel",
    "SwervePhysicsOptions",
    "build_swerve_model",
    "load_swerve_model",
    "swerve_open_loop",
    "swerve_test_twists",
]

_THICKNESS = 0.05


def _mujoco():
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise PhysicsUnavailableError(
            f"the physics model needs MuJoCo, which cannot be imported ({exc}); install it with "
            f"{install_hint('physics')}"
        ) from None
    return mujoco


def _f(v: float) -> str:
    return repr(float(v) + 0.0)


@dataclass(frozen=True)
class SwervePhysicsOptions:
    """What shapes the swerve model besides the robot (SI units).

    chassis_mass [kg] (10), wheel_mass [kg] per module wheel (0.4), friction μ (1.0),
    kv [N·m·s/rad] of each drive (20), steer_kp [N·m/rad] and steer_kd [N·m·s/rad] of each
    steering servo (200, 10), timestep [s] (0.002), wheel_armature and steer_armature [kg m²]
    (0.01 each: the reflected motor and gearbox inertia).
    """

    chassis_mass: float = 10.0
    wheel_mass: float = 0.4
    friction: float = 1.0
    kv: float = 20.0
    steer_kp: float = 200.0
    steer_kd: float = 10.0
    timestep: float = 0.002
    wheel_armature: float = 0.01
    steer_armature: float = 0.01

    def __post_init__(self) -> None:
        for f in fields(self):
            high = 0.05 if f.name == "timestep" else None
            object.__setattr__(
                self, f.name, number(f.name, getattr(self, f.name), low=0.0, high=high)
            )

    @classmethod
    def from_settings(cls, **settings) -> SwervePhysicsOptions:
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(settings) - known)
        if unknown:
            raise SimulationError(
                f"unknown swerve physics setting(s) {', '.join(unknown)}; "
                f"known: {', '.join(sorted(known))}"
            )
        return cls(**settings)


def build_swerve_model(robot: SwerveRobot, **settings) -> str:
    """MJCF text of the swerve model of ``robot`` (module documentation).

    >>> xml = build_swerve_model(SwerveRobot.square(0.3, 0.05))
    >>> xml.count('type="sphere"'), xml.count("<velocity "), xml.count("<position ")
    (4, 4, 4)
    """
    if not isinstance(robot, SwerveRobot):
        raise SimulationError(f"robot = {describe(robot)}: must be an omnikin SwerveRobot")
    opt = SwervePhysicsOptions.from_settings(**settings)
    return _mjcf(robot, opt)


def _mjcf(robot: SwerveRobot, opt: SwervePhysicsOptions) -> str:
    contact = (
        f'condim="3" friction="{_f(opt.friction)} 0 0" solref="{_f(2 * opt.timestep)} 1" '
        f'solimp="{" ".join(_f(v) for v in SOLIMP)}"'
    )
    z0 = float(robot.radii.max())
    pos = robot.positions
    centre = pos.mean(axis=0)
    half = np.maximum(np.abs(pos - centre).max(axis=0), 0.05)
    m = opt.chassis_mass
    inertia = (
        m / 12 * (4 * half[1] ** 2 + _THICKNESS**2),
        m / 12 * (4 * half[0] ** 2 + _THICKNESS**2),
        m / 12 * (4 * half[0] ** 2 + 4 * half[1] ** 2),
    )
    name = xml.sax.saxutils.quoteattr(robot.name or "omnikin-swerve")
    out = [
        f"<mujoco model={name}>",
        "  <!-- generated by omnikin.physics.swerve_model; SI units, radians -->",
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        (
            f'  <option timestep="{_f(opt.timestep)}" integrator="{INTEGRATOR}" solver="Newton" '
            f'jacobian="sparse" cone="elliptic" iterations="50" tolerance="1e-10"/>'
        ),
        "  <worldbody>",
        (
            f'    <geom name="floor" type="plane" size="0 0 0.1" contype="1" conaffinity="1" '
            f'{contact}/>'
        ),
        f'    <body name="chassis" pos="0 0 {_f(z0)}">',
        '      <freejoint name="root"/>',
        (
            f'      <inertial pos="{_f(centre[0])} {_f(centre[1])} 0" mass="{_f(m)}" '
            f'diaginertia="{" ".join(_f(v) for v in inertia)}"/>'
        ),
        (
            f'      <geom name="chassis" type="box" pos="{_f(centre[0])} {_f(centre[1])} 0" '
            f'size="{_f(half[0])} {_f(half[1])} {_f(_THICKNESS / 2)}" contype="0" conaffinity="0" '
            f'rgba="0.3 0.4 0.6 0.5"/>'
        ),
    ]
    mw = opt.wheel_mass
    for i, mod in enumerate(robot.modules, start=1):
        r = mod.radius
        i_wheel = 0.4 * mw * r * r  # a solid sphere
        out += [
            f'      <body name="steer{i}" pos="{_f(mod.x)} {_f(mod.y)} {_f(r - z0)}">',
            (
                f'        <joint name="steer{i}" type="hinge" axis="0 0 1" '
                f'armature="{_f(opt.steer_armature)}"/>'
            ),
            (
                f'        <inertial pos="0 0 0" mass="{_f(0.25 * mw)}" diaginertia="'
                f'{_f(1e-4)} {_f(1e-4)} {_f(1e-4)}"/>'
            ),
            f'        <body name="wheel{i}" pos="0 0 0">',
            (
                f'          <joint name="wheel{i}" type="hinge" axis="0 1 0" '
                f'armature="{_f(opt.wheel_armature)}"/>'
            ),
            (
                f'          <inertial pos="0 0 0" mass="{_f(mw)}" diaginertia="{_f(i_wheel)} '
                f'{_f(i_wheel)} {_f(i_wheel)}"/>'
            ),
            (
                f'          <geom name="wheel{i}" type="sphere" size="{_f(r)}" contype="2" '
                f'conaffinity="1" {contact} rgba="0.1 0.1 0.1 1"/>'
            ),
            "        </body>",
            "      </body>",
        ]
    out += ["    </body>", "  </worldbody>", "  <actuator>"]
    for i in range(1, robot.n_modules + 1):
        out.append(
            f'    <position name="steer{i}" joint="steer{i}" kp="{_f(opt.steer_kp)}" '
            f'kv="{_f(opt.steer_kd)}"/>'
        )
    for i in range(1, robot.n_modules + 1):
        out.append(f'    <velocity name="drive{i}" joint="wheel{i}" kv="{_f(opt.kv)}"/>')
    out += ["  </actuator>", "</mujoco>", ""]
    return "\n".join(out)


@dataclass(frozen=True, eq=False)
class SwervePhysicsModel:
    """A compiled swerve model with the addresses to drive and read it."""

    robot: SwerveRobot
    options: SwervePhysicsOptions
    xml: str = field(repr=False)
    model: MjModel = field(repr=False)
    steer_qpos: np.ndarray = field(repr=False)
    steer_dof: np.ndarray = field(repr=False)
    wheel_dof: np.ndarray = field(repr=False)

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    def make_data(
        self, module_angles: npt.ArrayLike | None = None, pose: Sequence[float] = (0.0, 0.0, 0.0)
    ) -> MjData:
        """A new ``mujoco.MjData`` at rest at ``pose``, the modules at ``module_angles``."""
        mujoco = _mujoco()
        d = mujoco.MjData(self.model)
        x, y, th = (float(v) for v in pose)
        d.qpos[0:3] = (x, y, float(self.robot.radii.max()))
        d.qpos[3:7] = (math.cos(th / 2), 0.0, 0.0, math.sin(th / 2))
        if module_angles is not None:
            d.qpos[self.steer_qpos] = module_angles
        mujoco.mj_forward(self.model, d)
        return d

    def command(
        self, data: MjData, module_angles: npt.ArrayLike, wheel_speeds: npt.ArrayLike
    ) -> None:
        """Steering targets [rad] and drive spin targets [rad/s], one each per module."""
        n = self.robot.n_modules
        data.ctrl[:n] = module_angles
        data.ctrl[n:] = wheel_speeds

    def step(self, data: MjData, nstep: int = 1) -> None:
        mujoco = _mujoco()
        mujoco.mj_step(self.model, data, nstep=int(nstep))
        if not np.all(np.isfinite(data.qvel[:6])):
            raise SimulationError(
                f"the MuJoCo swerve simulation diverged after t = "
                f"{data.time:g} s; try a smaller timestep"
            )


def load_swerve_model(robot: SwerveRobot, **settings) -> SwervePhysicsModel:
    """Build and compile the swerve model of ``robot``."""
    text = build_swerve_model(robot, **settings)
    opt = SwervePhysicsOptions.from_settings(**settings)
    mdl = compile_model(text)
    mujoco = _mujoco()

    def joint(name: str) -> int:
        return mujoco.mj_name2id(mdl, mujoco.mjtObj.mjOBJ_JOINT, name)

    n = robot.n_modules
    steer = [joint(f"steer{i}") for i in range(1, n + 1)]
    wheel = [joint(f"wheel{i}") for i in range(1, n + 1)]
    return SwervePhysicsModel(
        robot,
        opt,
        text,
        mdl,
        steer_qpos=np.array([mdl.jnt_qposadr[j] for j in steer]),
        steer_dof=np.array([mdl.jnt_dofadr[j] for j in steer]),
        wheel_dof=np.array([mdl.jnt_dofadr[j] for j in wheel]),
    )


def swerve_test_twists(robot: SwerveRobot, speed: float = 0.5) -> np.ndarray:
    """Twelve body twists of size ‖(v_x, v_y, L·ω)‖ = ``speed`` (as
    :func:`omnikin.physics.default_twists`): the axes, their reverses and six mixtures."""
    dirs = np.array(
        [
            [1, 0, 0],
            [0, 1, 0],
            [0, 0, 1],
            [-1, 0, 0],
            [0, -1, 0],
            [0, 0, -1],
            [1, 1, 0],
            [1, -1, 0],
            [1, 0, 1],
            [0, 1, -1],
            [1, 1, 1],
            [-1, 1, 1],
        ],
        float,
    )
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    out = dirs * float(speed)
    out[:, 2] /= robot.characteristic_length
    return out


@dataclass(frozen=True, eq=False)
class SwerveOpenLoopReport:
    """Per twist: ``commanded`` (K, 3), ``achieved`` (K, 3) mean chassis body twist over the
    hold window, ``errors`` (K,) ε; ``sim_time`` and ``wall_time`` [s] of the stepping."""

    robot: SwerveRobot
    commanded: np.ndarray
    achieved: np.ndarray
    errors: np.ndarray
    sim_time: float
    wall_time: float

    @property
    def max_error(self) -> float:
        return float(np.max(self.errors))

    @property
    def real_time_factor(self) -> float:
        return self.sim_time / self.wall_time if self.wall_time > 0 else math.inf


def swerve_open_loop(
    model: SwervePhysicsModel,
    twists=None,
    *,
    settle: float = 1.0,
    hold: float = 2.0,
    ramp: float = 0.3,
) -> SwerveOpenLoopReport:
    """Command each body twist as module states (angles from the start, spins ramped over
    ``ramp`` s), hold it, and average the chassis' body twist over [settle, settle + hold]."""
    if not isinstance(model, SwervePhysicsModel):
        raise SimulationError(
            f"model = {describe(model)}: must be a SwervePhysicsModel "
            f"(omnikin.physics.swerve_model.load_swerve_model)"
        )
    robot = model.robot
    xis = swerve_test_twists(robot) if twists is None else np.asarray(twists, dtype=float)
    if xis.ndim != 2 or xis.shape[1] != 3 or not np.all(np.isfinite(xis)):
        raise SimulationError(f"twists has shape {xis.shape}: expected (K, 3) finite twists")
    ts = model.timestep
    n_ramp = max(1, round(ramp / ts))
    n_settle, n_hold = round(settle / ts), round(hold / ts)
    length = robot.characteristic_length
    achieved, errors = [], []
    wall = 0.0
    for xi in xis:
        states = robot.module_states(xi)
        d = model.make_data(states.angles)
        quat = np.empty((n_hold, 4))
        vel = np.empty((n_hold, 6))
        t0 = time.perf_counter()
        for k in range(n_settle):
            model.command(d, states.angles, states.speeds * min(1.0, k / n_ramp))
            model.step(d)
        model.command(d, states.angles, states.speeds)
        for k in range(n_hold):
            model.step(d)
            quat[k] = d.qpos[3:7]
            vel[k] = d.qvel[0:6]
        wall += time.perf_counter() - t0
        got = body_twists(quat, vel).mean(axis=0)
        achieved.append(got)
        errors.append(twist_error(got, xi, length))
    return SwerveOpenLoopReport(
        robot,
        xis,
        np.array(achieved),
        np.array(errors),
        sim_time=len(xis) * (n_settle + n_hold) * ts,
        wall_time=wall,
    )
