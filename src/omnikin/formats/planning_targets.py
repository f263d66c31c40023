"""The planning targets of scenario files: ``waypoints`` (timed time-optimally) and ``recorded``.

::

    target:
      type: waypoints            # x, y and an optional heading per point (all or none)
      points:
        - {x: 0.0, y: 0.0, theta_deg: 0}
        - {x: 2.0, y: 1.0, theta_deg: 90}
        - {x: 4.0, y: 0.0, theta_deg: 90}
      wheel_acceleration_limit: 200   # rad/s², optional: overrides the scenario's, if any
      # heading: tangent            # optional: poses (default with headings) | tangent

    target: {type: recorded, file: paths/lap.csv}     # t,x,y,theta; relative to the scenario

Waypoints are timed by :func:`omnikin.time_optimal_trajectory` with the scenario's
``wheel_speed_limit`` (required for them) and ``wheel_acceleration_limit`` (optional); for a
swerve robot by :func:`~omnikin.planning.swerve_time_optimal.swerve_time_optimal_trajectory`
(each module's spin and its acceleration, and its steering rate limit).  Errors are :class:`~omnikin.ConfigError` naming the
file and field (``s.yaml: target.points[2]: repeats points[1] ...``).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from ..errors import ConfigError, SimulationError
from ..planning.recorded import RecordedTarget

__all__ = ["PLANNING_TARGET_TYPES", "target_from_planning_mapping", "MAX_WAYPOINTS"]

#: The ``target.type`` values handled here.
PLANNING_TARGET_TYPES = ("waypoints", "recorded")
#: The most waypoints a scenario file may list.
MAX_WAYPOINTS = 10_000


def _waypoints(m, field, robot, wheel_speed_limit, wheel_acceleration_limit):
    from ..kinematics.swerve import SwerveRobot
    from ..planning.time_optimal import time_optimal_trajectory

    plan = time_optimal_trajectory
    if isinstance(robot, SwerveRobot):  # every module's spin, acceleration and steering rate
        from ..planning.swerve_time_optimal import swerve_time_optimal_trajectory

        plan = swerve_time_optimal_trajectory

    pts = (field / "points").sequence(m["points"], min_len=2, max_len=MAX_WAYPOINTS)
    rows, with_heading = [], []
    for i, p in enumerate(pts):
        f = field / "points" / i
        pm = f.mapping(p, required=("x", "y"), optional=("theta_deg", "theta_rad"))
        theta = f.angle(pm, "theta", required=False, default=None)
        rows.append(
            ((f / "x").number(pm["x"], limit=1e6), (f / "y").number(pm["y"], limit=1e6), theta)
        )
        with_heading.append(theta is not None)
    if any(with_heading) and not all(with_heading):
        k = with_heading.index(not with_heading[0])
        raise (field / "points" / k).fail(
            "give a heading (theta_deg or theta_rad) for every point or for none"
        )
    heading = "poses" if with_heading[0] else "tangent"
    if "heading" in m:
        heading = (field / "heading").string(m["heading"], choices=("poses", "tangent"))
        if heading == "poses" and not with_heading[0]:
            raise (field / "heading").fail("'poses' needs a heading for every point")
    poses = [r if heading == "poses" else r[:2] for r in rows]
    if wheel_speed_limit is None:
        raise field.fail(
            "type waypoints is timed by the wheel limits: the scenario needs "
            "wheel_speed_limit [rad/s]"
        )
    if "wheel_acceleration_limit" in m:
        wheel_acceleration_limit = (field / "wheel_acceleration_limit").number(
            m["wheel_acceleration_limit"], positive=True, limit=1e9
        )
    try:
        return plan(
            robot,
            poses,
            wheel_speed_limit=wheel_speed_limit,
            wheel_acceleration_limit=wheel_acceleration_limit,
            heading=heading,
        )
    except SimulationError as exc:
        # "poses[3] ..." is the point of the same index in the file
        raise field.fail(str(exc).replace("poses[", "points[")) from None


def target_from_planning_mapping(
    data, field, robot, wheel_speed_limit=None, wheel_acceleration_limit=None, base_dir=None
):
    """A :class:`~omnikin.Trajectory` or :class:`RecordedTarget` from a scenario's ``target:``.

    ``field`` is the :class:`omnikin.formats.schema.Field` of the mapping; ``wheel_speed_limit`` and
    ``wheel_acceleration_limit`` the scenario's (already checked) limits; ``base_dir`` the folder
    that relative ``file:`` paths start from.

    >>> from omnikin import presets
    >>> from omnikin.formats.schema import Field
    >>> target = target_from_planning_mapping(
    ...     {"type": "waypoints", "points": [{"x": 0, "y": 0}, {"x": 3, "y": 0}]},
    ...     Field("s.yaml", "target"), presets.four_mecanum(), wheel_speed_limit=60)
    >>> round(target.duration, 3)
    1.0
    """
    if not isinstance(data, Mapping):
        raise field.error(
            data, f"must be a mapping with a 'type' key ({', '.join(PLANNING_TARGET_TYPES)})"
        )
    if "type" not in data:
        raise field.fail("missing required key 'type'")
    kind = (field / "type").string(data["type"], choices=PLANNING_TARGET_TYPES)
    if kind == "waypoints":
        m = field.mapping(
            data, required=("type", "points"), optional=("heading", "wheel_acceleration_limit")
        )
        return _waypoints(m, field, robot, wheel_speed_limit, wheel_acceleration_limit)
    m = field.mapping(data, required=("type", "file"))
    path = Path((field / "file").string(m["file"], max_len=4096))
    if not path.is_absolute():
        path = Path(base_dir or ".") / path
    try:
        return RecordedTarget.from_csv(path)
    except ConfigError as exc:
        raise (field / "file").fail(str(exc)) from None
