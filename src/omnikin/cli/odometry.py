"""``omnikin odometry ROBOT.yaml LOG.csv [LOG.csv ...] --out DIR``: dead reckoning against truth."""

from __future__ import annotations

import math
from pathlib import Path

import click

from .._checks import printable
from ..errors import ConfigError
from ._common import check_output_dir, echo, output_path, use_agg_backend
from ._lists import scalar_or_list


def _stems(logs) -> list[str]:
    stems = [Path(p).stem for p in logs]
    seen: dict[str, str] = {}
    for stem, p in zip(stems, logs):
        if stem in seen:
            raise ConfigError(
                f"{printable(p)}: the same file name as {printable(seen[stem])}: "
                f"the outputs DIR/<name>.odometry.csv would clash"
            )
        seen[stem] = p
    return stems


@click.command("odometry")
@click.argument("robot_file", type=click.Path(dir_okay=False))
@click.argument("logs", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option(
    "--out",
    "out_dir",
    required=True,
    type=click.Path(file_okay=False),
    help="Folder for <log>.odometry.csv, <log>.odometry.png and odometry.json.",
)
@click.option(
    "--heading",
    type=click.Choice(("wheels", "gyro", "truth")),
    default="wheels",
    show_default=True,
    help="Heading from the wheels, the log's gyro, or the truth.",
)
@click.option(
    "--counts-per-revolution",
    "cpr_text",
    default=None,
    metavar="C or C1,C2,...",
    help="Encoder counts per wheel revolution, for logs of count_<i> columns "
    "(default: the robot file's counts_per_revolution).",
)
@click.option("--no-figures", is_flag=True, help="Write the CSVs and the JSON only.")
def odometry(
    robot_file: str,
    logs: tuple[str, ...],
    out_dir: str,
    heading: str,
    cpr_text: str | None,
    no_figures: bool,
) -> None:
    """Dead-reckon each LOG with ROBOT_FILE from its first ground-truth pose (exact SE(2) steps,
    the whole log at once) and compare with the truth (a swerve robot: its logs carry each
    module's angle, steer_1 .. steer_n, beside its drive wheel's angle_1 .. angle_n).  Prints a table; writes per log a CSV
    (estimate beside truth, errors) and a figure, and DIR/odometry.json with
    final_position_error [m], final_heading_error [rad], max_position_error [m] and
    path_length [m] per log."""
    from ..formats.logs import read_log, write_table
    from ..formats.robot_file import load_robot_file
    from ..files import atomic_paths, json_text
    from ..kinematics.replay import replay

    out = check_output_dir(out_dir)
    stems = _stems(logs)
    spec = load_robot_file(robot_file, swerve=True)
    cpr = (
        scalar_or_list(cpr_text, "--counts-per-revolution")
        if cpr_text
        else spec.counts_per_revolution
    )
    robot = spec.robot
    read = [read_log(p, n_wheels=robot.n_wheels, counts_per_revolution=cpr) for p in logs]
    results = [replay(robot, lg, tracker=spec.tracker, heading=heading) for lg in read]
    report = {
        "robot": str(robot_file),
        "heading": heading,
        "tracker": list(spec.tracker),
        "logs": {},
    }
    for p, r in zip(logs, results):
        report["logs"][str(p)] = r.metrics()
    paths = []
    for stem in stems:
        paths.append(output_path(out, f"{stem}.odometry.csv"))
        if not no_figures:
            paths.append(output_path(out, f"{stem}.odometry.png"))
    paths.append(output_path(out, "odometry.json"))
    if not no_figures:
        use_agg_backend()
        from ..figures.replay import replay_figure
    with atomic_paths(*paths) as temps:
        k = 0
        for stem, r in zip(stems, results):
            write_table(temps[k], r.columns(), r.table())
            k += 1
            if not no_figures:
                m = r.metrics()
                title = f"{printable(stem)}: {robot.name or robot_file}" + (
                    f" — final error {m['final_position_error']:.3f} m, "
                    f"{math.degrees(m['final_heading_error']):.2f}°"
                    if r.truth is not None
                    else ""
                )
                fig = replay_figure([r], [f"odometry ({heading} heading)"], title=title)
                fig.savefig(temps[k], format="png", dpi=90)
                k += 1
        Path(temps[k]).write_text(json_text(report), encoding="utf-8")
    what = "swerve modules" if getattr(robot, "kind", None) == "swerve" else "wheels"
    echo(f"robot: {robot.name or robot_file} ({robot.n_wheels} {what}), heading from the {heading}")
    echo(
        f"{'log':<28} {'samples':>8} {'path [m]':>9} {'final [m]':>10} "
        f"{'final [deg]':>11} {'max [m]':>8}"
    )
    for stem, r in zip(stems, results):
        m = r.metrics()
        if r.truth is None:
            echo(
                f"{printable(stem)[:28]:<28} {m['samples']:>8} {m['path_length']:>9.3f} "
                f"{'(no truth)':>10}"
            )
            continue
        echo(
            f"{printable(stem)[:28]:<28} {m['samples']:>8} {m['path_length']:>9.3f} "
            f"{m['final_position_error']:>10.4f} "
            f"{math.degrees(m['final_heading_error']):>11.3f} "
            f"{m['max_position_error']:>8.4f}"
        )
    echo(f"wrote {len(paths)} files into {printable(out)}")
