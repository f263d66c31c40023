"""The plan of a batch: the checked runs of :func:`~omnikin.simulation.batch.simulate_batch`
(initial poses, targets, gains broadcast to N runs), the sampled reference of a shared target,
the divergence guard per run, the storage asked for and the engine that will run them."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..budget import NUMBA_MAX_WHEELS, check_numba_wheels
from ..budget import scale as budget_scale
from ..control.controller import wraps_heading
from ..errors import SimulationError
from ..geometry import wrap_angle
from ..targets.expressions import check_target_between_samples
from . import batch_checks
from .batch_checks import broadcast_runs, check_gains, gain_names, runs_of
from .loop import DIVERGENCE_FACTOR
from .settings import RunSettings
from .simulate import POSE_LIMIT, reference_samples
from ..kinematics.swerve import is_swerve

__all__ = ["BatchPlan", "plan_batch", "choose_backend"]


@dataclass(frozen=True, eq=False)
class BatchPlan:
    """N checked runs, ready for an engine (:mod:`~omnikin.simulation.batch_run`)."""

    settings: RunSettings
    t: np.ndarray  # (K,) sample times [s]
    x0: np.ndarray  # (N, 3) initial poses
    tgt: np.ndarray  # (N, 3) static target poses (the first reference sample if moving)
    target: object  # the shared target object, or None
    moving: bool  # the shared target moves: ``ref``/``ref_vel`` are its samples
    ref: np.ndarray  # (K, 3) x*(t_k) of a moving target, else (1, 3) zeros
    ref_vel: np.ndarray  # (K, 3) ẋ*(t_k) of a moving target, else (1, 3) zeros
    gain_table: np.ndarray  # (N, ≥ 2) per-run gains (check_gains)
    gain_names: tuple  # the names of the table's columns that were varied / kept
    div2: np.ndarray  # (N,) squared position error at which run i has diverged
    store_every: int  # 0: keep no samples
    #: (pose, error, wheel speeds, limit factor) arrays for stored samples
    store: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    backend: str  # "numba", "numpy" or "general"
    wrap: bool  # the controller wraps the heading error
    rel_tol: float
    abs_tol: float

    @property
    def n_runs(self) -> int:
        return self.x0.shape[0]


def choose_backend(
    controller, settings: RunSettings, backend: str, n_wheels: int, swerve: bool = False
) -> str:
    """The engine that runs: ``"general"`` for a law without a ``kernel_law``, with a wheel
    acceleration limit or on a swerve robot, else ``backend`` (``"auto"``: numba when it imports and the robot has
    few enough wheels to compile quickly, else numpy)."""
    from .batch_run import numba_available

    use = backend
    if (
        getattr(controller, "kernel_law", None) is None
        or settings.wheel_acceleration_limit is not None
        or swerve
    ):
        use = "general"
    elif backend == "auto":  # numba compiles for minutes above NUMBA_MAX_WHEELS
        use = (
            "numba"
            if n_wheels <= NUMBA_MAX_WHEELS * budget_scale() and numba_available()
            else "numpy"
        )
    elif backend == "numba" and not numba_available():
        raise SimulationError(
            'backend = "numba": numba is not installed (pip install '
            '"omnikin[fast]"), or use backend="numpy"'
        )
    if use == "numba":
        check_numba_wheels(n_wheels)
    return use


def plan_batch(
    robot,
    controller,
    targets,
    initial_poses,
    settings: RunSettings,
    *,
    gains,
    store_every,
    backend: str,
    rel_tol: float,
    abs_tol: float,
) -> BatchPlan:
    """Check the runs against each other and lay them out (see the module documentation)."""
    dt = settings.dt
    t = settings.time_grid()
    k_steps, n = t.size, robot.n_wheels
    wrap = wraps_heading(controller)
    x0 = runs_of(
        "initial_poses",
        initial_poses,
        (3,),
        "(N, 3) or (3,) finite numbers (x [m], y [m], theta [rad])",
    )
    target_obj = None
    ref = ref_vel = np.zeros((1, 3))
    if callable(getattr(targets, "evaluate", None)):
        target_obj = targets
        ref, ref_vel = reference_samples(targets, t, wrap)
        check_target_between_samples(targets, t[0], t[-1], error=SimulationError)
        moving = bool(np.any(ref != ref[0]) or np.any(ref_vel != 0.0))
        tgt = ref[:1].copy()
        if not moving:
            ref = ref_vel = np.zeros((1, 3))
    else:
        moving = False
        tgt = runs_of(
            "targets", targets, (3,), "(N, 3) or (3,) finite target poses, or a target object"
        ).copy()
        if not wrap:
            tgt[:, 2] = wrap_angle(tgt[:, 2])
    gain_rows = (
        {}
        if gains is None or not isinstance(gains, Mapping)
        else {k: np.atleast_1d(np.asarray(v, dtype=object)) for k, v in gains.items()}
    )
    for label, poses in (("initial_poses", x0), ("targets", tgt)):  # squares stay finite
        far = np.max(np.abs(poses), axis=1) > POSE_LIMIT
        if far.any():
            raise SimulationError(
                f"{label}[{int(np.argmax(far))}]: must lie within {POSE_LIMIT:g} of the origin"
            )
    n_runs = broadcast_runs(
        {
            "initial_poses": x0,
            "targets": tgt,
            **{f"gains[{k!r}]": v for k, v in gain_rows.items() if v.ndim == 1},
        }
    )
    model = robot
    if is_swerve(robot):
        from ..kinematics.swerve_command import SwerveCommandModel

        model = SwerveCommandModel(robot)  # the controller's robot
    gain_table = check_gains(controller, gains, n_runs, model, dt)
    names = (
        gain_names(controller)
        if getattr(controller, "kernel_law", None) is not None
        else tuple(n for n in gain_names(controller) if gains and n in gains)
    )
    x0 = np.ascontiguousarray(np.broadcast_to(x0, (n_runs, 3)))
    tgt = np.ascontiguousarray(np.broadcast_to(tgt, (n_runs, 3)))
    # the loop's divergence guard: |e_xy| beyond 1000·(|e_xy(0)| + target span + 1 m)
    span = float(np.max(np.ptp(ref[:, :2], axis=0))) if moving else 0.0
    start = ref[0] if moving else tgt
    offsets = np.broadcast_to(x0[:, :2] - start[..., :2], (n_runs, 2)).tolist()
    div2 = np.array(
        [(DIVERGENCE_FACTOR * (math.hypot(a, b) + span + 1.0)) ** 2 for a, b in offsets]
    )

    every = 0 if store_every is None else int(store_every)
    n_stored = 0 if every == 0 else -(-k_steps // every)
    if n_runs * n_stored * (7 + n) > batch_checks.MAX_STORED_VALUES:
        raise SimulationError(
            f"store_every = {store_every}: {n_runs} runs x {n_stored} samples x {7 + n} values "
            f"exceed {batch_checks.MAX_STORED_VALUES:.0e} numbers; store fewer samples (a larger "
            f"store_every) or fewer runs"
        )
    store = (
        np.empty((n_runs, n_stored, 3)),
        np.empty((n_runs, n_stored, 3)),
        np.empty((n_runs, n_stored, n)),
        np.empty((n_runs, n_stored)),
    )
    return BatchPlan(
        settings=settings,
        t=t,
        x0=x0,
        tgt=tgt,
        target=target_obj,
        moving=moving,
        ref=ref,
        ref_vel=ref_vel,
        gain_table=gain_table,
        gain_names=names,
        div2=div2,
        store_every=every,
        store=store,
        backend=choose_backend(controller, settings, backend, n, is_swerve(robot)),
        wrap=wrap,
        rel_tol=rel_tol,
        abs_tol=abs_tol,
    )
