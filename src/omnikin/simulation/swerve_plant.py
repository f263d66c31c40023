"""The ideal swerve plant: modules steer at their rate limit and, while misaligned, push only the
aligned component; the body moves with the least-squares twist of the contact velocities.

Each step of dt, for module i with commanded contact velocity (from the command's pair
(u_ix, u_iy), :mod:`omnikin.kinematics.swerve_command`):

1. the module state to reach: spin and angle, flipped for the whole robot
   (:func:`~omnikin.kinematics.swerve_optimise.optimise_modules`, ``"robot"`` or WPILib's
   ``"module"``) from the angle a_i it has now; a module at rest keeps its angle;
2. the module turns towards the target angle θ*_i (the shortest way) at its steering rate limit
   until it gets there, then holds it: a(t) goes linearly from a_0 to a_1 in
   min(dt, |θ*_i − a_0|/rate) (at once without a limit);
3. its wheel spins at the commanded signed speed s_i, and the contact moves with the component
   of the commanded velocity along the module: s_i·cos(θ*_i − a(t))·(cos a(t), sin a(t)) — the
   other component slides (a module pointing the wrong way cannot push).  Its mean over the step
   is exact: (s/2)·[(cos θ*, sin θ*) + mean of (cos(2a − θ*), sin(2a − θ*))] over the turn,
   the aligned velocity for the rest of the step;
4. the body moves with the least-squares body twist of those mean contact velocities (two
   equations per module, as Eq.28 for omni and mecanum wheels), held over the step and integrated
   exactly (SE(2) exponential) or by Euler.

With no steering rate limit the modules reach their targets at once and the plant is the
kinematic model itself.  The closed loop is :func:`omnikin.simulation.loop.run_closed_loop`,
shared with every other plant: :func:`simulate_swerve` drives it with a
:class:`~omnikin.kinematics.swerve_command.SwerveCommandModel` as the controller's robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import number, show
from ..errors import SimulationError
from ..kinematics.swerve import SwerveRobot, _wrap
from ..kinematics.swerve_command import SwerveCommandModel
from ..kinematics.swerve_optimise import METHODS, optimise_modules
from .plant import INTEGRATORS, _step_one

__all__ = ["SwervePlant", "SwerveRun", "simulate_swerve"]


def _mean_aligned(speed, target, a0, a1) -> np.ndarray:
    """Mean over a linear sweep a0 → a1 of s·cos(θ* − a)·(cos a, sin a), shape (n, 2)."""
    d = a1 - a0
    small = np.abs(d) < 1e-9
    dd = np.where(small, 1.0, d)
    am = 0.5 * (a0 + a1)
    cx = np.where(
        small,
        np.cos(2 * am - target),
        (np.sin(2 * a1 - target) - np.sin(2 * a0 - target)) / (2 * dd),
    )
    cy = np.where(
        small,
        np.sin(2 * am - target),
        (np.cos(2 * a0 - target) - np.cos(2 * a1 - target)) / (2 * dd),
    )
    return 0.5 * speed[:, None] * np.stack([np.cos(target) + cx, np.sin(target) + cy], axis=1)


class SwervePlant:
    """The ideal swerve plant (module documentation) as the closed loop drives it.

    Parameters
    ----------
    robot : SwerveRobot
    pose : (x, y, θ)
    dt : float
        Control period [s].
    integrator : {"exact", "euler"}
    module_angles : array_like, optional
        The modules' angles at the start [rad] (default 0: unsteered).
    optimise : {"robot", "module"}
        Which flips (omnikin's robot-level choice or WPILib's per-module ``optimize``).

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> robot = SwerveRobot.square(0.3, radius=0.05, steering_rate_limit=math.pi / 2)
    >>> plant = SwervePlant(robot, (0.0, 0.0, 0.0), dt=0.5)
    >>> cmd = SwerveCommandModel(robot).body_wheel_speeds([0.0, 1.0, 0.0])   # strafe left
    >>> plant.apply(cmd)                      # modules turn 45 of the 90 degrees
    >>> np.degrees(plant.module_angles()).round(9).tolist()
    [45.0, 45.0, 45.0, 45.0]
    >>> plant.apply(cmd); plant.apply(cmd)    # aligned after 1 s, then 0.5 s of full push
    >>> (plant.pose().round(6) + 0.0).tolist()   # and 1/π m forward while they were turning
    [0.31831, 1.0, 0.0]
    """

    __slots__ = (
        "_angles",
        "_dt",
        "_exact",
        "_last_twist",
        "_method",
        "_model",
        "_rate",
        "_robot",
        "_x",
    )

    def __init__(
        self,
        robot: SwerveRobot,
        pose,
        *,
        dt: float,
        integrator: str = "exact",
        module_angles=None,
        optimise: str = "robot",
    ) -> None:
        if not isinstance(robot, SwerveRobot):
            raise SimulationError(f"robot = {show(robot)}: must be an omnikin SwerveRobot")
        if integrator not in INTEGRATORS:
            raise SimulationError(
                f"integrator = {integrator!r}: must be one of {', '.join(INTEGRATORS)}"
            )
        if optimise not in METHODS:
            raise SimulationError(
                f"optimise = {show(optimise)}: must be one of {', '.join(METHODS)}"
            )
        self._robot = robot
        self._model = SwerveCommandModel(robot)
        self._x = np.array(pose, dtype=float)
        self._dt = number("dt", dt, low=0.0)
        self._exact = integrator == "exact"
        self._angles = (
            np.zeros(robot.n_modules)
            if module_angles is None
            else _wrap(np.array(module_angles, dtype=float))
        )
        if self._angles.shape != (robot.n_modules,):
            raise SimulationError(
                f"module_angles has shape {self._angles.shape}: expected ({robot.n_modules},)"
            )
        self._rate = robot.steering_rate_limits
        self._method = optimise
        self._last_twist = np.zeros(3)

    def pose(self) -> np.ndarray:
        return self._x

    def module_angles(self) -> np.ndarray:
        """Where each module points now [rad], in (−π, π]."""
        return self._angles.copy()

    def body_twist(self) -> np.ndarray:
        """The body twist the last step held [m/s, m/s, rad/s]."""
        return self._last_twist.copy()

    def apply(self, command) -> None:
        """Hold the command (2n contact-velocity components [rad/s]) for one step."""
        u = np.asarray(command, dtype=float)
        if u.shape != (self._model.n_wheels,):
            raise SimulationError(
                f"the swerve command has shape {u.shape}: expected "
                f"({self._model.n_wheels},), (u_x, u_y) per module"
            )
        wanted = self._model.module_states(u, self._angles)
        target = optimise_modules(self._robot, wanted, self._angles, method=self._method)
        turn = _wrap(target.angles - self._angles)
        step = np.clip(turn, -self._rate * self._dt, self._rate * self._dt)
        a0 = self._angles
        a1 = a0 + step
        # the share of the step spent turning (at the rate limit); aligned for the rest of it
        with np.errstate(invalid="ignore", divide="ignore"):
            busy = np.where(
                np.isinf(self._rate), 0.0, np.minimum(1.0, np.abs(turn) / (self._rate * self._dt))
            )
        v = target.speeds * self._robot.radii
        sweep = _mean_aligned(v, target.angles, a0, a1)
        held = _mean_aligned(v, target.angles, a1, a1)
        w = busy[:, None] * sweep + (1.0 - busy[:, None]) * held
        twist = w.reshape(-1) @ self._robot.velocity_pseudo_inverse.T
        self._angles = _wrap(a1)
        self._last_twist = twist
        self._x = _step_one(self._x, twist, self._dt, self._exact)


@dataclass(frozen=True, eq=False)
class SwerveRun:
    """A closed-loop run of a swerve robot: samples t (K,), pose (K, 3), reference (K, 3),
    error (K, 3), command (K, 2n) [rad/s], module_angles (K, n) [rad] before each step."""

    t: np.ndarray
    pose: np.ndarray
    reference: np.ndarray
    error: np.ndarray
    command: np.ndarray
    module_angles: np.ndarray


class _Recording:
    """The plant, recording its module angles before each step (the loop sees a Plant)."""

    def __init__(self, plant: SwervePlant) -> None:
        self.plant = plant
        self.angles: list[np.ndarray] = []

    def pose(self) -> np.ndarray:
        return self.plant.pose()

    def apply(self, u) -> None:
        self.angles.append(self.plant.module_angles())
        self.plant.apply(u)


def simulate_swerve(
    robot: SwerveRobot,
    controller,
    target,
    initial_pose,
    duration: float,
    dt: float,
    *,
    wheel_speed_limit: float | None = None,
    integrator: str = "exact",
    module_angles=None,
    optimise: str = "robot",
) -> SwerveRun:
    """Run ``controller`` (any :class:`~omnikin.control.Controller`, e.g. the paper's
    :class:`~omnikin.ExponentialController`) on the ideal swerve plant.

    The controller's robot is the :class:`~omnikin.kinematics.swerve_command.SwerveCommandModel`
    of ``robot`` (so the paper's laws compute u = G(θ)·v unchanged); ``wheel_speed_limit``
    [rad/s] bounds every module's spin (the loop scales the whole command).
    """
    from ..control.controller import wraps_heading
    from ..targets import StaticTarget
    from .loop import run_closed_loop
    from .simulate import (
        check_parts,
        check_pose,
        check_settings,
        reference_samples,
        time_grid,
    )

    if not isinstance(robot, SwerveRobot):
        raise SimulationError(f"robot = {show(robot)}: must be an omnikin SwerveRobot")
    if not callable(getattr(target, "evaluate", None)):
        target = StaticTarget(tuple(check_pose(target, "target")))
    check_parts(controller, target)
    duration, dt, limit, _ = check_settings(duration, dt, integrator, wheel_speed_limit)
    x0 = check_pose(initial_pose)
    model = SwerveCommandModel(robot)
    state = controller.start(model, dt)
    t = time_grid(duration, dt)
    ref, ref_vel = reference_samples(target, t, wraps_heading(controller))
    plant = _Recording(
        SwervePlant(
            robot, x0, dt=dt, integrator=integrator, module_angles=module_angles, optimise=optimise
        )
    )
    rec = run_closed_loop(
        model,
        controller,
        target,
        plant,
        t,
        ref,
        ref_vel,
        dt=dt,
        wheel_speed_limit=limit,
        state=state,
    )
    return SwerveRun(
        t=t,
        pose=rec.pose,
        reference=ref,
        error=rec.error,
        command=rec.wheel_speeds,
        module_angles=np.array(plant.angles),
    )


def transition_yaw(
    robot: SwerveRobot,
    states,
    current_angles,
    *,
    dt: float = 1e-3,
    optimise: str = "robot",
    duration: float | None = None,
) -> float:
    """Heading change [rad] while the modules steer from ``current_angles`` to ``states`` (held
    as the command) and beyond until all are aligned (or ``duration``), minus the heading
    change the command itself asks for over that time: the yaw the steering transition causes.
    """
    model = SwerveCommandModel(robot)
    vec = states.vectors(robot.radii) / robot.radii[:, None]
    command = vec.reshape(-1)
    plant = SwervePlant(
        robot, (0.0, 0.0, 0.0), dt=dt, module_angles=current_angles, optimise=optimise
    )
    omega = float((command @ model.body_pseudo_inverse.T)[2])
    rate = float(np.min(robot.steering_rate_limits))
    if duration is None:
        duration = (math.pi + 0.1) / rate
    k = math.ceil(duration / dt)
    for _ in range(k):
        plant.apply(command)
    return float(plant.pose()[2] - omega * k * dt)
