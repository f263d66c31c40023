"""The time parametrisation s(t) of a path under wheel speed and acceleration limits (toppra).

Along q(s), the body twist per unit path speed is ξ(s) = (R(θ)ᵀ(x′, y′), θ′), so the wheels spin
at u = G_b ξ(s)·ṡ and accelerate at u̇ = G_b ξ(s)·s̈ + G_b ξ′(s)·ṡ², where
ξ′ = (R(θ)ᵀ(x″, y″) + θ′·(b_y, −b_x), θ″) with (b_x, b_y) = R(θ)ᵀ(x′, y′).  In toppra's canonical
form (u = s̈, x = ṡ²):

* wheel speed, first order: x ≤ min_i (L_i / |a_i(s)|)² with a(s) = G_b ξ(s) — toppra's
  ``xbound`` (as its ``JointVelocityConstraint`` does).  The bound given at each grid point is the
  smallest over its two neighbouring intervals (sampled finely), so that ṡ² — linear in s between
  grid points under constant s̈ — stays below the true bound everywhere, not only at grid points;
* wheel acceleration, second order: a(s)·u + b(s)·x ∈ [−α, α] with b(s) = G_b ξ′(s), i.e.
  ``a, b, c = a, b, 0``, ``F = [I; −I]``, ``g = [α; α]``, discretised by toppra's
  first-order interpolation scheme (the constraint holds at both ends of each interval).

toppra (MIT licence, binary wheels on PyPI) is imported only here, only when called.
"""

from __future__ import annotations

import logging

import numpy as np

from .._checks import show
from ..errors import MissingDependencyError, SimulationError

__all__ = [
    "path_twists",
    "solve_parametrization",
    "conservative_speed_bound",
    "speed_bound",
    "run_toppra",
    "time_grid_of",
    "default_grid",
    "check_grid_points",
    "INSTALL_HINT",
    "PlanningUnavailableError",
]

INSTALL_HINT = 'time-optimal trajectories need toppra: pip install "omnikin[planning]"'


class PlanningUnavailableError(MissingDependencyError):
    """toppra is not installed (``pip install "omnikin[planning]"``)."""


_END_REFINEMENT = 5  # halvings of the first and last grid interval
_SUBSAMPLES = 8  # samples inside each grid interval for the conservative speed bound


