"""``omnikin sweep SCENARIO.yaml --lambda 0.2:2.0:10`` (or ``--kp a:b:n --ki a:b:n``): the
scenario's run once per gain point, all through the batch engine → a CSV of the metrics per
point and a figure (lines over one gain, heat maps over k_p × k_i).

A point whose discrete loop is unstable for the scenario's dt is not run: its row has
``stable = 0`` and empty (``nan``) metrics, and the sweep goes on with the others.  A moving
target has no settling time to speak of: its sweeps add ``tracking_rms``, the RMS position error
over the second half of the run, and draw it in the first panel."""

from __future__ import annotations

import math
import re
import sys
import time
from pathlib import Path

import click
import numpy as np

from .._checks import decimal_number, printable
from ..control.laws import ExponentialController
from ..budget import check_sweep
from ..files import atomic_paths
from ..formats.scenario import load_scenario
from ..errors import SimulationError
from ..simulation.batch import BACKENDS, gain_names
from ..simulation.metrics import DEFAULT_ABS_TOL, DEFAULT_REL_TOL
from ..simulation.simulate import time_grid
from ..study.gain_sweep import (
    MAX_POINTS,
    TRACKING,
    OPTION,
    csv_text,
    run_sweep,
    stable_points,
    sweep_figure,
)
from ._common import (
    PROGRESS_MIN_STEPS,
    check_output_dir,
    check_output_files,
    echo,
    output_path,
    use_agg_backend,
)
from ._lists import NUMBER
from .._checks import show


def parse_grid(spec: str, option: str, *, allow_zero: bool = False) -> np.ndarray:
    """``"a:b:n"`` → n evenly spaced values from a to b (``numpy.linspace``); ``"a"`` → [a]."""
    parts = spec.split(":")
    hint = f"--{option}"

    def number(text):
        try:
            v = decimal_number(text)
        except ValueError as exc:
            raise click.BadParameter(
                f"{printable(spec[:40])!r}: {printable(text[:20])!r} is not a number: {exc}",
                param_hint=hint,
            ) from None
        if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
            raise click.BadParameter(
                f"{spec!r}: {text} must be a finite number {'>= 0' if allow_zero else '> 0'}",
                param_hint=hint,
            )
        return v

    if len(parts) == 1:
        return np.array([number(parts[0])])
    if len(parts) != 3:
        raise click.BadParameter(
            f"{show(spec)}: expected a:b:n (n values from a to b) or one number", param_hint=hint
        )
    a, b = number(parts[0]), number(parts[1])
    if not re.fullmatch(r"[0-9]{1,30}", parts[2].strip()):
        raise click.BadParameter(
            f"{printable(spec[:40])!r}: n = {printable(parts[2][:20])!r} "
            f"must be a whole number in decimal digits",
            param_hint=hint,
        )
    n = int(parts[2])
    if not 1 <= n <= MAX_POINTS:
        raise click.BadParameter(
            f"{spec!r}: n = {n} must be between 1 and {MAX_POINTS}", param_hint=hint
        )
    if n == 1 and a != b:
        raise click.BadParameter(f"{spec!r}: one point cannot span {a:g} to {b:g}", param_hint=hint)
    return np.linspace(a, b, n)


def _axes(controller, lam, kp, ki) -> dict[str, np.ndarray]:
    """The grid axis of each gain of the scenario's controller (field name → values)."""
    given = {"gain": lam, "kp": kp, "ki": ki}
    names = gain_names(controller)
    for field, spec in given.items():
        if spec is not None and field not in names:
            kind = "model-based" if isinstance(controller, ExponentialController) else "P-I"
            wanted = " and/or ".join(f"--{OPTION[n]}" for n in names)
            raise click.BadParameter(
                f"the scenario's controller is {kind}: sweep {wanted}",
                param_hint=f"--{OPTION[field]}",
            )
    if all(given[n] is None for n in names):
        wanted = " and/or ".join(f"--{OPTION[n]} a:b:n" for n in names)
        raise click.UsageError(f"nothing to sweep: give {wanted}")
    return {
        n: (
            np.array([float(getattr(controller, n))])
            if given[n] is None
            else parse_grid(given[n], OPTION[n], allow_zero=(n == "ki"))
        )
        for n in names
    }


