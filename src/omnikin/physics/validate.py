"""Validating the kinematics on the roller-level model: open-loop twists, closed-loop control,
and figures of the ideal plant beside the physics.

Error metric of one open-loop case (dimensionless):

    ε = ‖(Δv_x, Δv_y, L·Δω)‖ / ‖(v_x, v_y, L·ω)‖,

Δ the achieved minus the commanded body twist, L = ``robot.characteristic_length`` (RMS distance
of the wheel centres from the body origin), so that a yaw rate counts as the speed it gives a
wheel.  ε = 0.01 is a 1 % error in the direction and magnitude of the motion.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from .._checks import describe, number
from ..control.controller import wraps_heading
from ..errors import OmnikinWarning, SimulationError
from ..geometry import integrate_body_twist, wrap_angle
from ..kinematics.robot import Robot
from ..simulation.result import SimulationResult
from ..simulation.loop import run_closed_loop
from ..simulation.settings import RunSettings, run_settings
from ..simulation.simulate import (
    check_parts,
    check_pose,
    reference_samples,
    sensing_loop,
)
from .model import PhysicsModel, body_twists

__all__ = [
    "DEFAULT_SPEED",
    "twist_error",
    "default_twists",
    "TwistCase",
    "OpenLoopReport",
    "open_loop",
    "closed_loop",
    "MujocoPlant",
    "plot_comparison",
    "comparison_figure",
]

#: Size ‖(v_x, v_y, L·ω)‖ of the default test twists [m/s].
DEFAULT_SPEED = 0.5


def twist_error(achieved, commanded, length: float):
    """ε = ‖(Δv_x, Δv_y, L·Δω)‖ / ‖(v_x, v_y, L·ω)‖ for body twists of shape (..., 3).

    >>> twist_error([0.99, 0.0, 0.0], [1.0, 0.0, 0.0], 0.3)
    0.01
    """
    a = np.asarray(achieved, dtype=float)
    c = np.asarray(commanded, dtype=float)
    w = np.array([1.0, 1.0, float(length)])
    num = np.linalg.norm((a - c) * w, axis=-1)
    den = np.linalg.norm(c * w, axis=-1)
    out = num / den
    return float(out) if out.ndim == 0 else out


def default_twists(robot: Robot, speed: float = DEFAULT_SPEED) -> np.ndarray:
    """Twelve body twists (v_x, v_y, ω), each of size ‖(v_x, v_y, L·ω)‖ = ``speed``: forward,
    left, counter-clockwise and their reverses, then six mixtures (diagonals, arcs, all three).

    Returns shape (12, 3).
    """
    if not (isinstance(robot, Robot)):
        raise SimulationError(f"robot = {describe(robot)}: must be an omnikin.Robot")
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


@dataclass(frozen=True)
class TwistCase:
    """One open-loop case: a body twist commanded as u = G_b·ξ and held.

    Attributes
    ----------
    commanded : (3,) ξ = (v_x, v_y, ω) [m/s, m/s, rad/s]
    achieved : (3,) mean body twist of the chassis over the hold window (from its free joint)
    from_wheels : (3,) least-squares body twist G_b†·ū of the mean measured hub speeds ū
    error : ε(achieved, commanded), the acceptance number
    slip_error : ε(achieved, from_wheels): what the wheels lose to the floor and the rollers
    tracking_error : ε(from_wheels, commanded): what the speed loops lose
    drift : [m] distance between the final position and the ideal SE(2) integration of ξ over
        the window (same start)
    heading_drift : [rad] final heading minus the ideal one
    relative_drift : ‖(Δx, Δy, L·Δθ)‖ / (‖(v_x, v_y, L·ω)‖·window): drift per distance moved
    """

    commanded: np.ndarray
    achieved: np.ndarray
    from_wheels: np.ndarray
    error: float
    slip_error: float
    tracking_error: float
    drift: float
    heading_drift: float
    relative_drift: float


@dataclass(frozen=True, eq=False)
class OpenLoopReport:
    """The open-loop validation of one model: its cases and the cost of simulating them."""

    robot: Robot
    rollers: int
    cases: tuple
    settle: float
    hold: float
    sim_time: float
    wall_time: float
    kinematics: Robot

    @property
    def max_error(self) -> float:
        """Largest ε over the cases."""
        return max(c.error for c in self.cases)

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second while stepping (one core, this process)."""
        return self.sim_time / self.wall_time if self.wall_time > 0 else math.inf

    def to_dict(self) -> dict:
        """``{"cases": [{"commanded", "achieved", "error"}, …], "max_error", "real_time_factor"}``
        (plain floats; the ``omnikin physics --json`` schema)."""
        return {
            "cases": [
                {
                    "commanded": [float(v) for v in c.commanded],
                    "achieved": [float(v) for v in c.achieved],
                    "error": float(c.error),
                }
                for c in self.cases
            ],
            "max_error": float(self.max_error),
            "real_time_factor": float(self.real_time_factor),
        }


