"""``omnikin import-urdf ROBOT.urdf --wheels J1,J2,... (--beta-deg B | --mecanum | --swerve) --out
FILE``: a robot file from a URDF (or xacro) file."""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..formats.robot_yaml import write_robot_yaml
from ..interop.urdf import read_urdf, wheel_joint_names
from ._common import echo, check_output_dir, check_output_files
from .._checks import show


def split_list(text: str, option: str) -> list[str]:
    """``"a, b,c"`` → ``["a", "b", "c"]``; an empty entry is a usage error."""
    items = [s.strip() for s in text.split(",")]
    if not all(items):
        raise click.BadParameter(
            f"{show(text)}: expected a comma-separated list with no empty entries",
            param_hint=option,
        )
    return items


def numbers(text: str, option: str, *, positive: bool = False) -> list[float]:
    values = []
    for item in split_list(text, option):
        try:
            v = float(item)
        except ValueError:
            raise click.BadParameter(f"{item!r}: not a number", param_hint=option) from None
        if not math.isfinite(v) or (positive and v <= 0):
            raise click.BadParameter(
                f"{show(item)}: must be a finite number{' > 0' if positive else ''}",
                param_hint=option,
            )
        values.append(v)
    return values


@click.command("import-urdf")
@click.argument("urdf_file", type=click.Path())
@click.option(
    "--wheels",
    default=None,
    help="Wheel joints, comma-separated, in the order W1, W2, ... of the robot "
    "(without it: the file's candidates are listed).",
)
@click.option(
    "--beta-deg",
    default=None,
    help="Roller angle beta [deg]: one for all wheels or one per wheel (0 = omni).",
)
@click.option(
    "--mecanum",
    is_flag=True,
    help="Mecanum X pattern: beta = -45 deg where x*y > 0, +45 deg where x*y < 0.",
)
@click.option(
    "--swerve",
    is_flag=True,
    help="A swerve robot: --wheels names the drive joints, each below a steering joint "
    "about a vertical axis through its wheel (its <limit velocity> is the steering rate limit).",
)
@click.option(
    "--radius",
    default=None,
    help="Wheel radius [m], one or one per wheel (default: the collision geometry).",
)
@click.option("--base-link", default=None, help="Body frame link (default base_link).")
@click.option("--name", default=None, help="Robot name (default the URDF's).")
@click.option(
    "--trust-xacro",
    is_flag=True,
    help="Follow <xacro:include> of files inside the xacro file's folder (refused "
    "without it; $(eval), $(env), load_yaml and files outside stay refused).",
)
@click.option(
    "--xacro-arg",
    "xacro_args",
    multiple=True,
    metavar="NAME=VALUE",
    help="Value of a <xacro:arg> (repeatable).",
)
@click.option(
    "--out", required=True, type=click.Path(dir_okay=False), help="Robot file (YAML) to write."
)
def import_urdf(
    urdf_file,
    wheels,
    beta_deg,
    mecanum,
    swerve,
    radius,
    base_link,
    name,
    trust_xacro,
    xacro_args,
    out,
) -> None:
    """Make a robot file from URDF_FILE (a .urdf, or a .xacro / .urdf.xacro file).

    A .urdf file is never expanded as xacro. A .xacro file is expanded by omnikin's own
    whitelist expander (properties, arithmetic, args, macros, if/unless); it never runs code
    or reads the environment, and reads other files only with --trust-xacro.

    Wheel positions come from the joint origins composed down from the base link, drive
    directions from the joint axes (the wheel rolls along axis x z), radii from the wheel links'
    collision cylinders or spheres. The roller angle beta is not in URDF: give --beta-deg or
    --mecanum. With --swerve, --wheels names the drive joints of swerve modules (a steering
    joint above each, no castor offset).
    """
    xargs = {}
    for item in xacro_args:
        key, sep, value = item.partition("=")
        if not sep or not key.strip().isidentifier():
            raise click.BadParameter(f"{item!r}: expected NAME=VALUE", param_hint="--xacro-arg")
        xargs[key.strip()] = value
    xacro_options = {"trust": trust_xacro, "xacro_args": xargs or None}
    if wheels is None:
        candidates = wheel_joint_names(urdf_file, **xacro_options)
        raise click.UsageError(
            f"give --wheels J1,J2,... (the robot's wheel order W1, W2, ...); "
            f"the continuous and revolute joints of {urdf_file} are: "
            f"{', '.join(candidates) or 'none'}"
        )
    joints = split_list(wheels, "--wheels")
    if swerve and (mecanum or beta_deg is not None):
        raise click.UsageError("--swerve modules have standard wheels: no --beta-deg or --mecanum")
    radii = None
    if radius is not None:
        values = numbers(radius, "--radius", positive=True)
        radii = values[0] if len(values) == 1 else values
    if swerve:
        _import_swerve(urdf_file, joints, radii, base_link, name, xacro_options, Path(out))
        return
    if mecanum and beta_deg is not None:
        raise click.UsageError("give --beta-deg or --mecanum, not both")
    if not mecanum and beta_deg is None:
        raise click.UsageError(
            "the roller angle beta is not in URDF: give --beta-deg (0 for omni "
            "wheels; one value or one per wheel) or --mecanum"
        )
    beta = None
    if beta_deg is not None:
        values = [math.radians(b) for b in numbers(beta_deg, "--beta-deg")]
        beta = values[0] if len(values) == 1 else values
    out_path = Path(out)
    check_output_dir(out_path, "--out", file=True)
    check_output_files([out_path], inputs=[urdf_file])
    read = read_urdf(
        urdf_file,
        joints,
        beta=beta,
        mecanum=mecanum,
        radius=radii,
        base_link=base_link,
        name=name,
        **xacro_options,
    )
    check_output_files([out_path], inputs=[urdf_file])  # never over what was read
    robot = read.robot
    how = " (xacro expanded)" if read.xacro else ""
    echo(f"read {urdf_file}{how}: {robot.n_wheels} wheels below {read.base_link!r}")
    for i, w in enumerate(read.wheels):
        x, y, _ = w.position
        echo(
            f"  W{i + 1} {w.joint}: x = {x:.6g} m, y = {y:.6g} m, "
            f"alpha = {math.degrees(w.alpha):.6g} deg, r = {w.radius:.6g} m "
            f"({w.radius_source}), beta = {math.degrees(w.beta):.6g} deg"
            + (
                ""
                if w.friction_beta is None
                else f" (its gazebo friction: {math.degrees(w.friction_beta):.6g} deg)"
            )
        )
    echo(f"robot: rank G = {robot.rank}, condition number {robot.condition_number:.6g}")
    used = ("--mecanum: " + read.beta_source) if mecanum else f"--beta-deg {beta_deg}"
    echo(f"note: URDF has no roller angle beta; used {used}")
    comments = [
        f"robot from {urdf_file}{how}, base link {read.base_link}, by omnikin import-urdf",
        "wheel joints: " + ", ".join(f"W{i + 1} = {j}" for i, j in enumerate(read.joint_names)),
        f"beta is not in URDF; used {used}",
    ]
    write_robot_yaml(robot, out_path, comments)
    echo(f"wrote {out_path}")


