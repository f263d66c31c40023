"""``simulate``: one closed-loop run of a controller driving the paper's ideal plant."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._checks import describe, real_array, refuse_unordered, show
from ..budget import check_simulation
from ..control.controller import check_controller, wraps_heading
from ..errors import SimulationError
from ..targets.expressions import check_target_between_samples
from ..geometry import wrap_angle
from ..kinematics.robot import Robot
from ..kinematics.swerve import SwerveRobot, is_swerve
from .loop import run_closed_loop
from .plant import IdealPlant, PlantImperfections
from ..targets import StaticTarget
from .result import SimulationResult

if TYPE_CHECKING:
    from ..control.controller import Controller
    from ..motors.drivetrain import Drivetrain
    from ..sensing.sensors import Sensors
    from ..sensing.slip import SlipDetector
    from ..targets.base import Target

from .settings import (  # re-exported: their home is .settings
    MAX_STEPS,
    RunSettings,
    check_acceleration_limit,
    check_settings,
    run_settings,
    time_grid,
)

__all__ = [
    "simulate",
    "time_grid",
    "MAX_STEPS",
    "POSE_LIMIT",
    "check_settings",
    "check_parts",
    "check_pose",
    "reference_samples",
    "check_acceleration_limit",
    "sensing_loop",
    "RunSettings",
    "run_settings",
    "as_target",
]

#: simulate's keywords handed to the swerve plant (simulation/swerve_result.py decides)
_SWERVE_KEYS = frozenset(
    "settings integrator wheel_speed_limit wheel_acceleration_limit motor_time_constant "
    "progress sensors estimator slip_detector imperfections drivetrain".split()
)


def check_parts(controller, target, progress=None) -> None:
    """Refuse a controller, target or progress callback that cannot play its part."""
    check_controller(controller)
    if not callable(getattr(target, "evaluate", None)):
        raise SimulationError(
            f"target = {type(target).__name__} object: must be a target with "
            f"evaluate(t) (e.g. omnikin.StaticTarget((x, y, theta)))"
        )
    if progress is not None and not callable(progress):
        raise SimulationError(f"progress = {show(progress)}: must be a callable progress(k, K)")


#: Poses and targets farther than this from the origin [m, rad] are refused (the arithmetic of a
#: run, squared distances included, must stay far inside the floating-point range).
POSE_LIMIT = 1e9


def check_pose(initial_pose, name: str = "initial_pose") -> np.ndarray:
    """The initial pose as a finite (3,) array within :data:`POSE_LIMIT`, or a
    :class:`SimulationError`."""
    refuse_unordered(
        name,
        initial_pose,
        "must be 3 finite numbers (x [m], y [m], theta [rad])",
        error=SimulationError,
    )
    x0 = real_array(initial_pose)  # complex, booleans, text, mappings: refused
    if x0 is None or x0.shape != (3,) or not np.all(np.isfinite(x0)):
        raise SimulationError(
            f"{name} = {show(initial_pose)}: must be 3 finite numbers (x [m], y [m], theta [rad])"
        )
    if np.max(np.abs(x0)) > POSE_LIMIT:
        raise SimulationError(
            f"{name} = {show(initial_pose)}: must lie within {POSE_LIMIT:g} of the origin"
        )
    return x0


def reference_samples(target, t: np.ndarray, wrap_heading: bool):
    """x*(t_k), ẋ*(t_k) on the grid, checked (shape, finite).  With ``wrap_heading=False`` the
    heading is atan2's principal value, as Eq.48 literally gives it."""
    ref, ref_vel = target.evaluate(t)
    ref = np.array(ref, dtype=float)
    ref_vel = np.array(ref_vel, dtype=float)
    if ref.shape != (t.size, 3) or ref_vel.shape != (t.size, 3):
        raise SimulationError(
            f"target.evaluate returned shapes {ref.shape}, {ref_vel.shape}; "
            f"expected ({t.size}, 3) each"
        )
    bad = ~(np.all(np.isfinite(ref), axis=1) & np.all(np.isfinite(ref_vel), axis=1))
    if bad.any():
        raise SimulationError(f"the target is not finite at t = {t[np.argmax(bad)]:g} s")
    far = np.max(np.abs(ref), axis=1) > POSE_LIMIT
    if far.any():
        raise SimulationError(
            f"the target is farther than {POSE_LIMIT:g} from the origin at "
            f"t = {t[np.argmax(far)]:g} s"
        )
    if not wrap_heading:
        ref[:, 2] = wrap_angle(ref[:, 2])  # literal Eq.48: atan2's principal value
    return ref, ref_vel


