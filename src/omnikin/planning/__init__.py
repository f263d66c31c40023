"""Planning: paths through poses, time-optimal trajectories under wheel limits, recorded paths.

toppra is imported only when a trajectory is timed (``pip install "omnikin[planning]"``); scipy
only when a path or a recorded target is built.
"""

from .path import PosePath, pose_path
from .recorded import RecordedTarget, read_recorded_csv
from ..formats.planning_targets import PLANNING_TARGET_TYPES, target_from_planning_mapping
from .time_optimal import time_optimal_trajectory
from .trajectory import Trajectory

__all__ = [
    "time_optimal_trajectory",
    "Trajectory",
    "PosePath",
    "pose_path",
    "RecordedTarget",
    "read_recorded_csv",
    "target_from_planning_mapping",
    "PLANNING_TARGET_TYPES",
]
