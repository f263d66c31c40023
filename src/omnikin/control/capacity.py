"""The wheel capacity left at one step: per-wheel bounds from the speed and acceleration limits,
and the closed-form 1-D linear programs the limited laws solve over them.

With a wheel-speed limit L and an acceleration limit a, the command u_k sent at step k must lie in
the box B_k = {u : lo_i ≤ u_i ≤ hi_i} with

    lo_i = max(−L, u_{k−1,i} − a·dt),    hi_i = min(L, u_{k−1,i} + a·dt),

(:func:`wheel_bounds`; a missing limit is ±∞).  B_k is never empty while |u_{k−1}| ≤ L.  A
command of the form u = c + d·x (c, d per wheel, x a scalar: a heading rate, a scale) lies in
B_k exactly for x in an interval, the intersection over the wheels of
{x : lo_i ≤ c_i + d_i·x ≤ hi_i} (:func:`line_interval`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["wheel_bounds", "line_interval", "largest_scale", "clip_to_bounds"]

#: Bounds are tightened by this relative margin so that a command on the edge of the box still
#: passes the loop's own limits after rounding.
MARGIN = 1e-12


def wheel_bounds(previous, speed_limit, accel_limit, dt: float):
    """(lo, hi), the per-wheel box B_k the next command must stay in (module docs).

    >>> lo, hi = wheel_bounds(np.array([0.0, 9.5]), 10.0, 100.0, 0.01)
    >>> np.round(lo, 9).tolist(), np.round(hi, 9).tolist()
    ([-1.0, 8.5], [1.0, 10.0])
    """
    p = np.asarray(previous, dtype=float)
    lo = np.full(p.shape, -math.inf)
    hi = np.full(p.shape, math.inf)
    if speed_limit is not None:
        lim = float(speed_limit) * (1.0 - MARGIN)
        lo[:] = -lim
        hi[:] = lim
    if accel_limit is not None:
        step = float(accel_limit) * dt * (1.0 - MARGIN)
        lo = np.maximum(lo, p - step)
        hi = np.minimum(hi, p + step)
    if speed_limit is not None:  # the margin must not push the box off u_{k-1} itself
        lim = float(speed_limit)
        lo = np.minimum(lo, np.clip(p, -lim, lim))
        hi = np.maximum(hi, np.clip(p, -lim, lim))
    return lo, hi


def line_interval(c, d, lo, hi):
    """(x_lo, x_hi), the x with lo ≤ c + d·x ≤ hi for every wheel; x_lo > x_hi when there is
    none.  Wheels with d_i = 0 only decide emptiness.

    >>> line_interval(np.array([0.0, 1.0]), np.array([1.0, -2.0]), -np.ones(2) * 3, np.ones(2) * 3)
    (-1.0, 2.0)
    """
    x_lo, x_hi = -math.inf, math.inf
    for ci, di, li, hi_i in zip(
        np.asarray(c, float).tolist(),
        np.asarray(d, float).tolist(),
        np.asarray(lo, float).tolist(),
        np.asarray(hi, float).tolist(),
    ):
        if di > 0.0:
            x_lo, x_hi = max(x_lo, (li - ci) / di), min(x_hi, (hi_i - ci) / di)
        elif di < 0.0:
            x_lo, x_hi = max(x_lo, (hi_i - ci) / di), min(x_hi, (li - ci) / di)
        elif not li <= ci <= hi_i:
            return math.inf, -math.inf
    return x_lo, x_hi


def clip_to_bounds(u, lo, hi) -> np.ndarray:
    """u clipped wheel by wheel into [lo, hi] (the exact final safety step of a law)."""
    return np.minimum(np.maximum(np.asarray(u, dtype=float), lo), hi)


def largest_scale(a, b, lo, hi):
    """The largest s ∈ [0, 1] for which some x puts s·a + x·b in the box [lo, hi] (a 2-D linear
    program in (s, x), solved exactly by eliminating x: Fourier–Motzkin), or ``None`` when no
    s ∈ [0, 1] has one.

    For each wheel with b_i ≠ 0 the box gives x ≥ l_i(s) and x ≤ h_i(s), both affine in s; some x
    exists exactly when l_i(s) ≤ h_j(s) for every pair (i, j) — each an affine inequality in s —
    and lo_k ≤ s·a_k ≤ hi_k for the wheels with b_k = 0.

    >>> largest_scale(np.array([2.0, 2.0]), np.array([1.0, -1.0]), -np.ones(2), np.ones(2))
    0.5
    >>> largest_scale(np.array([1.0, 1.0]), np.array([1.0, 1.0]), np.array([5.0, -1.0]),
    ...               np.array([6.0, 0.0])) is None
    True
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    s_lo, s_hi = 0.0, 1.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        on = b != 0.0
        pos = b[on] > 0.0
        bo, ao = b[on], a[on]
        # x ≥ (low_i − s·a_i)/b_i and x ≤ (high_i − s·a_i)/b_i, with low/high swapped for b_i < 0
        low = np.where(pos, lo[on], hi[on]) / bo
        high = np.where(pos, hi[on], lo[on]) / bo
        slope = -ao / bo
        # l_i(s) ≤ h_j(s):  (slope_i − slope_j)·s ≤ high_j − low_i  for every pair
        c = (slope[:, None] - slope[None, :]).ravel()
        d = (high[None, :] - low[:, None]).ravel()
        # the wheels that the heading term does not reach: lo_k ≤ s·a_k ≤ hi_k
        c = np.concatenate([c, a[~on], -a[~on]])
        d = np.concatenate([d, hi[~on], -lo[~on]])
        if np.any((c == 0.0) & (d < 0.0)):
            return None
        up, down = c > 0.0, c < 0.0
        if up.any():
            s_hi = min(s_hi, float(np.min(d[up] / c[up])))
        if down.any():
            s_lo = max(s_lo, float(np.max(d[down] / c[down])))
    if s_lo > s_hi:
        return None
    # s_hi is exact up to the rounding of d/c: a wheel may then sit an ulp outside its bound
    # at s_hi·a (the fuzz profile found one, issue 27).  Step s down until the box holds in
    # floating point as line_interval checks it (at most ~1e-9 relative).
    step = max(abs(s_hi), 1e-300) * 2.0**-52
    for _ in range(24):
        x_lo, x_hi = line_interval(s_hi * a, b, lo, hi)
        if x_lo <= x_hi:
            return s_hi
        s_hi = max(s_hi - step, 0.0)
        step *= 2.0
        if s_hi < s_lo:
            return None
    return None
