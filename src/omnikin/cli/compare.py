"""``omnikin compare SCENARIO.yaml --controllers exponential,pi,decoupled,mpc --out DIR``: one
scenario, several controllers → a figure, a metrics table (CSV + JSON) and the table on stdout."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import click

from ..files import atomic_path, atomic_write_text, write_json
from ._common import (
    check_output_dir,
    check_output_files,
    echo,
    output_path,
    use_agg_backend,
    warn_target_demand,
)
from ._lists import NUMBER, wheel_acceleration_limit, wheel_speed_limit
from .._checks import show


def _one(value, option: str) -> float:
    if isinstance(value, list):
        raise click.BadParameter(
            "one value for every wheel (a per-wheel list is not a scenario limit)",
            param_hint=option,
        )
    if not value > 0.0:
        raise click.BadParameter(f"{value:g}: must be > 0", param_hint=option)
    return value


@click.command()
@click.argument("scenario_file", type=click.Path(dir_okay=False))
@click.option(
    "--controllers",
    default="exponential,pi,decoupled,mpc",
    show_default=True,
    help="Comma-separated registered laws: exponential, pi, decoupled, mpc, limited, or any law added with omnikin.control.registry.register_controller.",
)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default="out",
    show_default=True,
    help="Folder for <scenario>.compare.{png,csv,json}.",
)
@click.option(
    "--transient",
    type=NUMBER,
    default=None,
    help="Seconds excluded from the RMS errors [default: 2, at most half the run].",
)
@click.option("--no-figure", is_flag=True, help="Skip the figure (no matplotlib needed).")
@click.option(
    "--wheel-speed-limit",
    "speed_text",
    default=None,
    metavar="L",
    help="Override the scenario's wheel speed limit: rad/s, or rpm with the suffix "
    "(500rpm), at the wheel.",
)
@click.option(
    "--wheel-acceleration-limit",
    "accel_text",
    default=None,
    metavar="A",
    help="Override the scenario's wheel acceleration limit [rad/s^2] (or rpm/s).",
)
def compare(
    scenario_file: str, controllers: str, out_dir: str, transient, no_figure, speed_text, accel_text
) -> None:
    """Run SCENARIO_FILE with each of --controllers; write a figure and a metrics table."""
    from ..paper.comparison import compare as run_compare, controller_for, plot_comparison
    from ..formats.scenario import load_scenario

    if transient is not None and not (math.isfinite(transient) and transient >= 0):
        raise click.BadParameter(
            f"{show(transient)}: must be a finite number >= 0", param_hint="--transient"
        )
    names = [c.strip() for c in controllers.split(",")]
    if not all(names):
        raise click.BadParameter(
            f"{show(controllers)}: expected names separated by commas", param_hint="--controllers"
        )
    limits = {}
    if speed_text is not None:
        limits["wheel_speed_limit"] = _one(wheel_speed_limit(speed_text), "--wheel-speed-limit")
    if accel_text is not None:
        limits["wheel_acceleration_limit"] = _one(
            wheel_acceleration_limit(accel_text), "--wheel-acceleration-limit"
        )
    scenario = load_scenario(scenario_file, swerve=True)
    if limits:
        scenario = dataclasses.replace(scenario, **limits)
    for name in names:  # refuse a bad name before any run
        controller_for(name, scenario)
    stem = Path(scenario_file).stem
    paths = {ext: output_path(out_dir, f"{stem}.compare.{ext}") for ext in ("csv", "json", "png")}
    check_output_dir(out_dir)
    check_output_files(
        [paths["csv"], paths["json"]] + ([] if no_figure else [paths["png"]]),
        inputs=[scenario_file],
    )
    if not no_figure:
        use_agg_backend()
    warn_target_demand(scenario, scenario_file)
    table = run_compare(scenario, names, transient=transient)
    echo(table.to_text())
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    atomic_write_text(paths["csv"], table.to_csv_text())
    write_json(paths["json"], table.to_dict())
    written = [paths["csv"], paths["json"]]
    if not no_figure:
        import matplotlib.pyplot as plt

        fig = plot_comparison(table)
        with atomic_path(paths["png"]) as tmp:
            fig.savefig(tmp, dpi=90, format="png")
        plt.close(fig)
        written.append(paths["png"])
    echo("wrote " + ", ".join(str(p) for p in written))
