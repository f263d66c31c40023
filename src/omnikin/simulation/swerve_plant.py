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
   exactly (SE(2) exponential) or by Euler;
5. each module's drive encoder turns with the ground: its wheel rolls with the body's contact
   velocity along the module's axis, Δφ_i = ∫ (cos a, sin a)·A_i·ξ dt / r_i (exact over the
   sweep; :meth:`SwervePlant.wheel_angles`), and its absolute steering encoder reads a_i
   (:meth:`SwervePlant.module_angles`).  A module with an injected
   :class:`~omnikin.simulation.plant.SlipEvent` (``wheel`` = the module's number) pushes only
   (1 − fraction) of its aligned velocity while its wheel spins at the full one (the encoder
   reads it): the slip the residual of :mod:`omnikin.sensing.swerve` detects.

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
from .plant import INTEGRATORS, PlantImperfections, SlipEvent, _step_one
from .swerve_batch import module_spins
from .swerve_result import SwerveSimulationResult  # re-exported: its home is .swerve_result

__all__ = ["SwervePlant", "SwerveRun", "SwerveSimulationResult", "simulate_swerve"]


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


def _mean_axis(a0, a1) -> np.ndarray:
    """Mean of (cos a, sin a) over a linear sweep a0 → a1, shape (n, 2)."""
    d = a1 - a0
    small = np.abs(d) < 1e-9
    dd = np.where(small, 1.0, d)
    am = 0.5 * (a0 + a1)
    cx = np.where(small, np.cos(am), (np.sin(a1) - np.sin(a0)) / dd)
    cy = np.where(small, np.sin(am), (np.cos(a0) - np.cos(a1)) / dd)
    return np.stack([cx, cy], axis=1)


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
    slip_events : sequence of omnikin.simulation.plant.SlipEvent
        Injected slips (``wheel`` = module number, 1-based).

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
        "_events",
        "_phi",
        "_k",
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
        slip_events=(),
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
        self._phi = np.zeros(robot.n_modules)
        self._k = 0
        self._events = tuple(slip_events)
        for e in self._events:
            if not isinstance(e, SlipEvent):
                raise SimulationError(
                    f"slip_events: {show(e)} is not an omnikin.simulation.plant.SlipEvent"
                )
            if e.wheel > robot.n_modules:
                raise SimulationError(
                    f"slip.events.wheel = {e.wheel}: the robot has {robot.n_modules} modules"
                )

    def pose(self) -> np.ndarray:
        return self._x

    def module_angles(self) -> np.ndarray:
        """Where each module points now [rad], in (−π, π]."""
        return self._angles.copy()

    def wheel_angles(self) -> np.ndarray:
        """Each module's accumulated drive-wheel angle [rad] (what its drive encoder reads)."""
        return self._phi.copy()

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
        slipping = np.zeros(self._robot.n_modules, dtype=bool)
        if self._events:
            keep = np.ones(self._robot.n_modules)
            for e in self._events:
                if e.active(self._k * self._dt):
                    keep[e.wheel - 1] *= 1.0 - e.fraction
                    slipping[e.wheel - 1] = True
            pushed = w
            w = w * keep[:, None]
        twist = w.reshape(-1) @ self._robot.velocity_pseudo_inverse.T
        # the drive encoders: the wheel rolls with the body's contact velocity along its axis
        # (mean of (cos a, sin a) over the sweep, then aligned at a1); a slipping module's
        # wheel spins with what it pushes
        ground = (twist @ self._robot.velocity_matrix.T).reshape(-1, 2)
        axis = busy[:, None] * _mean_axis(a0, a1) + (1.0 - busy[:, None]) * np.stack(
            [np.cos(a1), np.sin(a1)], axis=1
        )
        roll = np.sum(ground * axis, axis=1)
        if slipping.any():
            roll = np.where(slipping, np.sum(pushed * axis, axis=1), roll)
        self._phi = self._phi + self._dt * roll / self._robot.radii
        self._angles = _wrap(a1)
        self._last_twist = twist
        self._k += 1
        self._x = _step_one(self._x, twist, self._dt, self._exact)


@dataclass(frozen=True, eq=False)
class SwerveRun:
    """A closed-loop run of a swerve robot: samples t (K,), pose (K, 3), reference (K, 3),
    error (K, 3), command (K, 2n) [rad/s], module_angles (K, n) [rad] before each step
    (what :func:`omnikin.physics.swerve_loop.swerve_closed_loop` returns)."""

    t: np.ndarray
    pose: np.ndarray
    reference: np.ndarray
    error: np.ndarray
    command: np.ndarray
    module_angles: np.ndarray


class _Recording:
    """The plant, recording its module angles before each step (the loop sees a Plant; the
    sensors read its encoders through it)."""

    def __init__(self, plant: SwervePlant) -> None:
        self.plant = plant
        self.angles: list[np.ndarray] = []

    def pose(self) -> np.ndarray:
        return self.plant.pose()

    def wheel_angles(self) -> np.ndarray:
        return self.plant.wheel_angles()

    def module_angles(self) -> np.ndarray:
        return self.plant.module_angles()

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
    wheel_acceleration_limit: float | None = None,
    integrator: str = "exact",
    module_angles=None,
    optimise: str = "robot",
    progress=None,
    sensors=None,
    estimator=None,
    slip_detector=None,
    slip_events=(),
    imperfections=None,
) -> SwerveSimulationResult:
    """Run ``controller`` (any :class:`~omnikin.control.Controller`, e.g. the paper's
    :class:`~omnikin.ExponentialController`, :class:`~omnikin.control.decoupled.DecoupledController`
    or :class:`~omnikin.control.mpc.MPCController`) on the ideal swerve plant.

    Parameters
    ----------
    robot : SwerveRobot
    controller : Controller
        Its robot is the :class:`~omnikin.kinematics.swerve_command.SwerveCommandModel` of
        ``robot`` (so the paper's laws compute u = G(θ)·v unchanged).
    target : a target, or a pose (x, y, θ)
    initial_pose : (x, y, θ) [m, m, rad]
    duration, dt : float [s]
    wheel_speed_limit : float or None
        L [rad/s]: every module's spin |u_i| ≤ L (the loop scales the whole command).
    wheel_acceleration_limit : float or None
        α [rad/s²]: every module's command changes by |u_i − u_i,prev| ≤ α·dt per step (the
        contact velocity's change, a disc; the loop scales the whole command as for wheels).
    integrator : {"exact", "euler"}
    module_angles : array_like or None
        The modules' angles at the start [rad] (default 0: unsteered).
    optimise : {"robot", "module"}
        The plant's flips (:class:`SwervePlant`).
    progress : callable or None
        ``progress(k, K)`` about every 1 % of the steps.
    sensors, estimator, slip_detector
        As for :func:`omnikin.simulate` (:mod:`omnikin.sensing.swerve`): drive encoders read
        each module's spin, absolute steering encoders its angle (to the encoders' resolution);
        :class:`~omnikin.sensing.WheelOdometry`/:class:`~omnikin.sensing.GyroOdometry` are the
        swerve odometry, :class:`~omnikin.sensing.KalmanFilter` the EKF on the swerve forward
        kinematics; the slip detector names the module.
    slip_events : sequence of omnikin.simulation.plant.SlipEvent
        Injected slips (``wheel`` = module number).
    imperfections : omnikin.simulation.plant.PlantImperfections or None
        As for :func:`omnikin.simulate`: its ``slip_events`` join ``slip_events``; a traction
        limit or a command latency is refused (not modelled on the swerve plant).

    Returns
    -------
    SwerveSimulationResult
        The fields of :class:`~omnikin.simulation.result.SimulationResult` (``wheel_speeds``:
        each module's commanded spin |u_i| [rad/s], n columns), ``command`` (the stacked
        (u_ix, u_iy) per module, 2n columns) and ``module_angles``.

    Raises
    ------
    SimulationError
        Bad settings, before any step; a diverged run.

    Examples
    --------
    >>> import omnikin
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> robot = SwerveRobot.square(0.3, radius=0.05, steering_rate_limit=10.0)
    >>> res = simulate_swerve(robot, omnikin.ExponentialController(1.0), (1.0, 0.0, 0.0),
    ...                       (0.0, 0.0, 0.0), 8.0, 0.01, wheel_speed_limit=20.0)
    >>> bool(res.module_speeds.max() <= 20.0), bool(abs(res.error[-1]).max() < 1e-3)
    (True, True)
    """
    from ..budget import check_simulation
    from ..control.controller import wraps_heading
    from ..targets import StaticTarget
    from ..targets.expressions import check_target_between_samples
    from .loop import run_closed_loop
    from .simulate import (
        check_acceleration_limit,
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
    check_parts(controller, target, progress)
    duration, dt, limit, _ = check_settings(duration, dt, integrator, wheel_speed_limit)
    accel = check_acceleration_limit(wheel_acceleration_limit)
    x0 = check_pose(initial_pose)
    slip_events = tuple(slip_events) + _imperfect_slips(imperfections)
    model = SwerveCommandModel(robot)
    check_simulation(time_grid(duration, dt).size, model.n_wheels)  # memory, before work
    sensing = None
    if estimator is not None or sensors is not None or slip_detector is not None:
        from ..sensing.swerve import SwerveSensingLoop

        sensing = SwerveSensingLoop(model, dt, x0, sensors, estimator, slip_detector)
    state = controller.start(model, dt)
    t = time_grid(duration, dt)
    ref, ref_vel = reference_samples(target, t, wraps_heading(controller))
    check_target_between_samples(target, t[0], t[-1], error=SimulationError)
    plant = _Recording(
        SwervePlant(
            robot,
            x0,
            dt=dt,
            integrator=integrator,
            module_angles=module_angles,
            optimise=optimise,
            slip_events=slip_events,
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
        wheel_acceleration_limit=accel,
        progress=progress,
        state=state,
        sensing=sensing,
    )
    return SwerveSimulationResult(
        t=t,
        pose=rec.pose,
        reference=ref,
        reference_velocity=ref_vel,
        error=rec.error,
        wheel_speeds=module_spins(rec.wheel_speeds),
        saturation=rec.saturation,
        dt=dt,
        integrator=integrator,
        robot=robot,
        controller=controller,
        target=target,
        controller_flags=rec.flags,
        estimate=rec.estimate,
        estimate_covariance=rec.covariance,
        slip=rec.slip,
        module_angles=np.array(plant.angles),
        command=rec.wheel_speeds,
    )


def _imperfect_slips(imperfections) -> tuple:
    """The slip events of ``imperfections``; what the swerve plant does not model is refused."""
    if imperfections is None:
        return ()
    if not isinstance(imperfections, PlantImperfections):
        raise SimulationError(
            f"imperfections = {show(imperfections)}: must be an "
            f"omnikin.simulation.plant.PlantImperfections"
        )
    if imperfections.traction_limit is not None or imperfections.latency_steps:
        raise SimulationError(
            "imperfections: the swerve plant models slip events only (no traction_limit, "
            "no latency)"
        )
    return imperfections.slip_events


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
