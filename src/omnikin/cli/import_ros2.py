"""``omnikin import-ros2 PARAMS.yaml --out robot.yaml``: a robot file from the parameter file of
``omni_wheel_drive_controller`` or ``mecanum_drive_controller``."""

from __future__ import annotations

from pathlib import Path

import click

from ..formats.robot_yaml import robot_to_mapping, write_robot_yaml
from ..interop.ros2 import read_ros2_parameters
from ._common import check_output_dir, check_output_files, echo


@click.command("import-ros2")
@click.argument("params_file", type=click.Path())
@click.option(
    "--controller",
    default=None,
    help="Name of the controller block (default: the only omni/mecanum one).",
)
@click.option(
    "--out", required=True, type=click.Path(dir_okay=False), help="Robot file (YAML) to write."
)
def import_ros2(params_file, controller, out) -> None:
    """Make a robot file from a ros2_control PARAMS_FILE (omni or mecanum drive controller)."""
    out_path = Path(out)
    check_output_dir(out_path, "--out", file=True)
    read = read_ros2_parameters(params_file, controller=controller)
    check_output_files([out_path], inputs=[params_file])  # never over what was read
    robot = read.robot
    echo(f"read {params_file}: {read.controller_name} ({read.kind}), {robot.n_wheels} wheels")
    written = robot_to_mapping(robot)["wheels"]  # rounded as the file writes them
    for i, (w, joint) in enumerate(zip(written, read.joint_names)):
        echo(
            f"  W{i + 1} {joint}: x = {w['x']:.6g} m, y = {w['y']:.6g} m, "
            f"alpha = {w['alpha_deg']:.6g} deg, beta = {w['beta_deg']:.6g} deg, "
            f"r = {w['radius']:.6g} m"
        )
    if read.kind == "mecanum":
        echo(
            "note: mecanum_drive_controller knows only l1 + l2; the wheels are placed "
            "with l1 = l2 (its kinematics do not depend on the split)"
        )
    comments = [
        f"robot from {params_file} ({read.controller_name}) by omnikin import-ros2",
        "wheel joints: " + ", ".join(f"W{i + 1} = {j}" for i, j in enumerate(read.joint_names)),
    ]
    if read.kind == "omni":
        spin = (
            "every alpha is the wheel's angle - 90 deg (the controller's spin sense, "
            "clockwise round the body): a robot whose wheels drive along angle + 90 deg "
            "(the paper's omni presets; an export that said its joint axes must be flipped) "
            "is this one with every alpha turned by 180 deg and its wheel speeds negated"
        )
        echo(f"note: {spin}")
        comments.append(spin)
    write_robot_yaml(robot, out_path, comments)
    echo(f"wrote {out_path}")
