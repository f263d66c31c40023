"""Gain sweeps: a scenario run once per gain point through the batch engine, the metrics per point
as CSV columns, and the sweep figure (lines over one gain, heat maps over k_p × k_i).

A point whose discrete loop is unstable for the scenario's dt is not run: its row has
``stable = 0`` and empty (``nan``) metrics.  A moving target has no settling time to speak of: its
sweeps add ``tracking_rms``, the RMS position error over the second half of the run.
``omnikin sweep`` (:mod:`omnikin.cli.sweep`) is the command line of it."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import SimulationError
from ..simulation.batch import simulate_batch
from ..simulation.simulate import time_grid
from ..targets import StaticTarget

#: The most gain points one sweep may have (all axes together).
MAX_POINTS = 100_000
#: The metrics of each point, in CSV order after the gains: (column, label, unit).
METRICS = (
    ("settling_time", "settling time", "s"),
    ("overshoot", "overshoot", "1"),
    ("iae", "IAE ∫‖e‖dt", "m·s"),
    ("peak_wheel_speed", "peak |u|", "rad/s"),
)
_EXTRA = (
    "final_error_x",
    "final_error_y",
    "final_error_theta",
    "settling_time_x",
    "settling_time_y",
    "settling_time_theta",
)
#: CLI option (and CSV column) of each controller field.
OPTION = {"gain": "lambda", "kp": "kp", "ki": "ki"}
#: The tracking metric of moving-target sweeps (CSV column, label, unit).
TRACKING = ("tracking_rms", "RMS position error, 2nd half", "m")
#: Stored samples per run for the tracking metric (the batch engine's ``store_every``).
TRACKING_SAMPLES = 400
#: Points per batch call when samples are stored (bounds the memory of a moving-target sweep).
STORED_CHUNK = 2048


def stable_points(scenario, points: dict[str, np.ndarray]) -> np.ndarray:
    """(N,) bool: the discrete closed loop of each point is stable with the scenario's dt (the
    controller's own ``spectral_radius(dt) < 1``, the test ``simulate`` applies).  A gain the
    controller refuses outright (e.g. negative) is an error, not an unstable point."""
    names = list(points)
    table = np.column_stack([points[k] for k in names])
    uniq, inverse = np.unique(table, axis=0, return_inverse=True)
    ok = np.empty(len(uniq), dtype=bool)
    for j, row in enumerate(uniq):
        values = dict(zip(names, (float(v) for v in row)))
        try:
            ctrl = dataclasses.replace(scenario.controller, **values)
        except SimulationError as exc:
            where = ", ".join(f"--{OPTION[k]} point {v:g}" for k, v in values.items())
            raise SimulationError(f"{where}: {exc}") from None
        radius = getattr(ctrl, "spectral_radius", None)
        if radius is not None:
            ok[j] = radius(scenario.dt) < 1.0
        else:  # any other controller: its own start-up check decides
            try:
                ctrl.start(scenario.robot, scenario.dt)
                ok[j] = True
            except SimulationError:
                ok[j] = False
    return ok[inverse.ravel()]


def is_moving(target) -> bool:
    """True for any target but a :class:`~omnikin.StaticTarget` (its reference moves)."""
    return not isinstance(target, StaticTarget)


def run_sweep(
    scenario,
    points: dict[str, np.ndarray],
    *,
    rel_tol: float,
    abs_tol: float,
    backend: str,
    progress=None,
) -> tuple[dict[str, np.ndarray], str]:
    """The metrics of every point (columns of the CSV) and the engine that ran.

    Unstable points (:func:`stable_points`) are not run: ``stable`` is 0 and their metrics are
    ``nan``.  Moving targets add the ``tracking_rms`` column.  ``progress(done, total)``, if
    given, is called after each chunk of points.
    """
    n_points = next(iter(points.values())).size
    stable = stable_points(scenario, points)
    moving = is_moving(scenario.target)
    run_idx = np.flatnonzero(stable)
    n_run = run_idx.size
    chunk = n_run if progress is None else max(256, -(-n_run // 50))
    store_every = None
    if moving:
        steps = time_grid(scenario.duration, scenario.dt).size
        store_every = max(1, steps // TRACKING_SAMPLES)
        chunk = min(chunk, STORED_CHUNK)
    keys = [m[0] for m in METRICS] + list(_EXTRA) + ([TRACKING[0]] if moving else [])
    values = {k: np.full(n_points, np.nan) for k in keys}
    engine = backend
    for start in range(0, n_run, max(chunk, 1)):
        sel = run_idx[start : start + chunk]
        res = simulate_batch(
            scenario.robot,
            scenario.controller,
            targets=scenario.target,
            initial_poses=scenario.initial_pose,
            settings=scenario.settings,
            gains={k: v[sel] for k, v in points.items()},
            rel_tol=rel_tol,
            abs_tol=abs_tol,
            backend=backend,
            store_every=store_every,
        )
        engine = res.backend
        cols = res.columns()
        for k in keys:
            if k != TRACKING[0]:
                values[k][sel] = cols[k]
        if moving:
            assert res.t is not None and res.error is not None  # stored: store_every is set
            late = res.t >= 0.5 * scenario.duration
            err = np.hypot(res.error[:, late, 0], res.error[:, late, 1])
            values[TRACKING[0]][sel] = np.sqrt(np.mean(err**2, axis=1))
        if progress is not None:
            progress(start + sel.size, n_run)
    columns = {OPTION[k]: v for k, v in points.items()}
    columns.update(values)
    columns["stable"] = stable.astype(float)
    return columns, engine


def csv_text(columns: dict[str, np.ndarray]) -> str:
    """Header line, then one row per point (``%.17g``; ``inf`` for a run that never settled)."""
    table = np.column_stack([np.asarray(v, dtype=float) for v in columns.values()])
    lines = [",".join(columns)]
    lines += [",".join(f"{x:.17g}" for x in row) for row in table]
    return "\n".join(lines) + "\n"


def sweep_figure(columns: dict[str, np.ndarray], axes: dict[str, np.ndarray], title: str):
    """Lines of the four metrics over one gain, or their heat maps over two (k_p × k_i).

    A moving-target sweep shows the tracking error (``tracking_rms``) instead of the settling
    time; unstable points are marked (lines) or grey (heat maps).
    """
    from matplotlib.figure import Figure

    varying = [k for k, v in axes.items() if v.size > 1]
    fig = Figure(figsize=(10.5, 7.5), layout="constrained")
    panels = fig.subplots(2, 2)
    fig.suptitle(title)
    metrics = ((TRACKING,) + METRICS[1:]) if TRACKING[0] in columns else METRICS
    unstable = np.asarray(columns["stable"]) == 0
    for ax, (key, label, unit) in zip(panels.flat, metrics):
        values = np.asarray(columns[key], dtype=float)
        never = np.isinf(values)
        if len(varying) <= 1:
            name = varying[0] if varying else next(iter(axes))
            x = columns[OPTION[name]]
            ax.plot(x, np.where(np.isfinite(values), values, np.nan), marker="o", ms=3, lw=1.2)
            for mask, what, colour in (
                (never, "never settles", "tab:orange"),
                (unstable, "unstable: not run", "tab:red"),
            ):
                if mask.any():  # marked along the top edge (axes coordinates in y)
                    ax.plot(
                        x[mask],
                        np.full(mask.sum(), 0.97),
                        "x",
                        color=colour,
                        transform=ax.get_xaxis_transform(),
                        label=what,
                    )
            if never.any() or unstable.any():
                ax.legend(
                    loc="upper left",
                    bbox_to_anchor=(1.01, 1.0),
                    borderaxespad=0.0,
                    fontsize="small",
                )
            ax.set_xlabel(_symbol(name))
            ax.set_ylabel(f"{label} [{unit}]")
            ax.grid(True, alpha=0.3)
        else:
            kx, ky = varying
            grid = np.ma.masked_invalid(values.reshape(axes[kx].size, axes[ky].size).T)
            mesh = ax.pcolormesh(axes[kx], axes[ky], grid, shading="nearest", cmap="viridis")
            mesh.cmap.set_bad("lightgray")
            fig.colorbar(mesh, ax=ax, label=f"{label} [{unit}]")
            ax.set_xlabel(_symbol(kx))
            ax.set_ylabel(_symbol(ky))
            notes = [w for m, w in ((never, "never settles"), (unstable, "unstable")) if m.any()]
            if notes:
                ax.set_title(f"grey: {' or '.join(notes)}", fontsize="small")
    return fig


def _symbol(field: str) -> str:
    return {"gain": "λ [1/s]", "kp": "k_p [1/s]", "ki": "k_i [1/s²]"}[field]
