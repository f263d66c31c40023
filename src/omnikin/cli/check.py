"""``omnikin check ROBOT.yaml``: the robot as omnikin understands it."""

from __future__ import annotations

import math
from pathlib import Path

import click
import numpy as np

from ..files import json_text
from ..formats.robot_file import load_robot
from ..kinematics.swerve import SwerveRobot
from ._common import check_output_dir, echo
from ._lists import NUMBER
from .._checks import show


def _draw(robot, out_file: str, title: str) -> None:
    from ._common import use_agg_backend

    use_agg_backend()
    from matplotlib.figure import Figure

    from ..figures.run import plot_robot, save_figure

    fig = Figure(figsize=(6.5, 5.5), layout="constrained")
    ax = fig.subplots()
    plot_robot(robot, ax)
    ax.set_title(f"{title}: seen from above (x forward, y left)", fontsize="medium")
    save_figure(fig, out_file)


def robot_report(robot, theta: float) -> dict:
    """The facts ``check`` prints, as plain data (also its ``--json`` output)."""
    return {
        "name": robot.name,
        "n_wheels": robot.n_wheels,
        "wheels": [
            {
                "index": i + 1,
                "kind": w.kind,
                "x": w.x,
                "y": w.y,
                "alpha_deg": w.alpha_deg,
                "beta_deg": w.beta_deg,
                "radius": w.radius,
            }
            for i, w in enumerate(robot.wheels)
        ],
        "rank": robot.rank,
        "condition_number": robot.condition_number,
        "singular_values": robot.singular_values.tolist(),
        "controllable": robot.is_controllable(theta),
        "theta_rad": theta,
        "inverse_jacobian": robot.inverse_jacobian(theta).tolist(),
    }


@click.command()
# No click-side checks on the path: load_robot reports a missing file or a directory as one
# ConfigError line (click's own check would print a three-line usage error instead).
@click.argument("robot_file", type=click.Path())
@click.option(
    "--theta-deg",
    type=NUMBER,
    default=0.0,
    show_default=True,
    help="Heading θ at which to print G(θ), in degrees.",
)
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@click.option(
    "--out",
    "out_file",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also draw the robot (wheels, drive directions, top rollers) to this .png, "
    ".svg or .pdf file.",
)
def check(robot_file: str, theta_deg: float, as_json: bool, out_file: str | None) -> None:
    """Describe ROBOT_FILE: wheel table, rank, condition number, controllability, G(θ)."""
    if not math.isfinite(theta_deg):
        raise click.BadParameter(f"{show(theta_deg)}: must be finite", param_hint="--theta-deg")
    if out_file is not None:
        from ..figures.run import FIGURE_FORMATS  # (matplotlib loads only when drawing)

        if Path(out_file).suffix.lower().lstrip(".") not in FIGURE_FORMATS:
            raise click.BadParameter(
                f"{show(out_file)}: must end in "
                f"{', '.join('.' + f for f in FIGURE_FORMATS[:-1])} or "
                f".{FIGURE_FORMATS[-1]}",
                param_hint="--out",
            )
    robot = load_robot(robot_file, swerve=True)
    if out_file is not None:  # after the read: never over the robot file
        check_output_dir(out_file, file=True)
    if isinstance(robot, SwerveRobot):
        from ._swerve import print_check

        print_check(robot, robot_file, as_json)
        if out_file is not None:
            from matplotlib.figure import Figure

            from ..figures.run import save_figure
            from ..figures.swerve import plot_swerve_robot
            from ._common import use_agg_backend

            use_agg_backend()
            fig = Figure(figsize=(6.5, 5.5), layout="constrained")
            ax = fig.subplots()
            plot_swerve_robot(robot, ax)
            ax.set_title(
                f"{robot.name or Path(robot_file).stem}: seen from above (x forward, y left)",
                fontsize="medium",
            )
            save_figure(fig, out_file)
            if not as_json:
                echo(f"wrote {out_file}")
        return
    rep = robot_report(robot, math.radians(theta_deg))
    if out_file is not None:
        _draw(robot, out_file, rep["name"] or Path(robot_file).stem)
    if as_json:
        echo(json_text(rep), nl=False)
        return
    echo(f"robot: {rep['name'] or robot_file} ({rep['n_wheels']} wheels)")
    echo(
        f"{'wheel':>5} {'kind':>8} {'x [m]':>9} {'y [m]':>9} {'alpha[deg]':>10} "
        f"{'beta[deg]':>9} {'r [m]':>7}"
    )
    for w in rep["wheels"]:
        echo(
            f"{'W' + str(w['index']):>5} {w['kind']:>8} {w['x']:9.4f} {w['y']:9.4f} "
            f"{w['alpha_deg']:10.3f} {w['beta_deg']:9.3f} {w['radius']:7.4f}"
        )
    echo(f"rank G = {rep['rank']} (3 needed: omnidirectional)")
    echo(f"condition number = {rep['condition_number']:.6g}")
    echo(f"controllable (Eq.29-30, A = 0, B = G^+): {'yes' if rep['controllable'] else 'no'}")
    echo(f"G(theta = {theta_deg:g} deg) [rad/s per (m/s, m/s, rad/s)]:")
    with np.printoptions(precision=6, suppress=True, linewidth=120):
        echo(str(np.array(rep["inverse_jacobian"])))
    if out_file is not None:
        echo(f"wrote {out_file}")
