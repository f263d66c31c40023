"""Hypothesis strategies shared by the kinematics tests: random valid wheels and robots.

A random robot has 3–8 wheels.  Wheel i sits at distance ρ_i ∈ [0.1, 1] m from the body origin at
polar angle 2π(i + u_i)/n (u_i ∈ [0, 0.8]: any angle in its own sector, so no two wheels coincide);
its drive direction is α_i = polar angle + 90° + δ_i with δ_i anywhere in [−180°, 180°] (so α is
unrestricted, but hypothesis shrinks towards the tangential drive of a regular omni robot); its
roller angle β_i ∈ (−80°, 80°) (or exactly 0, an omni wheel) and its radius r_i ∈ [0.02, 0.2] m.
Draws that are degenerate (a :class:`GeometryError`) or ill-conditioned (condition number above
:data:`MAX_CONDITION`) are rejected, so that properties can be checked to 1e-12 relative.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from omnikin import GeometryError, Robot, Wheel

__all__ = ["MAX_CONDITION", "BETA_MAX", "reals", "robots", "headings", "velocities"]

#: Robots drawn for 1e-12 property checks have cond(G) below this (errors grow like cond·eps).
MAX_CONDITION = 1e3
#: Largest |β| drawn [rad] (80°).
BETA_MAX = math.radians(80.0)


def reals(lo: float, hi: float, **kw) -> st.SearchStrategy[float]:
    """Finite floats in [lo, hi]."""
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False, **kw)


_beta = st.one_of(st.just(0.0), reals(-BETA_MAX, BETA_MAX, exclude_min=True, exclude_max=True))


@st.composite
def robots(draw, min_wheels: int = 3, max_wheels: int = 8) -> Robot:
    """A random well-conditioned robot of mixed omni and mecanum wheels with mixed radii."""
    n = draw(st.integers(min_wheels, max_wheels))
    wheels = []
    for i in range(n):
        phi = 2.0 * math.pi * (i + draw(reals(0.0, 0.8))) / n
        rho = draw(reals(0.1, 1.0))
        alpha = math.remainder(phi + math.pi / 2 + draw(reals(-math.pi, math.pi)), 2 * math.pi)
        wheels.append(
            Wheel(
                rho * math.cos(phi), rho * math.sin(phi), alpha, draw(_beta), draw(reals(0.02, 0.2))
            )
        )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            robot = Robot(wheels)
        except GeometryError:
            robot = None
    assume(robot is not None and robot.condition_number < MAX_CONDITION)
    return robot


def headings() -> st.SearchStrategy[float]:
    """A heading θ [rad], several turns either way."""
    return reals(-20.0, 20.0)


def velocities() -> st.SearchStrategy[np.ndarray]:
    """A world-frame velocity (ẋ, ẏ, θ̇) [m/s, m/s, rad/s], not all tiny."""
    comp = reals(-10.0, 10.0)
    return (
        st.tuples(comp, comp, comp)
        .map(lambda t: np.array(t, dtype=float))
        .filter(lambda v: float(np.linalg.norm(v)) > 1e-3)
    )
