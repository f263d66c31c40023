"""``omnikin export ros2 ROBOT.yaml`` and ``omnikin export wpilib ROBOT.yaml``: a robot file in
the form of ros2_control's omni/mecanum drive controllers or WPILib's MecanumDriveKinematics."""

from __future__ import annotations

from pathlib import Path

import click

from ..formats.robot_file import load_robot
from ..files import atomic_write_text
from ..interop.ros2 import to_ros2_control
from ..interop.wpilib import to_wpilib_mecanum
from ..errors import ConfigError
from ._common import check_output_dir, echo, printable
from .import_urdf import split_list
from ._lists import Whole


@click.group("export", invoke_without_command=True)
@click.pass_context
def export(ctx) -> None:
    """Export a robot file to the tools of the robot stack (ros2, wpilib) or as C code (c)."""
    if ctx.invoked_subcommand is None:  # bare `omnikin export`: the normal help
        echo(ctx.get_help())


def _emit(text: str, out: str | None, notes=()) -> None:
    """Print ``text`` (notes on stderr), or write it to ``out`` and say so (notes on stdout)."""
    if out is None:
        echo(text, nl=False)
    else:
        atomic_write_text(out, text)
    for note in notes:
        echo(f"note: {note}", err=out is None)
    if out is not None:
        echo(f"wrote {out}")


@export.command("ros2")
@click.argument("robot_file", type=click.Path())
@click.option(
    "--kind",
    type=click.Choice(["auto", "omni", "mecanum"]),
    default="auto",
    show_default=True,
    help="Which controller.",
)
@click.option(
    "--joints",
    default=None,
    help="Wheel joint names, comma-separated, in the robot's order (W1 first).",
)
@click.option("--controller-name", default=None, help="Controller name (default: its type's).")
@click.option(
    "--update-rate",
    type=Whole(low=1),
    default=100,
    show_default=True,
    help="controller_manager update_rate [Hz].",
)
@click.option(
    "--out",
    default=None,
    type=click.Path(dir_okay=False),
    help="Parameter file to write (default: print it).",
)
def ros2(robot_file, kind, joints, controller_name, update_rate, out) -> None:
    """Write the ros2_control parameters (omni_wheel_drive_controller or
    mecanum_drive_controller) of ROBOT_FILE, or say which conditions it breaks."""
    robot = load_robot(robot_file)
    if out is not None:  # after the read: never over the robot file (by name or inode)
        check_output_dir(Path(out), "--out", file=True)
    names = None if joints is None else split_list(joints, "--joints")
    ctrl = to_ros2_control(
        robot,
        kind,
        joint_names=names,
        controller_name=controller_name,
        update_rate=update_rate,
        source_name=str(robot_file),
    )
    _emit(ctrl.to_yaml(), out, ctrl.notes())


@export.command("wpilib")
@click.argument("robot_file", type=click.Path())
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["json", "java", "python"]),
    default="json",
    show_default=True,
    help="Output form.",
)
@click.option(
    "--out",
    default=None,
    type=click.Path(dir_okay=False),
    help="File to write (default: print it).",
)
def wpilib(robot_file, fmt, out) -> None:
    """Write WPILib's MecanumDriveKinematics form of ROBOT_FILE (module positions, wheel order
    FL, FR, RL, RR, m/s per rad/s) as JSON or a Java / Python snippet; for a swerve robot its
    SwerveDriveKinematics form (module translations, wheel radii)."""
    from ..kinematics.swerve import SwerveRobot

    robot = load_robot(robot_file, swerve=True)
    if out is not None:  # after the read: never over the robot file (by name or inode)
        check_output_dir(Path(out), "--out", file=True)
    if isinstance(robot, SwerveRobot):
        from ..interop.wpilib_swerve import to_wpilib_swerve

        form = to_wpilib_swerve(robot)
    else:
        form = to_wpilib_mecanum(robot)
    text = {"json": form.to_json, "java": form.to_java, "python": form.to_python}[fmt]()
    _emit(text, out)


@export.command("c")
@click.argument("robot_file", type=click.Path())
@click.option(
    "--out",
    "out_dir",
    required=True,
    type=click.Path(file_okay=False),
    help="New (or empty) folder for P.h, P.c, main.c and arduino/P_drive/.",
)
@click.option(
    "--double/--float",
    "double",
    default=True,
    show_default=True,
    help="The float type of the generated code.",
)
@click.option(
    "--prefix",
    default="omnikin",
    show_default=True,
    help="Prefix of every generated name (a C identifier).",
)
def c_code(robot_file, out_dir, double, prefix) -> None:
    """Write C99 code of ROBOT_FILE for a microcontroller: kinematics (G_b's entries as
    literals), least-squares forward kinematics, the slip residual, desaturation, an exact
    odometry step and the paper's two laws; no heap, only <math.h>."""
    from ..interop.c_export import check_prefix, to_c, write_c

    check_prefix(prefix)
    out = Path(out_dir)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ConfigError(
            f"--out {printable(out)}: exists and is not an empty folder (the C "
            f"files are written into a new or empty folder only)"
        )
    check_output_dir(out)
    robot = load_robot(robot_file, swerve=True)  # a swerve robot: interop/swerve_c_export.py
    code = to_c(
        robot,
        c_type="double" if double else "float",
        prefix=prefix,
        source_name=Path(robot_file).name,
    )
    written = write_c(code, out)
    kind = "double" if double else "float"
    from ..kinematics.swerve import is_swerve

    if is_swerve(robot):  # module states, FK, odometry; no Arduino sketch
        echo(
            f"wrote {len(written)} files to {printable(out)}: {prefix}.h, {prefix}.c, main.c "
            f"({robot.n_wheels} swerve modules, {kind})"
        )
        return
    echo(
        f"wrote {len(written)} files to {printable(out)}: {prefix}.h, {prefix}.c, main.c, "
        f"arduino/{prefix}_drive/ ({robot.n_wheels} wheels, {kind})"
    )
