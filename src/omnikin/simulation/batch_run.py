"""The engines of :func:`~omnikin.simulation.batch.simulate_batch`, each filling the output
columns of :mod:`~omnikin.simulation.kernel_layout` for a :class:`~.batch_plan.BatchPlan`:
``"general"`` (any controller: :func:`~omnikin.simulation.loop.run_closed_loop` run by run),
``"numba"`` (the compiled kernels of :mod:`._kernels`, blocks of runs on threads) and ``"numpy"``
(:mod:`._numpy_kernel`, vectorised over the runs)."""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np

from ..errors import SimulationError
from ..targets import StaticTarget
from .kernel_layout import OUT, OUT_COLUMNS, KernelArgs, out_columns
from .loop import DIVERGENCE_FACTOR, run_closed_loop
from .metrics import compute_metrics
from .plant import IdealPlant, MotorLag
from ..kinematics.swerve import is_swerve

__all__ = ["run_plan", "numba_available", "cpu_count"]

_NUMBA: list = []


def numba_available() -> bool:
    """Whether the numba backend can run here (imports numba on the first call)."""
    if not _NUMBA:
        try:
            from . import _kernels  # noqa: F401  (imports numba)

            _NUMBA.append(True)
        except ImportError:
            _NUMBA.append(False)
    return _NUMBA[0]


def run_plan(robot, controller, plan, threads=None) -> np.ndarray:
    """Run every run of ``plan`` on its engine; returns the (N, len(OUT_COLUMNS)) output
    columns (the stored samples go into ``plan.store``).  Raises the first failed run's
    SimulationError, as :func:`~omnikin.simulation.simulate.simulate` would."""
    out = np.empty((plan.n_runs, len(OUT_COLUMNS)))
    if plan.backend == "general":
        _run_general(robot, controller, plan, out)
        return out
    settings = plan.settings
    law = controller.kernel_law
    limit = settings.wheel_speed_limit
    tau = settings.motor_time_constant
    args = KernelArgs(
        x0=plan.x0,
        tgt=plan.tgt,
        gains=plan.gain_table,
        div2=plan.div2,
        ref_pose=np.ascontiguousarray(plan.ref),
        ref_vel=np.ascontiguousarray(plan.ref_vel),
        moving=plan.moving,
        is_pi=law.kind == "pi",
        anti_windup=bool(law.anti_windup),
        wrap=plan.wrap,
        exact=settings.integrator == "exact",
        limit=math.inf if limit is None else limit,
        blend=0.0 if tau is None else MotorLag(tau, settings.dt).blend,
        n_steps=plan.t.size,
        dt=settings.dt,
        rel_tol=plan.rel_tol,
        abs_tol=plan.abs_tol,
        store_every=plan.store_every,
    )
    if plan.backend == "numba":
        _run_numba(robot, args, out, plan.store, threads)
    else:
        from ._numpy_kernel import run_numpy

        run_numpy(robot, args, out, plan.store)
    _raise_failed(out, plan.t)
    return out


