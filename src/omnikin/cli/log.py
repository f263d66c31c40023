"""``omnikin log convert --from SOURCE IN --out OUT.csv``: what a robot recorded → omnikin's log CSV.

The sources are :data:`omnikin.formats.log_convert.CONVERTERS`; each takes the options listed
there (an option another source takes is refused with exit 2).
"""

from __future__ import annotations

import click

from .._checks import printable
from ..formats.log_convert import CONVERTERS, convert_log
from ._common import check_output_dir, check_output_files, echo
from ._log_options import source_options


@click.group("log")
def log() -> None:
    """Robot logs: convert what a robot recorded into omnikin's log CSV (docs/real-data.md)."""


@log.command("convert")
@click.argument("in_file", metavar="IN", type=click.Path())  # a rosbag2 bag is a folder
@click.option(
    "--from",
    "source",
    required=True,
    type=click.Choice(sorted(CONVERTERS)),
    help="What IN is: " + "; ".join(f"{k}: {c.help}" for k, c in sorted(CONVERTERS.items())),
)
@click.option(
    "--metadata",
    type=click.Path(dir_okay=False),
    default=None,
    help="optiodom: the data set's <id>_metadata.csv (default: the one beside IN).",
)
@click.option(
    "--out",
    "out_file",
    required=True,
    type=click.Path(dir_okay=False),
    help="The omnikin log CSV to write (atomically; never half-written).",
)
@source_options
def convert(in_file: str, source: str, metadata: str | None, out_file: str, **options) -> None:
    """Convert the log IN (recorded by a robot) into omnikin's log CSV: t, angle_1 .. angle_n
    [rad] in the robot's wheel order, and the ground truth x_true, y_true, theta_true when IN has
    one."""
    check_output_dir(out_file, "--out", file=True)
    check_output_files(
        [out_file], inputs=[in_file] + [p for p in (metadata, options["robot"]) if p]
    )
    result = convert_log(source, in_file, metadata=metadata, **options)
    from ..formats.logs import write_log

    write_log(out_file, result)
    extra = [
        name
        for name, v in (
            ("ground truth", result.truth),
            ("gyro_theta", result.gyro_theta),
            ("gyro_rate", result.gyro_rate),
        )
        if v is not None
    ]
    echo(
        f"wrote {printable(out_file)}: {len(result)} samples over {result.duration:.6g} s, "
        f"{result.n_wheels} wheels" + (f", {', '.join(extra)}" if extra else "")
    )
