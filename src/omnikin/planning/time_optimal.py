"""Time-optimal trajectories for any omni/mecanum robot under wheel speed (and acceleration) limits.

:func:`time_optimal_trajectory` joins world poses by a path (:mod:`.path`: shape-preserving C¹
with headings, C² with the tangent heading) and times it with
toppra (:mod:`.solver`) so that the robot starts and ends at rest and reaches the end as soon as
the wheels allow: every |u_i| ≤ L_i and, when given, every |u̇_i| ≤ α_i.  The limits act on the
wheels of the real robot (through G(θ) along the path), not on a chassis speed.
"""

from __future__ import annotations

import numpy as np

from .._checks import number
from ..errors import SimulationError
from ..kinematics.feasibility import wheel_limits
from .path import pose_path
from .solver import (
    check_grid_points,
    default_grid,
    path_twists,
    solve_parametrization,
    time_grid_of,
)
from .trajectory import Trajectory

__all__ = ["time_optimal_trajectory", "SPEED_TOLERANCE", "ACCELERATION_TOLERANCE"]

#: A planned trajectory is checked between its grid points: no wheel faster than (1 + this)·L_i …
SPEED_TOLERANCE = 1e-3
#: … and no wheel acceleration above (1 + this)·α_i; otherwise the grid is refined.
ACCELERATION_TOLERANCE = 2e-2
_REFINEMENTS = 3


def _worst(traj, gb, limits, acc) -> tuple[float, float]:
    """Largest |u_i|/L_i and |u̇_i|/α_i at the grid points and at ¼, ½, ¾ of each interval (in
    time: a turn of a shape-preserving path can peak between the midpoints)."""
    tg = traj.grid_times
    inner = (tg[:-1, None] + np.diff(tg)[:, None] * np.array([0.25, 0.5, 0.75])).ravel()
    t = np.concatenate([tg, inner])
    u, du = traj.wheel_state(t)
    # s̈ is constant per interval: evaluate the acceleration at both ends of each interval with the
    # interval's own s̈ (at a grid point the two neighbouring intervals differ)
    speed = float(np.max(np.abs(u) / limits))
    if acc is None:
        return speed, 0.0
    s, sd = traj.grid, traj.path_speed
    sdd = (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * np.diff(s))
    _, xi, dxi = path_twists(traj.path, s[:-1])
    # the right end of each interval from the left (the tangent heading's θ″ jumps at poses)
    _, xir, dxir = path_twists(traj.path, np.maximum(s[1:] - 1e-9 * max(s[-1], 1.0), s[:-1]))
    left = (xi @ gb.T) * sdd[:, None] + (dxi @ gb.T) * (sd[:-1] ** 2)[:, None]
    right = (xir @ gb.T) * sdd[:, None] + (dxir @ gb.T) * (sd[1:] ** 2)[:, None]
    accel = max(
        float(np.max(np.abs(du) / acc)),
        float(np.max(np.abs(left) / acc)),
        float(np.max(np.abs(right) / acc)),
    )
    return speed, accel


def time_optimal_trajectory(
    robot,
    poses,
    *,
    wheel_speed_limit,
    wheel_acceleration_limit=None,
    dt: float = 0.01,
    heading: str | None = None,
    grid_points: int | None = None,
) -> Trajectory:
    """The fastest trajectory through ``poses`` that keeps every wheel within its limits.

    Parameters
    ----------
    robot : Robot
    poses : (M, 3) world poses (x, y, θ) [m, m, rad], or (M, 2) points (x, y), M ≥ 2, passed in
        order and joined by :func:`omnikin.planning.path.pose_path` (no overshoot but beside corners).
    wheel_speed_limit : L_i [rad/s], a scalar or one per wheel (> 0).
    wheel_acceleration_limit : α_i [rad/s²], a scalar or one per wheel, or None (speed only:
        the robot then reaches the path's top speed at once).
    dt : sample step [s] of the trajectory's ``t``, ``pose``, ``velocity``, ``wheel_speeds``.
    heading : ``"poses"`` (θ from the poses; default for (M, 3)) or ``"tangent"`` (θ = direction
        of travel, as WPILib does, and the poses' θ column, if any, is not used; the default, and
        the only choice, for (M, 2)).
    grid_points : points of the path discretisation (default: max(600, M − 1), at most 20000;
        the poses are always grid points).

    Returns
    -------
    Trajectory
        A :class:`~omnikin.planning.Trajectory` that starts and ends at rest; it is a target for
        :func:`omnikin.simulate`.

    Raises
    ------
    SimulationError
        Bad poses (naming the pose), or a path the limits cannot time.
    MissingDependencyError
        toppra is not installed (with the install hint).

    Examples
    --------
    >>> import omnikin
    >>> from omnikin import presets
    >>> robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
    >>> traj = omnikin.time_optimal_trajectory(robot, [[0, 0, 0], [3, 0, 0]], wheel_speed_limit=60)
    >>> round(traj.duration, 3)             # 3 m at r·L = 3 m/s (no acceleration limit)
    1.0
    >>> traj = omnikin.time_optimal_trajectory(robot, [[0, 0, 0], [3, 0, 0]],
    ...                                        wheel_speed_limit=60, wheel_acceleration_limit=120)
    >>> round(traj.duration, 3)             # bang-coast-bang: 3/3 + 3/6 = 1.5 s
    1.5
    """
    dt = number("dt", dt, low=0.0)
    limits = wheel_limits(wheel_speed_limit, robot.n_wheels)
    acc = (
        None
        if wheel_acceleration_limit is None
        else wheel_limits(
            wheel_acceleration_limit, robot.n_wheels, "wheel_acceleration_limit", "rad/s²"
        )
    )
    points = check_grid_points(grid_points)
    path = pose_path(poses, heading=heading, length_scale=max(robot.characteristic_length, 1e-3))
    gb = np.asarray(robot.body_jacobian)
    n_points = points
    for _attempt in range(_REFINEMENTS + 1):
        grid = default_grid(path.knots, n_points)
        sd, _ = solve_parametrization(gb, limits, acc, path, grid)
        tg = time_grid_of(grid, sd)
        if not np.all(np.isfinite(tg)):
            raise SimulationError(
                "the path cannot be followed within the wheel limits: its time is not finite"
            )
        traj = Trajectory.from_profile(robot, path, grid, sd, tg, limits, acc, dt)
        speed, accel = _worst(traj, gb, limits, acc)
        if speed <= 1.0 + SPEED_TOLERANCE and accel <= 1.0 + ACCELERATION_TOLERANCE:
            return traj
        n_points = 2 * (grid.size - 1)
    raise SimulationError(
        f"could not time this path within the wheel limits (after refining the "
        f"grid to {grid.size} points the wheels reach {speed:.4g}×L and "
        f"{accel:.4g}×α)"
    )
