"""``omnikin bench [--quick] [--out DIR]``: run the benchmarks of :mod:`omnikin.bench.suite`,
print the table of ratios and write ``DIR/performance.json``."""

from __future__ import annotations

import click

from ..bench.suite import format_table, run_benchmarks, write_report
from ._common import check_output_dir, echo


@click.command()
@click.option("--quick", is_flag=True, help="Fewer repeats and 2000 robots (a smoke run).")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default="benchmarks/results",
    show_default=True,
    help="Folder for performance.json.",
)
def bench(quick: bool, out_dir: str) -> None:
    """Run the benchmarks; print a table of ratios (all measured in this run) and write JSON."""
    check_output_dir(out_dir)
    report = run_benchmarks(quick)
    echo(format_table(report))
    echo(f"wrote {write_report(report, out_dir)}")
