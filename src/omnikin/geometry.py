"""Planar rotations, angle wrapping and the SE(2) exponential.

Plain functions on arrays (the layer under :class:`~omnikin.kinematics.robot.Robot`).  Frames follow
REP-103: x forward, y left, angles counter-clockwise positive, radians.
"""

from __future__ import annotations

import math
from typing import overload

import numpy as np
import numpy.typing as npt

from ._checks import describe, refuse_unordered
from .errors import GeometryError

__all__ = [
    "rotation",
    "wrap_angle",
    "wrap_scalar",
    "unwrap_angles",
    "body_to_world",
    "world_to_body",
    "se2_exp",
    "integrate_body_twist",
]


def _floats(name: str, value) -> np.ndarray:
    """``value`` as a float array; a mapping, set, iterator or text is refused (GeometryError
    naming ``name``), never read by its keys or characters.  An ndarray skips the check."""
    if type(value) is not np.ndarray:
        refuse_unordered(name, value)
        if isinstance(value, (str, bytes)):
            raise GeometryError(f"{name} = {describe(value)}: must be an array of real numbers")
    return np.asarray(value, dtype=float)


def rotation(theta: float) -> np.ndarray:
    """Rotation matrix R(θ) of Eq.11: body → world for planar vectors, shape (2, 2)."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


@overload
def wrap_angle(angle: float) -> float: ...
@overload
def wrap_angle(angle: npt.ArrayLike) -> float | np.ndarray: ...
def wrap_angle(angle: npt.ArrayLike) -> float | np.ndarray:
    """Wrap angles to the half-open interval (−π, π].

    Parameters
    ----------
    angle : float or array_like
        Angles [rad].

    Returns
    -------
    float or ndarray
        The same angles in (−π, π], elementwise; ``wrap_angle(-pi)`` is ``pi``.

    Examples
    --------
    >>> wrap_angle(-math.pi) == math.pi
    True
    >>> wrap_angle(np.array([0.0, 7.0])).round(6)
    array([0.      , 0.716815])
    """
    a = _floats("angle", angle)
    wrapped = np.pi - np.mod(np.pi - a, 2.0 * np.pi)
    # np.mod may round up to exactly 2π for angles a few ulps above π (e.g. nextafter(π, 4)),
    # which would give −π: outside the interval.
    wrapped = np.where(wrapped <= -np.pi, np.pi, wrapped)
    if wrapped.ndim == 0:
        return float(wrapped)
    return wrapped


def wrap_scalar(angle: float) -> float:
    """:func:`wrap_angle` for one Python float, without array overhead (same result)."""
    w = math.pi - (math.pi - angle) % (2.0 * math.pi)
    return math.pi if w <= -math.pi else w


def unwrap_angles(angles) -> np.ndarray:
    """Remove 2π jumps from a sequence of headings (``numpy.unwrap`` along the last axis).

    Parameters
    ----------
    angles : array_like, shape (..., K)
        Headings [rad], e.g. wrapped ones.

    Returns
    -------
    ndarray, shape (..., K)
        A continuous heading: consecutive values differ by less than π.

    Examples
    --------
    >>> unwrap_angles([3.0, -3.0]).round(6).tolist()
    [3.0, 3.283185]
    """
    return np.unwrap(_floats("angles", angles), axis=-1)


def world_to_body(velocity, theta):
    """Rotate world-frame rates (ẋ, ẏ, θ̇) into the body twist (v_x, v_y, ω): diag(R(θ)ᵀ, 1) (Eq.14).

    ``velocity`` has shape (..., 3) and ``theta`` broadcasts against ``velocity[..., 0]``.
    """
    v = _floats("velocity", velocity)
    c, s = np.cos(theta), np.sin(theta)
    out = np.empty(np.broadcast_shapes(v.shape, np.shape(c) + (3,)))
    out[..., 0] = c * v[..., 0] + s * v[..., 1]
    out[..., 1] = -s * v[..., 0] + c * v[..., 1]
    out[..., 2] = v[..., 2]
    return out


def body_to_world(twist, theta):
    """Rotate a body twist (v_x, v_y, ω) into world-frame rates (ẋ, ẏ, θ̇): diag(R(θ), 1) (Eq.11)."""
    v = _floats("twist", twist)
    c, s = np.cos(theta), np.sin(theta)
    out = np.empty(np.broadcast_shapes(v.shape, np.shape(c) + (3,)))
    out[..., 0] = c * v[..., 0] - s * v[..., 1]
    out[..., 1] = s * v[..., 0] + c * v[..., 1]
    out[..., 2] = v[..., 2]
    return out


def se2_exp(twist, dt):
    """Displacement (dx, dy, dθ) in the *starting body frame* after moving with a constant body
    twist (v_x, v_y, ω) for ``dt`` seconds — the exponential map of se(2).

    Uses series expansions of sin(φ)/φ and (1 − cos φ)/φ near φ = ωdt = 0 so that the result is
    accurate to rounding for every φ.

    Parameters
    ----------
    twist : array_like, shape (..., 3)
        Body twist (v_x, v_y, ω) [m/s, m/s, rad/s].
    dt : float or array_like
        Duration [s].

    Returns
    -------
    ndarray, shape (..., 3)
        (dx, dy, dθ) [m, m, rad] in the body frame at the start.

    Examples
    --------
    Half a turn at 1 m/s forward and π rad/s ends 2/π m to the left of the start, facing back:

    >>> se2_exp([1.0, 0.0, math.pi], 1.0).round(6)
    array([0.      , 0.63662 , 3.141593])
    """
    v = _floats("twist", twist)
    phi = v[..., 2] * dt
    small = np.abs(phi) < 1e-4
    phi_safe = np.where(small, 1.0, phi)
    phi2 = phi * phi
    a = np.where(small, 1.0 - phi2 / 6.0 + phi2 * phi2 / 120.0, np.sin(phi_safe) / phi_safe)
    # (1 − cos φ)/φ written as 2 sin²(φ/2)/φ: 1 − cos φ cancels catastrophically for small φ.
    b = np.where(
        small,
        phi / 2.0 - phi * phi2 / 24.0 + phi * phi2 * phi2 / 720.0,
        2.0 * np.sin(0.5 * phi_safe) ** 2 / phi_safe,
    )
    vx, vy = v[..., 0] * dt, v[..., 1] * dt
    out = np.empty(np.broadcast_shapes(v.shape, np.shape(phi) + (3,)))
    out[..., 0] = a * vx - b * vy
    out[..., 1] = b * vx + a * vy
    out[..., 2] = phi
    return out


def integrate_body_twist(pose, twist, dt):
    """New world pose after a constant body twist over ``dt`` (exact; SE(2) exponential).

    ``pose`` (x, y, θ) and ``twist`` (v_x, v_y, ω) have shape (..., 3).  θ is not wrapped, so a
    heading history stays continuous.
    """
    p = _floats("pose", pose)
    delta = se2_exp(twist, dt)
    return p + body_to_world(delta, p[..., 2])