def simulate(
    robot: Robot | SwerveRobot,
    controller: Controller,
    target: Target | ArrayLike,
    initial_pose: ArrayLike,
    duration: float | None = None,
    dt: float | None = None,
    *,
    settings: RunSettings | None = None,
    integrator: str = "exact",
    wheel_speed_limit: float | None = None,
    wheel_acceleration_limit: float | None = None,
    motor_time_constant: float | None = None,
    progress: Callable[[int, int], object] | None = None,
    sensors: Sensors | None = None,
    estimator=None,  # any registered estimator (omnikin.sensing: WheelOdometry, KalmanFilter, …)
    slip_detector: SlipDetector | None = None,
    imperfections: PlantImperfections | None = None,
    drivetrain: Drivetrain | None = None,
) -> SimulationResult:
    """Simulate ``controller`` steering ``robot`` towards ``target`` from ``initial_pose``.

    At each sample t_k = k·dt (t < duration): the error e_k = x_k − x*(t_k) (Eq.31), the
    controller's wheel command u_k (for the paper's laws, u_k = G(θ_k)·v_k of Eq.36 or Eq.38),
    the optional wheel-speed limit (the whole vector scaled so max|u_i| ≤ limit, which keeps the
    direction of travel), the optional first-order motor lag, then the plant moves with the
    least-squares body twist G_b†u (Eq.28) held over the step.  The loop is
    :func:`omnikin.simulation.loop.run_closed_loop`, shared by every plant.

    Parameters
    ----------
    robot : Robot or SwerveRobot
        A swerve robot runs on the ideal swerve plant and returns a
        :class:`~omnikin.simulation.swerve_result.SwerveSimulationResult` (docs/swerve.md).
    controller : Controller
        Any :class:`omnikin.control.Controller` (``start`` and ``step``), e.g.
        :class:`~omnikin.ExponentialController` or :class:`~omnikin.PIController`.
    target : a target with ``evaluate(t) -> (pose (K,3), velocity (K,3))`` (see omnikin.targets),
        or a pose (x, y, θ), which is a :class:`~omnikin.StaticTarget`
    initial_pose : (x, y, θ) [m, m, rad]
    duration, dt : float [s]
        The keyword form of the run settings (with the four below); or give ``settings``.
    settings : RunSettings or None
        duration, dt, integrator and limits as one value checked when it was made
        (:class:`~omnikin.RunSettings`); not together with the keyword form.
    integrator : ``"exact"`` (zero-order hold + SE(2) exponential, default) or ``"euler"`` (the
        paper's ẋ = G†u forward Euler step)
    wheel_speed_limit : float or None
        u_max [rad/s] applied to every wheel.
    wheel_acceleration_limit : float or None
        a_max [rad/s²]: the command sent changes by at most a_max·dt per wheel and step (from
        rest before the first step), scaled as a whole so the twist direction is kept where it
        can be (:func:`omnikin.control.rate_limited`).
    motor_time_constant : float or None
        τ [s] of a first-order motor lag (None: ideal motors, as in the paper).
    progress : callable or None
        Called as ``progress(k, K)`` about every 1 % of the steps (for progress bars).
    sensors : omnikin.sensing.Sensors or None
        Encoders, gyro, absolute pose sensor and the seed of their noise.
    estimator : omnikin.sensing.WheelOdometry, GyroOdometry, KalmanFilter or None
        With an estimator (it needs ``sensors``) the controller sees the estimate x̂, not the
        true pose; the result gains ``estimate``, ``estimate_covariance`` and ``slip``.
    slip_detector : omnikin.sensing.SlipDetector or None
        Flags slip from the encoders' least-squares residual (needs an estimator; robots with
        more than three wheels); the Kalman filter down-weights the flagged wheels.
    imperfections : omnikin.simulation.plant.PlantImperfections or None
        Injected slip events, a traction limit per wheel and command latency in whole steps.
    drivetrain : omnikin.motors.Drivetrain or None
        Drive this robot's motors, mass and battery instead of the ideal plant: the wheel
        command goes to per-wheel velocity loops (:mod:`omnikin.simulation.drivetrain_plant`).
        Its robot must be ``robot``; not with ``motor_time_constant`` or ``imperfections``.

    Returns
    -------
    SimulationResult
        The samples t_k, poses, references, errors, wheel commands, limit factors (and the
        estimate, its covariance and slip flags with an estimator); ``.metrics()`` summarises.

    Raises
    ------
    SimulationError
        Settings that cannot work — non-positive or non-finite dt/duration, dt > duration, a gain
        that makes the discrete loop diverge (e.g. λ·dt ≥ 2), a bad integrator name — before any
        step runs; a non-finite value during the run (naming the step).

    Examples
    --------
    >>> import omnikin
    >>> res = simulate(omnikin.presets.four_mecanum(), omnikin.ExponentialController(0.8),
    ...                omnikin.StaticTarget((1.0, -0.5, 0.7)), (0.0, 0.0, 0.0), 12.0, 0.01)
    >>> round(res.metrics().settling_time, 2)
    4.89
    """
    if is_swerve(robot):  # issue 22: the ideal swerve plant (simulation/swerve_result.py)
        from .swerve_result import simulate_swerve_result

        return simulate_swerve_result(
            robot,
            controller,
            target,
            initial_pose,
            duration,
            dt,
            **{k: v for k, v in locals().items() if k in _SWERVE_KEYS},
        )
    if not isinstance(robot, Robot):
        raise SimulationError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    target = as_target(target)
    check_parts(controller, target, progress)
    run = run_settings(
        settings,
        duration,
        dt,
        integrator=integrator,
        wheel_speed_limit=wheel_speed_limit,
        wheel_acceleration_limit=wheel_acceleration_limit,
        motor_time_constant=motor_time_constant,
    )
    dt = run.dt
    x0 = check_pose(initial_pose)
    t = run.time_grid()
    check_simulation(t.size, robot.n_wheels)  # memory budget, before work
    sensing = sensing_loop(robot, dt, x0, sensors, estimator, slip_detector)
    state = controller.start(robot, dt)  # refuses, e.g., lambda*dt >= 2 before any sampling
    ref, ref_vel = reference_samples(target, t, wraps_heading(controller))
    check_target_between_samples(target, t[0], t[-1], error=SimulationError)  # tan(t) poles
    if drivetrain is None:
        plant = IdealPlant.from_settings(robot, x0, run, imperfections=imperfections)
    else:
        plant = _drivetrain_plant(drivetrain, robot, x0, dt, run.motor_time_constant, imperfections)
    rec = run_closed_loop(
        robot,
        controller,
        target,
        plant,
        t,
        ref,
        ref_vel,
        dt=dt,
        wheel_speed_limit=run.wheel_speed_limit,
        wheel_acceleration_limit=run.wheel_acceleration_limit,
        progress=progress,
        state=state,
        sensing=sensing,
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
        integrator=run.integrator,
        robot=robot,
        controller=controller,
        target=target,
        controller_flags=rec.flags,
        estimate=rec.estimate,
        estimate_covariance=rec.covariance,
        slip=rec.slip,
    )


