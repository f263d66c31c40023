r"""Model-predictive control under hard wheel speed and acceleration limits (OSQP).

At every sample t_k the controller solves one quadratic program over the next N steps of the
target, x*_{k+1} … x*_{k+N} (read ahead with ``target.evaluate``,
:data:`~omnikin.control.read_ahead.BLOCK` steps beyond the horizon at once, and kept while the
steps keep to that time grid: :mod:`omnikin.control.read_ahead`), on the kinematic model of
Eq.28 linearised about predicted headings θ̄_j (the previous solution shifted by one step; the
current heading for j = 0).  Its variables are the displacements δ_j = x_{k+j} − x_k from the
pose now (j = 1 … N) and the scaled wheel speeds v_j = u_j / σ (j = 0 … N − 1):

.. math::

    \min_{\delta, v}\; \sum_{j=1}^{N} e_j^T Q\, e_j
        + \sigma^2 \sum_{j=0}^{N-1} v_j^T R\, v_j + (v_j - v_{j-1})^T S\, (v_j - v_{j-1}),
    \qquad e_j = \delta_j - (x^*_{k+j} - x_k)

subject to

    δ_{j+1} = δ_j + dt·σ·M(θ̄_j)·v_j,  j = 0 … N − 1,   M(θ) = diag(R(θ), 1)·G_b†   (δ_0 = 0)
    σ·v_0 ∈ B_k                   (the box of both limits from u_{k−1}: capacity.wheel_bounds)
    |σ·v_j| ≤ L,                  j = 1 … N − 1   (wheel-speed limit, per wheel — hard)
    |σ·(v_j − v_{j−1})| ≤ a_max·dt, j = 1 … N − 1   (acceleration limit — hard)

with v_{−1} = u_{k−1}/σ (the previous command), Q = diag(q_p, q_p, q_θ), R = r·I, S = s·I, and
the command u_k = σ·v_0.  This is the QP on poses x_j and wheel speeds u_j written in other
units: σ = 1 / max |(G_b†)_{xy}| [rad/s] is the wheel speed of about 1 m/s, so v is in m/s and δ
in m, and the target enters relative to the pose.  OSQP's tolerances are then an accuracy in
those units, the same anywhere on the floor (with x_j and u_j in rad/s the relative tolerance
grew with the target's distance from the origin: the tracking error varied 2.5× with OSQP's
settings, and the same problem 50 m away gave other commands).  Tracking is a soft cost and the only hard constraints are on the
inputs, which v_j = v_{−1} always satisfies: the QP is feasible for every target, reachable or
not (an infeasible target is tracked as well as the wheels allow).  The heading reference is
unwrapped next to the current heading, so the robot turns the short way.

The QP (3N + nN variables, 3N + 2nN − n constraints) is set up once in
:meth:`MPCController.start` and kept in the state; each step updates q, l, u and the
heading-dependent values of the constraint matrix (its sparsity pattern is fixed; OSQP
refactorises its KKT matrix once per step for them), and warm-starts OSQP from the previous
primal and dual solution shifted by one step, the last step repeated.  OSQP is given half the
cost above, and its duals of the dynamics rows are then −Σ_{i>j} Q e_i, so each shifted one
also gets the new last step's term; the dual of v_0's box B_k is the sum of the old duals of
v_1's speed and rate rows (B_k is those two constraints, now on v_0).  The first step starts
from holding u_{k−1}.  OSQP stops on its primal and dual residuals (``tolerance``, checked
every 10 iterations; its duality-gap test is off: it added iterations and no accuracy here),
adapts ρ every 50 iterations, and stops at ``max_iter`` iterations or, if given, after
``time_limit`` seconds.

Each step's flag: 0 solved; 3 (``LIMITED``) solved, but the command is on a wheel limit and the
predicted pose misses the target (an unreachable target, reported per step); 1 not solved to
tolerance (OSQP "solved inaccurate", its iteration limit or its time limit) — the solution
reached is used; 2 solver failure or a non-finite solution — the fallback command decelerates
every wheel as fast as the acceleration limit allows (direction kept), or stops if there is
none.  In every case the command is finally clipped wheel by wheel onto the box of both limits
(:func:`omnikin.control.capacity.wheel_bounds`), so no limit is ever exceeded.

On a swerve robot (its :class:`~omnikin.kinematics.swerve_command.SwerveCommandModel`: u is
(u_x, u_y) per module) the speed and acceleration limits are discs per module, and the rows
above act on T·v_j instead of v_j: T the facet normals of the 16-gon inscribed in each disc
(:mod:`omnikin.control.swerve_capacity`), bounds cos(π/16)·L and cos(π/16)·a_max·dt (at most
1.9 % of the limit given up, between the polygon's vertices); the final clip is
:func:`~omnikin.control.swerve_capacity.guard` onto the exact discs.  With ``steering=True`` and
modules with a steering rate limit ρ_i, the QP also keeps each module's command at step j
within ρ_i·dt·(j + 1) of the angle a_i the module points at now (the loop reads it:
:attr:`~omnikin.control.ControlStep.module_angles`), on the side (a_i or a_i + π) of the
previous solution, within a slack δ = ``steering_slack``·L: two rows per module and step,
W_j·σ·v_j ≥ −δ (:func:`~omnikin.control.swerve_capacity.steering_rows`), a convex cone that
holds 0 (the QP stays feasible).  Step 0's wedge is exact (the command sent is one the modules
can point at by the end of the step); the later ones are the angles reachable by then, an outer
bound.  Without it the steering is the plant's: it turns each module at its rate and the module
pushes only its aligned component meanwhile.

Requires the ``mpc`` extra: ``pip install "omnikin[mpc]"``.

Examples
--------
>>> import omnikin
>>> from omnikin.control.mpc import MPCController
>>> res = omnikin.simulate(omnikin.presets.four_mecanum(), MPCController(horizon=10),
...                        omnikin.StaticTarget((0.5, 0.2, 0.3)), (0.0, 0.0, 0.0),
...                        duration=2.0, dt=0.01, wheel_speed_limit=30.0,
...                        wheel_acceleration_limit=300.0)
>>> bool(abs(res.wheel_speeds).max() <= 30.0), bool((res.controller_flags != 2).all())
(True, True)
>>> bool(abs(res.error[-1]).max() < 1e-2)
True
"""

