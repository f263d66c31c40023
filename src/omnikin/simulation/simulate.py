"""``simulate``: one closed-loop run of a controller driving the paper's ideal plant."""

from __future__ import annotations

import math

import numpy as np

from .._checks import number
from ..errors import SimulationError
from ..geometry import wrap_angle, wrap_scalar
from ..kinematics.robot import Robot
from ..control.laws import tracking_error
from .plant import INTEGRATORS, MotorLag, _step_one
from .result import SimulationResult

__all__ = ["simulate", "time_grid", "MAX_STEPS", "POSE_LIMIT", "check_settings", "check_parts",
           "check_pose", "reference_samples"]

#: The most samples one run may have (guards against a dt typo: 1e-9 s over an hour).
MAX_STEPS = 10_000_000
#: A run whose position error exceeds this many times (initial error + target span + 1 m) has
#: diverged: :func:`simulate` raises instead of returning absurd (if finite) numbers.
DIVERGENCE_FACTOR = 1000.0


def _finite(name: str, value, *, positive: bool = False) -> float:
    return number(name, value, low=0.0 if positive else None)


def time_grid(duration: float, dt: float) -> np.ndarray:
    """t_k = k·dt for k = 0 … K−1 with t_{K−1} < duration (tolerant of rounding in duration/dt)."""
    k = duration / dt
    n = int(round(k)) if abs(k - round(k)) < 1e-9 * max(1.0, k) else int(math.ceil(k))
    return np.arange(n) * dt


def check_parts(controller, target, progress=None) -> None:
    """Refuse a controller, target or progress callback that cannot play its part."""
    if not all(callable(getattr(controller, m, None)) for m in (
            "velocity", "update_state", "initial_state", "spectral_radius")):
        raise SimulationError(f"controller = {controller!r}: must be an ExponentialController or "
                              f"a PIController (or have their methods)")
    if not callable(getattr(target, "evaluate", None)):
        raise SimulationError(f"target = {target!r}: must be a target with evaluate(t) (e.g. "
                              f"omnikin.StaticTarget((x, y, theta)))")
    if progress is not None and not callable(progress):
        raise SimulationError(f"progress = {progress!r}: must be a callable progress(k, K)")


def check_settings(controller, duration, dt, integrator, wheel_speed_limit):
    """Validate run settings before any step; returns (duration, dt, limit)."""
    duration = _finite("duration", duration, positive=True)
    dt = _finite("dt", dt, positive=True)
    if dt > duration:
        raise SimulationError(f"dt = {dt!r} s is longer than duration = {duration!r} s")
    if duration / dt > MAX_STEPS:
        raise SimulationError(f"duration/dt = {duration / dt:.3g} steps; at most {MAX_STEPS} "
                              f"are allowed in one run")
    if integrator not in INTEGRATORS:
        raise SimulationError(f"integrator = {integrator!r}: must be one of "
                              f"{', '.join(INTEGRATORS)}")
    limit = None if wheel_speed_limit is None else _finite("wheel_speed_limit",
                                                           wheel_speed_limit, positive=True)
    rho = controller.spectral_radius(dt)
    if not rho < 1.0:
        rule = ("lambda*dt must be < 2" if controller.discrete_loop(dt).shape == (1, 1) else
                "the eigenvalues of [[1 - kp*dt, -ki*dt], [dt, 1]] must lie inside the unit circle")
        if np.all(np.abs(np.linalg.eigvals(controller.discrete_loop(dt)) - 1.0) < 1e-9):
            raise SimulationError(
                f"the discrete closed loop of {type(controller).__name__} with dt = {dt:g} s does "
                f"not contract (spectral radius {rho:.4g}): the gains are negligible for this dt")
        raise SimulationError(
            f"the discrete closed loop of {type(controller).__name__} with dt = {dt:g} s diverges "
            f"(spectral radius {rho:.4g} >= 1; {rule}): reduce the gains or dt")
    return duration, dt, limit


#: Poses and targets farther than this from the origin [m, rad] are refused (the arithmetic of a
#: run, squared distances included, must stay far inside the floating-point range).
POSE_LIMIT = 1e9


def check_pose(initial_pose, name: str = "initial_pose") -> np.ndarray:
    """The initial pose as a finite (3,) array within :data:`POSE_LIMIT`, or a
    :class:`SimulationError`."""
    try:
        x0 = None if isinstance(initial_pose, (str, bytes)) else np.asarray(initial_pose,
                                                                            dtype=float)
    except (TypeError, ValueError):
        x0 = None
    if x0 is None or x0.shape != (3,) or not np.all(np.isfinite(x0)):
        raise SimulationError(f"{name} = {initial_pose!r}: must be 3 finite numbers "
                              f"(x [m], y [m], theta [rad])")
    if np.max(np.abs(x0)) > POSE_LIMIT:
        raise SimulationError(f"{name} = {initial_pose!r}: must lie within {POSE_LIMIT:g} of the "
                              f"origin")
    return x0


def reference_samples(target, t: np.ndarray, wrap_heading: bool):
    """x*(t_k), ẋ*(t_k) on the grid, checked (shape, finite).  With ``wrap_heading=False`` the
    heading is atan2's principal value, as Eq.48 literally gives it."""
    ref, ref_vel = target.evaluate(t)
    ref = np.array(ref, dtype=float)
    ref_vel = np.array(ref_vel, dtype=float)
    if ref.shape != (t.size, 3) or ref_vel.shape != (t.size, 3):
        raise SimulationError(f"target.evaluate returned shapes {ref.shape}, {ref_vel.shape}; "
                              f"expected ({t.size}, 3) each")
    bad = ~(np.all(np.isfinite(ref), axis=1) & np.all(np.isfinite(ref_vel), axis=1))
    if bad.any():
        raise SimulationError(f"the target is not finite at t = {t[np.argmax(bad)]:g} s")
    far = np.max(np.abs(ref), axis=1) > POSE_LIMIT
    if far.any():
        raise SimulationError(f"the target is farther than {POSE_LIMIT:g} from the origin at "
                              f"t = {t[np.argmax(far)]:g} s")
    if not wrap_heading:
        ref[:, 2] = wrap_angle(ref[:, 2])   # literal Eq.48: atan2's principal value
    return ref, ref_vel


