"""``simulate_batch``: many closed loops of one robot in one pass — the batch engine.

Each run is :func:`~omnikin.simulation.simulate.simulate` (same loop, same arithmetic, same
validation) towards a static target pose, or towards one shared target object, with its own
initial pose, target and (optionally) gains.  The metrics of
:mod:`~omnikin.simulation.metrics` are computed online, so memory is O(N) unless samples are
asked for (``store_every``).

Any :class:`~omnikin.control.Controller` runs here.  A law that declares a
:class:`~omnikin.control.KernelLaw` (the paper's two laws) runs on a fast path with two
backends that compute the same thing: ``"numba"`` (compiled SIMD kernels in
:mod:`~omnikin.simulation._kernels`, blocks of runs spread over the cores; numba is imported on
the first call, never at ``import omnikin``) and ``"numpy"`` (vectorised over the runs, one
Python step per sample).  Every other controller runs on the ``"general"`` path: the closed loop
of :func:`~omnikin.simulation.loop.run_closed_loop`, run by run, with the same validation and
metrics.  All agree with ``simulate`` run by run to rounding (tests hold them to 1e-12); the
fast paths are not bit-identical to it, because numpy's 3- and n-term dot products go through
BLAS, whose summation order depends on the CPU.  The kernels' arguments and output columns are
named once, in :mod:`~omnikin.simulation.kernel_layout`.
"""

from __future__ import annotations

import dataclasses
import io
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .._arrays import readonly
from .._checks import describe, number, real_array, refuse_unordered, show
from ..control.controller import check_controller, wraps_heading
from ..errors import SimulationError
from ..targets.expressions import check_target_between_samples
from ..files import atomic_write_text
from ..geometry import wrap_angle
from ..kinematics.robot import Robot
from ..kinematics.swerve import is_swerve
from ..targets import StaticTarget
from .kernel_layout import OUT, OUT_COLUMNS, KernelArgs, out_columns
from .loop import DIVERGENCE_FACTOR, run_closed_loop
from .metrics import DEFAULT_ABS_TOL, DEFAULT_REL_TOL, compute_metrics
from .plant import IdealPlant, MotorLag
from .simulate import check_acceleration_limit, check_settings, reference_samples, time_grid
from .simulate import POSE_LIMIT
from ..budget import NUMBA_MAX_WHEELS, check_numba_wheels
from ..budget import scale as budget_scale

__all__ = [
    "simulate_batch",
    "BatchResult",
    "BACKENDS",
    "gain_names",
    "check_gains",
    "numba_available",
    "cpu_count",
    "MAX_STORED_VALUES",
]

#: ``backend`` values: ``"auto"`` is the fast path for a law with a ``kernel_law`` (``"numba"``
#: when numba imports, else ``"numpy"``) and ``"general"`` for any other controller.
BACKENDS = ("auto", "numba", "numpy", "general")
#: The most numbers ``store_every`` may keep (N × samples × (7 + n)); 2e8 doubles = 1.6 GB.
MAX_STORED_VALUES = 200_000_000


