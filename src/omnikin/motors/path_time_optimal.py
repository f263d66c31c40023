"""Time-optimal moves along curved paths (and with rotation) under the motors and traction.

Along a path q(s) through world poses (:func:`omnikin.planning.path.pose_path`) the body twist is
ξ(s)·ṡ and its rate ξ(s)·s̈ + ξ′(s)·ṡ² (:func:`omnikin.planning.solver.path_twists`).  The
rigid-body dynamics (:mod:`.dynamics`) need the generalised force

    W = M·(ξ s̈ + ξ′ ṡ²) + c(ξ)·ṡ² + G_bᵀ τ_rr         (c is quadratic in the twist),

and the wheel torques τ = P·W + Z·λ (P = G_b(G_bᵀG_b)⁻¹, Z a basis of null(G_bᵀ), λ the
torques that fight each other without moving the body).  In toppra's canonical variables
(u = s̈, x = ṡ²) the torques are linear in (u, x, λ), and so is traction,
|τ_i − τ_rr,i − J_i·u̇_i| ≤ μ N_i r_i cos β_i with u̇ = G_b ξ u + G_b ξ′ x.

The torque-speed line is linear in the wheel speed u_i = (G_b ξ)_i·ṡ = (G_b ξ)_i·√x, not in x:
each motor row reads τ_i ≤ P + S·√x (or τ_i ≥ …) with a constant current-limit row beside it.
That cannot be one of toppra's linear constraints exactly, so each √x is replaced by its tangent
at the previous iteration's x̄, √x ≈ (x + x̄)/(2√x̄), and the plan is iterated until ṡ stops
changing (at most ``iterations`` times).  Where S < 0 (the line falls with speed: the driving
torque of a wheel turning forward) the tangent row is conservative for every x, since P + S√x is
convex in x; where S > 0 (the braking reserve that grows with speed) the tangent slightly
over-estimates away from x̄.  At the fixed point x = x̄ both are exact at every grid point.  The
rows are written in toppra's first-order interpolation form (each holds at both ends of every
interval) and the bounds are tightened by ``margin`` (a fraction of each wheel's stall torque
and traction) so that they also hold between grid points; the result is checked on a ``sample``
grid (1 ms by default) against the exact torque-speed curves, and the grid is refined when a
wheel is found above them.

For four wheels the one fighting torque λ is eliminated exactly (Fourier–Motzkin: every pair of
an upper and a lower bound on λ); for three wheels there is none; for five or more wheels λ = 0
(the least-norm torques P·W), a conservative restriction.  The bus voltage is the battery's
open-circuit voltage (no sag) and only a stator current limit (or none) is modelled here: a
supply current limit is refused.  The trajectory is a :class:`omnikin.planning.Trajectory`, a
target for :func:`omnikin.simulate`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from ..errors import SimulationError
from .drivetrain import Drivetrain
from .dynamics import coriolis, mass_matrix

__all__ = ["PathMove", "com_acceleration", "path_move", "wheel_rows"]

_REFINEMENTS = 3
_DEFAULT_POINTS = 2000  # grid points by default (600 costs ~1 % in duration on a figure-8)
_SPEED_CAP = 2.0  # wheel speeds are capped at this multiple of the free speed
_X_FLOOR = 1e-9  # tangent points below this fraction of the speed bound are raised to it


@dataclass(frozen=True, eq=False)
class PathMove:
    """A time-optimal move along a path under the motors and traction.

    Attributes
    ----------
    trajectory : Trajectory
        The timed path (a target for :func:`omnikin.simulate`).
    duration : float
        Time from rest to rest [s].
    iterations : int
        Linearisation rounds of the last grid.
    durations : ndarray
        The duration after each round [s] (it converges from above).
    time, path_position, path_speed : ndarray
        The check grid (every ``sample`` s): t [s], s [m], ṡ [m/s], shape (K,).
    wheel_torques, torque_low, torque_high, contact_forces : ndarray
        (K, n) [N·m, N·m, N·m, N]: the torques of the plan and the wheels' exact ranges there,
        and the magnitude of each contact force.
    traction : ndarray
        μ·N_i [N] on the check grid, shape (K, n): the static share, less the load transfer of
        the centre of mass's acceleration when the drivetrain has a ``com_height``.
    """

    trajectory: object
    duration: float
    iterations: int
    durations: np.ndarray
    time: np.ndarray
    path_position: np.ndarray
    path_speed: np.ndarray
    wheel_torques: np.ndarray
    torque_low: np.ndarray
    torque_high: np.ndarray
    contact_forces: np.ndarray
    traction: np.ndarray

    def __repr__(self) -> str:
        return (
            f"PathMove({self.duration:.4g} s, {self.iterations} rounds, "
            f"{self.time.size} checked samples)"
        )


def _split(dt: Drivetrain):
    gb = dt.robot.body_jacobian
    n = gb.shape[0]
    p = gb @ np.linalg.inv(gb.T @ gb)
    z = np.linalg.svd(gb.T)[2][3:].T if n > 3 else np.zeros((n, 0))
    if z.shape[1] > 1:
        z = np.zeros((n, 0))  # five or more wheels: least-norm torques (module docstring)
    return gb, p, z


def _motor(dt: Drivetrain):
    m = dt.motor
    gain = dt.efficiency * dt.gearing * dt.motors_per_wheel * m.k_t
    return m, gain, dt.battery.voltage


def wheel_rows(dt: Drivetrain, xi, dxi, margin: float = 0.0):
    """The constraints of every wheel at path points with twist ξ and ξ′, shapes (K, 3).

    Each row r reads  A_r·s̈ + B_r·ṡ² + S_r·ṡ + C_r·λ + D_r ≤ 0  (λ the fighting torque, empty
    for three wheels); rows per wheel: the driving line, the current limit (if any), the braking
    line, the braking limit, traction forward and backward.

    Parameters
    ----------
    dt : Drivetrain
    xi, dxi : ndarray
        (K, 3) body twists per unit ṡ and their s-derivatives.
    margin : float
        Fraction of each wheel's stall torque / traction torque by which the bounds are tightened.

    Returns
    -------
    tuple of ndarray
        A, B, S, D of shape (K, R) and C of shape (K, R, n − 3) (or (K, R, 0)).

    Raises
    ------
    SimulationError
        A supply current limit (not covered here).

    Examples
    --------
    >>> from omnikin import presets
    >>> from omnikin.motors import DCMotor, Drivetrain
    >>> dt = Drivetrain(presets.three_omni(radius=0.05, l=0.2), DCMotor.from_name("neo"),
    ...                 mass=10.0, gearing=10.0)
    >>> a, b, s, c, d = wheel_rows(dt, [[1.0, 0, 0]], [[0.0, 0, 0]])
    >>> a.shape, c.shape  # 4 rows per wheel: driving and braking lines, traction both ways
    ((1, 12), (1, 12, 0))
    >>> import dataclasses
    >>> limited = dataclasses.replace(dt, current_limit=40.0)  # + the current limit both ways
    >>> wheel_rows(limited, [[1.0, 0, 0]], [[0.0, 0, 0]])[0].shape
    (1, 18)
    """
    if dt.current_limit is not None and dt.current_limit_kind != "stator":
        raise SimulationError(
            "time-optimal paths model a stator current limit (or none); a supply "
            "current limit is not covered"
        )
    xi = np.atleast_2d(np.asarray(xi, dtype=float))
    dxi = np.atleast_2d(np.asarray(dxi, dtype=float))
    gb, p, z = _split(dt)
    n = gb.shape[0]
    mm = mass_matrix(dt)
    m, gain, v0 = _motor(dt)
    aw = xi @ gb.T  # (K, n) wheel speed per unit ṡ
    bw = dxi @ gb.T
    sg = np.sign(aw)
    rr = dt.rolling_torque * sg
    a_t = (xi @ mm.T) @ p.T  # ∂τ/∂s̈
    b_t = (dxi @ mm.T + coriolis(dt, xi)) @ p.T  # ∂τ/∂ṡ²
    c_t = (rr @ gb) @ p.T
    k = xi.shape[0]
    stall = gain * v0 / m.R
    slope = -gain * dt.gearing / (m.k_v * m.R) * aw  # ∂(line torque)/∂ṡ, (K, n)
    f = m.free_current
    rows_a, rows_b, rows_s, rows_d, rows_c = [], [], [], [], []
    zz = np.broadcast_to(z, (k, n, z.shape[1]))

    def add(sign, const, s_coef, tau_a=a_t, tau_b=b_t, tau_c=c_t, extra_b=0.0):
        # sign·τ_i − (const + s_coef·ṡ) ≤ 0 with τ = tau_a u + tau_b x + tau_c + Z λ
        rows_a.append(sign * tau_a)
        rows_b.append(sign * tau_b + extra_b)
        rows_s.append(-s_coef)
        rows_d.append(sign * tau_c - const)
        rows_c.append(sign * zz)

    tight = margin * stall
    moving = aw != 0.0
    # driving line τ ≤ gain·((V − G u/k_v)/R − f·sgn u); at rest gain·max(min(V/R, I) − f, 0)
    hi_rest = gain * max(min(v0 / m.R, dt.current_limit or np.inf) - f, 0.0)
    add(
        1.0,
        np.where(moving, gain * (v0 / m.R - f * sg), hi_rest) - tight,
        np.where(moving, slope, 0.0),
    )
    lo_rest = gain * min(max(-v0 / m.R, -(dt.current_limit or np.inf)) + f, 0.0)
    add(
        -1.0,
        -np.where(moving, gain * (-v0 / m.R - f * sg), lo_rest) - tight,
        np.where(moving, -slope, 0.0),
    )
    if dt.current_limit is not None:
        lim = dt.current_limit
        add(1.0, np.where(moving, gain * (lim - f * sg), hi_rest) - tight, np.zeros((k, n)))
        add(-1.0, -np.where(moving, gain * (-lim - f * sg), lo_rest) - tight, np.zeros((k, n)))
    # traction |τ − τ_rr − J (a u + b x)| ≤ μ r cos β · N(a_com), with the load transfer of
    # the centre of mass's acceleration a_com = A_c·s̈ + B_c·ṡ² (linear, centripetal included)
    t_max = dt.traction_torque * (1.0 - margin)
    j = dt.wheel_inertia
    qa, qb = _transfer_rows(dt, xi, dxi, margin)
    for sign in (1.0, -1.0):
        add(
            sign,
            np.broadcast_to(t_max, (k, n)) + sign * rr,
            np.zeros((k, n)),
            tau_a=a_t - j * aw + sign * qa,
            tau_b=b_t - j * bw + sign * qb,
        )
    return (
        np.concatenate(rows_a, axis=1),
        np.concatenate(rows_b, axis=1),
        np.concatenate(rows_s, axis=1),
        np.concatenate(rows_c, axis=1),
        np.concatenate(rows_d, axis=1),
    )


def com_acceleration(dt: Drivetrain, xi, dxi):
    """(A_c, B_c), shapes (K, 2): the centre of mass's acceleration in the body frame along the
    path is A_c·s̈ + B_c·ṡ² (v̇ + ω×v + ω̇×c − ω²c with v = ξ ṡ, ω = ξ_3 ṡ).

    Parameters
    ----------
    dt : Drivetrain
    xi, dxi : ndarray
        (K, 3) body twists per unit ṡ and their s-derivatives.

    Returns
    -------
    tuple of ndarray

    Examples
    --------
    >>> from omnikin import presets
    >>> from omnikin.motors import DCMotor, Drivetrain
    >>> dt = Drivetrain(presets.three_omni(), DCMotor.from_name("neo"), mass=10.0)
    >>> a, b = com_acceleration(dt, [[1.0, 0, 0.5]], [[0.0, 0, 0]])   # arc of radius 2 m
    >>> b.tolist()                                                     # v²/R to the left
    [[0.0, 0.5]]
    """
    xi = np.atleast_2d(np.asarray(xi, dtype=float))
    dxi = np.atleast_2d(np.asarray(dxi, dtype=float))
    cx, cy = dt.com_offset
    w, dw = xi[:, 2], dxi[:, 2]
    a = np.column_stack([xi[:, 0] - w * cy, xi[:, 1] + w * cx])
    b = np.column_stack(
        [
            dxi[:, 0] - w * xi[:, 1] - dw * cy - w * w * cx,
            dxi[:, 1] + w * xi[:, 0] + dw * cx - w * w * cy,
        ]
    )
    return a, b


def _transfer_rows(dt, xi, dxi, margin):
    """The traction bound's fall μ r cos β·(K m h)·a_com as (coefficient of s̈, of ṡ²), (K, n)."""
    n = dt.robot.n_wheels
    if dt.com_height <= 0:
        z = np.zeros((np.atleast_2d(xi).shape[0], n))
        return z, z
    a, b = com_acceleration(dt, xi, dxi)
    cb = np.cos([w.beta for w in dt.robot.wheels])
    scale = dt.mu * dt.robot.radii * cb * (1.0 - margin)
    lt = dt.load_transfer  # (n, 2)
    return (a @ lt.T) * scale, (b @ lt.T) * scale


