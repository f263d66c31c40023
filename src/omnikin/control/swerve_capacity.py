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
(:func:`polygon_bounds`), the form every limited law already handles.  Every command in the
polygon keeps |u_i| ≤ L (the polygon is inside the disc; its vertices touch it): the limit is
never exceeded, and what is lost is at most 1 − cos(π/m) of the limit (16 sides: 1.9 %,
between two vertices; nothing along the 16 vertex directions).  NᵀN = (m/4)·I, so
u = (4/m)·Nᵀ·y recovers the command from y exactly (:func:`from_rows`).

:func:`guard` is the final safety step of a law on a swerve robot: each module's command moved
towards its previous one, the least it takes to keep both discs exactly (the polygon's answer
is already inside; the guard catches a QP solved only to its tolerance).

The steering rate limit is not a constraint here: the plant
(:class:`~omnikin.simulation.swerve_plant.SwervePlant`) turns each module at its rate and a
misaligned module pushes only its aligned component; the laws are told nothing of it.  The
acceleration disc bounds how fast the command's direction can change, Δangle ≤ α·dt / |u_i|,
which for a moving module is a bound on the steering the command asks for.

>>> rows = polygon_rows(1, 16)
>>> rows.shape, bool(np.allclose(rows.T @ rows, 4.0 * np.eye(2)))
((8, 2), True)
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .capacity import wheel_bounds

__all__ = ["SIDES", "polygon_rows", "polygon_bounds", "from_rows", "guard", "shrink"]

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