def gain_names(controller) -> tuple[str, ...]:
    """The gains a run may override: those the controller's ``kernel_law`` names (``("gain",)``
    for λ, ``("kp", "ki")`` for P-I), or else every field of a dataclass controller."""
    law = getattr(controller, "kernel_law", None)
    if law is not None:
        return tuple(law.gain_names)
    if dataclasses.is_dataclass(controller) and not isinstance(controller, type):
        return tuple(f.name for f in dataclasses.fields(controller))
    return ()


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


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Per-run metrics of N closed loops (definitions of :mod:`omnikin.simulation.metrics`).

    Attributes
    ----------
    final_error : (N, 3) e = x − x* at the last sample [m, m, rad]
    settling_time : (N,) first sample time after which every component stays in its band
        max(rel_tol·|e_c(0)|, abs_tol) [s]; ``inf`` if the last sample is outside
    settling_time_components : (N, 3) the same per component (x, y, θ)
    overshoot : (N,) largest fraction by which a component crosses to the other side of zero
    iae : (N,) ∫‖e‖dt (rectangle rule over the samples)
    peak_wheel_speed : (N,) max over samples and wheels of |u_i| [rad/s] (after the limit)
    gains : mapping of gain name (``"gain"``, or ``"kp"`` and ``"ki"``) to its (N,) values
    initial_poses : (N, 3)
    targets : (N, 3) the static target poses, or None for a shared moving ``target``
    target : the target object, if one was given (else None)
    t : (K_s,) times of the stored samples, or None (``store_every`` not given)
    pose, error : (N, K_s, 3) stored samples, or None
    wheel_speeds : (N, K_s, n) stored wheel commands [rad/s], or None
    saturation : (N, K_s) stored wheel-speed limit factors (1 = not limited), or None
    n_steps : samples per run (K); ``t`` holds every ``store_every``-th of them
    backend : ``"numba"`` or ``"numpy"``, the engine that ran

    All arrays are read-only.

    Examples
    --------
    >>> import omnikin
    >>> b = omnikin.simulate_batch(omnikin.presets.three_omni(), omnikin.ExponentialController(1.0),
    ...                            [0.0, 0.0, 0.0], [[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], 8.0, 0.01,
    ...                            backend="numpy")
    >>> b.n_runs, b.settling_time.round(2).tolist()
    (2, [3.9, 3.9])
    """

    final_error: np.ndarray
    settling_time: np.ndarray
    settling_time_components: np.ndarray
    overshoot: np.ndarray
    iae: np.ndarray
    peak_wheel_speed: np.ndarray
    gains: Mapping
    initial_poses: np.ndarray
    targets: np.ndarray | None
    t: np.ndarray | None
    pose: np.ndarray | None
    error: np.ndarray | None
    wheel_speeds: np.ndarray | None
    saturation: np.ndarray | None
    duration: float
    dt: float
    n_steps: int
    integrator: str
    wheel_speed_limit: float | None
    motor_time_constant: float | None
    rel_tol: float
    abs_tol: float
    backend: str
    robot: Robot = field(repr=False)
    controller: object = field(repr=False)
    target: object = field(default=None, repr=False)
    wheel_acceleration_limit: float | None = None

    @property
    def n_runs(self) -> int:
        return self.final_error.shape[0]

    def __len__(self) -> int:
        return self.n_runs

    def controller_for(self, run: int):
        """The controller of run ``run`` (the batch's controller with that run's gains)."""
        return dataclasses.replace(
            self.controller, **{k: float(v[run]) for k, v in self.gains.items()}
        )

    def columns(self) -> dict[str, np.ndarray]:
        """Per-run columns, in CSV order: ``run``, the gains, the metrics (SI units)."""
        cols = {"run": np.arange(self.n_runs)}
        cols.update(self.gains)
        cols.update(
            {
                "settling_time": self.settling_time,
                "overshoot": self.overshoot,
                "iae": self.iae,
                "peak_wheel_speed": self.peak_wheel_speed,
                "final_error_x": self.final_error[:, 0],
                "final_error_y": self.final_error[:, 1],
                "final_error_theta": self.final_error[:, 2],
                "settling_time_x": self.settling_time_components[:, 0],
                "settling_time_y": self.settling_time_components[:, 1],
                "settling_time_theta": self.settling_time_components[:, 2],
            }
        )
        return cols

    def to_csv_text(self) -> str:
        cols = self.columns()
        buf = io.StringIO()
        table = np.column_stack([np.asarray(v, dtype=float) for v in cols.values()])
        fmt = ["%d"] + ["%.17g"] * (len(cols) - 1)
        np.savetxt(buf, table, delimiter=",", fmt=fmt, header=",".join(cols), comments="")
        return buf.getvalue()

    def to_csv(self, path) -> None:
        """One row per run (:meth:`columns`), written atomically; ``inf`` for never settled."""
        atomic_write_text(path, self.to_csv_text())

    def __repr__(self) -> str:
        from .reprs import batch_repr

        return batch_repr(self)

    def _repr_html_(self) -> str:
        from .reprs import batch_html

        return batch_html(self)


# --------------------------------------------------------------------------------- validation
def _runs_of(name: str, value, shape_tail: tuple, what: str) -> np.ndarray:
    refuse_unordered(name, value, f"must be {what}", error=SimulationError)
    a = real_array(value)
    if a is None:
        raise SimulationError(f"{name} = {show(value)}: must be {what}")
    if a.shape == shape_tail:
        a = a[None]
    if a.ndim != len(shape_tail) + 1 or a.shape[1:] != shape_tail or a.shape[0] < 1:
        raise SimulationError(f"{name} has shape {a.shape}: must be {what}")
    bad = ~np.all(np.isfinite(a.reshape(a.shape[0], -1)), axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise SimulationError(f"{name}[{i}] = {a[i].tolist()!r}: must be finite")
    return a


def _broadcast_runs(named: dict) -> int:
    sizes = {k: a.shape[0] for k, a in named.items() if a.shape[0] != 1}
    if len(set(sizes.values())) > 1:
        listed = ", ".join(f"{k} has {v}" for k, v in sizes.items())
        raise SimulationError(
            f"the number of runs disagrees ({listed}): give one value or the same number N of each"
        )
    return next(iter(sizes.values()), 1)


def check_gains(controller, gains, n_runs: int, robot, dt: float, where=None) -> np.ndarray:
    """(N, len(gain_names)) per-run gains (padded to at least 2 columns), every distinct row
    validated like the controller: rebuilt with ``dataclasses.replace`` and started with
    ``start(robot, dt)`` (for the paper's laws: positive, finite, and a sampled loop that
    contracts), before any step runs.

    ``where(run, values)`` names a failing run in the error (default ``gains['kp'][3] = 2.0``).
    """
    names = gain_names(controller)
    if gains and not names:
        raise SimulationError(
            f"gains: {type(controller).__name__} has no gains a batch can vary "
            f"(a controller's gains must be fields of a dataclass)"
        )
    if gains is None:
        gains = {}
    if not isinstance(gains, Mapping):
        raise SimulationError(
            f"gains = {show(gains)}: must be a mapping of gain name to values "
            f"({', '.join(repr(n) for n in names)})"
        )
    unknown = sorted(set(gains) - set(names), key=str)
    if unknown:
        raise SimulationError(
            f"gains has unknown key {unknown[0]!r}: {type(controller).__name__} "
            f"takes {', '.join(repr(n) for n in names)}"
        )
    if getattr(controller, "kernel_law", None) is None:  # general path: what is given
        names = tuple(n for n in names if n in gains)
    cols = []
    for name in names:
        if name not in gains:
            cols.append(np.full(n_runs, float(getattr(controller, name))))
            continue
        raw = gains[name]
        refuse_unordered(f"gains[{name!r}]", raw, "must be numbers", error=SimulationError)
        v = real_array(raw)
        if v is None:
            raise SimulationError(f"gains[{name!r}] = {show(raw)}: must be numbers")
        if v.ndim == 0:
            v = np.full(n_runs, float(v))
        elif v.ndim == 1 and v.shape[0] == 1:
            v = np.full(n_runs, float(v[0]))
        if v.ndim != 1 or v.shape[0] not in (1, n_runs):
            raise SimulationError(
                f"gains[{name!r}] has shape {v.shape}: must be one number or "
                f"({n_runs},), one per run"
            )
        cols.append(np.broadcast_to(v, (n_runs,)).astype(float))
    if not names:
        return np.zeros((n_runs, 2))
    table = np.column_stack(cols + [np.zeros(n_runs)] * max(0, 2 - len(cols)))
    uniq, first = np.unique(table[:, : len(names)], axis=0, return_index=True)
    order = np.argsort(first)  # report the first bad run in run order

    def fail(exc, row, i):
        values = dict(zip(names, (float(x) for x in row)))
        label = (
            where(int(i), values)
            if where is not None
            else ", ".join(f"gains[{n!r}][{i}] = {values[n]!r}" for n in names if n in gains)
        )
        raise SimulationError(f"{label}: {exc}" if label else str(exc)) from None

    for j in order:
        try:  # the controller's own checks: the same test simulate applies
            dataclasses.replace(controller, **dict(zip(names, (float(x) for x in uniq[j])))).start(
                robot, dt
            )
        except SimulationError as exc:
            fail(exc, uniq[j], first[j])
    return np.ascontiguousarray(table)


# ------------------------------------------------------------------------------------- engine
def simulate_batch(
    robot: Robot,
    controller,
    initial_poses,
    targets,
    duration: float,
    dt: float,
    *,
    integrator: str = "exact",
    wheel_speed_limit: float | None = None,
    wheel_acceleration_limit: float | None = None,
    motor_time_constant: float | None = None,
    gains=None,
    store_every: int | None = None,
    rel_tol: float = DEFAULT_REL_TOL,
    abs_tol: float = DEFAULT_ABS_TOL,
    backend: str = "auto",
    threads: int | None = None,
) -> BatchResult:
    """Simulate N closed loops of ``robot`` at once and return their metrics.

    Run i is ``simulate(robot, controller_i, StaticTarget(targets[i]), initial_poses[i],
    duration, dt, integrator=..., wheel_speed_limit=..., motor_time_constant=...)``, where
    ``controller_i`` is ``controller`` with run i's entries of ``gains``.

    Parameters
    ----------
    robot : Robot
    controller : ExponentialController or PIController
        The law, its heading wrap and anti-windup, and the gains of every run not in ``gains``.
    initial_poses : (N, 3) or (3,)
        x₀ = (x [m], y [m], θ [rad]) per run, or one pose for every run.
    targets : (N, 3) or (3,), or a target object
        Static target poses x* per run (or one for all), or one object with
        ``evaluate(t) -> (pose (K, 3), velocity (K, 3))`` that every run follows (it may move).
    duration, dt : float [s]
    integrator, wheel_speed_limit, wheel_acceleration_limit, motor_time_constant
        As for :func:`~omnikin.simulation.simulate.simulate`.  The compiled kernels have no
        acceleration limit: with one, every controller runs on the general path.
    gains : mapping, optional
        Per-run gains by the controller's field names: ``{"gain": λ}`` for the model-based
        law, ``{"kp": k_p, "ki": k_i}`` (either or both) for P-I; each value one number or
        (N,) numbers.  Every distinct value is validated like the controller (positive, finite,
        spectral radius of the discrete loop < 1) before any step runs.
    store_every : int, optional
        Keep pose, error, wheel speeds and limit factor at samples 0, s, 2s, … (memory
        N × K/s); by default no trajectory is kept (memory O(N)).
    rel_tol, abs_tol : float
        The settling band of :mod:`~omnikin.simulation.metrics`.
    backend : ``"auto"``, ``"numba"`` or ``"numpy"``
    threads : int, optional
        Threads for the numba backend (default: the CPUs this process may use).

    Returns
    -------
    BatchResult
        Per-run settling time, final error, peak wheel speed and limit use (and the samples
        kept with ``store_every``).

    Raises
    ------
    SimulationError
        Everything :func:`simulate` rejects, shapes that do not give N runs, unknown gain names
        — before any step; a run whose pose stops being finite (naming the run and the step).

    Examples
    --------
    >>> import numpy as np
    >>> from omnikin import presets
    >>> from omnikin.control import ExponentialController
    >>> lam = np.array([0.5, 1.0, 2.0])
    >>> res = simulate_batch(presets.four_mecanum(), ExponentialController(1.0), [0, 0, 0],
    ...                      [1.0, 0.5, 0.3], duration=10.0, dt=0.01, gains={"gain": lam},
    ...                      backend="numpy")
    >>> res.settling_time          # faster with a larger lambda (2% band)
    array([7.81, 3.9 , 1.94])
    """
    swerve = is_swerve(robot)  # a swerve robot: the general path (simulation/swerve_batch.py)
    if not isinstance(robot, Robot) and not swerve:
        raise SimulationError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    check_controller(controller)
    duration, dt, limit, tau = check_settings(
        duration, dt, integrator, wheel_speed_limit, motor_time_constant
    )
    if swerve:
        from .swerve_batch import check_swerve_batch

        check_swerve_batch(backend, wheel_acceleration_limit, motor_time_constant)
    lag = None if tau is None else MotorLag(tau, dt)
    accel = check_acceleration_limit(wheel_acceleration_limit)
    rel_tol = number("rel_tol", rel_tol, low=0.0, low_open=False)
    abs_tol = number("abs_tol", abs_tol, low=0.0, low_open=False)
    if store_every is not None and (
        isinstance(store_every, bool)
        or not isinstance(store_every, (int, np.integer))
        or store_every < 1
    ):
        raise SimulationError(
            f"store_every = {show(store_every)}: must be an integer >= 1 "
            f"(or None to keep no samples)"
        )
    if backend not in BACKENDS:
        raise SimulationError(f"backend = {show(backend)}: must be one of {', '.join(BACKENDS)}")
    if threads is not None and (
        isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1
    ):
        raise SimulationError(f"threads = {show(threads)}: must be an integer >= 1")
    law = getattr(controller, "kernel_law", None)
    if law is None and backend in ("numba", "numpy"):
        raise SimulationError(
            f"backend = {backend!r}: {type(controller).__name__} declares no "
            f"kernel_law for the fast path; use backend='auto' or 'general'"
        )
    if accel is not None and backend in ("numba", "numpy"):
        raise SimulationError(
            f"backend = {backend!r}: the compiled kernels have no wheel "
            f"acceleration limit; use backend='auto' or 'general'"
        )

    t = time_grid(duration, dt)
    k_steps, n = t.size, robot.n_wheels
    wrap = wraps_heading(controller)
    x0 = _runs_of(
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
        tgt = _runs_of(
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
    n_runs = _broadcast_runs(
        {
            "initial_poses": x0,
            "targets": tgt,
            **{f"gains[{k!r}]": v for k, v in gain_rows.items() if v.ndim == 1},
        }
    )
    model = robot
    if swerve:
        from ..kinematics.swerve_command import SwerveCommandModel

        model = SwerveCommandModel(robot)  # the controller's robot
    gain_table = check_gains(controller, gains, n_runs, model, dt)
    names = (
        gain_names(controller)
        if law is not None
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
    if n_runs * n_stored * (7 + n) > MAX_STORED_VALUES:
        raise SimulationError(
            f"store_every = {store_every}: {n_runs} runs x {n_stored} samples x {7 + n} values "
            f"exceed {MAX_STORED_VALUES:.0e} numbers; store fewer samples (a larger "
            f"store_every) or fewer runs"
        )
    store = (
        np.empty((n_runs, n_stored, 3)),
        np.empty((n_runs, n_stored, 3)),
        np.empty((n_runs, n_stored, n)),
        np.empty((n_runs, n_stored)),
    )

    use = backend
    if law is None or accel is not None or swerve:
        use = "general"
    elif backend == "auto":  # numba compiles for minutes above NUMBA_MAX_WHEELS
        use = "numba" if n <= NUMBA_MAX_WHEELS * budget_scale() and numba_available() else "numpy"
    elif backend == "numba" and not numba_available():
        raise SimulationError(
            'backend = "numba": numba is not installed (pip install '
            '"omnikin[fast]"), or use backend="numpy"'
        )
    if use == "numba":
        check_numba_wheels(n)
    out = np.empty((n_runs, len(OUT_COLUMNS)))
    if use == "general":
        run_gains = {name: gain_table[:, i] for i, name in enumerate(names)}
        _run_general(
            robot,
            controller,
            run_gains,
            x0,
            tgt,
            target_obj,
            moving,
            ref,
            ref_vel,
            div2,
            t,
            dt,
            integrator,
            limit,
            accel,
            tau,
            rel_tol,
            abs_tol,
            every,
            out,
            store,
        )
    else:
        args = KernelArgs(
            x0=x0,
            tgt=tgt,
            gains=gain_table,
            div2=div2,
            ref_pose=np.ascontiguousarray(ref),
            ref_vel=np.ascontiguousarray(ref_vel),
            moving=moving,
            is_pi=law.kind == "pi",
            anti_windup=bool(law.anti_windup),
            wrap=wrap,
            exact=integrator == "exact",
            limit=math.inf if limit is None else limit,
            blend=0.0 if lag is None else lag.blend,
            n_steps=k_steps,
            dt=dt,
            rel_tol=rel_tol,
            abs_tol=abs_tol,
            store_every=every,
        )
        if use == "numba":
            _run_numba(robot, args, out, store, threads)
        else:
            _run_numpy(robot, args, out, store)
        _raise_failed(out, t)

    e0 = out_columns(out, "e0")
    last = out_columns(out, "last_out")
    ts = np.where(last < 0, t[0], np.where(last == k_steps - 1, np.inf, (last + 1.0) * dt))
    moving_c = np.abs(e0) > abs_tol
    crossing = out_columns(out, "cross") / np.where(moving_c, np.abs(e0), 1.0)
    overshoot = np.max(np.where(moving_c, np.maximum(crossing, 0.0), 0.0), axis=1)
    iae = out_columns(out, "iae_sum") * (dt if k_steps > 1 else 0.0)
    stored = every > 0
    return BatchResult(
        final_error=readonly(out_columns(out, "e_final")),
        settling_time=readonly(np.max(ts, axis=1)),
        settling_time_components=readonly(ts),
        overshoot=readonly(overshoot),
        iae=readonly(iae),
        peak_wheel_speed=readonly(out_columns(out, "peak_wheel_speed")),
        gains={name: readonly(gain_table[:, i]) for i, name in enumerate(names)},
        initial_poses=readonly(x0),
        targets=None if moving else readonly(tgt),
        t=readonly(t[::every]) if stored else None,
        pose=readonly(store[0]) if stored else None,
        error=readonly(store[1]) if stored else None,
        wheel_speeds=readonly(store[2]) if stored else None,
        saturation=readonly(store[3]) if stored else None,
        duration=duration,
        dt=dt,
        n_steps=k_steps,
        integrator=integrator,
        wheel_speed_limit=limit,
        motor_time_constant=tau,
        wheel_acceleration_limit=accel,
        rel_tol=rel_tol,
        abs_tol=abs_tol,
        backend=use,
        robot=robot,
        controller=controller,
        target=target_obj,
    )


def _run_general(
    robot,
    controller,
    run_gains,
    x0,
    tgt,
    target_obj,
    moving,
    ref,
    ref_vel,
    div2,
    t,
    dt,
    integrator,
    limit,
    accel,
    tau,
    rel_tol,
    abs_tol,
    every,
    out,
    store,
) -> None:
    """Any controller: the closed loop of :func:`~omnikin.simulation.loop.run_closed_loop`, run
    by run on the ideal plant, its metrics written into the kernels' output columns."""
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
            model, plant = swerve_loop_parts(robot, x0[i], dt, integrator)
        else:
            model = robot
            plant = IdealPlant(robot, x0[i], dt=dt, integrator=integrator, motor_time_constant=tau)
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
                wheel_speed_limit=limit,
                wheel_acceleration_limit=accel,
                diverged2=float(div2[i]),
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


def _run_numba(robot, args, out, store, threads) -> None:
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


def _run_numpy(robot, args: KernelArgs, out, store) -> None:
    """The kernels' loop, vectorised over the runs with numpy (same operations, same order)."""
    (
        x0,
        tgt,
        gain_table,
        div2,
        ref_pose,
        ref_vel,
        moving,
        is_pi,
        anti_windup,
        wrap,
        exact,
        limit,
        blend,
        n_steps,
        dt,
        rel_tol,
        abs_tol,
        store_every,
    ) = (getattr(args, name) for name in KernelArgs._fields)
    store_pose, store_err, store_u, store_sat = store
    gb = robot.body_jacobian
    gp = robot.body_pseudo_inverse
    n_runs, n = x0.shape[0], gb.shape[0]
    x, y, th = (x0[:, c].copy() for c in range(3))
    g1, g2 = gain_table[:, 0], gain_table[:, 1]
    integral = np.zeros((3, n_runs))
    ua = np.zeros((n, n_runs))
    last = np.full((3, n_runs), -1.0)
    over = np.full((3, n_runs), -np.inf)
    acc = np.zeros(n_runs)
    comp = np.zeros(n_runs)
    peak = np.zeros(n_runs)
    bad = np.full(n_runs, -1.0)
    far = np.full(n_runs, -1.0)
    e_init = band = sign = None
    e = np.empty((3, n_runs))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for k in range(n_steps):
            if moving:
                tx, ty, tt = ref_pose[k]
                rv = ref_vel[k]
            else:
                tx, ty, tt = tgt[:, 0], tgt[:, 1], tgt[:, 2]
                rv = (0.0, 0.0, 0.0)
            e[0] = x - tx
            e[1] = y - ty
            e[2] = th - tt
            if wrap:
                e[2] = wrap_angle(e[2])
            far = np.where((e[0] * e[0] + e[1] * e[1] > div2) & (far < 0), float(k), far)
            if k == 0:
                e_init = e.copy()
                band = np.maximum(rel_tol * np.abs(e_init), abs_tol)
                sign = np.sign(e_init)
            last = np.where(np.abs(e) > band, float(k), last)
            over = np.maximum(over, -sign * e)
            norm = np.sqrt((e[0] * e[0] + e[1] * e[1]) + e[2] * e[2])
            tot = acc + norm
            comp += np.where(np.abs(acc) >= norm, (acc - tot) + norm, (norm - tot) + acc)
            acc = tot
            v = [rv[c] - g1 * e[c] for c in range(3)]
            if is_pi:
                v = [v[c] + g2 * integral[c] for c in range(3)]
            c, s = np.cos(th), np.sin(th)
            b0 = c * v[0] + s * v[1]
            b1 = -s * v[0] + c * v[1]
            b2 = v[2]
            u = (b0 * gb[:, 0:1] + b1 * gb[:, 1:2]) + b2 * gb[:, 2:3]  # (n, N)
            pk = np.max(np.abs(u), axis=0)
            sc = np.where(pk > limit, limit / pk, 1.0)
            peak = np.maximum(peak, pk * sc)
            u = u * sc
            if blend > 0.0:
                ua = ua + blend * (u - ua)
                up = ua
            else:
                up = u
            w0, w1, w2 = up[0] * gp[0, 0], up[0] * gp[1, 0], up[0] * gp[2, 0]
            for i in range(1, n):
                w0 = w0 + up[i] * gp[0, i]
                w1 = w1 + up[i] * gp[1, i]
                w2 = w2 + up[i] * gp[2, i]
            if is_pi:
                new = integral - dt * e
                integral = np.where(anti_windup & (sc < 1.0), integral, new)
            if store_every and k % store_every == 0:
                ks = k // store_every
                store_pose[:, ks] = np.column_stack([x, y, th])
                store_err[:, ks] = e.T
                store_u[:, ks] = u.T
                store_sat[:, ks] = sc
            phi = w2 * dt
            vx, vy = w0 * dt, w1 * dt
            if exact:  # plant._step_one: A = sin φ/φ, B = 2 sin²(φ/2)/φ, series near 0
                small = np.abs(phi) < 1e-4
                phs = np.where(small, 1.0, phi)
                p2 = phi * phi
                fa = np.where(small, (1.0 - p2 / 6.0) + p2 * p2 / 120.0, np.sin(phs) / phs)
                sh = np.sin(0.5 * phs)
                fb = np.where(
                    small,
                    (phi / 2.0 - phi * p2 / 24.0) + phi * p2 * p2 / 720.0,
                    2.0 * (sh * sh) / phs,
                )
                vx, vy = fa * vx - fb * vy, fb * vx + fa * vy
            x = x + (c * vx - s * vy)
            y = y + (s * vx + c * vy)
            th = th + phi
            ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(th)
            bad = np.where(~ok & (bad < 0), float(k), bad)
    out_columns(out, "e_final")[:] = e.T
    out_columns(out, "e0")[:] = e_init.T
    out_columns(out, "last_out")[:] = last.T
    out_columns(out, "cross")[:] = over.T
    out_columns(out, "iae_sum")[:] = acc + comp
    out_columns(out, "peak_wheel_speed")[:] = peak
    out_columns(out, "bad_step")[:] = bad
    out_columns(out, "far_step")[:] = far