def as_target(target):
    """``target`` itself if it has ``evaluate``; a pose (x, y, θ) as a
    :class:`~omnikin.StaticTarget` (as in ``simulate_batch``); anything else unchanged, for
    :func:`check_parts` to refuse."""
    if callable(getattr(target, "evaluate", None)):
        return target
    refuse_unordered(
        "target",
        target,
        "must be a target or 3 finite numbers (x [m], y [m], theta [rad])",
        error=SimulationError,
    )  # {0: x, 1: y, 2: θ}
    try:
        return StaticTarget(tuple(check_pose(target, "target")))
    except (SimulationError, TypeError):
        return target


def _drivetrain_plant(drivetrain, robot, x0, dt, tau, imperfections):
    from .drivetrain_plant import DrivetrainPlant

    if tau is not None or imperfections is not None:
        raise SimulationError(
            "drivetrain: give the motors' dynamics or motor_time_constant / imperfections, not both"
        )
    if getattr(drivetrain, "robot", None) != robot:
        raise SimulationError("drivetrain.robot: must be the simulated robot")
    return DrivetrainPlant(drivetrain, x0, dt=dt)


def sensing_loop(robot, dt, initial_pose, sensors, estimator, slip_detector):
    """The :class:`omnikin.sensing.SensingLoop` of a run, or None without an estimator
    (refuses an estimator without sensors, a detector without an estimator, …)."""
    from ..sensing.pipeline import SensingLoop, check_sensing

    check_sensing(sensors, estimator, slip_detector)
    if estimator is None:
        return None
    return SensingLoop(robot, dt, initial_pose, sensors, estimator, slip_detector)
