"""Converters from what robots record to omnikin's log (:class:`~omnikin.formats.logs.WheelLog`).

:data:`CONVERTERS` maps a source name (``omnikin log convert --from NAME``) to the module and
function that reads it; the module is imported only when that source is used (ROS bag readers
and robotpy are optional).  A converter is ``function(path, **options) -> WheelLog``; the options
it takes are listed beside it, so the command line can refuse an option that the chosen source
does not use.  Add a source by adding one entry.

>>> sorted(CONVERTERS)[:1]
['optiodom']
>>> convert_log("nosuch", "run.csv")
Traceback (most recent call last):
...
omnikin.errors.ConfigError: --from nosuch: unknown log source; expected one of: optiodom, rosbag, wpilog
"""

from __future__ import annotations

import importlib
from typing import NamedTuple

from .._checks import printable
from ..errors import ConfigError

__all__ = ["Converter", "CONVERTERS", "convert_log"]


class Converter(NamedTuple):
    """Where a converter lives and which keyword options it takes."""

    module: str
    function: str
    options: tuple[str, ...]
    help: str


#: source name → converter.
CONVERTERS: dict[str, Converter] = {
    "optiodom": Converter(
        "omnikin.interop.optiodom",
        "convert_optiodom",
        ("metadata",),
        "OptiOdom run CSV (per-cycle encoder ticks, ground truth); --metadata <id>_metadata.csv",
    ),
    "rosbag": Converter(
        "omnikin.interop.bags",
        "convert_rosbag",
        (
            "robot",
            "wheels_topic",
            "truth_topic",
            "truth_frames",
            "gyro_topic",
            "joint_map",
            "time_offset",
            "max_offset",
            "onto",
        ),
        "ROS bag (rosbag1 .bag, rosbag2 folder/.db3/.mcap): JointState wheels, "
        "PoseStamped/Odometry/tf truth, Imu gyro; --robot, --wheels-topic",
    ),
    "wpilog": Converter(
        "omnikin.interop.wpilog",
        "convert_wpilog",
        (
            "robot",
            "wheel_entries",
            "wheel_unit",
            "truth_entry",
            "gyro_entry",
            "gyro_unit",
            "time_offset",
            "max_offset",
            "onto",
        ),
        "WPILib .wpilog: encoder entries, Pose2d truth, gyro heading; --robot, --wheel-entries",
    ),
}


def convert_log(source: str, path, **options):
    """Read ``path`` with the converter named ``source``; options that are ``None`` are left out.

    Raises
    ------
    ConfigError
        Unknown source, an option that source does not take, or whatever the converter refuses.
    """
    if source not in CONVERTERS:
        raise ConfigError(
            f"--from {printable(source)}: unknown log source; expected one of: "
            f"{', '.join(sorted(CONVERTERS))}"
        )
    conv = CONVERTERS[source]
    given = {k: v for k, v in options.items() if v is not None and v != ()}
    extra = sorted(set(given) - set(conv.options))
    if extra:
        opt = extra[0].replace("_", "-")
        raise ConfigError(
            f"--{opt}: not an option of --from {source} (it takes: "
            f"{', '.join('--' + o.replace('_', '-') for o in conv.options) or 'none'})"
        )
    function = getattr(importlib.import_module(conv.module), conv.function)
    return function(path, **given)
