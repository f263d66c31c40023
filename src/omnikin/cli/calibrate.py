"""``omnikin calibrate ROBOT.yaml LOG.csv ... --out CALIBRATED.yaml``: the robot from its logs."""

from __future__ import annotations

import math
from pathlib import Path

import click

from .._checks import printable
from ..errors import ConfigError
from ._common import check_output_dir, check_output_files, echo, output_path, use_agg_backend
from ._lists import NUMBER, scalar_or_list


def _summary(metrics) -> tuple[float, float, float, float]:
    pe = [m["final_position_error"] for m in metrics]
    he = [math.degrees(m["final_heading_error"]) for m in metrics]
    return sum(pe) / len(pe), max(pe), sum(he) / len(he), max(he)


@click.command("calibrate")
@click.argument("robot_file", type=click.Path(dir_okay=False))
@click.argument("logs", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option(
    "--out",
    "out_file",
    required=True,
    type=click.Path(dir_okay=False),
    help="The calibrated robot file to write (a normal robot file).",
)
@click.option(
    "--fit",
    "fit_text",
    default="radius,scale,tracker",
    show_default=True,
    help="What to fit: comma-separated of radius, scale, tracker, position, alpha, beta "
    "(a swerve robot: radius, scale, tracker, position, steer — its steering encoder offsets).",
)
@click.option(
    "--validate",
    "validate",
    multiple=True,
    type=click.Path(dir_okay=False),
    help="A log not used for fitting, to compare nominal and calibrated errors on (repeatable).",
)
@click.option(
    "--report",
    "report_dir",
    default=None,
    type=click.Path(file_okay=False),
    help="Folder for calibration.json and a figure per --validate log.",
)
@click.option(
    "--method",
    type=click.Choice(("path", "segments")),
    default="path",
    show_default=True,
    help="Integrated-path errors (OptiOdom) or relative motion over stretches.",
)
@click.option(
    "--segment-length",
    type=NUMBER,
    default=1.0,
    show_default=True,
    help="Metres of path between residuals.",
)
@click.option(
    "--loss",
    type=click.Choice(("soft_l1", "huber", "cauchy", "arctan", "linear")),
    default="soft_l1",
    show_default=True,
    help="Robust loss (linear: plain LS).",
)
@click.option(
    "--f-scale",
    type=NUMBER,
    default=0.2,
    show_default=True,
    help="Residual [m] where the robust loss bends.",
)
@click.option(
    "--start-heading",
    type=click.Choice(("fit", "truth")),
    default=None,
    help="Each run's start heading: fitted (default for the path method) or the truth's, smoothed.",
)
@click.option(
    "--counts-per-revolution",
    "cpr_text",
    default=None,
    metavar="C or C1,C2,...",
    help="Encoder counts per wheel revolution for logs of count_<i> columns "
    "(default: the robot file's).",
)
def calibrate(
    robot_file: str,
    logs: tuple[str, ...],
    out_file: str,
    fit_text: str,
    validate: tuple[str, ...],
    report_dir: str | None,
    method: str,
    segment_length: float,
    loss: str,
    f_scale: float,
    start_heading: str | None,
    cpr_text: str | None,
) -> None:
    """Fit ROBOT_FILE's wheel radii, size scale and tracked-frame pose (or what --fit names) to
    the ground truth of the LOGs, print each parameter with its standard error, and write the
    calibrated robot file.  With --validate, print nominal against calibrated final errors on
    those logs."""
    from ..calibration import calibrate as fit_robot
    from ..calibration import evaluate, parse_fit
    from ..files import atomic_paths, json_text
    from ..formats.logs import read_log
    from ..formats.robot_file import load_robot_file
    from ..calibration.fit import with_offsets
    from ..calibration.model import SWERVE_FIT_KINDS
    from ..formats.robot_yaml import robot_to_yaml
    from ..kinematics.swerve import SwerveRobot

    check_output_dir(out_file, "--out", file=True)
    check_output_files([out_file], inputs=[robot_file, *logs, *validate])
    if report_dir is not None:
        check_output_dir(report_dir, "--report")
    spec = load_robot_file(robot_file, swerve=True)
    robot = spec.robot
    swerve = isinstance(robot, SwerveRobot)
    kinds = parse_fit(fit_text, SWERVE_FIT_KINDS if swerve else None)
    cpr = (
        scalar_or_list(cpr_text, "--counts-per-revolution")
        if cpr_text
        else spec.counts_per_revolution
    )
    fitted = [read_log(p, n_wheels=robot.n_wheels, counts_per_revolution=cpr) for p in logs]
    checks = [read_log(p, n_wheels=robot.n_wheels, counts_per_revolution=cpr) for p in validate]
    for lg in fitted:
        lg.require_truth("calibrate fits the robot to the ground truth")
    for lg in checks:
        lg.require_truth("--validate compares the odometry with the ground truth")
    cal = fit_robot(
        robot,
        fitted,
        fit=kinds,
        tracker=spec.tracker,
        method=method,
        segment_length=segment_length,
        loss=loss,
        f_scale=f_scale,
        start_heading=start_heading,
    )
    name = robot.name or Path(robot_file).stem
    comments = [
        (
            f"Calibrated from {len(fitted)} log(s) by omnikin calibrate ({method} method, "
            f"{loss} loss, --fit {','.join(kinds)}); nominal: {Path(robot_file).name}."
        )
    ]
    comments += [
        f"{n} = {v:.6g} {u} +/- {s:.2g} (nominal {v0:.6g})".replace("  ", " ")
        for n, v0, v, s, u in cal.table()
    ]
    offsets = cal.steering_offsets if "steer" in kinds else None
    if offsets is not None:
        comments.append(
            "steering encoder offsets [deg], to add to each module's encoder angle: "
            + ", ".join(f"M{i + 1} {math.degrees(d):+.4f}" for i, d in enumerate(offsets))
        )
    text = robot_to_yaml(
        cal.robot, comments, counts_per_revolution=spec.counts_per_revolution, tracker=cal.tracker
    )
    sensing = None
    if robot.n_wheels > 3 and not swerve:
        from ..calibration.slip import sensing_statistics

        sensing = sensing_statistics(cal.robot, fitted)
    nominal_metrics = evaluate(robot, checks, spec.tracker) if checks else []
    calibrated_metrics = evaluate(cal.robot, checks, cal.tracker, offsets) if checks else []
    outputs = [Path(out_file)]
    figures = []
    if report_dir is not None:
        outputs.append(output_path(report_dir, "calibration.json"))
        stems = [Path(p).stem for p in validate]
        if len(set(stems)) != len(stems):
            raise ConfigError(
                "--validate: two logs of the same file name: their figures in --report would clash"
            )
        figures = [output_path(report_dir, f"{s}.calibration.png") for s in stems]
        outputs += figures
    report = {
        "robot": str(robot_file),
        "logs": list(logs),
        "fit": list(kinds),
        "method": method,
        "loss": loss,
        "f_scale": f_scale,
        "segment_length": segment_length,
        "residuals": cal.residuals,
        "seconds": cal.seconds,
        "cost_nominal": cal.cost_nominal,
        "cost": cal.cost,
        "parameters": [
            {"name": n, "nominal": v0, "value": v, "std_error": s, "unit": u}
            for n, v0, v, s, u in cal.table()
        ],
        "tracker": list(cal.tracker),
        "steering_offsets_deg": None if offsets is None else [math.degrees(d) for d in offsets],
        "singular_values": cal.identifiability.singular_values.tolist(),
        "poorly_separated": cal.identifiability.describe(),
        "sensing": sensing,
        "validate": {
            str(p): {"nominal": a, "calibrated": b}
            for p, a, b in zip(validate, nominal_metrics, calibrated_metrics)
        },
    }
    if figures:
        use_agg_backend()
        from ..figures.replay import replay_figure
        from ..kinematics.replay import replay
    with atomic_paths(*outputs) as temps:
        Path(temps[0]).write_text(text, encoding="utf-8")
        if report_dir is not None:
            Path(temps[1]).write_text(json_text(report), encoding="utf-8")
            for tmp, lg, p in zip(temps[2:], checks, validate):
                fig = replay_figure(
                    [
                        replay(robot, lg, tracker=spec.tracker),
                        replay(cal.robot, with_offsets(lg, offsets), tracker=cal.tracker),
                    ],
                    ["nominal", "calibrated"],
                    title=f"{printable(Path(p).name)}: {name}, nominal and calibrated",
                )
                fig.savefig(tmp, format="png", dpi=90)
    echo(
        f"calibrated {name} from {len(fitted)} log(s): {method} method, {loss} loss, "
        f"{cal.residuals} residuals, {cal.seconds:.2f} s"
    )
    echo(f"{'parameter':<16} {'nominal':>10} {'calibrated':>11}   std error")
    for n, v0, v, s, u in cal.table():
        unit = f" {u}" if u else ""
        echo(f"{n:<16} {v0:>10.5g} {v:>11.6g} ± {s:.2g}{unit}")
    for line in cal.identifiability.describe():
        echo(f"poorly separated by these logs: {line}")
    if offsets is not None:
        echo(
            "steering encoder offsets (add to each module's encoder angle): "
            + ", ".join(f"M{i + 1} {math.degrees(d):+.4f} deg" for i, d in enumerate(offsets))
        )
    if sensing is not None:
        echo(
            f"from the wheels' residual: encoder noise {sensing['encoder_noise']:.3g} rad "
            f"per sample, slip {sensing['slip_std']:.3g} of each increment (sensing "
            f"models: WheelEncoders(noise=...), KalmanFilter(slip_std=...))"
        )
    if checks:
        a, b = _summary(nominal_metrics), _summary(calibrated_metrics)
        echo(
            f"validation on {len(checks)} log(s), final error: position mean / max, "
            f"heading mean / max"
        )
        echo(f"  nominal     {a[0]:.4f} / {a[1]:.4f} m   {a[2]:.2f} / {a[3]:.2f} deg")
        echo(f"  calibrated  {b[0]:.4f} / {b[1]:.4f} m   {b[2]:.2f} / {b[3]:.2f} deg")
    echo(
        f"wrote {printable(out_file)}"
        + (f" and the report in {printable(report_dir)}" if report_dir else "")
    )
