"""Shapes of a robot for figures and animations, as plain arrays in the body frame [m].

No matplotlib here: :mod:`omnikin.figures.run` and :mod:`omnikin.figures.animation` draw these shapes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["WheelShape", "robot_outline", "wheel_shapes", "roller_axis_top_view", "to_world"]

#: Roller lines drawn across each wheel.
ROLLERS_DRAWN = 3


@dataclass(frozen=True)
class WheelShape:
    """One wheel seen from above, in the body frame [m].

    Attributes
    ----------
    rect : (5, 2) closed rectangle, long side (2r) along the drive direction α
    rollers : (ROLLERS_DRAWN, 2, 2) segments along the axis of the top rollers (what one sees
        looking down on the robot; the rollers touching the floor are their mirror image about
        the drive direction)
    drive : (2, 2) from the centre along +α (positive wheel spin drives this way), length r
    centre : (2,) the wheel centre
    """

    rect: np.ndarray
    rollers: np.ndarray
    drive: np.ndarray
    centre: np.ndarray


def roller_axis_top_view(alpha: float, beta: float) -> np.ndarray:
    """Unit direction (body frame) of the top rollers' axes of a wheel (α, β) seen from above.

    The floor rollers slide freely along s = −sin β·e_x + cos β·e_y (the wheel frame's axes
    e_x = drive direction, e_y = axle); their axes are perpendicular to s, cos β·e_x + sin β·e_y;
    the top rollers are their mirror image about e_x: cos β·e_x − sin β·e_y.  An omni wheel
    (β = 0) has its roller axes along the drive direction; the paper's four-mecanum robot
    (β = −45° at front-left) has its top rollers pointing at the centre: the X pattern.

    >>> roller_axis_top_view(0.0, math.radians(-45)).round(4)
    array([0.7071, 0.7071])
    """
    ex = np.array([math.cos(alpha), math.sin(alpha)])
    ey = np.array([-math.sin(alpha), math.cos(alpha)])
    return math.cos(beta) * ex - math.sin(beta) * ey


def robot_outline(robot, margin: float | None = None) -> np.ndarray:
    """Body outline in the body frame: the convex hull of the wheel centres grown by ``margin``
    (default: the largest wheel radius), as a closed (M, 2) polygon.  Collinear layouts get a
    circle through the farthest wheel."""
    pts = robot.positions
    grow = float(np.max(robot.radii)) if margin is None else margin
    try:
        from scipy.spatial import ConvexHull

        hull = pts[ConvexHull(pts).vertices]
    except Exception:
        rad = float(np.max(np.linalg.norm(pts, axis=1))) + grow
        a = np.linspace(0, 2 * math.pi, 41)
        return np.column_stack([rad * np.cos(a), rad * np.sin(a)])
    centre = hull.mean(axis=0)
    d = hull - centre
    n = np.linalg.norm(d, axis=1, keepdims=True)
    grown = centre + d * (1 + grow / np.where(n > 0, n, 1.0))
    return np.vstack([grown, grown[:1]])


def wheel_shapes(robot) -> list[WheelShape]:
    """A :class:`WheelShape` per wheel, W1 first."""
    out = []
    for w in robot.wheels:
        ex = np.array([math.cos(w.alpha), math.sin(w.alpha)])
        ey = np.array([-math.sin(w.alpha), math.cos(w.alpha)])
        half_l, half_w = w.radius, 0.35 * w.radius
        centre = np.array([w.x, w.y])
        rect = np.array(
            [
                centre + sx * half_l * ex + sy * half_w * ey
                for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1), (1, 1))
            ]
        )
        axis = roller_axis_top_view(w.alpha, w.beta)
        # each roller segment stays inside the wheel's rectangle and clear of its neighbours
        across, lengthwise = abs(float(axis @ ey)), abs(float(axis @ ex))
        along = 0.9 * min(
            half_w / across if across > 1e-9 else math.inf,
            0.3 * half_l / lengthwise if lengthwise > 1e-9 else math.inf,
        )
        offsets = np.linspace(-0.55, 0.55, ROLLERS_DRAWN) * half_l
        rollers = np.array(
            [[centre + o * ex - along * axis, centre + o * ex + along * axis] for o in offsets]
        )
        drive = np.array([centre, centre + w.radius * 1.6 * ex])
        out.append(WheelShape(rect=rect, rollers=rollers, drive=drive, centre=centre))
    return out


def to_world(points, pose) -> np.ndarray:
    """Body-frame points (..., 2) at ``pose`` (x, y, θ) in the world frame."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.asarray(points) @ np.array([[c, s], [-s, c]]) + np.asarray(pose[:2])