from __future__ import annotations

import math
import signal
from dataclasses import dataclass

import numpy as np

from .._checks import flag, number, show
from ..errors import SimulationError
from .capacity import clip_to_bounds, wheel_bounds
from .controller import ControlOutput, ControlStep
from .read_ahead import target_poses
from .swerve_capacity import guard, polygon_bounds, polygon_rows, steering_rows, wedge_slack
from .swerve_capacity import shrink as swerve_shrink

__all__ = ["MPCController", "MPCState", "MAX_HORIZON", "LIMITED"]

#: The step flag of a solved step whose command sits on a wheel limit while the predicted pose
#: misses the target by more than ``tracking_tolerance``: the target is not trackable there.
LIMITED = 3

#: The longest horizon accepted [steps].
MAX_HORIZON = 500
#: The OSQP settings besides the tolerances, the iteration and the time limit (module docs).
_OSQP_SETTINGS = {
    "verbose": False,
    "warm_starting": True,
    "polishing": False,
    "check_termination": 10,
    "check_dualgap": False,
    "adaptive_rho": True,
    "adaptive_rho_interval": 50,
}


#: OSQP's status of a solve interrupted by SIGINT (``osqp.constant("OSQP_SIGINT")``).
_OSQP_SIGINT = 10


def _limit_rows(robot):
    """The rows T the limits act on: None (the wheels themselves) or, for a swerve robot, the
    polygon rows of :mod:`omnikin.control.swerve_capacity`."""
    from ..kinematics.swerve_command import SwerveCommandModel

    if isinstance(robot, SwerveCommandModel):
        return polygon_rows(robot.swerve.n_modules)
    return None


def _row_pairs(w) -> np.ndarray:
    """The two non-zeros of each row of a block-diagonal wedge matrix W (2n, 2n): row r's
    entries in its module's columns 2⌊r/2⌋, 2⌊r/2⌋ + 1, shape (2n, 2)."""
    r = np.arange(w.shape[0])
    first = r - r % 2
    return np.stack([w[r, first], w[r, first + 1]], axis=1)


def _osqp():
    try:
        import osqp
    except ImportError:
        raise SimulationError(
            'MPCController needs the OSQP solver: pip install "omnikin[mpc]"'
        ) from None
    return osqp


