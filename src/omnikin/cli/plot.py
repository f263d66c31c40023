"""``omnikin plot RESULT.csv --out FILE.png``: re-plot a saved run as the three panels."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from ..simulation.result import SimulationResult
from .._checks import printable, show
from ..budget import check_plot
from ..errors import ConfigError
from ._common import check_output_dir, check_output_files, echo, use_agg_backend

#: Largest |value| a plotted CSV may hold (a simulation stays within 1e9 m and its divergence
#: guard; matplotlib's axis arithmetic overflows near the float limit).
PLOT_MAX_MAGNITUDE = 1e100


def default_title(result_csv, loaded) -> str:
    """The scenario's name, controller and robot from ``<stem>.metrics.json`` beside the CSV
    (``omnikin simulate`` writes both), else the run's wheels, duration and samples."""
    import json

    from ..files import read_regular

    path = Path(result_csv)
    meta = path.with_name(f"{path.stem}.metrics.json")
    try:
        scenario = json.loads(read_regular(meta, 1 << 20, "metrics file"))["scenario"]
        name, law = scenario.get("name"), scenario["controller"]["type"]
        robot = scenario.get("robot")
        if isinstance(name, str) and isinstance(law, str):
            return printable(
                f"{name} ({law}" + (f", robot {robot}" if isinstance(robot, str) else "") + ")"
            )
    except (OSError, ValueError, KeyError, TypeError, ConfigError):
        pass
    t = loaded.t
    return (
        f"simulated run: {loaded.n_wheels} wheels, t = {t[0]:.4g} to {t[-1]:.4g} s, "
        f"{t.size} samples"
    )


@click.command()
@click.argument("result_csv", type=click.Path(dir_okay=False))
@click.option(
    "--out",
    "out_file",
    type=click.Path(dir_okay=False),
    required=True,
    help="Figure file to write: .png, .svg or .pdf.",
)
@click.option(
    "--title",
    default=None,
    help="Figure title (default: the scenario's name and controller from the "
    "metrics JSON written beside the CSV, else the run's wheels and duration).",
)
def plot(result_csv: str, out_file: str, title: str | None) -> None:
    """Plot RESULT_CSV (from ``omnikin simulate``): posture, wheel speeds and errors."""
    if Path(out_file).suffix.lower().lstrip(".") not in ("png", "svg", "pdf"):
        raise click.BadParameter(
            f"{show(out_file)}: must end in .png, .svg or .pdf", param_hint="--out"
        )
    use_agg_backend()
    from ..figures.run import plot_result, save_figure

    check_output_dir(out_file, file=True)
    check_output_files([out_file], inputs=[result_csv])
    loaded = SimulationResult.from_csv(result_csv)
    check_plot(loaded.t.size, loaded.n_wheels, printable(result_csv))
    big = max(
        float(np.max(np.abs(a)))
        for a in (  # column by column: no copy of the table
            loaded.t,
            loaded.pose,
            loaded.reference,
            loaded.error,
            loaded.wheel_speeds,
            loaded.estimate,
        )
        if a is not None
    )
    if big > PLOT_MAX_MAGNITUDE:  # matplotlib overflows near 1.7e308
        raise ConfigError(
            f"{printable(result_csv)}: values up to {big:.3g} cannot be plotted "
            f"(at most {PLOT_MAX_MAGNITUDE:g} in magnitude)"
        )
    if title is None:
        title = default_title(result_csv, loaded)
    axes = plot_result(loaded, title=title)
    save_figure(axes[0].figure, out_file)
    echo(f"wrote {out_file}")