@click.command()
@click.argument("scenario_file", type=click.Path(dir_okay=False))
@click.option(
    "--lambda",
    "lam",
    metavar="A:B:N",
    help="Model-based law: N values of λ from A to B (or one value).",
)
@click.option("--kp", metavar="A:B:N", help="P-I law: values of k_p (default: the scenario's).")
@click.option("--ki", metavar="A:B:N", help="P-I law: values of k_i (default: the scenario's).")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default="out",
    show_default=True,
    help="Folder for <scenario>.sweep.csv and <scenario>.sweep.png.",
)
@click.option(
    "--rel-tol",
    type=NUMBER,
    default=DEFAULT_REL_TOL,
    show_default=True,
    help="Settling band relative to each initial error component.",
)
@click.option(
    "--abs-tol",
    type=NUMBER,
    default=DEFAULT_ABS_TOL,
    show_default=True,
    help="Absolute floor of the settling band (m, rad).",
)
@click.option(
    "--backend",
    type=click.Choice(BACKENDS),
    default="auto",
    show_default=True,
    help="Batch engine: numba (compiled, all cores) or numpy.",
)
@click.option("--no-plot", is_flag=True, help="Write only the CSV (no matplotlib).")
def sweep(
    scenario_file: str,
    lam,
    kp,
    ki,
    out_dir: str,
    rel_tol: float,
    abs_tol: float,
    backend: str,
    no_plot: bool,
) -> None:
    """Run SCENARIO_FILE once per gain point; write the metrics (CSV) and a figure (PNG).

    A:B:N is N evenly spaced values from A to B.  The P-I law sweeps the grid k_p × k_i (heat
    maps); a sweep over one gain draws lines.  Moving targets are swept too.
    """
    for name, v in (("--rel-tol", rel_tol), ("--abs-tol", abs_tol)):
        if not (math.isfinite(v) and v > 0):
            raise click.BadParameter(f"{show(v)}: must be a finite number > 0", param_hint=name)
    scenario = load_scenario(scenario_file, swerve=True)
    if getattr(scenario, "drivetrain", None) is not None:  # the batch engine is ideal-plant only
        raise SimulationError(
            f"{printable(scenario_file)}: robot: a drivetrain: section: the sweep runs the "
            f"ideal plant (batch engine), not the motors; use omnikin simulate or compare"
        )
    axes = _axes(scenario.controller, lam, kp, ki)
    n_points = math.prod(v.size for v in axes.values())
    if n_points > MAX_POINTS:
        raise click.UsageError(f"{n_points} gain points: at most {MAX_POINTS} per sweep")
    mesh = np.meshgrid(*axes.values(), indexing="ij")
    points = {k: m.ravel() for k, m in zip(axes, mesh)}
    stable = stable_points(scenario, points)
    if not stable.any():
        raise SimulationError(
            f"every one of the {n_points} gain points gives an unstable "
            f"discrete loop with dt = {scenario.dt:g} s: reduce the gains or dt"
        )
    stem = Path(scenario_file).stem
    csv_path = output_path(out_dir, f"{stem}.sweep.csv")
    png_path = output_path(out_dir, f"{stem}.sweep.png")
    check_output_dir(out_dir)
    check_output_files([csv_path] + ([] if no_plot else [png_path]), inputs=[scenario_file])
    steps = time_grid(scenario.duration, scenario.dt).size
    check_sweep(n_points, steps, scenario.robot.n_wheels)

    t0 = time.perf_counter()
    if n_points * steps >= PROGRESS_MIN_STEPS and sys.stderr.isatty():
        with click.progressbar(
            length=int(stable.sum()), label=f"sweeping {stem}", file=sys.stderr
        ) as bar:
            seen = [0]

            def progress(done, _total):
                bar.update(done - seen[0])
                seen[0] = done

            columns, engine = run_sweep(
                scenario,
                points,
                rel_tol=rel_tol,
                abs_tol=abs_tol,
                backend=backend,
                progress=progress,
            )
    else:
        columns, engine = run_sweep(
            scenario, points, rel_tol=rel_tol, abs_tol=abs_tol, backend=backend
        )
    elapsed = time.perf_counter() - t0

    figure = None
    if not no_plot:
        use_agg_backend()
        names = (
            ", ".join(
                f"{OPTION[k]} {v[0]:g}..{v[-1]:g} ({v.size})" for k, v in axes.items() if v.size > 1
            )
            or "one point"
        )
        figure = sweep_figure(columns, axes, f"{scenario.name or stem}: {names}")
    with atomic_paths(csv_path, *([] if figure is None else [png_path])) as tmps:
        tmps[0].write_text(csv_text(columns), encoding="utf-8")
        if figure is not None:
            figure.savefig(tmps[1], dpi=110)

    settle = np.asarray(columns["settling_time"])
    summary = f"{stem}: {n_points} gain points x {steps} steps in {elapsed:.3g} s ({engine})"

    def at(i):
        return ", ".join(f"{OPTION[k]} = {points[k][i]:.4g}" for k in points)

    if TRACKING[0] in columns:
        track = np.asarray(columns[TRACKING[0]])
        best = int(np.nanargmin(track))
        summary += f"; smallest tracking error {track[best]:.4g} m RMS at {at(best)}"
    elif np.isfinite(settle).any():
        best = int(np.argmin(np.where(np.isfinite(settle), settle, np.inf)))
        summary += f"; fastest settling {settle[best]:.4g} s at {at(best)}"
    else:
        summary += "; no point settles within the run"
    echo(summary)
    if not stable.all():
        bad = np.flatnonzero(~stable)
        echo(
            f"omnikin: warning: {bad.size} of {n_points} gain points give an unstable "
            f"discrete loop with dt = {scenario.dt:g} s (first: {at(int(bad[0]))}); they "
            f"were not run and are marked stable = 0 in the CSV",
            err=True,
        )
    echo(f"wrote {csv_path}" + ("" if figure is None else f" and {png_path}"))