def _import_swerve(urdf_file, joints, radii, base_link, name, xacro_options, out_path) -> None:
    """``--swerve``: the swerve robot file of ``urdf_file``'s modules (drive joints ``joints``)."""
    from ..interop.urdf import swerve_from_urdf
    from ..kinematics.swerve import SwerveRobot

    check_output_dir(out_path, "--out", file=True)
    check_output_files([out_path], inputs=[urdf_file])
    read = swerve_from_urdf(
        urdf_file, joints, radius=radii, base_link=base_link, name=name, **xacro_options
    )
    check_output_files([out_path], inputs=[urdf_file])  # never over what was read
    robot = read.robot
    assert isinstance(robot, SwerveRobot)
    echo(f"read {urdf_file}: {robot.n_modules} swerve modules below {read.base_link!r}")
    for i, (m, drive, steer, off, sign) in enumerate(
        zip(robot.modules, read.drive_joints, read.steer_joints, read.angle_offset, read.steer_sign)
    ):
        rate = "none" if m.steering_rate_limit is None else f"{m.steering_rate_limit:.6g} rad/s"
        echo(
            f"  M{i + 1} {drive} (steered by {steer}): x = {m.x:.6g} m, y = {m.y:.6g} m, "
            f"r = {m.radius:.6g} m, steering rate limit {rate}; module angle = "
            f"{math.degrees(off):.6g} deg {'+' if sign > 0 else '-'} {steer}"
        )
    echo(f"mobility: {robot.mobility.describe()}")
    comments = [
        f"swerve robot from {urdf_file}, base link {read.base_link}, by omnikin import-urdf",
        "modules: "
        + ", ".join(
            f"M{i + 1} = {d} (steer {s})"
            for i, (d, s) in enumerate(zip(read.drive_joints, read.steer_joints))
        ),
        "module angle [deg] = offset + sign * steering joint: "
        + ", ".join(
            f"M{i + 1} {math.degrees(o):.6g} {'+' if g > 0 else '-'}"
            for i, (o, g) in enumerate(zip(read.angle_offset, read.steer_sign))
        ),
    ]
    write_robot_yaml(robot, out_path, comments)
    echo(f"wrote {out_path}")