def _kinematics(pm: PhysicsModel, kinematics) -> Robot:
    if not isinstance(pm, PhysicsModel):
        raise SimulationError(
            f"model = {describe(pm)}: must be an omnikin.physics.PhysicsModel "
            f"(see omnikin.physics.load_model)"
        )
    kin = pm.robot if kinematics is None else kinematics
    if not isinstance(kin, Robot) or kin.n_wheels != pm.robot.n_wheels:
        raise SimulationError(
            f"kinematics = {describe(kinematics)}: must be an omnikin.Robot with "
            f"{pm.robot.n_wheels} wheels like the model's"
        )
    return kin


def open_loop(
    model: PhysicsModel,
    twists=None,
    *,
    settle: float = 1.0,
    hold: float = 2.0,
    ramp: float = 0.3,
    kinematics: Robot | None = None,
) -> OpenLoopReport:
    """Command u = G_b·ξ for each body twist ξ, hold it, and measure what the chassis does.

    Each case starts at rest at the origin; the command ramps up linearly over ``ramp`` seconds
    (a step would only make the wheels spin up against friction), is held, and the chassis'
    body twist and the hub speeds are averaged over every physics step of the window
    [``settle``, ``settle`` + ``hold``].

    Parameters
    ----------
    model : PhysicsModel
    twists : (K, 3) body twists (v_x, v_y, ω); default :func:`default_twists` (12 cases)
    settle, hold, ramp : float [s], ramp ≤ settle
    kinematics : Robot or None
        The robot whose G_b computes the commands and whose G_b† the wheel odometry (default the
        model's robot).  Pass :func:`~omnikin.physics.corrected_robot` to test the finite-roller
        correction.  Errors are always against the commanded ξ.
    """
    kin = _kinematics(model, kinematics)
    robot = model.robot
    settle, hold, ramp = (
        number(n, v, low=0.0) for n, v in (("settle", settle), ("hold", hold), ("ramp", ramp))
    )
    if ramp > settle:
        raise SimulationError(f"ramp = {ramp!r} s: must be <= settle = {settle!r} s")
    xis = default_twists(robot) if twists is None else np.asarray(twists, dtype=float)
    if xis.ndim != 2 or xis.shape[1] != 3 or xis.shape[0] == 0 or not np.all(np.isfinite(xis)):
        raise SimulationError(
            f"twists has shape {xis.shape}: expected (K, 3) finite body twists (v_x, v_y, omega)"
        )
    length = robot.characteristic_length
    if np.any(np.linalg.norm(xis * [1.0, 1.0, length], axis=1) == 0):
        raise SimulationError("twists: a zero twist has no relative error; give non-zero twists")
    peak = float(np.abs(kin.body_wheel_speeds(xis)).max())
    if peak > model.max_wheel_speed:
        raise SimulationError(
            f"twists need hub speeds up to {peak:.4g} rad/s, more than the "
            f"{model.max_wheel_speed:.4g} rad/s this model resolves (N = {model.rollers} "
            f"rollers, timestep {model.timestep:g} s); give slower twists or a smaller timestep"
        )
    ts = model.timestep
    n_ramp = max(1, int(round(ramp / ts)))
    n_settle = int(round(settle / ts))
    n_hold = int(round(hold / ts))
    window = n_hold * ts
    d = model.make_data()
    cases = []
    wall = 0.0
    for xi in xis:
        model.reset(d)
        u = kin.body_wheel_speeds(xi)
        quat = np.empty((n_hold, 4))
        vel = np.empty((n_hold, 6))
        hub = np.empty((n_hold, robot.n_wheels))
        t0 = time.perf_counter()
        for k in range(n_settle):
            if k <= n_ramp:
                model.command(d, u * min(1.0, k / n_ramp))
            model.step(d)
        start = model.pose(d)
        model.command(d, u)
        for k in range(n_hold):
            model.step(d)
            quat[k] = d.qpos[3:7]
            vel[k] = d.qvel[0:6]
            hub[k] = d.qvel[model.hub_dof]
        end = model.pose(d)
        wall += time.perf_counter() - t0
        achieved = body_twists(quat, vel).mean(axis=0)
        from_wheels = kin.body_twist(hub.mean(axis=0))
        w, qz = quat[:, 0], quat[:, 3]
        yaw = np.unwrap(
            np.concatenate(
                [
                    [start[2]],
                    np.arctan2(
                        2.0 * (w * qz + quat[:, 1] * quat[:, 2]),
                        1.0 - 2.0 * (quat[:, 2] ** 2 + qz**2),
                    ),
                ]
            )
        )
        ideal = integrate_body_twist(start, xi, window)
        dpos = float(np.hypot(*(end[:2] - ideal[:2])))
        dth = float(yaw[-1] - ideal[2])
        size = float(np.linalg.norm(xi * [1.0, 1.0, length]))
        cases.append(
            TwistCase(
                commanded=xi.copy(),
                achieved=achieved,
                from_wheels=from_wheels,
                error=twist_error(achieved, xi, length),
                slip_error=twist_error(achieved, from_wheels, length),
                tracking_error=twist_error(from_wheels, xi, length),
                drift=dpos,
                heading_drift=dth,
                relative_drift=float(np.hypot(dpos, length * dth)) / (size * window),
            )
        )
    return OpenLoopReport(
        robot=robot,
        rollers=model.rollers,
        cases=tuple(cases),
        settle=settle,
        hold=window,
        sim_time=len(cases) * (n_settle + n_hold) * ts,
        wall_time=wall,
        kinematics=kin,
    )


