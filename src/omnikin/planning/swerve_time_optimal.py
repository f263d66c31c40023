"""Time-optimal trajectories for a swerve robot under module speed, drive acceleration and
steering rate limits.

Along a path q(s) the body twist is ξ(s)·ṡ (ξ = dq/ds in body axes, :func:`.solver.path_twists`),
so module i's contact moves with w_i(s)·ṡ, w_i = A_i·ξ (A_i its two rows of the velocity
matrix).  Its direction does not depend on ṡ, and so, exactly:

* spin u_i = a_i(s)·ṡ with a_i = |w_i|/r_i;
* spin acceleration u̇_i = a_i(s)·s̈ + b_i(s)·ṡ² with b_i = ŵ_i·w_i′/r_i (w_i′ = A_i·ξ′);
* steering rate ȧ_i = κ_i(s)·ṡ with κ_i = (w_i × w_i′)/|w_i|² (no s̈ term: w × w = 0).

Speed and steering limits bound ṡ² ≤ min_i min((L_i/a_i)², (ρ_i/κ_i)²); acceleration limits are
linear in (s̈, ṡ²) — the form toppra solves, as for omni and mecanum robots (whose a_i and b_i are
fixed rows of G_b), only with rows that change along the path.  The squared-speed bounds at the
grid points are lowered so that the chord of ṡ² (linear in s under constant s̈) stays under the
bound between them (each interval's end approached from inside counts: with the tangent heading
θ″ and so the steering rate jump at the poses); the result is checked at the grid points, at ¼,
½, ¾ of each interval and at its end from inside, and the grid refined when a module exceeds a limit by more than :data:`SPEED_TOLERANCE`.

The result is a :class:`~omnikin.planning.Trajectory` whose robot is the
:class:`~omnikin.kinematics.swerve_command.SwerveCommandModel` (its ``wheel_speeds`` are the
(u_x, u_y) pairs of the modules; :func:`module_speeds` gives each module's spin), and it is a
target for :func:`omnikin.simulation.swerve_plant.simulate_swerve`.
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import number, show
from ..errors import SimulationError
from ..kinematics.feasibility import wheel_limits
from ..kinematics.swerve import SwerveRobot
from ..kinematics.swerve_command import SwerveCommandModel
from .path import pose_path
from .solver import (
    run_toppra,
    check_grid_points,
    default_grid,
    path_twists,
    time_grid_of,
)
from .trajectory import Trajectory

__all__ = [
    "swerve_time_optimal_trajectory",
    "module_profile",
    "module_speeds",
    "module_rates",
    "SPEED_TOLERANCE",
]

#: A planned trajectory is checked at its grid points and inside each interval: no module faster
#: than (1 + this)·L_i (and no steering rate above (1 + this)·ρ_i), else the grid is refined.
SPEED_TOLERANCE = 1e-3
_SUBSAMPLES = 8
#: where in each time interval the plan is checked besides its start (a sharp turn of a
#: shape-preserving path peaks between the midpoints; the steering rate jumps at a pose, so the
#: end is checked from inside too)
_CHECK_FRACTIONS = np.array([0.25, 0.5, 0.75, 1.0 - 1e-9])
_REFINEMENTS = 3


def module_profile(robot: SwerveRobot, path, s):
    """(a, b, κ) at path positions s, each (K, n): spin per ṡ, the ṡ² coefficient of the spin
    acceleration and steering rate per ṡ (module documentation)."""
    _, xi, dxi = path_twists(path, np.asarray(s, dtype=float))
    w = robot.module_velocities(xi)
    dw = robot.module_velocities(dxi)
    speed = np.hypot(w[..., 0], w[..., 1])
    safe = np.where(speed > 0, speed, 1.0)
    r = robot.radii
    a = speed / r
    b = np.where(speed > 0, (w[..., 0] * dw[..., 0] + w[..., 1] * dw[..., 1]) / safe, 0.0) / r
    kappa = np.where(speed > 0, (w[..., 0] * dw[..., 1] - w[..., 1] * dw[..., 0]) / safe**2, 0.0)
    return a, b, kappa


def _bound(robot, limits, rates, path, s) -> np.ndarray:
    a, _, kappa = module_profile(robot, path, s)
    with np.errstate(divide="ignore", invalid="ignore"):
        speed = np.where(a > 0, limits / np.where(a > 0, a, 1.0), np.inf)
        steer = np.where(
            np.abs(kappa) > 0, rates / np.where(np.abs(kappa) > 0, np.abs(kappa), 1.0), np.inf
        )
    return np.min(np.minimum(speed, steer), axis=1) ** 2


def _conservative_bound(robot, limits, rates, path, grid) -> np.ndarray:
    """Squared-speed bounds at the grid points whose chords (ṡ² is linear in s under constant
    s̈) stay under the bound between them: each interval's worst ratio chord/B over
    :data:`_SUBSAMPLES` interior samples divides the bounds at its ends (as
    :func:`omnikin.planning.solver.conservative_speed_bound` does for fixed rows)."""
    n = grid.size - 1
    m = _SUBSAMPLES + 1
    # interior samples, and the interval's end approached from inside: the steering rate jumps
    # at a pose with the tangent heading (θ″ does), and the bound must hold on both sides
    frac = np.concatenate([np.arange(m) / m, [1.0 - 1e-9]])
    k = frac.size
    sub = np.concatenate([(grid[:-1, None] + np.diff(grid)[:, None] * frac).ravel(), grid[-1:]])
    bound = _bound(robot, limits, rates, path, sub)
    at_grid = bound[::k]
    inner = bound[:-1].reshape(n, k)[:, 1:]
    chord = at_grid[:-1, None] * (1.0 - frac[1:]) + at_grid[1:, None] * frac[1:]
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.max(np.where(np.isfinite(chord), chord / inner, 1.0), axis=1)
    ratio = np.maximum(np.nan_to_num(ratio, nan=1.0, posinf=1.0), 1.0)
    worst = np.maximum(np.concatenate([ratio[:1], ratio]), np.concatenate([ratio, ratio[-1:]]))
    return at_grid / worst


def _acceleration_arrays(robot, acc, path, grid):
    """toppra's first-order interpolation form of |a_i(s)·s̈ + b_i(s)·ṡ²| ≤ α_i (each interval
    with its own end values; the right end from the left)."""
    n = robot.n_modules
    a, b, _ = module_profile(robot, path, grid)
    eps = 1e-9 * max(path.length, 1.0)
    al, bl, _ = module_profile(robot, path, np.maximum(grid[1:] - eps, grid[:-1]))
    delta = np.diff(grid)[:, None]
    a_i = np.zeros((grid.size, 2 * n))
    b_i = np.zeros((grid.size, 2 * n))
    a_i[:, :n], b_i[:, :n] = a, b
    a_i[:-1, n:] = al + 2.0 * delta * bl
    b_i[:-1, n:] = bl
    a_i[-1, n:], b_i[-1, n:] = a[-1], b[-1]
    f1 = np.concatenate([np.eye(n), -np.eye(n)])
    f = np.zeros((4 * n, 2 * n))
    f[: 2 * n, :n] = f1
    f[2 * n :, n:] = f1
    g = np.concatenate([acc, acc, acc, acc])
    return a_i, b_i, np.zeros_like(a_i), f, g, None, None


def _solve(robot, limits, rates, acc, path, grid):
    xmax = _conservative_bound(robot, limits, rates, path, grid)
    arrays = None if acc is None else _acceleration_arrays(robot, acc, path, grid)
    return run_toppra(path, grid, xmax, arrays, "module")


def module_speeds(trajectory: Trajectory) -> np.ndarray:
    """Each module's spin |u_i| [rad/s] at the trajectory's samples, shape (K, n)."""
    u = np.asarray(trajectory.wheel_speeds)
    pairs = u.reshape(u.shape[0], -1, 2)
    return np.hypot(pairs[..., 0], pairs[..., 1])


def module_rates(trajectory: Trajectory, t) -> tuple[np.ndarray, np.ndarray]:
    """(spin |u_i| [rad/s], steering rate ȧ_i [rad/s]) of each module at times t, (K, n) each:
    from the (u_x, u_y) pairs and their rates, ȧ = (u × u̇)/|u|² (0 for a module at rest)."""
    u, du = trajectory.wheel_state(t)
    p = u.reshape(u.shape[0], -1, 2)
    dp = du.reshape(du.shape[0], -1, 2)
    spin = np.hypot(p[..., 0], p[..., 1])
    safe = np.where(spin > 0, spin, 1.0)
    steer = np.where(spin > 0, (p[..., 0] * dp[..., 1] - p[..., 1] * dp[..., 0]) / safe**2, 0.0)
    return spin, steer


def _worst(traj, limits, rates) -> float:
    tg = traj.grid_times
    inner = (tg[:-1, None] + np.diff(tg)[:, None] * _CHECK_FRACTIONS).ravel()
    spin, steer = module_rates(traj, np.concatenate([tg, inner]))
    speed = np.max(spin / limits)
    with np.errstate(divide="ignore", invalid="ignore"):
        turn = np.max(np.where(np.isfinite(rates), np.abs(steer) / rates, 0.0))
    return float(max(speed, turn))


def swerve_time_optimal_trajectory(
    robot: SwerveRobot,
    poses,
    *,
    wheel_speed_limit,
    wheel_acceleration_limit=None,
    steering: bool = True,
    dt: float = 0.01,
    heading: str | None = None,
    grid_points: int | None = None,
) -> Trajectory:
    """The fastest trajectory through ``poses`` that keeps every module within its limits.

    Parameters
    ----------
    robot : SwerveRobot
    poses : (M, 3) world poses or (M, 2) points, joined as for
        :func:`omnikin.time_optimal_trajectory`.
    wheel_speed_limit : L_i [rad/s] of each module's spin (scalar or one per module).
    wheel_acceleration_limit : α_i [rad/s²] of each module's spin, or None.
    steering : bool
        Bound each module's steering rate by the robot's ``steering_rate_limit`` (modules
        without one are not bound).
    dt, heading, grid_points : as for :func:`omnikin.time_optimal_trajectory`.

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> robot = SwerveRobot.square(0.3, radius=0.05)
    >>> traj = swerve_time_optimal_trajectory(robot, [[0, 0, 0], [3, 0, 0]],
    ...                                       wheel_speed_limit=60, wheel_acceleration_limit=120)
    >>> round(traj.duration, 3)              # bang-coast-bang: 3/3 + 3/6 = 1.5 s
    1.5
    """
    if not isinstance(robot, SwerveRobot):
        raise SimulationError(f"robot = {show(robot)}: must be an omnikin SwerveRobot")
    dt = number("dt", dt, low=0.0)
    limits = wheel_limits(wheel_speed_limit, robot.n_modules)
    acc = (
        None
        if wheel_acceleration_limit is None
        else wheel_limits(
            wheel_acceleration_limit, robot.n_modules, "wheel_acceleration_limit", "rad/s²"
        )
    )
    rates = robot.steering_rate_limits if steering else np.full(robot.n_modules, math.inf)
    points = check_grid_points(grid_points)
    path = pose_path(poses, heading=heading, length_scale=max(robot.characteristic_length, 1e-3))
    model = SwerveCommandModel(robot)
    n_points = points
    worst = math.inf
    for _ in range(_REFINEMENTS + 1):
        grid = default_grid(path.knots, n_points)
        sd = _solve(robot, limits, rates, acc, path, grid)
        tg = time_grid_of(grid, sd)
        if not np.all(np.isfinite(tg)):
            raise SimulationError(
                "the path cannot be followed within the module limits: its time is not finite"
            )
        traj = Trajectory.from_profile(model, path, grid, sd, tg, limits, acc, dt)
        worst = _worst(traj, limits, rates)
        if worst <= 1.0 + SPEED_TOLERANCE:
            return traj
        n_points = 2 * (grid.size - 1)
    raise SimulationError(
        f"could not time this path within the module limits (after refining "
        f"the grid to {grid.size} points the modules reach {worst:.4g}× their "
        f"limits)"
    )
