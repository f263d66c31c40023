"""The SE(2)-exact discretisation of a body twist (WPILib's ``ChassisSpeeds.discretize``) and the
SE(2) logarithm it rests on.

A controller that asks for (v_x, v_y, ω) over a period dt usually means "be at the pose
(v_x·dt, v_y·dt, ω·dt) of the starting body frame after dt": translate straight while turning.
A constant twist held for dt does not get there — it drives an arc (:func:`omnikin.se2_exp`) and
drifts sideways when ω ≠ 0.  The twist that does get there is log(pose)/dt, the SE(2) logarithm
of the desired displacement.  It exists for |ω·dt| < 2π; WPILib builds the displacement's
rotation as a ``Rotation2d`` and so wraps ω·dt into (−π, π] first (for π < |ω·dt| < 2π it turns
the other way round); omnikin does not wrap.

>>> import math
>>> d = discretize([1.0, 0.0, math.pi / 2], 1.0)      # a quarter turn while going 1 m forward
>>> [round(v, 12) for v in d.tolist()]               # held 1 s: ends at (1, 0, π/2)
[0.785398163397, -0.785398163397, 1.570796326795]
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import finite_array, number
from ..errors import GeometryError

__all__ = ["discretize", "half_angle_cotangent", "se2_log"]

#: Below this |φ| the series 1 − φ²/12 − φ⁴/720 replaces (φ/2)·cot(φ/2).
_SERIES = 1e-4


def half_angle_cotangent(phi):
    """(φ/2)·cot(φ/2), accurate to rounding for every |φ| < 2π (elementwise)."""
    p = np.asarray(phi, dtype=float)
    small = np.abs(p) < _SERIES
    h = np.where(small, 1.0, 0.5 * p)
    out = np.where(small, 1.0 - p * p / 12.0 - p**4 / 720.0, h / np.tan(h))
    return float(out) if out.ndim == 0 else out


def se2_log(displacement):
    """The twist ξ·dt (dx, dy, dθ) whose exponential is ``displacement`` (x, y, φ), shape (..., 3).

    Inverse of :func:`omnikin.geometry.se2_exp` with dt = 1 for |φ| < 2π:
    (dx, dy) = (φ/2)·[[cot(φ/2), 1], [−1, cot(φ/2)]]·(x, y), dθ = φ.
    """
    d = finite_array("displacement", displacement, 3, "component (x, y, φ)")
    phi = d[..., 2]
    if np.any(np.abs(phi) >= 2.0 * math.pi):
        raise GeometryError(
            "displacement: |φ| must be < 2π (a turn of a full revolution or more "
            "in one step has no unique constant twist)"
        )
    a = half_angle_cotangent(phi)
    h = 0.5 * phi
    out = np.empty(d.shape)
    out[..., 0] = a * d[..., 0] + h * d[..., 1]
    out[..., 1] = -h * d[..., 0] + a * d[..., 1]
    out[..., 2] = phi
    return out


def discretize(twist, dt: float):
    """The body twist that, held for ``dt``, reaches the pose (v_x·dt, v_y·dt, ω·dt) of the
    starting body frame: se2_log(ξ·dt)/dt (WPILib's ``ChassisSpeeds.discretize``).

    Parameters
    ----------
    twist : array_like, shape (..., 3)
        Body twist (v_x, v_y, ω) [m/s, m/s, rad/s].
    dt : float
        Period [s], > 0; |ω·dt| must stay below 2π.

    Returns
    -------
    ndarray, shape (..., 3)
        The discretised body twist; ω is unchanged, the translation turned by −ω·dt/2 and
        lengthened by (ω·dt/2)/sin(ω·dt/2).
    """
    xi = finite_array("twist", twist, 3, "body twist component (v_x, v_y, ω)")
    dt = number("dt", dt, low=0.0, error=GeometryError)
    return se2_log(xi * dt) / dt
