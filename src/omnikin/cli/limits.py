"""``omnikin limits ROBOT.yaml --wheel-speed-limit 60``: how fast the robot can go, exactly."""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..formats.robot_file import load_robot
from ..kinematics.feasibility import feasible_region
from ..kinematics.swerve import SwerveRobot
from ..files import write_json
from ._common import check_output_dir, echo, use_agg_backend
from ._lists import wheel_speed_limit
from .._checks import show


def limits_report(robot, region) -> dict:
    """The facts ``limits`` prints, as plain data (also its ``--json`` output)."""
    fast, slow = region.fastest_direction(), region.slowest_direction()
    poly = region.translation_polygon(0.0)
    a, b = region.halfspaces
    return {
        "name": robot.name,
        "n_wheels": robot.n_wheels,
        "wheel_speed_limit": region.wheel_speed_limit.tolist(),
        "top_forward_speed": region.top_speed(0.0),
        "top_backward_speed": region.top_speed(math.pi),
        "top_sideways_speed": region.top_speed(math.pi / 2),
        "top_rotation_rate": region.max_rotation_rate,
        "fastest_direction": {"speed": fast.speed, "angle_deg": fast.angle_deg},
        "slowest_direction": {"speed": slow.speed, "angle_deg": slow.angle_deg},
        "translation_polygon": poly.tolist(),
        "vertices": region.vertices.tolist(),
        "halfspaces": {"A": a.tolist(), "b": b.tolist()},
    }


@click.command()
@click.argument("robot_file", type=click.Path())
@click.option(
    "--wheel-speed-limit",
    "limit_text",
    required=True,
    metavar="L or L1,L2,...",
    help="Top wheel speed: rad/s, or rpm with the suffix (500rpm), at the wheel; one value, or one per wheel (W1 first). From the motors: omnikin drivetrain.",
)
@click.option(
    "--json",
    "json_file",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also write the report (polygon, vertices, half-spaces) as JSON to this file.",
)
@click.option(
    "--out",
    "png_file",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also draw the feasible region (polygon, slices, 3-D polytope) to this .png, "
    ".svg or .pdf file.",
)
def limits(robot_file: str, limit_text: str, json_file: str | None, png_file: str | None) -> None:
    """Top speeds of ROBOT_FILE under a wheel speed limit: forward, sideways, rotation, and the
    fastest and slowest directions of travel (exact, body frame, at ω = 0)."""
    limit = wheel_speed_limit(limit_text)
    if png_file is not None:
        from ..figures.run import FIGURE_FORMATS  # (matplotlib loads only when drawing)

        if Path(png_file).suffix.lower().lstrip(".") not in FIGURE_FORMATS:
            raise click.BadParameter(
                f"{show(png_file)}: must end in "
                f"{', '.join('.' + f for f in FIGURE_FORMATS[:-1])} or "
                f".{FIGURE_FORMATS[-1]}",
                param_hint="--out",
            )
    robot = load_robot(robot_file, swerve=True)
    for path, opt in ((json_file, "--json"), (png_file, "--out")):
        if path is not None:
            check_output_dir(path, opt, file=True)
    if isinstance(robot, SwerveRobot):
        from ._swerve import limits_report as swerve_report, print_limits

        rep = swerve_report(robot, limit)
        if png_file is not None:
            from ..figures.swerve import swerve_limits_figure
            from ..kinematics.swerve_limits import swerve_feasible_region

            use_agg_backend()
            from ..figures.run import save_figure

            fig = swerve_limits_figure(
                swerve_feasible_region(robot, limit),
                title=(
                    f"{robot.name or robot_file}: feasible translations (|u_i| ≤ {limit_text} rad/s)"
                ),
            )
            save_figure(fig, png_file, dpi=90)
        if json_file is not None:
            write_json(json_file, rep)
        print_limits(rep, robot_file)
        for path in (json_file, png_file):
            if path is not None:
                echo(f"wrote {path}")
        return
    region = feasible_region(robot, limit)
    rep = limits_report(robot, region)
    if png_file is not None:
        use_agg_backend()
        from ..figures.run import save_figure
        from ..figures.limits import limits_figure

        fig = limits_figure(
            region,
            title=f"{robot.name or robot_file}: feasible body twists (|u_i| ≤ {limit_text} rad/s)",
        )
        save_figure(fig, png_file, dpi=90)
    if json_file is not None:
        write_json(json_file, rep)
    lim = rep["wheel_speed_limit"]
    shown = f"{lim[0]:g}" if len(set(lim)) == 1 else ",".join(f"{v:g}" for v in lim)
    echo(f"robot: {rep['name'] or robot_file} ({rep['n_wheels']} wheels), |u_i| <= {shown} rad/s")
    echo(
        f"top forward speed    {rep['top_forward_speed']:.6g} m/s "
        f"(backward {rep['top_backward_speed']:.6g} m/s)"
    )
    echo(f"top sideways speed   {rep['top_sideways_speed']:.6g} m/s (to the left)")
    echo(
        f"top rotation rate    {rep['top_rotation_rate']:.6g} rad/s "
        f"({math.degrees(rep['top_rotation_rate']):.6g} deg/s)"
    )
    f, s = rep["fastest_direction"], rep["slowest_direction"]
    echo(f"fastest direction    {f['speed']:.6g} m/s at {f['angle_deg']:.4g} deg (body frame)")
    echo(f"slowest direction    {s['speed']:.6g} m/s at {s['angle_deg']:.4g} deg (body frame)")
    for path in (json_file, png_file):
        if path is not None:
            echo(f"wrote {path}")
