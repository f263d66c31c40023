"""One omni or mecanum wheel: where it sits, where it drives, how its rollers slide (paper Fig.4)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import number, show
from ..errors import GeometryError

__all__ = ["Wheel", "BETA_LIMIT_MARGIN", "RADIUS_RANGE", "POSITION_LIMIT"]

#: |β| may approach 90° no closer than this (radians): tan β, and so every wheel speed, diverges.
BETA_LIMIT_MARGIN = 1e-6
#: Radii outside this range [m] are not wheels (and 1/r leaves the floating-point range).
RADIUS_RANGE = (1e-6, 1e3)
#: Wheel centres farther than this from the body origin [m] are refused.
POSITION_LIMIT = 1e6


def _finite(name: str, value) -> float:
    return number(name, value, error=GeometryError)


@dataclass(frozen=True, slots=True)
class Wheel:
    """An omnidirectional wheel of the robot, in SI units and the body frame {B}.

    Parameters
    ----------
    x, y : float
        Centre of the wheel in the body frame [m] (x forward, y left).
    alpha : float
        α_i, direction of the wheel's driving velocity (the wheel frame's x axis) measured
        counter-clockwise from the body x axis [rad].  Positive wheel spin drives along +α.
    beta : float
        β_i, angle of the rollers' free-sliding direction measured from the wheel frame's y axis
        [rad]: 0 for an omni wheel, ±π/4 for a mecanum wheel, any value with |β| < π/2.
    radius : float
        Wheel radius r_i [m], in :data:`RADIUS_RANGE` (1 µm to 1 km).  Each wheel has its own
        (the paper assumes one r for all).  |x|, |y| ≤ :data:`POSITION_LIMIT`.

    Examples
    --------
    >>> w = Wheel.from_degrees(0.25, 0.1, alpha_deg=0, beta_deg=-45, radius=0.05)
    >>> w.kind
    'mecanum'
    """

    x: float
    y: float
    alpha: float
    beta: float
    radius: float

    def __post_init__(self) -> None:
        for name in ("x", "y", "alpha", "beta", "radius"):
            object.__setattr__(self, name, _finite(name, getattr(self, name)))
        if self.radius <= 0.0:
            raise GeometryError(f"radius = {show(self.radius)}: must be > 0 (metres)")
        if not RADIUS_RANGE[0] <= self.radius <= RADIUS_RANGE[1]:
            raise GeometryError(
                f"radius = {show(self.radius)}: must lie between {RADIUS_RANGE[0]:g} "
                f"and {RADIUS_RANGE[1]:g} m"
            )
        for name in ("x", "y"):
            if abs(getattr(self, name)) > POSITION_LIMIT:
                raise GeometryError(
                    f"{name} = {getattr(self, name)!r}: must be at most "
                    f"{POSITION_LIMIT:g} m from the body origin"
                )
        if abs(self.beta) >= math.pi / 2 - BETA_LIMIT_MARGIN:
            raise GeometryError(
                f"beta = {self.beta!r} rad ({math.degrees(self.beta):.6g} deg): must lie strictly "
                f"between -90 and 90 deg (rollers parallel to the drive direction transmit nothing)"
            )

    @classmethod
    def from_degrees(
        cls, x: float, y: float, alpha_deg: float, beta_deg: float, radius: float
    ) -> Wheel:
        """Build a wheel from angles in degrees (positions and radius stay in metres)."""
        return cls(
            x,
            y,
            math.radians(_finite("alpha_deg", alpha_deg)),
            math.radians(_finite("beta_deg", beta_deg)),
            radius,
        )

    @property
    def kind(self) -> str:
        """``"omni"`` when β = 0, otherwise ``"mecanum"`` (any non-zero roller angle)."""
        return "omni" if self.beta == 0.0 else "mecanum"

    @property
    def alpha_deg(self) -> float:
        return math.degrees(self.alpha)

    @property
    def beta_deg(self) -> float:
        return math.degrees(self.beta)

    def body_row(self) -> np.ndarray:
        """g_i(0): the wheel's row of the body Jacobian G_b, so that u_i = g_i(0)·(v_x, v_y, ω).

        Eq.24 with θ = 0: (1/r)[1, tan β] R(α)ᵀ [[1, 0, −y], [0, 1, x]], i.e. the three entries
        of Eq.25 at θ = 0.
        """
        t = math.tan(self.beta)
        c, s = math.cos(self.alpha), math.sin(self.alpha)
        a = c - t * s  # drive-sensitive direction, x component (Eq.25 col 1 at θ = 0)
        b = s + t * c  # ... y component (Eq.25 col 2 at θ = 0)
        m = self.x * b - self.y * a  # moment arm (Eq.25 col 3)
        return np.array([a, b, m]) / self.radius
