"""``omnikin ik ROBOT.yaml --vx 1 --vy 0 --omega 0.5``: wheel speeds for a velocity (Eq.27)."""

from __future__ import annotations

import math

import click
import numpy as np

from ..files import json_text
from ..formats.robot_file import load_robot
from .._checks import show
from ..geometry import world_to_body
from ..kinematics.swerve import SwerveRobot
from ._lists import NUMBER, refuse_overflow
from ._common import echo


def _finite(value: float, option: str) -> float:
    if not math.isfinite(value):
        raise click.BadParameter(f"{show(value)}: must be finite", param_hint=option)
    return value


def _what(body: bool, vx: float, vy: float, omega: float, theta_deg: float) -> str:
    return (
        f"body twist (v_x, v_y, ω) = ({vx:g}, {vy:g}, {omega:g})"
        if body
        else f"world rates (ẋ, ẏ, θ̇) = ({vx:g}, {vy:g}, {omega:g}) at θ = {theta_deg:g} deg"
    )


@click.command()
@click.argument("robot_file", type=click.Path())
@click.option(
    "--vx", type=NUMBER, default=0.0, show_default=True, help="ẋ (or v_x with --body) [m/s]."
)
@click.option(
    "--vy", type=NUMBER, default=0.0, show_default=True, help="ẏ (or v_y with --body) [m/s]."
)
@click.option("--omega", type=NUMBER, default=0.0, show_default=True, help="θ̇ = ω [rad/s].")
@click.option(
    "--theta-deg",
    type=NUMBER,
    default=0.0,
    show_default=True,
    help="Heading θ [deg] (for a world-frame velocity).",
)
@click.option(
    "--body", is_flag=True, help="The velocity is a body twist (v_x, v_y, ω), not world rates."
)
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
def ik(
    robot_file: str, vx: float, vy: float, omega: float, theta_deg: float, body: bool, as_json: bool
) -> None:
    """Wheel speeds u = G(θ)·(ẋ, ẏ, θ̇) [rad/s] of ROBOT_FILE (or u = G_b·(v_x, v_y, ω) with --body).

    For a swerve robot: each module's spin [rad/s] and angle [deg] in (−180, 180] (a module at
    rest keeps its unsteered angle 0), also as "modules" in --json."""
    for v, opt in ((vx, "--vx"), (vy, "--vy"), (omega, "--omega"), (theta_deg, "--theta-deg")):
        _finite(v, opt)
    robot = load_robot(robot_file, swerve=True)
    theta = math.radians(theta_deg)
    vel = np.array([vx, vy, omega])
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused below
        twist = vel if body else world_to_body(vel, theta)
    if isinstance(robot, SwerveRobot):
        from ._swerve import ik_report, print_ik

        rep = ik_report(
            robot,
            {
                "name": robot.name,
                "frame": "body" if body else "world",
                "theta_deg": theta_deg,
                "velocity": vel.tolist(),
                "body_twist": np.asarray(twist).tolist(),
            },
            twist,
        )
        if as_json:
            echo(json_text(rep))
        else:
            print_ik(rep, robot_file, _what(body, vx, vy, omega, theta_deg))
        return
    with np.errstate(over="ignore", invalid="ignore"):
        u = robot.body_wheel_speeds(twist)
        rep = {
            "name": robot.name,
            "frame": "body" if body else "world",
            "theta_deg": theta_deg,
            "velocity": vel.tolist(),
            "body_twist": np.asarray(twist).tolist(),
            "wheel_speeds": u.tolist(),
            "wheel_rpm": (u * 60.0 / (2.0 * math.pi)).tolist(),
            "wheel_surface_speeds": (u * robot.radii).tolist(),
        }
    given = "/".join(o for v, o in ((vx, "--vx"), (vy, "--vy"), (omega, "--omega")) if v) or "--vx"
    refuse_overflow(
        given,
        {
            "body twist components": twist,
            "wheel speeds": rep["wheel_speeds"],
            "wheel speeds in rpm": rep["wheel_rpm"],
            "surface speeds": rep["wheel_surface_speeds"],
        },
    )
    if as_json:
        echo(json_text(rep), nl=False)
        return
    what = _what(body, vx, vy, omega, theta_deg)
    echo(f"robot: {robot.name or robot_file}; {what}")
    echo(f"{'wheel':>5} {'u [rad/s]':>12} {'[rpm]':>10} {'r·u [m/s]':>10}")
    for i, (ui, rpm, sv) in enumerate(
        zip(rep["wheel_speeds"], rep["wheel_rpm"], rep["wheel_surface_speeds"])
    ):
        echo(f"{'W' + str(i + 1):>5} {ui:12.6g} {rpm:10.5g} {sv:10.5g}")