class MPCState:
    """The controller's memory: the OSQP problem (set up once), the constant parts of the QP, the
    previous solution (for the warm start and the predicted headings) and counters.

    Attributes
    ----------
    solver : osqp.OSQP
        The one problem object of the run (never rebuilt).
    scale : float
        σ [rad/s]: u_j = σ·v_j (module documentation).
    setups : int
        How many times a QP was set up (1 for a run).
    solves, iterations : int
        Steps solved and OSQP iterations summed over them.
    last_iterations : int
        OSQP's iterations at the last step.
    last_status : str
        OSQP's status at the last step.
    z, y, pose : numpy.ndarray or None
        The last solution (δ, v), its dual and the pose it was solved from (``None`` before the
        first step and after a failed one).
    rows : numpy.ndarray or None
        T, the rows the limits act on: ``None`` for wheels, a swerve robot's polygon rows
        (:func:`omnikin.control.swerve_capacity.polygon_rows`).
    block : tuple or None
        The target read ahead (:func:`omnikin.control.read_ahead.target_poses`): step index k,
        t_k, dt, the poses at t_k + dt … t_k + (N + BLOCK)·dt, and 1 (the first at step k + 1).
    """

    def __init__(self, solver, a_data, dyn_pos, f_xy, f_th, n, horizon, dt, scale):
        self.solver = solver
        self.a_data = a_data
        self.dyn_pos = dyn_pos
        self.f_xy = f_xy
        self.f_th = f_th
        self.n = n
        self.horizon = horizon
        self.dt = dt
        self.scale = scale
        # the rows T the limits act on (None: the wheels; swerve: polygons)
        self.rows: np.ndarray | None = None
        self.nq = n  # rows of T
        self.m_rows = 3 * horizon + (2 * horizon - 1) * n  # rows of A
        # the steering wedges' places in A's data (None: no wedges) and the modules' rates
        self.wedge_pos: np.ndarray | None = None
        self.rates: np.ndarray | None = None
        self.z: np.ndarray | None = None
        self.y: np.ndarray | None = None
        self.pose: np.ndarray | None = None
        self.block: tuple | None = None
        self.setups = 1
        self.solves = 0
        self.iterations = 0
        self.last_iterations = 0
        self.last_status = ""


