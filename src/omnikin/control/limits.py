"""Wheel-speed limits that keep the direction of travel.

u = G(θ)·v is linear in the commanded velocity v, so scaling the whole wheel vector by one factor
scales the realised twist by the same factor: the robot slows down along the commanded direction
instead of veering (clipping wheels one by one would change the direction).  This is WPILib's
``desaturate``.
"""

from __future__ import annotations

import numpy as np

from .._checks import finite_array, finite_values, show
from ..errors import SimulationError

__all__ = ["saturation_scale", "desaturate", "rate_limited"]


def saturation_scale(wheel_speeds, limit) -> np.ndarray | float:
    """The factor s ∈ (0, 1] with max_i |s·u_i| ≤ limit: min(1, limit / max_i |u_i|).

    ``wheel_speeds`` has shape (..., n); the result has shape (...).  ``limit`` [rad/s] > 0 and may
    be a scalar or broadcast against the leading axes.
    """
    u = finite_array("wheel_speeds", wheel_speeds, None, "wheel [rad/s]", error=SimulationError)
    try:
        lim = finite_values("limit", limit, "a wheel speed", "rad/s", error=SimulationError)
    except SimulationError:
        lim = None
    if lim is None or not np.all(lim > 0):
        raise SimulationError(f"limit = {show(limit)}: must be a finite wheel speed > 0 [rad/s]")
    if u.shape[-1] == 0:
        raise SimulationError(f"wheel_speeds has shape {u.shape}: expected (..., n) with n >= 1")
    peak = np.max(np.abs(u), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(
            peak > limit, np.asarray(limit, dtype=float) / np.where(peak > 0, peak, 1.0), 1.0
        )
    return float(s) if s.ndim == 0 else s


def desaturate(wheel_speeds, limit) -> np.ndarray:
    """Wheel speeds scaled so that none exceeds ``limit`` in magnitude, direction kept.

    Parameters
    ----------
    wheel_speeds : array_like, shape (..., n)
        Wheel speeds u [rad/s].
    limit : float or array_like
        The largest |u_i| allowed [rad/s], > 0 (broadcast against the leading axes).

    Returns
    -------
    ndarray, shape (..., n)
        s·u with s = min(1, limit / max_i |u_i|): a new array, equal to ``u`` when it is
        already within the limit.

    Raises
    ------
    SimulationError
        Non-finite wheel speeds, or a limit that is not a finite number > 0.

    Examples
    --------
    >>> desaturate([30.0, -60.0, 15.0], 30.0).tolist()
    [15.0, -30.0, 7.5]
    """
    scale = saturation_scale(wheel_speeds, limit)  # validates both
    return np.asarray(wheel_speeds, dtype=float) * np.asarray(scale)[..., None]


def rate_limited(command: np.ndarray, previous: np.ndarray, max_change: float):
    """The wheel command after a wheel acceleration limit: no wheel's speed changes by more than
    ``max_change`` (= limit·dt) [rad/s] from ``previous``.

    The command is scaled as a whole, u = s·command with the largest s ∈ [0, 1] that keeps
    every |u_i − previous_i| ≤ max_change, so that the direction of the twist is kept (as the
    speed limit keeps it).  When no such s exists — the wheels are already moving faster than
    one step can stop them — the change itself is scaled, u = previous + r·(command − previous)
    with r = max_change / max_i |command_i − previous_i|: the limit holds and the command is
    approached as fast as it allows.  Returns ``(u, s)`` with s the factor on the command (or r).
    Inputs are (n,) float arrays, already checked.

    >>> u, s = rate_limited(np.array([10.0, -10.0]), np.zeros(2), 2.0)
    >>> u.tolist(), s
    ([2.0, -2.0], 0.2)
    """
    lo, hi = 0.0, 1.0
    for c, p in zip(command.tolist(), previous.tolist()):
        if c > 0.0:
            lo, hi = max(lo, (p - max_change) / c), min(hi, (p + max_change) / c)
        elif c < 0.0:
            lo, hi = max(lo, (p + max_change) / c), min(hi, (p - max_change) / c)
        elif abs(p) > max_change:
            lo, hi = 1.0, 0.0
    if lo <= hi:
        return (command if hi >= 1.0 else command * hi), min(hi, 1.0)
    change = command - previous
    r = max_change / float(np.max(np.abs(change)))
    return previous + r * change, r
