r"""The capacity of a swerve robot's modules at one step, as linear constraints.

A swerve command is the stacked contact velocities u = (u_1x, u_1y, …) [rad/s]
(:class:`~omnikin.kinematics.swerve_command.SwerveCommandModel`).  Module i's speed limit is a
disc, |u_i| ≤ L (a second-order cone over (u, L)), its acceleration limit another,
|u_i − u_i,prev| ≤ α·dt: neither is a box, and OSQP and the decoupled law's closed-form
allocation take linear constraints only.  Both use the regular polygon of m sides (m even,
:data:`SIDES` = 16 by default) *inscribed* in each disc: with the facet normals
n_k = (cos φ_k, sin φ_k), φ_k = (2k + 1)·π/m, k = 0 … m/2 − 1,

    |n_k·u_i| ≤ L·cos(π/m)            (speed)
    |n_k·(u_i − u_i,prev)| ≤ α·dt·cos(π/m)   (acceleration)

so y = N·u (N block-diagonal, m/2 rows per module, :func:`polygon_rows`) lies in a box
(:func:`polygon_bounds`), the form every limited law already handles (MPC keeps it; the
decoupled law goes on from its answer to the exact discs, :func:`exact_scale`).  Every command in the
polygon keeps |u_i| ≤ L (the polygon is inside the disc; its vertices touch it): the limit is
never exceeded, and what is lost is at most 1 − cos(π/m) of the limit (16 sides: 1.9 %,
between two vertices; nothing along the 16 vertex directions).  NᵀN = (m/4)·I, so
u = (4/m)·Nᵀ·y recovers the command from y exactly (:func:`from_rows`).

:func:`guard` is the final safety step of a law on a swerve robot: each module's command moved
towards its previous one, the least it takes to keep both discs exactly (the polygon's answer
is already inside; the guard catches a QP solved only to its tolerance).

The steering rate limit ρ_i is a third constraint, the *wedge* of :func:`steering_rows`: a
module that points at a_i now (its steering encoder) can turn by at most h_i = ρ_i·dt in one
step, so its next command should point within h_i of a_i — or of a_i + π, the module flipped
with its speed negated, when the law wants it reversed and its previous command p_i is small
enough to reach 0 in that step (else it slows down along its axis first):

    n₁·u_i ≥ 0,  n₂·u_i ≥ 0,    n₁ = (cos(β_i − h_i + π/2), sin(…)),  n₂ = (cos(β_i + h_i − π/2), sin(…))

with β_i = a_i or a_i + π: a convex cone (h_i < π/2) that contains 0 (it need not contain p_i:
a module may lag its previous command).  A module with h_i ≥ π/2 has no wedge (a flip reaches
every direction within π/2).  The laws relax each wedge by a slack δ, n·u_i ≥ −δ
(:func:`wedge_slack`: a small share of the limit, never 0), so that a module at rest can start
turning towards a command it cannot point at yet: a command of size up to about δ in any
direction.  Over a horizon (MPC) step j's wedge has h_i·(j + 1), the angles reachable by then.
The plant (:class:`~omnikin.simulation.swerve_plant.SwervePlant`) still turns each module at its
rate and a misaligned module pushes only its aligned component: with the wedge the laws ask for
nothing the modules cannot follow (beyond δ), so every module points where the law wants it at
the end of the step and the body twist is the one the law chose.

>>> rows = polygon_rows(1, 16)
>>> rows.shape, bool(np.allclose(rows.T @ rows, 4.0 * np.eye(2)))
((8, 2), True)
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .capacity import largest_scale, line_interval, wheel_bounds

__all__ = [
    "SIDES",
    "polygon_rows",
    "polygon_bounds",
    "from_rows",
    "guard",
    "shrink",
    "disc_interval",
    "exact_scale",
    "steering_rows",
    "wedge_slack",
    "steer_blend",
]

#: Sides of the polygon inscribed in each module's disc (even): 1 − cos(π/16) = 1.9 % lost at
#: most.
SIDES = 16


def shrink(sides: int = SIDES) -> float:
    """cos(π/m): the polygon's inradius as a fraction of the limit.

    >>> round(shrink(16), 6)
    0.980785
    """
    return math.cos(math.pi / sides)


def polygon_rows(n_modules: int, sides: int = SIDES) -> np.ndarray:
    """N, shape (n·m/2, 2n): the facet normals n_k of the m-gon for every module (module
    documentation), block-diagonal.

    Parameters
    ----------
    n_modules : int
    sides : int
        m ≥ 4, even.

    Returns
    -------
    ndarray
        N with N·u the projections n_k·u_i, module by module (read-only, shared).

    Raises
    ------
    ValueError
        ``sides`` odd or below 4.

    Examples
    --------
    >>> polygon_rows(2, 4).round(6).tolist()[0]
    [0.707107, 0.707107, 0.0, 0.0]
    """
    if sides < 4 or sides % 2:
        raise ValueError(f"sides = {sides!r}: must be an even number >= 4")
    return _rows(int(n_modules), int(sides))


@functools.lru_cache(maxsize=32)
def _rows(n_modules: int, sides: int) -> np.ndarray:
    phi = (2.0 * np.arange(sides // 2) + 1.0) * math.pi / sides
    block = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    rows = np.kron(np.eye(n_modules), block)
    rows.flags.writeable = False  # shared between calls
    return rows


def polygon_bounds(rows, previous, speed_limit, accel_limit, dt: float, sides: int = SIDES):
    """(lo, hi) on y = N·u: the polygons of both limits about ``previous`` (u_{k−1}), as
    :func:`omnikin.control.capacity.wheel_bounds` gives the box of a wheeled robot."""
    c = shrink(sides)
    return wheel_bounds(
        rows @ np.asarray(previous, dtype=float),
        None if speed_limit is None else float(speed_limit) * c,
        None if accel_limit is None else float(accel_limit) * c,
        dt,
    )


def from_rows(y, sides: int = SIDES) -> np.ndarray:
    """u = (4/m)·Nᵀ·y with N = :func:`polygon_rows` (exact for y in N's range)."""
    y = np.asarray(y, dtype=float)
    n = y.size // (sides // 2)
    return (4.0 / sides) * (polygon_rows(n, sides).T @ y)


def steering_rows(angles, reach, desired=None, previous=None, flip_reach=None):
    """The wedge rows of every module (module documentation): ``(W, active)`` with W of shape
    (2n, 2n), two unit rows per module (block-diagonal), and ``active`` (2n,) the rows that
    hold (the rows of a module with ``reach`` ≥ π/2 are zero and inactive).  The wedge is
    W·u ≥ 0; the laws relax it by their slack δ, W·u ≥ −δ: every command within δ of the wedge.

    Parameters
    ----------
    angles : (n,) array_like
        a_i, where each module points now [rad] (its steering encoder).
    reach : (n,) array_like
        h_i = ρ_i·dt (or ρ_i·dt·(j + 1) over a horizon) [rad]; ``inf`` for no limit.
    desired : (2n,) array_like, optional
        The command the law wants: its pair picks the side of each wedge (about a_i, or about
        a_i + π, the module flipped, when the pair points against a_i).
    previous : (2n,) array_like, optional
        p, the previous command, with ``flip_reach``: a side against p_i is taken only when p_i
        can reach 0 in time, p_i·(cos β, sin β) ≥ −``flip_reach`` (α·dt·(j + 1), the
        acceleration limit's reach; ``None``: no limit).

    Examples
    --------
    >>> w, on = steering_rows([0.0], [0.1])        # pointing along +x: ±0.1 rad
    >>> bool(np.all(w @ [1.0, 0.09] >= 0)), bool(np.all(w @ [1.0, 0.11] >= 0)), on.tolist()
    (True, False, [True, True])
    >>> w, on = steering_rows([0.0], [0.1], desired=[-1.0, 0.0])   # reversed: the flipped wedge
    >>> bool(np.all(w @ [-1.0, 0.05] >= 0))
    True
    """
    a = np.asarray(angles, dtype=float).reshape(-1)
    n = a.size
    h = np.broadcast_to(np.asarray(reach, dtype=float), (n,))
    w = np.zeros((2 * n, 2 * n))
    active = np.zeros(2 * n, dtype=bool)
    want = None if desired is None else np.asarray(desired, dtype=float).reshape(-1, 2)
    prev = None if previous is None else np.asarray(previous, dtype=float).reshape(-1, 2)
    for i in range(n):
        if not h[i] < 0.5 * math.pi:
            continue
        beta = float(a[i])
        axis = np.array([math.cos(beta), math.sin(beta)])
        pref = None if want is None else want[i]
        if (pref is None or not pref.any()) and prev is not None:
            pref = prev[i]
        if pref is not None and float(pref @ axis) < 0.0:
            beta, axis = beta + math.pi, -axis
        if prev is not None and flip_reach is not None and float(prev[i] @ axis) < -flip_reach:
            beta += math.pi  # still moving the other way: it must slow down along its axis
        for r, phi in (
            (2 * i, beta - h[i] + 0.5 * math.pi),
            (2 * i + 1, beta + h[i] - 0.5 * math.pi),
        ):
            w[r, 2 * i], w[r, 2 * i + 1] = math.cos(phi), math.sin(phi)
            active[r] = True
    return w, active


def wedge_slack(fraction: float, s, desired) -> float:
    """δ [rad/s] for a law's wedges: ``fraction`` of the run's wheel-speed limit, or of the
    fastest module of the ``desired`` command when there is no limit (never 0: a module at rest
    must be able to start turning towards a command it cannot point at yet).

    >>> class S: wheel_speed_limit = 50.0
    >>> wedge_slack(0.02, S(), np.zeros(4))
    1.0
    """
    if s.wheel_speed_limit is not None:
        scale = float(s.wheel_speed_limit)
    else:
        pairs = np.asarray(desired, dtype=float).reshape(-1, 2)
        scale = float(np.max(np.hypot(pairs[:, 0], pairs[:, 1]))) if pairs.size else 0.0
    return max(fraction * scale, 1e-9)


def steer_blend(u, previous, angles, reach, slack: float, accel_limit, dt: float):
    """A law's command ``u`` made steerable: the largest share r ∈ [0, 1] of it, blended with
    the previous command p and with braking, that every module can point at in this step
    (its wedge, :func:`steering_rows`, relaxed by ``slack`` δ [rad/s]).

    The commands tried are the convex combinations u(r, q) = p + r·(u − p) + q·(z − p)
    (r, q ≥ 0, r + q ≤ 1) of p, u and z, p braked by the same fraction on every module as far
    as the acceleration limit allows in one step (0 without one): each of the three is inside
    every module's speed and acceleration discs when u is (a law's allocated command), so all
    of them are — no limit is given up.  r* is found exactly (a 2-D linear program,
    :func:`~omnikin.control.capacity.largest_scale`); q then the least that fits with r* (the
    speed kept where the steering allows it).

    Returns ``(u', r*)``: ``u`` itself (r* = 1) when it already fits, or when no blend does
    (a module that lags its previous command, from a standing start; the plant then steers it
    at its rate and it pushes only its aligned component meanwhile: r* = 0 flags it).

    >>> u, r = steer_blend([0.0, 1.0], [1.0, 0.0], [0.0], [0.1], 1e-9, None, 0.01)
    >>> round(r, 6), round(math.degrees(math.atan2(u[1], u[0])), 6)   # turned 0.1 rad
    (0.091186, 5.729578)
    """
    u = np.asarray(u, dtype=float)
    p = np.asarray(previous, dtype=float)
    flip = None if accel_limit is None else float(accel_limit) * dt
    w, on = steering_rows(angles, reach, u, p, flip)
    if not on.any():
        return u, 1.0
    w = w[on]
    if np.all(w @ u >= -slack):
        return u, 1.0
    pairs = p.reshape(-1, 2)
    peak = float(np.max(np.hypot(pairs[:, 0], pairs[:, 1])))
    keep = 0.0 if flip is None or peak == 0.0 else max(0.0, 1.0 - flip / peak)
    z = keep * p
    m = w.shape[0]
    aa = np.concatenate([w @ (u - p), [0.0, 1.0]])
    bb = np.concatenate([w @ (z - p), [1.0, 1.0]])
    lo = np.concatenate([-slack - w @ p, [0.0, -math.inf]])
    hi = np.concatenate([np.full(m, math.inf), [1.0, 1.0]])
    r = largest_scale(aa, bb, lo, hi)
    if r is None:
        return u, 0.0
    q_lo, q_hi = line_interval(r * aa, bb, lo, hi)
    if q_lo > q_hi:
        return u, 0.0
    q = min(max(q_lo, 0.0), 1.0 - r)
    return p + r * (u - p) + q * (z - p), r


def guard(u, previous, speed_limit, accel_limit, dt: float) -> np.ndarray:
    """Each module's command moved towards its previous one, u_i ← p_i + t_i·(u_i − p_i) with
    the largest t_i ∈ [0, 1] keeping |u_i| ≤ L and |u_i − p_i| ≤ α·dt (p_i inside both discs;
    otherwise the speed disc alone is kept by scaling u_i).

    >>> guard(np.array([3.0, 4.0]), np.zeros(2), 2.5, None, 0.01).tolist()
    [1.5, 2.0]
    """
    c = np.asarray(u, dtype=float).reshape(-1, 2).copy()
    p = np.asarray(previous, dtype=float).reshape(-1, 2)
    d = c - p
    for i in range(c.shape[0]):
        t = 1.0
        if speed_limit is not None:
            lim = float(speed_limit)
            if float(np.hypot(*c[i])) > lim:
                # |p + t·d| = L: the larger root of |d|²t² + 2(p·d)t + |p|² − L² = 0
                aa, bb = float(d[i] @ d[i]), float(p[i] @ d[i])
                cc = float(p[i] @ p[i]) - lim * lim
                if cc <= 0.0 and aa > 0.0:
                    t = min(t, (-bb + math.sqrt(max(bb * bb - aa * cc, 0.0))) / aa)
                else:  # the previous command is itself outside: scale towards 0
                    c[i] *= lim / float(np.hypot(*c[i]))
                    d[i] = c[i] - p[i]
        if accel_limit is not None:
            step = float(accel_limit) * dt
            size = float(np.hypot(*d[i]))
            if size > step:
                t = min(t, step / size)
        c[i] = p[i] + t * d[i]
        if speed_limit is not None and float(np.hypot(*c[i])) > speed_limit:  # rounding
            c[i] *= float(speed_limit) / float(np.hypot(*c[i]))
    return c.reshape(-1)


def disc_interval(c, d, centre, radius):
    """(x_lo, x_hi): the x with |c_i + x·d_i − centre_i| ≤ radius for every module (c, d,
    centre (n, 2); radius a number); x_lo > x_hi when there is none.  Each module's condition
    is a quadratic in x, |d|²x² + 2(c − centre)·d·x + |c − centre|² − R² ≤ 0: an interval.

    >>> disc_interval(np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]]), np.zeros((1, 2)), 2.0)
    (-2.0, 2.0)
    """
    q = np.asarray(c, dtype=float) - np.asarray(centre, dtype=float)
    d = np.asarray(d, dtype=float)
    aa = np.sum(d * d, axis=1)
    bb = np.sum(q * d, axis=1)
    cc = np.sum(q * q, axis=1) - float(radius) ** 2
    lo, hi = -math.inf, math.inf
    for a2, b2, c2 in zip(aa.tolist(), bb.tolist(), cc.tolist()):
        if a2 == 0.0:
            if c2 > 0.0:
                return math.inf, -math.inf
            continue
        disc = b2 * b2 - a2 * c2
        if disc < 0.0:
            return math.inf, -math.inf
        root = math.sqrt(disc)
        lo, hi = max(lo, (-b2 - root) / a2), min(hi, (-b2 + root) / a2)
    return lo, hi


def _heading_interval(s, a, b, p, speed_limit, step, band):
    lo, hi = band
    if speed_limit is not None:
        x_lo, x_hi = disc_interval(s * a, b, np.zeros_like(a), speed_limit)
        lo, hi = max(lo, x_lo), min(hi, x_hi)
    if step is not None:
        x_lo, x_hi = disc_interval(s * a, b, p, step)
        lo, hi = max(lo, x_lo), min(hi, x_hi)
    return lo, hi


def exact_scale(a, b, omega: float, previous, speed_limit, accel_limit, dt: float, start: float):
    """The decoupled law's allocation on the exact discs (no polygon): the largest
    s ∈ [``start``, 1] for which a heading rate ω' (between 0 and ω, else any) keeps every module
    inside both discs, found by bisection (the feasible s form an interval: the set is convex),
    and ω* = ω clipped to the rates that fit at s*.  ``start`` must be feasible (the polygon's
    answer is).  Returns ``(u, s*)``, or ``None`` when ``start`` is not feasible on the discs.

    >>> a, b = np.array([10.0, 0.0]), np.array([0.0, 0.0])
    >>> u, s = exact_scale(a, b, 0.0, np.zeros(2), 5.0, None, 0.01, 0.0)
    >>> round(s, 9)
    0.5
    """
    a2 = np.asarray(a, dtype=float).reshape(-1, 2)
    b2 = np.asarray(b, dtype=float).reshape(-1, 2)
    p2 = np.asarray(previous, dtype=float).reshape(-1, 2)
    lim = None if speed_limit is None else float(speed_limit) * (1.0 - 1e-12)
    step = None if accel_limit is None else float(accel_limit) * dt * (1.0 - 1e-12)
    for band in ((min(0.0, omega), max(0.0, omega)), (-math.inf, math.inf)):
        lo, hi = _heading_interval(start, a2, b2, p2, lim, step, band)
        if lo <= hi:
            break
    else:
        return None
    s_ok, s_bad = start, 1.0
    lo, hi = _heading_interval(1.0, a2, b2, p2, lim, step, band)
    if lo <= hi:
        s_ok = 1.0
    else:
        for _ in range(60):
            mid = 0.5 * (s_ok + s_bad)
            lo, hi = _heading_interval(mid, a2, b2, p2, lim, step, band)
            if lo <= hi:
                s_ok = mid
            else:
                s_bad = mid
    lo, hi = _heading_interval(s_ok, a2, b2, p2, lim, step, band)
    w = min(max(omega, lo), hi) if lo <= hi else 0.5 * (lo + hi)
    if not math.isfinite(w):
        w = 0.0
    return (s_ok * a2 + w * b2).reshape(-1), s_ok