def closed_loop(
    model: PhysicsModel,
    controller,
    target,
    initial_pose,
    duration: float | None = None,
    dt: float | None = None,
    *,
    settings: RunSettings | None = None,
    wheel_speed_limit: float | None = None,
    wheel_acceleration_limit: float | None = None,
    kinematics: Robot | None = None,
    sensors=None,
    estimator=None,
    slip_detector=None,
) -> SimulationResult:
    """The paper's closed loop with the MuJoCo robot as the plant.

    Every control period ``dt`` (a whole number of physics steps): read the pose (x, y, θ) of the
    chassis (θ unwrapped, continuous), form e = x − x* (Eq.31), the controller's v (Eq.35 or
    Eq.37), the wheel commands u = G(θ)·v (Eq.36 / Eq.38) — scaled down to ``wheel_speed_limit``
    like :func:`~omnikin.simulation.simulate` — and hold them on the actuators for the period.
    Commands beyond :attr:`PhysicsModel.max_wheel_speed` give an :class:`~omnikin.OmnikinWarning`
    (the contact no longer follows the rollers); a diverged simulation a SimulationError.

    Returns a :class:`~omnikin.simulation.result.SimulationResult` (``integrator = "mujoco"``) with
    the same fields as the ideal plant's, so the two can be compared and plotted alike;
    ``wheel_speeds`` are the commands sent.

    ``sensors``, ``estimator``, ``slip_detector`` work as in :func:`omnikin.simulate`; the
    encoders read the hub joints' angles, so any slip is the physics' own.

    The run settings are ``settings=RunSettings(duration, dt, wheel_speed_limit=...,
    wheel_acceleration_limit=...)`` or the same as keywords (``dt`` defaults to 0.01 s there);
    MuJoCo integrates the robot and its actuators, so a ``motor_time_constant`` or the
    ``"euler"`` integrator is refused.
    """
    kin = _kinematics(model, kinematics)
    check_parts(controller, target)
    run = run_settings(
        settings,
        duration,
        0.01 if dt is None and settings is None else dt,
        wheel_speed_limit=wheel_speed_limit,
        wheel_acceleration_limit=wheel_acceleration_limit,
    )
    if run.motor_time_constant is not None or run.integrator != "exact":
        raise SimulationError(
            "closed_loop: settings.motor_time_constant and settings.integrator do not apply to "
            "the MuJoCo plant (it integrates the robot and its actuators itself); leave them "
            "at None and 'exact'"
        )
    dt = run.dt
    ratio = dt / model.timestep
    substeps = int(round(ratio))
    if substeps < 1 or abs(ratio - substeps) > 1e-9 * max(1.0, ratio):
        raise SimulationError(
            f"dt = {dt!r} s: must be a whole multiple of the physics timestep {model.timestep:g} s"
        )
    x0 = check_pose(initial_pose)
    sensing = sensing_loop(kin, dt, x0, sensors, estimator, slip_detector)
    state = controller.start(kin, dt)
    t = run.time_grid()
    ref, ref_vel = reference_samples(target, t, wraps_heading(controller))
    plant = MujocoPlant(model, x0, substeps)
    rec = run_closed_loop(
        kin,
        controller,
        target,
        plant,
        t,
        ref,
        ref_vel,
        dt=dt,
        wheel_speed_limit=run.wheel_speed_limit,
        wheel_acceleration_limit=run.wheel_acceleration_limit,
        state=state,
        sensing=sensing,
    )
    if plant.peak > model.max_wheel_speed:
        warnings.warn(
            f"closed_loop: wheel commands reached {plant.peak:.4g} rad/s, beyond the "
            f"{model.max_wheel_speed:.4g} rad/s the model resolves at timestep "
            f"{model.timestep:g} s with {model.rollers} rollers; the physics is inaccurate there "
            f"(use a smaller timestep or a wheel_speed_limit)",
            OmnikinWarning,
            stacklevel=2,
        )
    return SimulationResult(
        t=t,
        pose=rec.pose,
        reference=ref,
        reference_velocity=ref_vel,
        error=rec.error,
        wheel_speeds=rec.wheel_speeds,
        saturation=rec.saturation,
        dt=dt,
        integrator="mujoco",
        robot=model.robot,
        controller=controller,
        target=target,
        controller_flags=rec.flags,
        estimate=rec.estimate,
        estimate_covariance=rec.covariance,
        slip=rec.slip,
    )


