"""``omnikin reproduce [--out DIR]``: the paper's Figures 7–12 and the claims report."""

from __future__ import annotations

import time

import click

from ._common import check_output_dir, echo, use_agg_backend


@click.command()
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default="out",
    show_default=True,
    help="Folder for fig07.png … fig12.png, report.md, report.json.",
)
@click.option(
    "--format",
    "figure_format",
    type=click.Choice(["png", "svg", "pdf"]),
    default="png",
    show_default=True,
    help="Figure file format.",
)
@click.option(
    "--real-robot",
    is_flag=True,
    help="Also re-run the scenarios at a real motor's wheel limits with the decoupled "
    "law and MPC (about 2 minutes more).",
)
def reproduce(out_dir: str, figure_format: str, real_robot: bool) -> None:
    """Run the paper's six experiments with both schemes; write figures and the report."""
    check_output_dir(out_dir)
    use_agg_backend()
    from ..paper.reproduction import EXPERIMENTS, reproduce as run

    t0 = time.perf_counter()
    run(
        out_dir,
        progress=lambda exp: echo(f"simulated {exp.stem}: {exp.title}", err=True),
        figure_format=figure_format,
        real_robot=real_robot,
    )
    names = ", ".join(f"{e.stem}.{figure_format}" for e in EXPERIMENTS)
    echo(
        f"wrote {names}, fig11_literal.{figure_format}, report.md and report.json to {out_dir}/ "
        f"in {time.perf_counter() - t0:.1f} s"
    )