def _eliminate(a, b, d, c):
    """Fourier–Motzkin elimination of one λ from rows a·u + b·x + c·λ + d ≤ 0, (K, R)."""
    if c.shape[2] == 0:
        return a, b, d
    g = c[0, :, 0]
    pos, neg, zero = g > 1e-12, g < -1e-12, np.abs(g) <= 1e-12
    cg = c[:, :, 0]
    out_a, out_b, out_d = [a[:, zero]], [b[:, zero]], [d[:, zero]]
    ip, ineg = np.flatnonzero(pos), np.flatnonzero(neg)
    wp = 1.0 / cg[:, ip]  # (K, P)
    wn = -1.0 / cg[:, ineg]  # (K, Q)
    for arr, out in ((a, out_a), (b, out_b), (d, out_d)):
        comb = arr[:, ip, None] * wp[:, :, None] + arr[:, None, ineg] * wn[:, None, :]
        out.append(comb.reshape(arr.shape[0], -1))
    return (np.concatenate(out_a, 1), np.concatenate(out_b, 1), np.concatenate(out_d, 1))


def _linear_rows(dt, xi, dxi, xbar, xmax, margin):
    """(a, b, d) of rows a·s̈ + b·ṡ² + d ≤ 0 with each S·√x replaced by its tangent at x̄."""
    a, b, s, c, d = wheel_rows(dt, xi, dxi, margin)
    xb = np.maximum(xbar, _X_FLOOR * np.where(np.isfinite(xmax), xmax, 1.0))[:, None]
    root = np.sqrt(xb)
    b = b + s / (2.0 * root)
    d = d + s * root / 2.0
    return _eliminate(a, b, d, c)