def path_twists(path, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, ξ, ξ′) at path positions s: the pose, the body twist per unit ṡ and its s-derivative."""
    q, d1, d2 = path.evaluate(s)
    th = q[:, 2]
    c, sn = np.cos(th), np.sin(th)
    bx = c * d1[:, 0] + sn * d1[:, 1]
    by = -sn * d1[:, 0] + c * d1[:, 1]
    xi = np.column_stack([bx, by, d1[:, 2]])
    cx = c * d2[:, 0] + sn * d2[:, 1]
    cy = -sn * d2[:, 0] + c * d2[:, 1]
    dxi = np.column_stack([cx + d1[:, 2] * by, cy - d1[:, 2] * bx, d2[:, 2]])
    return q, xi, dxi


def speed_bound(gb, limits, path, s) -> np.ndarray:
    """min_i (L_i / |a_i(s)|)² at s (inf where no wheel turns)."""
    _, xi, _ = path_twists(path, s)
    a = np.abs(xi @ gb.T)
    with np.errstate(divide="ignore"):
        r = np.where(a > 0, limits / np.where(a > 0, a, 1.0), np.inf)
    return np.min(r, axis=1) ** 2


def conservative_speed_bound(gb, limits, path, grid) -> np.ndarray:
    """Squared-speed bounds at the grid points that hold between them too.

    Under constant s̈ on an interval, ṡ² is linear in s between its ends; where the true bound
    B(s) is concave the chord through B at the ends rises above it.  Each interval's worst ratio
    r = max chord/B over :data:`_SUBSAMPLES` interior samples is found, and each grid point's
    bound divided by the larger r of its two intervals (r − 1 is of order Δs²·B″/B, or Δs at the
    few points where the limiting wheel changes).
    """
    n = grid.size - 1
    m = _SUBSAMPLES + 1
    frac = np.arange(m) / m
    sub = np.concatenate([(grid[:-1, None] + np.diff(grid)[:, None] * frac).ravel(), grid[-1:]])
    bound = speed_bound(gb, limits, path, sub)
    at_grid = bound[::m]  # (n + 1,)
    inner = bound[:-1].reshape(n, m)[:, 1:]  # (n, m - 1)
    chord = at_grid[:-1, None] * (1.0 - frac[1:]) + at_grid[1:, None] * frac[1:]
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.max(np.where(np.isfinite(chord), chord / inner, 1.0), axis=1)
    ratio = np.maximum(np.nan_to_num(ratio, nan=1.0, posinf=1.0), 1.0)
    worst = np.maximum(np.concatenate([ratio[:1], ratio]), np.concatenate([ratio, ratio[-1:]]))
    return at_grid / worst


def _import_toppra():
    try:
        import toppra
        import toppra.algorithm
        import toppra.constraint
        from toppra.interpolator import AbstractGeometricPath
    except ImportError:
        raise PlanningUnavailableError(INSTALL_HINT) from None
    return toppra, AbstractGeometricPath


def _interpolated_acceleration(gb, acc, path, grid):
    """toppra's first-order interpolation form of |a(s)·s̈ + b(s)·ṡ²| ≤ α on every interval,
    each interval with its own end values: b = G_b ξ′ jumps at the poses when the tangent heading
    is used (θ″ follows the spline's third derivative), so the right end of an interval takes the
    limit from the left (toppra's own helper would take the next interval's value there)."""
    n = gb.shape[0]
    _, xi, dxi = path_twists(path, grid)
    a, b = xi @ gb.T, dxi @ gb.T
    eps = 1e-9 * max(path.length, 1.0)
    left = np.maximum(grid[1:] - eps, grid[:-1])
    _, xil, dxil = path_twists(path, left)
    al, bl = xil @ gb.T, dxil @ gb.T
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


def solve_parametrization(gb, limits, acc_limits, path, grid) -> tuple[np.ndarray, np.ndarray]:
    """ṡ at each grid point (N+1,) and s̈ on each interval (N,) of the time-optimal profile that
    starts and ends at rest; raises :class:`~omnikin.SimulationError` if toppra finds none."""
    xmax = conservative_speed_bound(gb, limits, path, grid)
    arrays = None if acc_limits is None else _interpolated_acceleration(gb, acc_limits, path, grid)
    sd = run_toppra(path, grid, xmax, arrays, "wheel")
    sdd = (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * np.diff(grid))
    return sd, sdd


def run_toppra(path, grid, xmax, acc_arrays, what: str) -> np.ndarray:
    """ṡ at each grid point of the time-optimal profile from rest to rest along ``path``, with
    ṡ² ≤ ``xmax`` and, if given, toppra's interpolated acceleration constraint ``acc_arrays``;
    ``what`` ("wheel", "module") names the limited parts in the errors.

    Raises
    ------
    SimulationError
        toppra finds no profile, or the profile would stop somewhere inside the path.
    """
    toppra, AbstractGeometricPath = _import_toppra()
    from toppra.constraint import DiscretizationType, LinearConstraint

    xbound = np.column_stack([np.zeros_like(xmax), xmax])

    class _Span(AbstractGeometricPath):
        def __call__(self, s, order=0):
            return path.evaluate(s)[order]

        @property
        def dof(self):
            return 3

        @property
        def path_interval(self):
            return np.array([grid[0], grid[-1]])

    class _Speed(LinearConstraint):
        def __init__(self):
            super().__init__()
            self.dof = 3
            self._format_string = f"    {what} speed limits\n"

        def compute_constraint_params(self, _path, _grid, *args, **kwargs):
            return None, None, None, None, None, None, xbound

    constraints: list[LinearConstraint] = [_Speed()]
    if acc_arrays is not None:

        class _Acceleration(LinearConstraint):
            def __init__(self):
                super().__init__()
                self.dof = 3
                self.identical = True
                self.discretization_type = DiscretizationType.Interpolation
                self._format_string = f"    {what} acceleration limits\n"

            def compute_constraint_params(self, _path, _grid, *args, **kwargs):
                return acc_arrays

        constraints.append(_Acceleration())
    log = logging.getLogger("toppra")  # toppra logs its retries as warnings; we raise
    level = log.level  # errors instead, so quieten it while it runs
    log.setLevel(logging.ERROR)
    try:
        algo = toppra.algorithm.TOPPRA(
            constraints, _Span(), gridpoints=grid, solver_wrapper="seidel"
        )
        out = algo.compute_parameterization(0.0, 0.0)
    finally:
        log.setLevel(level)
    sd = None if out is None or out[1] is None else np.asarray(out[1], dtype=float)
    if sd is None or not np.all(np.isfinite(sd)):
        raise SimulationError(
            f"no time parametrisation keeps every {what} within its limits along "
            "this path (toppra found the path uncontrollable)"
        )
    sd = np.maximum(sd, 0.0)
    sd[0] = sd[-1] = 0.0
    sd = np.minimum(sd, np.sqrt(xmax))
    stuck = (sd[:-1] + sd[1:]) <= 0
    if stuck.any():
        k = int(np.argmax(stuck))
        raise SimulationError(
            f"the path cannot be followed within the {what} limits near path "
            f"position s = {grid[k]:.6g} m (the robot would have to stop there)"
        )
    return sd


def time_grid_of(grid, sd) -> np.ndarray:
    """Times at the grid points under constant s̈ per interval: Δt = 2Δs / (ṡ_k + ṡ_{k+1})."""
    dt = 2.0 * np.diff(grid) / (sd[:-1] + sd[1:])
    return np.concatenate([[0.0], np.cumsum(dt)])


def default_grid(knots, points: int | None) -> np.ndarray:
    """Grid points: the poses' knots plus a uniform subdivision of about ``points`` points."""
    m = knots.size - 1
    if points is None:
        points = min(max(600, m), 20_000)
    per = np.maximum(1, np.ceil(points * np.diff(knots) / knots[-1]).astype(int))
    seg = np.repeat(np.arange(m), per)
    start = np.concatenate([[0], np.cumsum(per)[:-1]])
    frac = (np.arange(seg.size) - start[seg]) / per[seg]
    grid = np.concatenate([knots[seg] + frac * np.diff(knots)[seg], knots[-1:]])
    # finer steps at both ends, where the robot leaves and reaches rest: under constant s̈ the
    # first interval from rest takes twice as long as at speed, so it is kept short
    first, last = grid[1] - grid[0], grid[-1] - grid[-2]
    halves = 0.5 ** np.arange(_END_REFINEMENT, 0, -1)
    return np.unique(
        np.concatenate(
            [
                grid[:1],
                grid[0] + first * halves,
                grid[1:-1],
                grid[-1] - last * halves[::-1],
                grid[-1:],
            ]
        )
    )


def check_grid_points(value) -> int | None:
    if value is None:
        return None
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, np.integer))
        or not (2 <= int(value) <= 200_000)
    ):
        raise SimulationError(f"grid_points = {show(value)}: must be an integer from 2 to 200000")
    return int(value)
