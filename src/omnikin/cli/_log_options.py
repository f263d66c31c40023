"""The ``omnikin log convert`` options of the ROS bag and WPILib log sources (``--from rosbag``,
``--from wpilog``), kept apart from the command so each source adds its own; parsing only (the
library's converters check the values)."""

from __future__ import annotations

import click

__all__ = ["source_options"]

_OPTIONS = [
    click.option(
        "--robot",
        type=click.Path(dir_okay=False),
        default=None,
        help="rosbag, wpilog: the robot file (wheel order and radii; the kinematics "
        "for the time offset fit).",
    ),
    click.option(
        "--wheels-topic",
        default=None,
        help="rosbag: the sensor_msgs/JointState topic of the wheels.",
    ),
    click.option(
        "--joint-map",
        default=None,
        help="rosbag: JOINT=WHEEL,... wheel numbers 1..n in the robot's order, -k for "
        "a flipped joint (default: joint names W1, wheel_1, front_left_wheel_joint "
        "... matched to the robot).",
    ),
    click.option(
        "--truth-topic",
        default=None,
        help="rosbag: ground truth: PoseStamped, PoseWithCovarianceStamped, "
        "TransformStamped, Odometry or TFMessage (/tf).",
    ),
    click.option(
        "--truth-frames",
        default=None,
        help="rosbag: PARENT:CHILD frames of the /tf transforms to use.",
    ),
    click.option("--gyro-topic", default=None, help="rosbag: a sensor_msgs/Imu topic."),
    click.option(
        "--wheel-entries",
        default=None,
        help="wpilog: one entry per wheel in the robot's order, comma separated: NAME, "
        "NAME[k] (array element) or NAME.field (struct field); -NAME flips it.",
    ),
    click.option(
        "--wheel-unit",
        type=click.Choice(["m", "rot", "rad"]),
        default=None,
        help="wpilog: what the wheel entries hold: metres of wheel travel (default), "
        "rotations or radians.",
    ),
    click.option(
        "--truth-entry",
        default=None,
        help="wpilog: a struct:Pose2d or double[3] (x, y, theta) entry.",
    ),
    click.option(
        "--gyro-entry",
        default=None,
        help="wpilog: a heading entry: struct:Rotation2d or a number (-NAME flips it).",
    ),
    click.option(
        "--gyro-unit",
        type=click.Choice(["rad", "deg"]),
        default=None,
        help="wpilog: unit of a number gyro entry (default rad).",
    ),
    click.option(
        "--time-offset",
        default=None,
        help="rosbag, wpilog: seconds added to the wheel (and gyro) stamps, or 'fit' "
        "(default: fitted against the ground truth).",
    ),
    click.option(
        "--max-offset",
        type=float,
        default=None,
        help="rosbag, wpilog: half-width of the offset search [s] (default 0.5).",
    ),
    click.option(
        "--onto",
        type=click.Choice(["truth", "wheels"]),
        default=None,
        help="rosbag, wpilog: the time base: the ground truth's samples (default) or the wheels'.",
    ),
]


def source_options(command):
    """Add the rosbag / wpilog options to ``command`` (each arrives as a keyword, None when not
    given, so the registry can refuse one the chosen source does not take)."""
    for option in reversed(_OPTIONS):
        command = option(command)
    return command
