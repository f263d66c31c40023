"""``omnikin fk ROBOT.yaml --wheel-speeds u1,u2,...``: the twist that best explains wheel speeds."""

from __future__ import annotations

import math

import click
import numpy as np

from ..files import json_text
from ..formats.robot_file import load_robot
from ..errors import GeometryError
from ..geometry import body_to_world
from ..kinematics.swerve import SwerveRobot
from ._lists import NUMBER, number_list, refuse_overflow
from ._common import echo
from .._checks import show


def _norm(x) -> float:
    """|x|, scaled so that it overflows only if the norm itself does (``numpy.linalg.norm`` of
    (1e200, 1e200) is inf; this gives 1.41e200)."""
    m = float(np.max(np.abs(x))) if np.size(x) else 0.0
    return m * float(np.linalg.norm(np.asarray(x) / m)) if m > 0 and np.isfinite(m) else m


@click.command()
@click.argument("robot_file", type=click.Path())
@click.option(
    "--wheel-speeds",
    "speeds_text",
    required=True,
    metavar="U1,U2,...",
    help="Wheel spin u_i [rad/s], one per wheel, W1 first.",
)
@click.option(
    "--angles-deg",
    "angles_text",
    default=None,
    metavar="A1,A2,...",
    help="Swerve robots: each module's steering angle [deg], one per module.",
)
@click.option(
    "--theta-deg",
    type=NUMBER,
    default=0.0,
    show_default=True,
    help="Heading θ [deg] for the world-frame rates.",
)
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
def fk(
    robot_file: str, speeds_text: str, angles_text: str | None, theta_deg: float, as_json: bool
) -> None:
    """Least-squares body twist G_b†·u and world rates (Eq.28) of ROBOT_FILE for the wheel
    speeds, and the residual u − G_b·G_b†·u that no rigid motion explains (slip, a bad wheel)."""
    if not math.isfinite(theta_deg):
        raise click.BadParameter(f"{show(theta_deg)}: must be finite", param_hint="--theta-deg")
    u = np.array(number_list(speeds_text, "--wheel-speeds"))
    robot = load_robot(robot_file, swerve=True)
    if isinstance(robot, SwerveRobot):
        from ._swerve import fk_report, print_fk

        if angles_text is None:
            raise click.BadParameter(
                f"{robot_file} is a swerve robot: give each module's angle too",
                param_hint="--angles-deg",
            )
        a = np.array(number_list(angles_text, "--angles-deg"))
        for vals, opt in ((u, "--wheel-speeds"), (a, "--angles-deg")):
            if vals.size != robot.n_modules:
                raise GeometryError(
                    f"{opt} has {vals.size} values: {robot_file} has "
                    f"{robot.n_modules} modules (one value each, M1 first)"
                )
        rep = fk_report(robot, u, a, theta_deg)
        if as_json:
            echo(json_text(rep))
        else:
            print_fk(rep, robot_file)
        return
    if angles_text is not None:
        raise click.BadParameter(f"{robot_file} has no steered modules", param_hint="--angles-deg")
    if u.size != robot.n_wheels:
        raise GeometryError(
            f"--wheel-speeds has {u.size} values: {robot_file} has "
            f"{robot.n_wheels} wheels (one value each, W1 first)"
        )
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused below
        twist = robot.body_twist(u)
        theta = math.radians(theta_deg)
        world = body_to_world(twist, theta)
        res = robot.residual(u)
        norm_u, norm_res = _norm(u), _norm(res)
    refuse_overflow(
        "--wheel-speeds",
        {
            "body twist components": twist,
            "world rates": world,
            "residuals": res,
            "norms |u| and |residual|": (norm_u, norm_res),
        },
    )
    rep = {
        "name": robot.name,
        "wheel_speeds": u.tolist(),
        "theta_deg": theta_deg,
        "body_twist": twist.tolist(),
        "world_velocity": np.asarray(world).tolist(),
        "residual": res.tolist(),
        "residual_norm": norm_res,
        "relative_residual": _norm(res / np.max(np.abs(u))) / _norm(u / np.max(np.abs(u)))
        if norm_u > 0
        else 0.0,
    }
    if as_json:
        echo(json_text(rep), nl=False)
        return
    echo(
        f"robot: {robot.name or robot_file}; wheel speeds [rad/s] = "
        f"({', '.join(f'{v:g}' for v in u)})"
    )
    echo("body twist (v_x, v_y, ω) = ({:.6g} m/s, {:.6g} m/s, {:.6g} rad/s)".format(*twist))
    echo(
        "world rates (ẋ, ẏ, θ̇) at θ = {:g} deg = ({:.6g}, {:.6g}, {:.6g})".format(
            theta_deg, *rep["world_velocity"]
        )
    )
    echo(
        f"least-squares residual |u − G·G⁺·u| = {rep['residual_norm']:.3g} rad/s "
        f"({100 * rep['relative_residual']:.3g} % of |u|)"
        + ("; n = 3 wheels: always 0 (no redundancy)" if robot.n_wheels == 3 else "")
    )
    if robot.n_wheels > 3:
        echo("per wheel [rad/s]: " + ", ".join(f"W{i + 1} {r:+.3g}" for i, r in enumerate(res)))
