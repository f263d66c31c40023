"""``omnikin sysid LOG...``: k_S, k_V, k_A per wheel from logged SysId tests (wheel speeds and
voltages, or currents with ``--robot``), as WPILib's SysId fits them; with ``--robot`` beside the
drivetrain model's values."""

from __future__ import annotations

import click

from ..files import json_text, write_json
from ._common import check_output_dir, echo


@click.command()
@click.argument("logs", nargs=-1, required=True, type=click.Path())
@click.option(
    "--robot",
    "robot_file",
    type=click.Path(),
    default=None,
    help="Robot file with a drivetrain: section: print the motor model's k_S, k_V, k_A too "
    "(and turn current_<i> columns into the motors' voltages).",
)
@click.option(
    "--json",
    "json_file",
    type=click.Path(dir_okay=False, allow_dash=True),
    default=None,
    help="Also write the fit as JSON to this file ('-': stdout, instead of the table).",
)
def sysid(logs, robot_file, json_file) -> None:
    """Fit k_S [V], k_V [V/(rad/s)] and k_A [V/(rad/s^2)] of every wheel from LOGS: omnikin log
    CSVs with speed_<i> [rad/s] and voltage_<i> [V] columns (or current_<i> [A] with --robot),
    one per test (quasistatic and dynamic, forward and backward), all in one least-squares
    fit."""
    from ..formats.logs import read_log
    from ..motors.sysid import fit_logs

    model = drive = None
    if robot_file is not None:
        from ..formats.drivetrain_file import load_drivetrain
        from ..simulation.drivetrain_plant import feedforward_gains

        robot, drive = load_drivetrain(robot_file, {})
        n = robot.n_wheels
        model = feedforward_gains(drive)
    else:
        n = None
    if json_file is not None and json_file != "-":
        check_output_dir(json_file, "--json", file=True)
    read = [read_log(path, n_wheels=n) for path in logs]
    fit, period = fit_logs(read, drive)
    data = {"logs": list(logs), "period": period, **fit.to_dict()}
    if model is not None:
        ks, kv, ka = model
        data["model"] = {"k_s": ks, "k_v": kv, "k_a": ka.tolist()}
    if json_file == "-":
        echo(json_text(data), nl=False)
        return
    if json_file is not None:
        write_json(json_file, data)
    samples = sum(len(log) for log in read)
    echo(f"{len(read)} log(s), {samples} samples, period {period:.6g} s")
    head = f"{'wheel':>5} {'k_S [V]':>10} {'k_V [V s/rad]':>14} {'k_A [V s^2/rad]':>16} {'R^2':>9}"
    echo(head + (" | model k_S, k_V, k_A" if model is not None else ""))
    for i in range(fit.k_s.size):
        line = (
            f"{'W' + str(i + 1):>5} {fit.k_s[i]:10.5g} {fit.k_v[i]:14.5g} "
            f"{fit.k_a[i]:16.5g} {fit.r_squared[i]:9.6f}"
        )
        if model is not None:
            line += f" | {model[0]:.5g}, {model[1]:.5g}, {model[2][i]:.5g}"
        echo(line)
    if json_file is not None:
        echo(f"wrote {json_file}")