def _run_general(robot, controller, plan, out) -> None:
    """Any controller: the closed loop of :func:`~omnikin.simulation.loop.run_closed_loop`, run
    by run on the ideal plant, its metrics written into the kernels' output columns."""
    t, x0, tgt, ref, ref_vel = plan.t, plan.x0, plan.tgt, plan.ref, plan.ref_vel
    moving, target_obj, every, store = plan.moving, plan.target, plan.store_every, plan.store
    settings, dt = plan.settings, plan.settings.dt
    rel_tol, abs_tol = plan.rel_tol, plan.abs_tol
    run_gains = {name: plan.gain_table[:, i] for i, name in enumerate(plan.gain_names)}
    k_steps = t.size
    swerve = is_swerve(robot)
    if swerve:
        from .swerve_batch import module_spins, swerve_loop_parts
    for i in range(x0.shape[0]):
        ctrl = (
            controller
            if not run_gains
            else dataclasses.replace(controller, **{k: float(v[i]) for k, v in run_gains.items()})
        )
        if moving or target_obj is not None:
            target, r, rv = target_obj, ref, ref_vel
            if not moving:
                r = np.broadcast_to(tgt[i], (k_steps, 3))
                rv = np.zeros((k_steps, 3))
        else:
            target = StaticTarget(tuple(tgt[i]))
            r, rv = np.broadcast_to(tgt[i], (k_steps, 3)), np.zeros((k_steps, 3))
        if swerve:
            model, plant = swerve_loop_parts(robot, x0[i], dt, settings.integrator)
        else:
            model, plant = robot, IdealPlant.from_settings(robot, x0[i], settings)
        try:
            rec = run_closed_loop(
                model,
                ctrl,
                target,
                plant,
                t,
                r,
                rv,
                dt=dt,
                wheel_speed_limit=settings.wheel_speed_limit,
                wheel_acceleration_limit=settings.wheel_acceleration_limit,
                diverged2=float(plan.div2[i]),
            )
        except SimulationError as exc:
            raise SimulationError(f"run {i}: {exc}") from None
        u = module_spins(rec.wheel_speeds) if swerve else rec.wheel_speeds
        m = compute_metrics(t, rec.error, u, rel_tol=rel_tol, abs_tol=abs_tol)
        e = rec.error
        band = np.maximum(rel_tol * np.abs(e[0]), abs_tol)
        outside = np.abs(e) > band
        last = np.where(outside.any(axis=0), k_steps - 1 - np.argmax(outside[::-1], axis=0), -1)
        out[i, OUT["e_final_x"] : OUT["e_final_x"] + 3] = e[-1]
        out[i, OUT["e0_x"] : OUT["e0_x"] + 3] = e[0]
        out[i, OUT["last_out_x"] : OUT["last_out_x"] + 3] = last
        out[i, OUT["cross_x"] : OUT["cross_x"] + 3] = np.max(-np.sign(e[0]) * e, axis=0)
        out[i, OUT["iae_sum"]] = (
            m.iae / dt if k_steps > 1 else float(np.sum(np.linalg.norm(e, axis=1)))
        )
        out[i, OUT["peak_wheel_speed"]] = m.peak_wheel_speed
        out[i, OUT["bad_step"]] = -1.0
        out[i, OUT["far_step"]] = -1.0
        if every:
            store[0][i] = rec.pose[::every]
            store[1][i] = rec.error[::every]
            store[2][i] = u[::every]
            store[3][i] = rec.saturation[::every]


def _raise_failed(out, t) -> None:
    """simulate's run-time errors, for the first run that failed (in run order)."""
    bad, far = out_columns(out, "bad_step"), out_columns(out, "far_step")
    failed = (bad >= 0) | (far >= 0)
    if not failed.any():
        return
    i = int(np.argmax(failed))
    if far[i] >= 0 and (bad[i] < 0 or far[i] <= bad[i]):
        k = int(far[i])
        raise SimulationError(
            f"run {i}: the closed loop diverged at t = {t[k]:g} s: the position error left "
            f"{DIVERGENCE_FACTOR:g} x (initial error + target span + 1 m) (the discrete loop "
            f"only contracts for small enough gain*dt and turn per step; with the exact "
            f"integrator lambda*dt must stay below phi*cot(phi/2), phi the heading change per "
            f"step): reduce the gains or dt"
        )
    k = int(bad[i])
    raise SimulationError(
        f"run {i}: the simulation diverged at t = {t[k]:g} s (step {k}): "
        f"the pose is no longer finite"
    )


def cpu_count() -> int:
    """The CPUs this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _run_numba(
    robot,
    args: KernelArgs,
    out: np.ndarray,
    store: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    threads: int | None,
) -> None:
    from concurrent.futures import ThreadPoolExecutor

    from . import _kernels as kn

    wheels = kn.wheel_table(robot.body_jacobian, robot.body_pseudo_inverse)
    n_runs = args.x0.shape[0]
    blocks = kn.n_blocks(n_runs)
    workers = max(1, min(threads or cpu_count(), blocks))
    edges = np.linspace(0, blocks, workers + 1).round().astype(int)

    def part(i):
        kn.run_blocks(wheels, *args, out, *store, int(edges[i]), int(edges[i + 1]))

    kn.run_blocks(wheels, *args, out, *store, 0, 0)  # compile (or load) once, on this thread
    if workers == 1:
        part(0)
        return
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for f in [pool.submit(part, i) for i in range(workers)]:
            f.result()
