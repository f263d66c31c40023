"""Bridges to the tools robotics users already work in: URDF in, ros2_control and WPILib out,
runs into MCAP for Foxglove.

* :mod:`~omnikin.interop.urdf` — :func:`robot_from_urdf`, :func:`read_urdf`: wheel positions,
  drive directions and radii from a URDF (or xacro) file; β is given, URDF has no roller angle.
  xacro files are expanded by omnikin's own whitelist expander (:mod:`~omnikin.interop.xacro`:
  no code, no environment, includes only inside the file's folder with ``trust=True``).
* :mod:`~omnikin.interop.ros2` — :func:`to_ros2_control` (parameter YAML of
  ``omni_wheel_drive_controller`` / ``mecanum_drive_controller``, or a refusal naming each
  condition the robot breaks) and :func:`read_ros2_parameters` (the reverse).
* :mod:`~omnikin.interop.wpilib` — :func:`to_wpilib_mecanum`: module positions for WPILib's
  ``MecanumDriveKinematics``, wheel order and m/s conversion, as JSON, Java or Python.
* :mod:`~omnikin.interop.mcap_log` — :func:`write_mcap`: a simulation as an MCAP file with
  Foxglove's well-known schemas (needs the optional extra ``pip install "omnikin[ros]"``).
* :mod:`~omnikin.interop.bags` — :func:`bag_to_log`: a ROS bag (rosbag1, rosbag2 sqlite3/MCAP,
  through ``rosbags``) as an omnikin wheel log; :mod:`~omnikin.interop.bag_write` —
  :func:`write_bag`: a run as a ROS 2 bag; :mod:`~omnikin.interop.wpilog` —
  :func:`wpilog_to_log`: a WPILib ``.wpilog`` as a wheel log (``pip install "omnikin[logs]"``).
* :mod:`~omnikin.interop.optiodom` — OptiOdom's real-robot data sets (per-cycle encoder ticks,
  motion-capture truth) as omnikin logs, and their nominal robots (docs/real-data.md).
* :mod:`~omnikin.formats.robot_yaml` — :func:`robot_to_yaml`, :func:`write_robot_yaml`: a robot
  as a robot file that :func:`omnikin.load_robot` reads back.

Submodules load on first use: ``import omnikin`` imports none of them (and never ``mcap``, which
is imported inside the functions that need it).
"""

from __future__ import annotations

import importlib

__all__ = [
    "robot_from_urdf",
    "read_urdf",
    "wheel_joint_names",
    "UrdfImport",
    "UrdfWheel",
    "to_ros2_control",
    "ros2_conditions",
    "read_ros2_parameters",
    "robot_from_ros2_parameters",
    "Ros2Controller",
    "Ros2Import",
    "NotExpressibleError",
    "to_wpilib_mecanum",
    "WpilibMecanum",
    "write_mcap",
    "MCAP_TOPICS",
    "bag_to_log",
    "read_bag_streams",
    "write_bag",
    "BAG_TOPICS",
    "wpilog_to_log",
    "robot_to_mapping",
    "robot_to_yaml",
    "write_robot_yaml",
]

_WHERE = {
    "robot_from_urdf": "urdf",
    "read_urdf": "urdf",
    "wheel_joint_names": "urdf",
    "UrdfImport": "urdf",
    "UrdfWheel": "urdf",
    "to_ros2_control": "ros2",
    "ros2_conditions": "ros2",
    "read_ros2_parameters": "ros2",
    "robot_from_ros2_parameters": "ros2",
    "Ros2Controller": "ros2",
    "Ros2Import": "ros2",
    "NotExpressibleError": "ros2",
    "to_wpilib_mecanum": "wpilib",
    "WpilibMecanum": "wpilib",
    "write_mcap": "mcap_log",
    "MCAP_TOPICS": "mcap_log",
    "bag_to_log": "bags",
    "read_bag_streams": "bags",
    "write_bag": "bag_write",
    "BAG_TOPICS": "bag_write",
    "wpilog_to_log": "wpilog",
    "robot_to_mapping": "omnikin.formats.robot_yaml",
    "robot_to_yaml": "omnikin.formats.robot_yaml",
    "write_robot_yaml": "omnikin.formats.robot_yaml",
}


def __getattr__(name: str):
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    path = module if module.startswith("omnikin.") else f"{__name__}.{module}"
    value = getattr(importlib.import_module(path), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
