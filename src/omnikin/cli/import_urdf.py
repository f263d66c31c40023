"""``omnikin import-urdf ROBOT.urdf --wheels J1,J2,... (--beta-deg B | --mecanum) --out FILE``: a
robot file from a URDF (or xacro) file."""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..formats.robot_yaml import write_robot_yaml
from ..interop.urdf import read_urdf, wheel_joint_names
from ._common import check_output_dir, check_output_files


def split_list(text: str, option: str) -> list[str]:
    """``"a, b,c"`` → ``["a", "b", "c"]``; an empty entry is a usage error."""
    items = [s.strip() for s in text.split(",")]
    if not all(items):
        raise click.BadParameter(f"{text!r}: expected a comma-separated list with no empty "
                                 f"entries", param_hint=option)
    return items


def numbers(text: str, option: str, *, positive: bool = False) -> list[float]:
    values = []
    for item in split_list(text, option):
        try:
            v = float(item)
        except ValueError:
            raise click.BadParameter(f"{item!r}: not a number", param_hint=option) from None
        if not math.isfinite(v) or (positive and v <= 0):
            raise click.BadParameter(f"{item!r}: must be a finite number"
                                     f"{' > 0' if positive else ''}", param_hint=option)
        values.append(v)
    return values


@click.command("import-urdf")
@click.argument("urdf_file", type=click.Path())
@click.option("--wheels", default=None,
              help="Wheel joints, comma-separated, in the order W1, W2, ... of the robot "
                   "(without it: the file's candidates are listed).")
@click.option("--beta-deg", default=None,
              help="Roller angle beta [deg]: one for all wheels or one per wheel (0 = omni).")
@click.option("--mecanum", is_flag=True,
              help="Mecanum X pattern: beta = -45 deg where x*y > 0, +45 deg where x*y < 0.")
@click.option("--radius", default=None,
              help="Wheel radius [m], one or one per wheel (default: the collision geometry).")
@click.option("--base-link", default=None, help="Body frame link (default base_link).")
@click.option("--name", default=None, help="Robot name (default the URDF's).")
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="Robot file (YAML) to write.")
def import_urdf(urdf_file, wheels, beta_deg, mecanum, radius, base_link, name, out) -> None:
    """Make a robot file from URDF_FILE (a .urdf, or a xacro file when xacro is installed).

    Wheel positions come from the joint origins composed down from the base link, drive
    directions from the joint axes (the wheel rolls along axis x z), radii from the wheel links'
    collision cylinders or spheres. The roller angle beta is not in URDF: give --beta-deg or
    --mecanum.
    """
    if wheels is None:
        candidates = wheel_joint_names(urdf_file)
        raise click.UsageError(f"give --wheels J1,J2,... (the robot's wheel order W1, W2, ...); "
                               f"the continuous and revolute joints of {urdf_file} are: "
                               f"{', '.join(candidates) or 'none'}")
    joints = split_list(wheels, "--wheels")
    if mecanum and beta_deg is not None:
        raise click.UsageError("give --beta-deg or --mecanum, not both")
    if not mecanum and beta_deg is None:
        raise click.UsageError("the roller angle beta is not in URDF: give --beta-deg (0 for omni "
                               "wheels; one value or one per wheel) or --mecanum")
    beta = None
    if beta_deg is not None:
        values = [math.radians(b) for b in numbers(beta_deg, "--beta-deg")]
        beta = values[0] if len(values) == 1 else values
    radii = None
    if radius is not None:
        values = numbers(radius, "--radius", positive=True)
        radii = values[0] if len(values) == 1 else values
    out_path = Path(out)
    check_output_dir(out_path, "--out", file=True)
    check_output_files([out_path], inputs=[urdf_file])
    read = read_urdf(urdf_file, joints, beta=beta, mecanum=mecanum, radius=radii,
                     base_link=base_link, name=name)
    check_output_files([out_path], inputs=[urdf_file])     # never over what was read
    robot = read.robot
    how = " (xacro expanded)" if read.xacro else ""
    click.echo(f"read {urdf_file}{how}: {robot.n_wheels} wheels below {read.base_link!r}")
    for i, w in enumerate(read.wheels):
        x, y, _ = w.position
        click.echo(f"  W{i + 1} {w.joint}: x = {x:.6g} m, y = {y:.6g} m, "
                   f"alpha = {math.degrees(w.alpha):.6g} deg, r = {w.radius:.6g} m "
                   f"({w.radius_source}), beta = {math.degrees(w.beta):.6g} deg"
                   + ("" if w.friction_beta is None else
                      f" (its gazebo friction: {math.degrees(w.friction_beta):.6g} deg)"))
    click.echo(f"robot: rank G = {robot.rank}, condition number {robot.condition_number:.6g}")
    used = ("--mecanum: " + read.beta_source) if mecanum else f"--beta-deg {beta_deg}"
    click.echo(f"note: URDF has no roller angle beta; used {used}")
    comments = [f"robot from {urdf_file}{how}, base link {read.base_link}, by omnikin import-urdf",
                "wheel joints: " + ", ".join(f"W{i + 1} = {j}" for i, j in
                                             enumerate(read.joint_names)),
                f"beta is not in URDF; used {used}"]
    write_robot_yaml(robot, out_path, comments)
    click.echo(f"wrote {out_path}")