def _toppra_arrays(dt, path, grid, xbar, xmax, margin):
    from ..planning.solver import path_twists

    _, xi, dxi = path_twists(path, grid)
    eps = 1e-9 * max(path.length, 1.0)
    left = np.maximum(grid[1:] - eps, grid[:-1])
    _, xil, dxil = path_twists(path, left)
    a0, b0, d0 = _linear_rows(dt, xi, dxi, xbar, xmax, margin)
    a1, b1, d1 = _linear_rows(dt, xil, dxil, xbar[1:], xmax[1:], margin)
    delta = np.diff(grid)[:, None]
    r = a0.shape[1]
    a_i = np.zeros((grid.size, 2 * r))
    b_i = np.zeros_like(a_i)
    c_i = np.zeros_like(a_i)
    a_i[:, :r], b_i[:, :r], c_i[:, :r] = a0, b0, d0
    a_i[:-1, r:] = a1 + 2.0 * delta * b1
    b_i[:-1, r:] = b1
    c_i[:-1, r:] = d1
    a_i[-1, r:], b_i[-1, r:], c_i[-1, r:] = a0[-1], b0[-1], d0[-1]
    f = np.eye(2 * r)
    return a_i, b_i, c_i, f, np.zeros(2 * r), None, None


def _torques_at(dt, xi, dxi, sdd, x):
    """The plan's wheel torques at samples: unique for three wheels; for four the middle of
    the fighting torque's feasible interval; for more the least-norm torques."""
    gb, p, z = _split(dt)
    mm = mass_matrix(dt)
    rr = dt.rolling_torque * np.sign(xi @ gb.T)
    w = (xi @ mm.T) * sdd[:, None] + (dxi @ mm.T + coriolis(dt, xi)) * x[:, None] + rr @ gb
    tau = w @ p.T
    if z.shape[1] == 1:
        a, b, s, c, d = wheel_rows(dt, xi, dxi, 0.0)
        rest = a * sdd[:, None] + b * x[:, None] + s * np.sqrt(x)[:, None] + d
        g = c[:, :, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = -rest / g
        hi = np.min(np.where(g > 1e-12, bound, np.inf), axis=1)
        lo = np.max(np.where(g < -1e-12, bound, -np.inf), axis=1)
        lam = np.where(np.isfinite(hi) & np.isfinite(lo), 0.5 * (hi + lo), 0.0)
        tau = tau + lam[:, None] * z[:, 0]
    return tau


def path_move(
    dt: Drivetrain,
    poses,
    *,
    heading: str | None = None,
    grid_points: int | None = None,
    iterations: int = 25,
    margin: float = 1e-3,
    sample: float = 1e-3,
) -> PathMove:
    """The time-optimal move through world ``poses`` from rest to rest under every wheel's
    torque-speed line, current limit and traction (module docstring).

    Parameters
    ----------
    dt : Drivetrain
    poses : array_like
        (M, 3) world poses (x, y, θ) or (M, 2) points, as for
        :func:`omnikin.time_optimal_trajectory`.
    heading : str or None
        ``"poses"`` or ``"tangent"`` (:func:`omnikin.planning.path.pose_path`).
    grid_points : int or None
        Points of the path discretisation (default 2000, refined up to three times when a
        wheel is found beyond its limits between grid points).
    iterations : int
        Most linearisation rounds per grid (stops when ṡ changes by < 1e-9 relative).
    margin : float
        Fraction of stall torque and traction kept in reserve for the between-grid variation.
    sample : float
        Step of the check grid and of the trajectory's samples [s].

    Returns
    -------
    PathMove

    Raises
    ------
    SimulationError
        Bad poses, a supply current limit, a path the drivetrain cannot follow, or a plan
        still above a torque curve after refining the grid.
    MissingDependencyError
        toppra or scipy is not installed.

    Examples
    --------
    >>> from omnikin import presets
    >>> from omnikin.motors import DCMotor, Drivetrain
    >>> dt = Drivetrain(presets.four_mecanum(l1=0.26, l2=0.28, radius=0.0762),
    ...                 DCMotor.from_name("kraken-x60"), mass=55.0, gearing=6.75,
    ...                 current_limit=60.0, mu=1.1)
    >>> move = path_move(dt, [[0, 0, 0], [2, 1, 0], [4, 0, 0]])
    >>> 1.5 < move.duration < 3.0
    True
    """
    from ..planning.path import pose_path
    from ..planning.solver import (
        check_grid_points,
        conservative_speed_bound,
        default_grid,
        run_toppra,
        time_grid_of,
    )
    from ..planning.trajectory import Trajectory

    if not isinstance(dt, Drivetrain):
        raise SimulationError(f"dt = {type(dt).__name__}: must be an omnikin.motors.Drivetrain")
    if not (isinstance(iterations, int) and 1 <= iterations <= 200):
        raise SimulationError(f"iterations = {iterations!r}: must be an integer from 1 to 200")
    if not (0.0 <= float(margin) < 0.5):
        raise SimulationError(f"margin = {margin!r}: must be in [0, 0.5)")
    if not (0.0 < float(sample) <= 1.0):
        raise SimulationError(f"sample = {sample!r}: must be in (0, 1] [s]")
    wheel_rows(dt, np.zeros((1, 3)), np.zeros((1, 3)))  # refuses a supply limit early
    robot = dt.robot
    points = check_grid_points(grid_points)
    path = pose_path(poses, heading=heading, length_scale=max(robot.characteristic_length, 1e-3))
    gb = robot.body_jacobian
    free = dt.wheel_free_speed
    if not np.all(free > 0):
        raise SimulationError("the motors cannot turn the wheels at this battery voltage")
    n_points = _DEFAULT_POINTS if points is None else points
    worst = np.inf
    for _attempt in range(_REFINEMENTS + 1):
        grid = default_grid(path.knots, n_points)
        # no wheel above twice its free speed (only braking could hold it there); the torque
        # rows themselves keep the wheels below their free speed wherever they drive
        xmax = conservative_speed_bound(gb, _SPEED_CAP * free, path, grid)
        # the first tangents at half the free speed: at rest they leave the driving line at
        # 3/4 of its stall torque (the tangent of √x at x̄ is (x + x̄)/(2√x̄))
        x_free = conservative_speed_bound(gb, free, path, grid)
        xbar = 0.25 * np.where(np.isfinite(x_free), x_free, 1.0)
        sd_prev = None
        durations = []
        rounds = 0
        for _round in range(iterations):
            rounds += 1
            arrays = _toppra_arrays(dt, path, grid, xbar, xmax, margin)
            sd = run_toppra(path, grid, xmax, arrays, "wheel")
            durations.append(float(time_grid_of(grid, sd)[-1]))
            if sd_prev is not None and np.max(np.abs(sd - sd_prev)) <= 1e-9 * np.max(sd):
                break
            sd_prev = sd
            xbar = sd * sd
        tg = time_grid_of(grid, sd)
        traj = Trajectory.from_profile(robot, path, grid, sd, tg, free, None, sample)
        check = _check(dt, traj, sample)
        worst = check[-1]
        if worst <= 1e-9:
            t, s, v, tau, lo, hi, force, traction = check[:-1]
            return PathMove(
                traj,
                traj.duration,
                rounds,
                readonly(np.array(durations)),
                readonly(t),
                readonly(s),
                readonly(v),
                readonly(tau),
                readonly(lo),
                readonly(hi),
                readonly(force),
                readonly(traction),
            )
        n_points = 2 * (grid.size - 1)
    raise SimulationError(
        f"could not time this path within the motor and traction limits (after refining the "
        f"grid to {grid.size} points a wheel is {worst:.3g} of its stall torque beyond them)"
    )


def _check(dt, traj, sample):
    """Samples every ``sample`` s: (t, s, ṡ, τ, τ_low, τ_high, |f|, worst excess) where the
    excess is the largest violation of a torque curve or of traction, over the stall torque."""
    from ..planning.solver import path_twists

    tg = traj.grid_times
    t = np.arange(0.0, tg[-1], sample)
    t = np.append(t, tg[-1])
    s, sd, sdd = traj._profile(t)
    # at a grid time take the interval that starts there (the profile's own convention)
    _, xi, dxi = path_twists(traj.path, s)
    x = sd * sd
    tau = _torques_at(dt, xi, dxi, sdd, x)
    gb = dt.robot.body_jacobian
    u = (xi @ gb.T) * sd[:, None]
    # at rest (the two ends) a wheel's friction acts against the way it is about to turn
    bounds = dt.torque_bounds((xi @ gb.T) * np.maximum(sd, 1e-300)[:, None], dt.battery.voltage)
    du = (xi @ gb.T) * sdd[:, None] + (dxi @ gb.T) * x[:, None]
    w = tau - dt.rolling_torque * np.sign(u) - dt.wheel_inertia * du
    cb = np.cos([wh.beta for wh in dt.robot.wheels])
    force = np.abs(w) / (dt.robot.radii * cb)
    ca, cb_ = com_acceleration(dt, xi, dxi)
    traction = dt.mu * dt.normal_forces_at(ca * sdd[:, None] + cb_ * x[:, None])  # (K, n)
    _, gain, v0 = _motor(dt)
    stall = gain * v0 / dt.motor.R
    excess = max(
        float(np.max(tau - bounds.high)),
        float(np.max(bounds.low - tau)),
        float(np.max((force - traction) * dt.robot.radii * cb)),
    )
    return t, s, sd, tau, bounds.low, bounds.high, force, traction, excess / stall
