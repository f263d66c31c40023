"""Numbers as written to files: rounded to what the geometry can mean, then the shortest decimal.

Arithmetic leaves noise in the last bits (``0.2 * cos 0`` is fine, ``0.2 * cos 60°`` reads
``0.10000000000000003``, ``cos 90°`` is ``6.1e-17``): coordinates are rounded to
:data:`LENGTH_QUANTUM` (1e-14) of the robot's size, radii and other sizes to 1e-14 of themselves
(a small wheel keeps its digits), angles in degrees to :data:`DEGREE_QUANTUM` (1e-11 deg), and
each is written as ``repr`` of the rounded float (the shortest text that reads back as it).
Both are above float noise (~1e-16 relative, a few ulps after arithmetic) and far below
what a controller's kinematics notice.

>>> round_length(0.19999999999999998, 0.2), round_length(1.2246467991473531e-17, 0.2)
(0.2, 0.0)
>>> round_degrees(119.99999999999999), round_radians(math.radians(60.0)) == math.radians(60.0)
(120.0, True)
"""

from __future__ import annotations

import math

__all__ = [
    "LENGTH_QUANTUM",
    "DEGREE_QUANTUM",
    "round_length",
    "round_degrees",
    "round_radians",
    "robot_size",
]

#: Lengths are rounded to this fraction of the robot's size (coordinates) or of themselves.
LENGTH_QUANTUM = 1e-14
#: Angles are rounded to this many degrees.
DEGREE_QUANTUM = 1e-11


def _round_to(v: float, quantum: float) -> float:
    v = float(v)
    if not (math.isfinite(v) and math.isfinite(quantum) and quantum > 0.0):
        return v + 0.0
    places = -math.floor(math.log10(quantum))  # 10**-places <= quantum
    return round(v, places) + 0.0  # + 0.0: no "-0.0"


def round_length(v: float, size: float | None = None) -> float:
    """``v`` [m] rounded to 1e-14 of ``size`` [m] (the robot's size, for a coordinate that may
    be 0), or of ``|v|`` itself (default: a radius, a distance)."""
    return _round_to(v, LENGTH_QUANTUM * abs(float(v if size is None else size)))


def round_degrees(v: float) -> float:
    """``v`` [deg] rounded to 1e-11 deg."""
    return _round_to(v, DEGREE_QUANTUM)


def round_radians(v: float) -> float:
    """``v`` [rad] snapped to the radians of a whole 1e-12 deg (a parameter written in radians
    must keep a controller's kinematics to 1e-12: 59.99999999999999 deg of noise becomes
    ``math.radians(60.0)``)."""
    return math.radians(_round_to(math.degrees(float(v)), 1e-12)) + 0.0


def robot_size(robot) -> float:
    """The size lengths are rounded against: the largest |x|, |y| or radius of the wheels [m]."""
    return max(max(abs(w.x), abs(w.y), abs(w.radius)) for w in robot.wheels)