def simulate(robot: Robot, controller, target, initial_pose, duration: float, dt: float, *,
             integrator: str = "exact", wheel_speed_limit: float | None = None,
             motor_time_constant: float | None = None, progress=None) -> SimulationResult:
    """Simulate ``controller`` steering ``robot`` towards ``target`` from ``initial_pose``.

    At each sample t_k = k·dt (t < duration): the error e_k = x_k − x*(t_k) (Eq.31), the command
    u_k = G(θ_k)·v_k of Eq.36 or Eq.38, the optional wheel-speed limit (the whole vector scaled
    so max|u_i| ≤ limit, which keeps the direction of travel), the optional first-order motor lag,
    then the plant moves with the least-squares body twist G_b†u (Eq.28) held over the step.

    Parameters
    ----------
    robot : Robot
    controller : ExponentialController or PIController
    target : a target with ``evaluate(t) -> (pose (K,3), velocity (K,3))`` (see omnikin.targets)
    initial_pose : (x, y, θ) [m, m, rad]
    duration, dt : float [s]
    integrator : ``"exact"`` (zero-order hold + SE(2) exponential, default) or ``"euler"`` (the
        paper's ẋ = G†u forward Euler step)
    wheel_speed_limit : float or None
        u_max [rad/s] applied to every wheel.
    motor_time_constant : float or None
        τ [s] of a first-order motor lag (None: ideal motors, as in the paper).
    progress : callable or None
        Called as ``progress(k, K)`` about every 1 % of the steps (for progress bars).

    Raises
    ------
    SimulationError
        Settings that cannot work — non-positive or non-finite dt/duration, dt > duration, a gain
        that makes the discrete loop diverge (e.g. λ·dt ≥ 2), a bad integrator name — before any
        step runs; a non-finite value during the run (naming the step).
    """
    if not isinstance(robot, Robot):
        raise SimulationError(f"robot = {robot!r}: must be an omnikin.Robot")
    check_parts(controller, target, progress)
    duration, dt, limit = check_settings(controller, duration, dt, integrator, wheel_speed_limit)
    x0 = check_pose(initial_pose)
    lag = None if motor_time_constant is None else MotorLag(
        _finite("motor_time_constant", motor_time_constant, positive=True), dt)

    t = time_grid(duration, dt)
    ref, ref_vel = reference_samples(target, t, controller.wrap_heading)

    k_steps, n = t.size, robot.n_wheels
    pose = np.empty((k_steps, 3))
    err = np.empty((k_steps, 3))
    u_log = np.empty((k_steps, n))
    sat = np.ones(k_steps)
    gb = robot.body_jacobian
    gb_pinv = robot.body_pseudo_inverse
    exact = integrator == "exact"
    wrap = controller.wrap_heading
    state = controller.initial_state()
    x = x0.copy()
    u_actual = np.zeros(n)
    every = max(1, k_steps // 100)
    span = float(np.max(np.ptp(ref[:, :2], axis=0)))
    e0 = tracking_error(x0, ref[0], wrap)
    diverged2 = (DIVERGENCE_FACTOR * (math.hypot(e0[0], e0[1]) + span + 1.0)) ** 2
    for k in range(k_steps):
        if progress is not None and k % every == 0:
            progress(k, k_steps)
        pose[k] = x
        e = x - ref[k]                                   # Eq.31
        if wrap:
            e[2] = wrap_scalar(e[2])
        if e[0] * e[0] + e[1] * e[1] > diverged2:
            raise SimulationError(
                f"the closed loop diverged at t = {t[k]:g} s: position error "
                f"{math.hypot(e[0], e[1]):.3g} m (the discrete loop only contracts for small "
                f"enough gain*dt and turn per step; with the exact integrator lambda*dt must stay "
                f"below phi*cot(phi/2), phi the heading change per step): reduce the gains or dt")
        err[k] = e
        v = controller.velocity(e, ref_vel[k], state)  # world-frame command (Eq.35 / Eq.37)
        c, sn = math.cos(x[2]), math.sin(x[2])
        u = gb @ np.array([c * v[0] + sn * v[1], -sn * v[0] + c * v[1], v[2]])   # Eq.27
        saturated = False
        if limit is not None:
            peak = float(np.max(np.abs(u)))
            if peak > limit:                    # saturation_scale, inlined (limit checked once)
                scale = limit / peak
                u = u * scale
                sat[k] = scale
                saturated = True
        u_log[k] = u
        state = controller.update_state(state, e, dt, saturated)
        if lag is not None:
            u_actual = lag(u_actual, u)
            u_plant = u_actual
        else:
            u_plant = u
        x = _step_one(x, gb_pinv @ u_plant, dt, exact)      # Eq.28 (least squares) + integrator
        if not (math.isfinite(x[0]) and math.isfinite(x[1]) and math.isfinite(x[2])):
            raise SimulationError(f"the simulation diverged at t = {t[k]:g} s (step {k}): the "
                                  f"pose is no longer finite")
    if progress is not None:
        progress(k_steps, k_steps)
    return SimulationResult(t=t, pose=pose, reference=ref, reference_velocity=ref_vel, error=err,
                            wheel_speeds=u_log, saturation=sat, dt=dt, integrator=integrator,
                            robot=robot, controller=controller, target=target)
