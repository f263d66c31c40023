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
Python step per sample, :mod:`~omnikin.simulation._numpy_kernel`).  Every other controller runs
on the ``"general"`` path: the closed loop of :func:`~omnikin.simulation.loop.run_closed_loop`,
run by run, with the same validation and metrics.  All agree with ``simulate`` run by run to
rounding (tests hold them to 1e-12); the fast paths are not bit-identical to it, because numpy's
3- and n-term dot products go through BLAS, whose summation order depends on the CPU.  The
kernels' arguments and output columns are named once, in
:mod:`~omnikin.simulation.kernel_layout`.

:func:`simulate_batch` reads check → plan → run → collect: :mod:`.batch_checks` (inputs),
:mod:`.batch_plan` (the N runs laid out), :mod:`.batch_run` (the engines) and
:mod:`.batch_result` (:class:`BatchResult`).
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

from .._checks import describe
from ..control.controller import check_controller
from ..errors import SimulationError
from ..kinematics.robot import Robot
from ..kinematics.swerve import SwerveRobot, is_swerve
from .batch_checks import BACKENDS, MAX_STORED_VALUES, check_gains, check_options, gain_names
from .batch_plan import plan_batch
from .batch_result import BatchResult, collect
from .batch_run import cpu_count, numba_available, run_plan
from .metrics import DEFAULT_ABS_TOL, DEFAULT_REL_TOL
from .settings import RunSettings, run_settings

if TYPE_CHECKING:
    from ..control.controller import Controller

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

#: The old positional order (before 0.3): initial poses first.  Deprecated.
_OLD_ORDER = ("initial_poses", "targets", "duration", "dt")


def simulate_batch(
    robot: Robot | SwerveRobot,
    controller: Controller,
    *positional,
    targets=None,
    initial_poses=None,
    settings: RunSettings | None = None,
    duration: float | None = None,
    dt: float | None = None,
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

    Call it as ``simulate_batch(robot, controller, targets=..., initial_poses=...,
    settings=RunSettings(duration, dt, ...))`` — targets before initial poses, as in
    :func:`~omnikin.simulation.simulate.simulate`.  Run i is ``simulate(robot, controller_i,
    StaticTarget(targets[i]), initial_poses[i], settings=settings)``, where ``controller_i`` is
    ``controller`` with run i's entries of ``gains``.

    The old positional form ``simulate_batch(robot, controller, initial_poses, targets,
    duration, dt)`` still works in this release and gives a :class:`DeprecationWarning`; both
    arguments are (N, 3) arrays, so the order cannot be told from the values: name them.

    Parameters
    ----------
    robot : Robot
    controller : Controller
        The law, its heading wrap and anti-windup, and the gains of every run not in ``gains``.
    targets : (N, 3) or (3,), or a target object
        Static target poses x* per run (or one for all), or one object with
        ``evaluate(t) -> (pose (K, 3), velocity (K, 3))`` that every run follows (it may move).
    initial_poses : (N, 3) or (3,)
        x₀ = (x [m], y [m], θ [rad]) per run, or one pose for every run.
    settings : RunSettings or None
        Duration, dt, integrator and limits (:class:`~omnikin.RunSettings`).  The compiled
        kernels have no acceleration limit: with one, every controller runs on the general path.
    duration, dt, integrator, wheel_speed_limit, wheel_acceleration_limit, motor_time_constant
        The keyword form of ``settings`` (not with it), as for
        :func:`~omnikin.simulation.simulate.simulate`.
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
    backend : ``"auto"``, ``"numba"``, ``"numpy"`` or ``"general"``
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
    >>> from omnikin import RunSettings, presets
    >>> from omnikin.control import ExponentialController
    >>> lam = np.array([0.5, 1.0, 2.0])
    >>> res = simulate_batch(presets.four_mecanum(), ExponentialController(1.0),
    ...                      targets=[1.0, 0.5, 0.3], initial_poses=[0, 0, 0],
    ...                      settings=RunSettings(duration=10.0, dt=0.01), gains={"gain": lam},
    ...                      backend="numpy")
    >>> res.settling_time          # faster with a larger lambda (2% band)
    array([7.81, 3.9 , 1.94])
    """
    given = _old_positional(
        positional, initial_poses=initial_poses, targets=targets, duration=duration, dt=dt
    )
    swerve = is_swerve(robot)  # a swerve robot: the general path (simulation/swerve_batch.py)
    if not isinstance(robot, Robot) and not swerve:
        raise SimulationError(f"robot = {describe(robot)}: must be an omnikin.Robot")
    check_controller(controller)
    run = run_settings(
        settings,
        given["duration"],
        given["dt"],
        integrator=integrator,
        wheel_speed_limit=wheel_speed_limit,
        wheel_acceleration_limit=wheel_acceleration_limit,
        motor_time_constant=motor_time_constant,
    )
    if swerve:
        from .swerve_batch import check_swerve_batch

        check_swerve_batch(backend, run.motor_time_constant)
    rel_tol, abs_tol = check_options(
        controller,
        run,
        rel_tol=rel_tol,
        abs_tol=abs_tol,
        store_every=store_every,
        backend=backend,
        threads=threads,
    )
    plan = plan_batch(
        robot,
        controller,
        given["targets"],
        given["initial_poses"],
        run,
        gains=gains,
        store_every=store_every,
        backend=backend,
        rel_tol=rel_tol,
        abs_tol=abs_tol,
    )
    out = run_plan(robot, controller, plan, threads)
    return collect(plan, out, robot, controller)


def _old_positional(positional: tuple, **keywords) -> dict:
    """``initial_poses, targets, duration, dt`` of a call, from the deprecated positional form
    (warned) or from the keywords."""
    if len(positional) > len(_OLD_ORDER):
        raise TypeError(
            f"simulate_batch() takes at most {2 + len(_OLD_ORDER)} positional arguments "
            f"({2 + len(positional)} given)"
        )
    for name, value in zip(_OLD_ORDER, positional):
        if keywords[name] is not None:
            raise TypeError(f"simulate_batch() got multiple values for argument {name!r}")
        keywords[name] = value
    if positional:
        warnings.warn(
            "simulate_batch(robot, controller, initial_poses, targets, ...): passing the poses "
            "by position is deprecated (the documented order is now targets, initial_poses, as "
            "in simulate) and will be an error in the next release; name them: "
            "simulate_batch(robot, controller, targets=..., initial_poses=..., "
            "settings=RunSettings(duration, dt))",
            DeprecationWarning,
            stacklevel=3,
        )
    missing = [k for k in ("targets", "initial_poses") if keywords[k] is None]
    if missing:
        raise SimulationError(
            f"{' and '.join(missing)}: missing; call simulate_batch(robot, controller, "
            f"targets=..., initial_poses=..., settings=RunSettings(duration, dt))"
        )
    return keywords
