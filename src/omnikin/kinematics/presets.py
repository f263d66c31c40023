"""The paper's three robots (Tables I–II, Sec V), wheels in the paper's order W1 first.

The paper never states the wheel radius r (erratum 7); :data:`DEFAULT_RADIUS` = 0.05 m (a common
100 mm omni/mecanum wheel) is used unless one is given.  The closed-loop posture of the ideal plant
does not depend on r: the wheel commands scale as 1/r.
"""

from __future__ import annotations

import math

from .robot import Robot
from .wheel import Wheel

__all__ = ["DEFAULT_RADIUS", "three_omni", "four_mecanum", "six_omni", "PRESETS"]

DEFAULT_RADIUS = 0.05


def _on_circle(l: float, placement_deg, alpha_deg, radius: float, name: str) -> Robot:
    wheels = []
    for phi, alpha in zip(placement_deg, alpha_deg):
        p = math.radians(phi)
        wheels.append(Wheel(l * math.cos(p), l * math.sin(p), math.radians(alpha), 0.0, radius))
    return Robot(wheels, name=name)


def three_omni(l: float = 0.5, radius: float = DEFAULT_RADIUS) -> Robot:
    """Three omni wheels on a circle of radius ``l`` [m] (Table I, Eq.39 with row 1 corrected).

    Wheels at 60°, 180°, −60° (Sec V text), α = (150°, −90°, 30°), β = 0.
    """
    return _on_circle(l, (60.0, 180.0, -60.0), (150.0, -90.0, 30.0), radius, "three-omni")


def four_mecanum(l1: float = 0.25, l2: float = 0.1, radius: float = DEFAULT_RADIUS) -> Robot:
    """Four mecanum wheels (Table I, Eq.40): W1..W4 = front-left (l1, l2), rear-left (−l1, l2),
    rear-right (−l1, −l2), front-right (l1, −l2); α = 0; β = (−45°, 45°, −45°, 45°).

    ``l1`` is the half wheelbase (along x), ``l2`` the half track width (along y) [m].
    """
    q = math.pi / 4
    spec = ((l1, l2, -q), (-l1, l2, q), (-l1, -l2, -q), (l1, -l2, q))
    return Robot([Wheel(x, y, 0.0, b, radius) for x, y, b in spec], name="four-mecanum")


def six_omni(l: float = 0.5, radius: float = DEFAULT_RADIUS) -> Robot:
    """Six omni wheels on a circle of radius ``l`` [m] (Table II, Eq.41–47).

    Wheels at 0°, 90°, 135°, 180°, −135°, −90° (Eq.41–46), α = (90°, 180°, −135°, −90°, −45°, 0°).
    """
    return _on_circle(
        l,
        (0.0, 90.0, 135.0, 180.0, -135.0, -90.0),
        (90.0, 180.0, -135.0, -90.0, -45.0, 0.0),
        radius,
        "six-omni",
    )


#: Preset factories by the names robot and scenario files use (``preset: four_mecanum``).
PRESETS = {"three_omni": three_omni, "four_mecanum": four_mecanum, "six_omni": six_omni}