class MujocoPlant:
    """The MuJoCo robot as a plant of the closed loop (:class:`omnikin.simulation.loop.Plant`):
    ``pose()`` reads the chassis pose (θ unwrapped, continuous), ``apply(u)`` holds the wheel
    commands on the hub actuators for ``substeps`` physics steps."""

    def __init__(self, model: PhysicsModel, pose, substeps: int) -> None:
        self.model = model
        self.data = model.make_data(pose)
        self.substeps = int(substeps)
        self.theta = float(pose[2])
        self.peak = 0.0
        self.steps = 0

    def pose(self) -> np.ndarray:
        p = self.model.pose(self.data)
        self.theta += wrap_angle(p[2] - self.theta)
        return np.array([p[0], p[1], self.theta])

    def wheel_angles(self) -> np.ndarray:
        """The hub joints' angles φ_i [rad] (what the encoders count; slip is the physics')."""
        return self.data.qpos[self.model.hub_qpos].copy()

    def apply(self, wheel_speeds) -> None:
        self.peak = max(self.peak, float(np.abs(wheel_speeds).max()))
        self.model.command(self.data, wheel_speeds)
        try:
            self.model.step(self.data, self.substeps)
        except SimulationError as exc:
            raise SimulationError(
                f"{exc} (control step {self.steps}, peak wheel command {self.peak:.4g} rad/s, "
                f"resolved up to {self.model.max_wheel_speed:.4g} rad/s)"
            ) from None
        self.steps += 1


