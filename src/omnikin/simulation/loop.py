"""The closed loop: one step, shared by every plant.

:func:`run_closed_loop` is the only place where a controller meets a plant.  At each sample
t_k = k·dt:

1. read the pose x_k from the plant;
2. form the error e_k = x_k − x*(t_k) (Eq.31), e_θ wrapped unless the controller's
   ``wrap_heading`` is ``False``; stop if the run has diverged;
3. ask the controller for the wheel command (:class:`~omnikin.control.controller.ControlStep`
   in, :class:`~omnikin.control.controller.ControlOutput` out);
4. apply the run's wheel-speed limit (the whole vector scaled so that max|u_i| ≤ limit, which
   keeps the direction of travel), then its wheel acceleration limit (no wheel changes by more
   than limit·dt from the previous command, u_{−1} = 0: the robot starts at rest;
   :func:`~omnikin.control.limits.rate_limited`, or the robot's own ``rate_limited`` when it
   has one: a swerve command's modules, each |u_i − u_i,prev| ≤ limit·dt);
5. hold the command on the plant for the step.

With ``sensing`` (a :class:`omnikin.sensing.SensingLoop`) step 1 also reads the plant's sensors
and runs the estimator: the controller's ``ControlStep.pose`` and ``error`` are then the
*estimate* x̂_k and x̂_k − x*(t_k), while the recorded ``pose``/``error`` (and the divergence
test) stay the true ones; the record gains the estimate, its covariance and the slip flags.

:func:`~omnikin.simulation.simulate.simulate` runs it with the ideal plant
(:class:`~omnikin.simulation.plant.IdealPlant`), the batch engine's general path does the same
run by run, and :func:`omnikin.physics.closed_loop` with the MuJoCo robot.  A plant is any object
with ``pose()`` and ``apply(wheel_speeds)`` (:class:`Plant`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..control.controller import ControlStep, wraps_heading
from ..control.limits import rate_limited
from ..errors import SimulationError
from ..geometry import wrap_scalar

__all__ = ["Plant", "LoopRecord", "run_closed_loop", "DIVERGENCE_FACTOR", "divergence_radius2"]

#: A run whose position error exceeds this many times (initial error + target span + 1 m) has
#: diverged: the loop raises instead of returning absurd (if finite) numbers.
DIVERGENCE_FACTOR = 1000.0
_START = object()  # run_closed_loop's default: call controller.start


class Plant(Protocol):
    """What the closed loop drives: the pose now, and a wheel command held for one step."""

    def pose(self) -> np.ndarray:
        """The true pose x_k = (x, y, θ) [m, m, rad], θ continuous."""
        ...

    def apply(self, wheel_speeds: np.ndarray) -> None:
        """Hold the wheel command [rad/s] for one control period."""
        ...


@dataclass(frozen=True, eq=False)
class LoopRecord:
    """The samples of one closed-loop run (K samples, n wheels)."""

    pose: np.ndarray  # (K, 3) x_k before the step
    error: np.ndarray  # (K, 3) e_k
    wheel_speeds: np.ndarray  # (K, n) u_k sent to the plant (after the limit)
    saturation: np.ndarray  # (K,) factor the speed and acceleration limits applied (1: none)
    flags: np.ndarray  # (K,) the controller's per-step flags (0 = normal)
    estimate: np.ndarray | None = None  # (K, 3) x̂_k the controller saw (with sensing)
    covariance: np.ndarray | None = None  # (K, 3, 3) its covariance (Kalman filter only)
    slip: np.ndarray | None = None  # (K,) slip flags: 0, wheel i ≥ 1, or −1


def divergence_radius2(x0, reference) -> float:
    """The squared position error beyond which a run towards ``reference`` (K, 3) from ``x0``
    has diverged: (DIVERGENCE_FACTOR·(|e_xy(0)| + target span + 1 m))²."""
    span = float(np.max(np.ptp(reference[:, :2], axis=0)))
    e0 = math.hypot(x0[0] - reference[0, 0], x0[1] - reference[0, 1])
    return (DIVERGENCE_FACTOR * (e0 + span + 1.0)) ** 2


def _command(out, n: int, k: int, t: float):
    try:
        u, state, *rest = out
    except (TypeError, ValueError):
        raise SimulationError(
            f"the controller's step returned {type(out).__name__} at step {k}: "
            f"expected ControlOutput(wheel_speeds, state[, flag])"
        ) from None
    if len(rest) > 1:
        raise SimulationError(
            f"the controller's step returned {2 + len(rest)} values at step "
            f"{k}: expected ControlOutput(wheel_speeds, state[, flag])"
        )
    try:
        u = np.asarray(u, dtype=float)
    except (TypeError, ValueError):
        u = None
    if u is None or u.shape != (n,):
        raise SimulationError(
            f"the controller's wheel command at step {k} is not {n} real numbers"
            f" (one per wheel, rad/s)"
        )
    if not (np.isfinite(u).all()):
        raise SimulationError(
            f"the controller's wheel command is not finite at t = {t:g} s (step {k})"
        )
    return u, state, (int(rest[0]) if rest else 0)


def run_closed_loop(
    robot,
    controller,
    target,
    plant,
    t: np.ndarray,
    reference: np.ndarray,
    reference_velocity: np.ndarray,
    *,
    dt: float,
    wheel_speed_limit: float | None = None,
    wheel_acceleration_limit: float | None = None,
    progress=None,
    diverged2: float | None = None,
    state=_START,
    sensing=None,
) -> LoopRecord:
    """Run ``controller`` on ``plant`` over the samples ``t`` (see the module documentation).

    ``reference``, ``reference_velocity`` are x*(t_k), ẋ*(t_k), shape (K, 3), already checked
    (:func:`~omnikin.simulation.simulate.reference_samples`); ``robot`` is the controller's model
    of the plant; ``diverged2`` the squared position error at which the run is stopped (default
    :func:`divergence_radius2`).  The controller's ``start(robot, dt)`` runs before the first
    step, unless its result is given as ``state``.  ``sensing``: the controller sees the
    estimate (see the module documentation).

    Raises
    ------
    SimulationError
        The run diverged, the pose or the command stopped being finite, or the controller
        returned something that is not a wheel command — naming the time and the step.
    """
    k_steps, n = t.size, robot.n_wheels
    pose = np.empty((k_steps, 3))
    err = np.empty((k_steps, 3))
    u_log = np.empty((k_steps, n))
    sat = np.ones(k_steps)
    flags = np.zeros(k_steps, dtype=np.int64)
    wrap = wraps_heading(controller)
    limit = wheel_speed_limit
    accel = wheel_acceleration_limit
    max_change = None if accel is None else accel * dt
    if state is _START:
        state = controller.start(robot, dt)
    step = controller.step
    # a robot whose command is not one speed per wheel (a swerve robot's (u_x, u_y) per
    # module) says how fast its command asks the wheels to turn
    command_peak = getattr(robot, "command_peak", None)
    limit_rate = getattr(robot, "rate_limited", None) or rate_limited  # per module, if it says
    u_prev = np.zeros(n)
    angles_of = getattr(plant, "module_angles", None)  # a swerve plant's steering encoders
    x = np.array(plant.pose(), dtype=float)
    if diverged2 is None:
        diverged2 = divergence_radius2(x, reference)
    every = max(1, k_steps // 100)
    if sensing is not None:
        est = np.empty((k_steps, 3))
        cov = np.empty((k_steps, 3, 3))
        slip = np.zeros(k_steps, dtype=np.int64)
        has_cov = True
    for k in range(k_steps):
        if progress is not None and k % every == 0:
            progress(k, k_steps)
        pose[k] = x
        e = x - reference[k]  # Eq.31
        if wrap:
            e[2] = wrap_scalar(e[2])
        if e[0] * e[0] + e[1] * e[1] > diverged2:
            raise SimulationError(
                f"the closed loop diverged at t = {t[k]:g} s: position error "
                f"{math.hypot(e[0], e[1]):.3g} m (the sampled loop only contracts for small "
                f"enough gains*dt and turn per step; with the exact integrator lambda*dt must "
                f"stay below phi*cot(phi/2), phi the heading change per step): reduce the gains "
                f"or dt"
            )
        err[k] = e
        tk = float(t[k])
        seen, e_seen = x, e
        if sensing is not None:
            obs = sensing.observe(k, plant)
            seen = est[k] = obs.pose
            slip[k] = obs.slip
            if obs.covariance is None:
                has_cov = False
            else:
                cov[k] = obs.covariance
            e_seen = seen - reference[k]
            if wrap:
                e_seen[2] = wrap_scalar(e_seen[2])
        u, state, flags[k] = _command(
            step(
                ControlStep(
                    k,
                    tk,
                    dt,
                    seen,
                    reference[k],
                    reference_velocity[k],
                    e_seen,
                    target,
                    robot,
                    u_prev,
                    limit,
                    accel,
                    None if angles_of is None else np.array(angles_of(), dtype=float),
                ),
                state,
            ),
            n,
            k,
            tk,
        )
        if limit is not None:
            peak = float(np.max(np.abs(u))) if command_peak is None else command_peak(u)
            if peak > limit:
                scale = limit / peak
                u = u * scale
                sat[k] = scale
        if max_change is not None:
            u, scale = limit_rate(u, u_prev, max_change)
            sat[k] *= scale
        u_log[k] = u
        plant.apply(u)
        u_prev = u
        x = np.array(plant.pose(), dtype=float)
        if not (math.isfinite(x[0]) and math.isfinite(x[1]) and math.isfinite(x[2])):
            raise SimulationError(
                f"the simulation diverged at t = {tk:g} s (step {k}): the pose is no longer finite"
            )
    if progress is not None:
        progress(k_steps, k_steps)
    if sensing is None:
        return LoopRecord(pose=pose, error=err, wheel_speeds=u_log, saturation=sat, flags=flags)
    return LoopRecord(
        pose=pose,
        error=err,
        wheel_speeds=u_log,
        saturation=sat,
        flags=flags,
        estimate=est,
        covariance=cov if has_cov else None,
        slip=slip,
    )
