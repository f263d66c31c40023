"""The input checks of :func:`~omnikin.simulation.batch.simulate_batch`: run arrays, per-run
gains and the engine options — everything refused before any step runs."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from .._checks import number, real_array, refuse_unordered, show
from ..errors import SimulationError

__all__ = [
    "BACKENDS",
    "MAX_STORED_VALUES",
    "gain_names",
    "check_gains",
    "runs_of",
    "broadcast_runs",
    "check_options",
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


def runs_of(name: str, value, shape_tail: tuple, what: str) -> np.ndarray:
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


def broadcast_runs(named: dict) -> int:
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


def check_options(
    controller, settings, *, rel_tol, abs_tol, store_every, backend, threads
) -> tuple[float, float]:
    """Refuse engine options that cannot work (``store_every``, ``backend``, ``threads``, a fast
    backend for a law without a ``kernel_law`` or with an acceleration limit); returns the
    settling band (rel_tol, abs_tol) as floats."""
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
    if getattr(controller, "kernel_law", None) is None and backend in ("numba", "numpy"):
        raise SimulationError(
            f"backend = {backend!r}: {type(controller).__name__} declares no "
            f"kernel_law for the fast path; use backend='auto' or 'general'"
        )
    if settings.wheel_acceleration_limit is not None and backend in ("numba", "numpy"):
        raise SimulationError(
            f"backend = {backend!r}: the compiled kernels have no wheel "
            f"acceleration limit; use backend='auto' or 'general'"
        )
    return rel_tol, abs_tol