# ----------------------------------------------------------------------------- figures
def plot_comparison(
    ideal: SimulationResult, physics: SimulationResult, axes, *, labels=("ideal plant", "MuJoCo")
):
    """Ideal plant and physics side by side on three Axes: (a) paths in the x–y plane with the
    target, (b) position error ‖(e_x, e_y)‖ [m] and |e_θ| [rad] against t, (c) wheel commands
    u_i(t) (ideal dashed, physics solid).  Returns the artists drawn."""
    from ..figures.run import WHEEL_COLORS

    a0, a1, a2 = axes
    arts = []
    ref = physics.reference
    if np.all(np.ptp(ref, axis=0) == 0.0):
        arts += a0.plot(
            ref[0, 0], ref[0, 1], marker="*", ms=14, color="tab:red", ls="none", label="target x*"
        )
    else:
        arts += a0.plot(
            ref[:, 0], ref[:, 1], color="tab:red", ls=":", lw=1.2, label="target path x*(t)"
        )
    for res, lab, color, ls in (
        (ideal, labels[0], "tab:blue", "--"),
        (physics, labels[1], "tab:orange", "-"),
    ):
        arts += a0.plot(res.pose[:, 0], res.pose[:, 1], color=color, ls=ls, lw=1.5, label=lab)
        arts += a1.plot(
            res.t,
            np.hypot(res.error[:, 0], res.error[:, 1]),
            color=color,
            ls=ls,
            lw=1.3,
            label=f"‖e_xy‖ [m], {lab}",
        )
        arts += a1.plot(
            res.t,
            np.abs(res.error[:, 2]),
            color=color,
            ls=ls,
            lw=0.9,
            alpha=0.6,
            label=f"|e_θ| [rad], {lab}",
        )
    arts += a0.plot(
        physics.pose[0, 0],
        physics.pose[0, 1],
        marker="o",
        ms=7,
        color="black",
        ls="none",
        label="start x₀",
    )
    for i in range(physics.wheel_speeds.shape[1]):
        color = WHEEL_COLORS[i % len(WHEEL_COLORS)]
        arts += a2.plot(ideal.t, ideal.wheel_speeds[:, i], color=color, ls="--", lw=0.9)
        arts += a2.plot(
            physics.t, physics.wheel_speeds[:, i], color=color, lw=1.1, label=f"u{i + 1}"
        )
    a0.set_aspect("equal", adjustable="datalim")
    a0.set_xlabel("x [m]")
    a0.set_ylabel("y [m]")
    a1.set_xlabel("t [s]")
    a1.set_ylabel("tracking error")
    a1.set_yscale("symlog", linthresh=1e-3)
    a2.set_xlabel("t [s]")
    a2.set_ylabel("wheel command u [rad/s] (ideal dashed)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="x-small")
    return arts


def comparison_figure(runs, *, title: str = ""):
    """A figure with one row of :func:`plot_comparison` per ``(label, ideal, physics)`` in
    ``runs``.  Returns a ``matplotlib.figure.Figure`` (no pyplot state; save it yourself)."""
    from matplotlib.figure import Figure

    runs = list(runs)
    if not runs:
        raise SimulationError("comparison_figure needs at least one (label, ideal, physics) run")
    fig = Figure(figsize=(16, 4.8 * len(runs)), layout="constrained", dpi=100)
    axes = np.atleast_2d(fig.subplots(len(runs), 3))
    for row, (label, ideal, physics) in enumerate(runs):
        plot_comparison(ideal, physics, axes[row])
        for col, what in enumerate(("path", "error", "wheel commands")):
            axes[row, col].set_title(f"{label}: {what}", fontsize="medium")
    if title:
        fig.suptitle(title, fontsize="large")
    return fig
