"""Targets for the controllers: a fixed pose, or a moving pose x*(t) of Sec V.B (Eq.48–56).

Every target follows the :class:`Target` protocol: ``evaluate(t)`` takes a float array of times
(K,) [s] and returns the world-frame pose (K, 3) = (x*, y*, θ*) [m, m, rad] and its velocity
(K, 3) = (ẋ*, ẏ*, θ̇*) [m/s, m/s, rad/s].  θ* is continuous in t (no 2π jumps), whatever the
sampling.

A :class:`TrajectoryTarget` takes x*(t) and y*(t) with exact first and second derivatives
(symbolic, :mod:`omnikin.targets.expressions`) and, unless an explicit θ*(t) is given, the tangent
heading of Eq.48, θ* = atan2(ẏ*, ẋ*), with the rate of Eq.50 as it should be printed (erratum 8):

    θ̇* = (ẋ*ÿ* − ẏ*ẍ*) / (ẋ*² + ẏ*²).

The continuous branch of the tangent heading
--------------------------------------------
θ*(t) = atan2(ẏ*(t), ẋ*(t)) + 2π·k(t): the atan2 value is exact at every query time; the integer
k(t) is read off an internal grid that starts at t = 0 (where k = 0) and does not depend on the
query times.  The grid has a base step of :data:`HEADING_GRID_STEP`; an interval is accepted
only if the wrapped change of atan2 across it agrees (to 0.1 rad) with the trapezoid integral of
the exact θ̇*, and |θ̇*|·h ≤ 1 rad at its ends; otherwise it is bisected (up to
:data:`HEADING_MAX_BISECTIONS` times).  Along the accepted grid the heading is summed from
t = 0, and at a query time the branch nearest to the linear interpolation of the grid is taken.
The grid grows on demand in blocks of 8 s and is kept (a private, deterministic cache), so
repeated single-time queries, as a simulator makes, are cheap.  Features finer than the grid at
which the tangent turns a full 2π between two grid points while turning slowly at both of them
are below its resolution; such a trajectory needs an explicit θ*.

A trajectory that stops (ẋ* = ẏ* = 0) has no tangent heading there, and θ̇* is unbounded near it.
The heading is then defined only from t = 0 up to the first stop (or an interval the bisection
cannot resolve); a query at or beyond it raises :class:`~omnikin.SimulationError` — so does
x* = t², y* = 0, which stops at t = 0.  Give an explicit ``theta`` for such trajectories.
Non-finite values never leave :meth:`TrajectoryTarget.evaluate`: they raise
:class:`~omnikin.SimulationError` naming the quantity and the time.

The paper's targets
-------------------
Errata numbers refer to ``docs/errata.md``.
:func:`paper_moving_target` gives the three moving targets of Eq.51–52 with their exact
derivatives (errata 9–11 are thereby fixed); :class:`PrintedPaperTarget` and
:func:`printed_paper_derivatives` reproduce the *printed* Eq.53–56 and Eq.50 literally, for the
report that compares the two.

>>> target = paper_moving_target("three_omni")
>>> pose, velocity = target.evaluate([0.0, 1.0])
>>> pose.round(6).tolist()
[[2.0, 0.0, 1.570796], [2.0, 0.0, 7.853982]]
>>> velocity[:, 2].round(6).tolist()
[6.283185, 6.283185]
"""

from .base import StaticTarget, Target
from .demand import WheelDemand, wheel_demand
from .heading import HEADING_GRID_STEP, HEADING_MAX_BISECTIONS, MAX_HEADING_TIME
from .printed import (
    PRINTED_DENOMINATOR_FLOOR,
    PRINTED_PAPER_DERIVATIVES,
    PrintedPaperTarget,
    printed_paper_derivatives,
)
from .trajectory import PAPER_MOVING_TARGETS, TrajectoryTarget, paper_moving_target
from .registry import TARGETS, register_target, target_names

__all__ = [
    "Target",
    "StaticTarget",
    "TrajectoryTarget",
    "PrintedPaperTarget",
    "paper_moving_target",
    "printed_paper_derivatives",
    "PAPER_MOVING_TARGETS",
    "PRINTED_PAPER_DERIVATIVES",
    "PRINTED_DENOMINATOR_FLOOR",
    "HEADING_GRID_STEP",
    "HEADING_MAX_BISECTIONS",
    "MAX_HEADING_TIME",
    "WheelDemand",
    "wheel_demand",
    "TARGETS",
    "register_target",
    "target_names",
]