@dataclass(frozen=True)
class MPCController:
    """Receding-horizon QP under hard wheel limits (see the module documentation).

    Parameters
    ----------
    horizon : int
        N, steps looked ahead (1 … 500; default 20).
    position_weight, heading_weight : float
        q_p [1/m²], q_θ [1/rad²] > 0 (defaults 100 and 10).
    wheel_weight, rate_weight : float
        r, s > 0 [s²/rad²] on the wheel speeds and their change per step (defaults 1e-6, 1e-5).
    max_iter : int
        OSQP's iteration limit per step (default 500); a step that reaches it is flagged 1.
    tolerance : float
        OSQP's absolute and relative tolerance (default 1e-4), on the scaled QP.
    tracking_tolerance : float
        > 0 [m]: a solved step is flagged ``LIMITED`` (3) when its command is on a wheel limit and
        the pose predicted one step ahead misses the target by more than this (default 0.02 m).
    wrap_heading : bool
        Turn the short way to the target heading (default ``True``).
    time_limit : float or None
        > 0 [s]: OSQP's wall-time limit per step, a real-time guard (default ``None``: none, so
        that a run does not depend on the machine's load).  A step stopped by it is flagged 1; its
        command is the iterate reached, clipped onto the limits like every command.  OSQP counts
        its update (the refactorisation) and solve in it, and its setup at the first step; the
        rest of the step (building the update, reading the target ahead every
        :data:`~omnikin.control.read_ahead.BLOCK` steps; ~0.1 ms) comes on top.
    warm_start : bool
        Start each solve from the previous primal and dual solution shifted by one step
        (default ``True``); ``False`` starts every solve from zero (slower; the same solution
        to the tolerance).
    steering : bool
        On a swerve robot with steering rate limits, plan with each module's steering wedge
        (module documentation; default ``False``).  On the example swerve robots
        (``benchmarks/bench_swerve_control.py``, docs/swerve.md) it cuts the commanded
        misalignment beyond the modules' reach 5–20× at about the same tracking (position RMS
        0.86–1.02×, once 1.7×), for 1.3–2.0× the time per step.
    steering_slack : float
        δ as a fraction of the wheel-speed limit (default 0.02), in (0, 1]: how far beyond its
        wedge a module's command may go (a module at rest can start turning with it).

    Examples
    --------
    >>> import omnikin
    >>> res = omnikin.simulate(omnikin.presets.four_mecanum(), MPCController(horizon=10),
    ...                        (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 2.0, 0.01,
    ...                        wheel_speed_limit=30.0, wheel_acceleration_limit=600.0)
    >>> bool(abs(res.wheel_speeds).max() <= 30.0 + 1e-9)
    True
    """

    horizon: int = 20
    position_weight: float = 100.0
    heading_weight: float = 10.0
    wheel_weight: float = 1e-6
    rate_weight: float = 1e-5
    max_iter: int = 500
    tolerance: float = 1e-4
    tracking_tolerance: float = 0.02
    wrap_heading: bool = True
    time_limit: float | None = None
    warm_start: bool = True
    steering: bool = False
    steering_slack: float = 0.02

    def __post_init__(self) -> None:
        h = self.horizon
        if isinstance(h, bool) or not isinstance(h, (int, np.integer)):
            raise SimulationError(f"horizon = {show(h)}: must be a whole number of steps")
        if not 1 <= h <= MAX_HORIZON:
            raise SimulationError(f"horizon = {h}: must be >= 1 and <= {MAX_HORIZON} steps")
        object.__setattr__(self, "horizon", int(h))
        for key in (
            "position_weight",
            "heading_weight",
            "wheel_weight",
            "rate_weight",
            "tolerance",
            "tracking_tolerance",
        ):
            object.__setattr__(self, key, number(key, getattr(self, key), low=0.0))
        m = self.max_iter
        if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or not 1 <= m <= 10**6:
            raise SimulationError(f"max_iter = {show(m)}: must be a whole number >= 1 and <= 1e6")
        object.__setattr__(self, "max_iter", int(m))
        if self.time_limit is not None:
            object.__setattr__(
                self,
                "time_limit",
                number("time_limit", self.time_limit, low=0.0, high=1e3, high_open=False),
            )
        object.__setattr__(self, "wrap_heading", flag("wrap_heading", self.wrap_heading))
        object.__setattr__(self, "warm_start", flag("warm_start", self.warm_start))
        object.__setattr__(self, "steering", flag("steering", self.steering))
        object.__setattr__(
            self,
            "steering_slack",
            number("steering_slack", self.steering_slack, low=0.0, high=1.0, high_open=False),
        )

    @property
    def name(self) -> str:
        return "MPC"

    # ------------------------------------------------------------------------ the QP
    def start(self, robot, dt: float) -> MPCState:
        """Set up the QP once (P, the pattern of A) and the OSQP problem object."""
        osqp = _osqp()
        from scipy import sparse

        n, N = robot.n_wheels, self.horizon
        nx, nu = 3 * N, n * N
        f = np.asarray(robot.body_pseudo_inverse, dtype=float)  # (3, n): twist = F u
        # the limits act on T·u: T = I (one row per wheel), or a swerve robot's polygon rows
        rows_t = _limit_rows(robot)
        nq = n if rows_t is None else rows_t.shape[0]
        t_mat = np.eye(n) if rows_t is None else rows_t
        t_nz = [(r, c, float(t_mat[r, c])) for r in range(nq) for c in range(n) if t_mat[r, c]]
        scale = 1.0 / float(np.max(np.abs(f[:2])))  # σ: u = σ v
        q = np.tile([self.position_weight, self.position_weight, self.heading_weight], N)
        d = sparse.eye(nu, format="csc") - sparse.eye(nu, k=-n, format="csc")
        p_v = scale**2 * (self.wheel_weight * sparse.eye(nu) + self.rate_weight * (d.T @ d))
        p_mat = sparse.block_diag([sparse.diags(q), p_v], format="csc")
        rows, cols, vals, dyn = [], [], [], []
        for j in range(N):  # dynamics: δ_{j+1} − δ_j − dt·σ·M_j·v_j = 0
            for r in range(3):
                rows.append(3 * j + r)
                cols.append(3 * j + r)
                vals.append(1.0)
                if j > 0:
                    rows.append(3 * j + r)
                    cols.append(3 * (j - 1) + r)
                    vals.append(-1.0)
                for i in range(n):
                    if r < 2:
                        dyn.append(len(vals))
                    rows.append(3 * j + r)
                    cols.append(nx + n * j + i)
                    vals.append(-dt * scale * f[r, i])
        nt = nq * N
        for j in range(N):  # |σ T v_j| ≤ L (j = 0: the box B_k)
            for r, c, v in t_nz:
                rows.append(nx + nq * j + r)
                cols.append(nx + n * j + c)
                vals.append(v)
        for j in range(1, N):  # |σ T (v_j − v_{j−1})| ≤ a·dt, j ≥ 1
            for r, c, v in t_nz:
                rows.append(nx + nt + nq * (j - 1) + r)
                cols.append(nx + n * j + c)
                vals.append(v)
                rows.append(nx + nt + nq * (j - 1) + r)
                cols.append(nx + n * (j - 1) + c)
                vals.append(-v)
        m_rows = nx + 2 * nt - nq
        wedge = []  # the steering wedges: two rows per module per step, values set each step
        if self._steers(robot):
            for j in range(N):
                for r in range(n):  # row 2i, 2i+1 act on u_ix, u_iy of module i
                    for c in (r - r % 2, r - r % 2 + 1):
                        wedge.append(len(vals))
                        rows.append(m_rows + n * j + r)
                        cols.append(nx + n * j + c)
                        vals.append(1.0)  # a placeholder (off until set): never a zero
            m_rows += nu
        rows, cols, vals = np.array(rows), np.array(cols), np.array(vals)
        order = np.lexsort((rows, cols))  # CSC order, explicit zeros kept
        inverse = np.empty_like(order)
        inverse[order] = np.arange(order.size)
        indptr = np.concatenate([[0], np.cumsum(np.bincount(cols, minlength=nx + nu))])
        a_data = vals[order].copy()
        a_mat = sparse.csc_matrix((a_data.copy(), rows[order], indptr), shape=(m_rows, nx + nu))
        solver = osqp.OSQP()
        lower = np.full(m_rows, -np.inf)
        upper = np.full(m_rows, np.inf)
        lower[:nx] = upper[:nx] = 0.0
        settings = dict(
            _OSQP_SETTINGS, eps_abs=self.tolerance, eps_rel=self.tolerance, max_iter=self.max_iter
        )
        if self.time_limit is not None:
            settings["time_limit"] = self.time_limit
        solver.setup(p_mat, np.zeros(nx + nu), a_mat, lower, upper, **settings)
        state = MPCState(solver, a_data, inverse[np.array(dyn)], f[:2], f[2], n, N, dt, scale)
        state.rows = rows_t
        state.nq = nq
        state.m_rows = m_rows
        if wedge:
            state.wedge_pos = inverse[np.array(wedge)]
            state.rates = np.asarray(robot.swerve.steering_rate_limits, dtype=float)
        return state

    def _steers(self, robot) -> bool:
        """Whether the QP has steering wedges: ``steering`` on, a swerve robot, a rate limit."""
        from ..kinematics.swerve_command import SwerveCommandModel

        return (
            self.steering
            and isinstance(robot, SwerveCommandModel)
            and bool(np.isfinite(robot.swerve.steering_rate_limits).any())
        )

    def _wedges(self, s: ControlStep, state: MPCState, p, v_next):
        """The wedge rows' values (each step's W_j, in the pattern's order) and their lower
        bounds (−δ/σ on, −inf off): module i at step j points within ρ_i·dt·(j + 1) of its
        angle now, on the side of v_next_j (the previous solution shifted), if the run gives
        the modules' angles."""
        n, N = state.n, state.horizon
        values = np.zeros((N, n, 2))
        lower = np.full(N * n, -np.inf)
        if s.module_angles is None:
            return values.reshape(-1), lower
        slack = wedge_slack(self.steering_slack, s, p) / state.scale
        accel = s.wheel_acceleration_limit
        rates = state.rates
        assert rates is not None  # set with wedge_pos
        for j in range(N):
            flip = None if accel is None else float(accel) * s.dt * (j + 1) * swerve_shrink()
            w, on = steering_rows(
                s.module_angles,
                rates * s.dt * (j + 1),
                None if v_next is None else v_next[j],
                p,
                flip,
            )
            if not on.any():
                break  # later steps reach further still
            # row r of module i acts on its two columns: the pattern keeps (u_ix, u_iy)
            values[j] = _row_pairs(w)
            lower[n * j : n * (j + 1)] = np.where(on, -slack, -np.inf)
        return values.reshape(-1), lower

    def step(self, s: ControlStep, state: MPCState) -> ControlOutput:
        """Update and solve the QP; u_k = σ·v_0 of its solution, clipped onto the limits."""
        n, N, dt, scale = state.n, state.horizon, s.dt, state.scale
        nx, nu = 3 * N, n * N
        p = np.asarray(s.previous_command, dtype=float)
        rows_t, nq = state.rows, state.nq
        nt = nq * N
        if rows_t is None:
            box_lo, box_hi = wheel_bounds(p, s.wheel_speed_limit, s.wheel_acceleration_limit, dt)
            shrink = 1.0
        else:
            box_lo, box_hi = polygon_bounds(
                rows_t, p, s.wheel_speed_limit, s.wheel_acceleration_limit, dt
            )
            shrink = swerve_shrink()
        x = np.asarray(s.pose, dtype=float)
        ahead, state.block = target_poses(s, state.block, 1, N)
        ref = ahead.copy()
        if self.wrap_heading:
            ref[:, 2] += 2.0 * math.pi * round((x[2] - float(s.reference[2])) / (2.0 * math.pi))
        ref -= x  # the target relative to the pose now
        z = state.z
        # predicted headings: the previous solution shifted by one step
        if z is not None:
            assert state.pose is not None  # set with z
            th = np.concatenate([[x[2]], state.pose[2] + z[5:nx:3]])
        else:
            th = np.full(N, x[2])
        c, sn = np.cos(th)[:, None], np.sin(th)[:, None]
        fx, fy = state.f_xy
        blocks = np.empty((N, 2, n))
        blocks[:, 0] = (-dt * scale) * (c * fx - sn * fy)
        blocks[:, 1] = (-dt * scale) * (sn * fx + c * fy)
        state.a_data[state.dyn_pos] = blocks.reshape(-1)
        qvec = np.zeros(nx + nu)
        weights = np.array([self.position_weight, self.position_weight, self.heading_weight])
        qvec[:nx] = -(ref * weights).reshape(-1)
        qvec[nx : nx + n] = -self.rate_weight * scale * p
        lim = (
            math.inf if s.wheel_speed_limit is None else float(s.wheel_speed_limit) * shrink / scale
        )
        step = (
            math.inf
            if s.wheel_acceleration_limit is None
            else float(s.wheel_acceleration_limit) * shrink * dt / scale
        )
        lower = np.concatenate([np.zeros(nx), np.full(nt, -lim), np.full(nt - nq, -step)])
        upper = np.concatenate([np.zeros(nx), np.full(nt, lim), np.full(nt - nq, step)])
        lower[nx : nx + nq], upper[nx : nx + nq] = box_lo / scale, box_hi / scale
        if state.wedge_pos is not None:
            v_next = None
            if z is not None:  # the previous solution's commands, shifted by one step
                v_next = np.concatenate([z[nx + n :], z[-n:]]).reshape(N, n)
            values, w_lower = self._wedges(s, state, p, v_next)
            state.a_data[state.wedge_pos] = values
            lower = np.concatenate([lower, w_lower])
            upper = np.concatenate([upper, np.full(nu, np.inf)])
        solver = state.solver
        solver.update(q=qvec, l=lower, u=upper, Ax=state.a_data)
        if not self.warm_start:
            solver.warm_start(x=np.zeros(nx + nu), y=np.zeros(state.m_rows))
        elif z is not None:  # shifted by one step, the last step repeated
            assert state.pose is not None and state.y is not None  # set with z
            moved = state.pose - x  # the last pose seen from this one
            moved[2] = math.remainder(moved[2], 2.0 * math.pi)
            d = z[:nx].reshape(N, 3) + moved
            d = np.concatenate([d[1:], d[-1:]])
            v = np.concatenate([z[nx + n :], z[-n:]])
            y = state.y
            # the dual of dynamics row j is −Σ_{i>j} Q e_i: shifted, each gains the new last
            # step's term
            tail = -weights * (d[-1] - ref[-1])
            y_dyn = np.concatenate([y[3:nx].reshape(N - 1, 3) + tail, tail[None]]).reshape(-1)
            if N > 1:  # v_1's rate row becomes part of v_0's box
                box = np.concatenate(
                    [
                        y[nx + nq : nx + 2 * nq] + y[nx + nt : nx + nt + nq],
                        y[nx + 2 * nq : nx + nt],
                        np.zeros(nq),
                    ]
                )
                ys = np.concatenate([y_dyn, box, y[nx + nt + nq : nx + 2 * nt - nq], np.zeros(nq)])
            else:
                ys = np.concatenate([y_dyn, np.zeros(nq)])
            if state.wedge_pos is not None:  # the wedges' duals, shifted by one step
                m0 = nx + 2 * nt - nq
                ys = np.concatenate([ys, y[m0 + n :], np.zeros(n)])
            solver.warm_start(x=np.concatenate([d.reshape(-1), v]), y=ys)
        else:  # first step: hold the previous command
            v0 = (np.clip(p, box_lo, box_hi) if rows_t is None else p) / scale
            drift = np.concatenate([-blocks[0] @ v0, [dt * scale * float(state.f_th @ v0)]])
            solver.warm_start(
                x=np.concatenate([np.outer(np.arange(1, N + 1), drift).reshape(-1), np.tile(v0, N)])
            )
        flag, u = 0, None
        try:
            res = solver.solve(raise_error=False)
            status, code = str(res.info.status), int(res.info.status_val)
            sol = np.array(res.x, dtype=float)
            dual = np.array(res.y, dtype=float)
            state.last_iterations = int(res.info.iter)
            state.iterations += state.last_iterations
        except Exception as exc:
            # no solution: empty arrays, which fail the shape checks below
            status, code, sol, dual = f"error: {exc}", -1, np.empty(0), np.empty(0)
        if code == _OSQP_SIGINT:
            # OSQP catches SIGINT while it solves (to stop the solve) and so swallows the
            # user's Ctrl-C: give it back to the program (its own handler is in place again)
            signal.raise_signal(signal.SIGINT)
        state.solves += 1
        state.last_status = status
        ok = (
            sol.shape == (nx + nu,)
            and bool(np.all(np.isfinite(sol)))
            and dual.shape == (state.m_rows,)
            and bool(np.all(np.isfinite(dual)))
        )
        if ok and code == 1:  # OSQP_SOLVED
            u = scale * sol[nx : nx + n]
        elif ok and code in (2, 7, 8):  # solved inaccurate, iteration or time limit
            flag, u = 1, scale * sol[nx : nx + n]
        else:
            flag = 2
        if u is None:  # fallback: brake within the acceleration limit
            state.z = state.y = state.pose = None
            u = self.fallback(p, s.wheel_acceleration_limit, dt, rows_t is not None)
        else:
            state.z, state.y, state.pose = sol, dual, x.copy()
        if rows_t is None:
            u = clip_to_bounds(u, box_lo, box_hi)
            y_u = u
        else:  # each module within both discs exactly (the QP's polygons are inside them)
            u = guard(u, p, s.wheel_speed_limit, s.wheel_acceleration_limit, dt)
            y_u = rows_t @ u
        if flag == 0:
            miss = math.hypot(sol[0] - ref[0, 0], sol[1] - ref[0, 1])  # δ_1 against x*_{k+1}
            near = 1e-3 * float(np.max(np.minimum(box_hi - box_lo, 1e6)))  # QP tolerance
            if miss > self.tracking_tolerance and (
                np.any(y_u <= box_lo + near) or np.any(y_u >= box_hi - near)
            ):
                flag = LIMITED
        return ControlOutput(u, state, flag)

    @staticmethod
    def fallback(previous, accel_limit, dt: float, modules: bool = False) -> np.ndarray:
        """The safe command: every wheel slowed towards 0 by the same fraction, as fast as the
        acceleration limit allows (0 at once without one); ``modules``: a swerve command,
        whose modules' |u_i| the limit bounds."""
        p = np.asarray(previous, dtype=float)
        if modules and p.size:
            pairs = p.reshape(-1, 2)
            peak = float(np.max(np.hypot(pairs[:, 0], pairs[:, 1])))
        else:
            peak = float(np.max(np.abs(p))) if p.size else 0.0
        if accel_limit is None or peak == 0.0:
            return np.zeros_like(p)
        r = min(1.0, float(accel_limit) * dt / peak)
        return p * (1.0 - r)
