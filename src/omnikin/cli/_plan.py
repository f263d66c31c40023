"""What ``simulate`` says about a planned target (``type: waypoints``): its duration, how far
its path leaves the waypoints' box, and a warning when the run ends before the plan does."""

from __future__ import annotations

import numpy as np

from .._checks import printable
from ._common import echo


def plan_lines(scenario) -> tuple[list[str], list[str]]:
    """(notes, warnings) for the scenario's target; both empty when it is not planned."""
    target = scenario.target
    path = getattr(target, "path", None)
    points = getattr(path, "points", None)
    if path is None or points is None or not hasattr(target, "duration"):
        return [], []
    plan = float(target.duration)
    notes = [
        f"planned target: {len(points)} waypoints, time-optimal duration {plan:.4g} s "
        f"(scenario duration {scenario.duration:.4g} s)"
    ]
    size = float(np.hypot(*np.ptp(points, axis=0)))
    over = float(path.overshoot)
    if over > 0.01 * max(size, 1e-12):
        lo, hi = points.min(axis=0), points.max(axis=0)
        kind = "C² spline" if path.heading == "tangent" else "path"
        notes.append(
            f"the planned {kind} leaves the waypoints' box "
            f"x {lo[0]:.4g}..{hi[0]:.4g} m, y {lo[1]:.4g}..{hi[1]:.4g} m by up to "
            f"{over:.3g} m"
        )
    warnings = []
    if scenario.duration < plan - 0.5 * scenario.dt:
        warnings.append(
            f"duration {scenario.duration:.4g} s ends before the plan does "
            f"({plan:.4g} s): the run stops {plan - scenario.duration:.4g} s short "
            f"of the last waypoint (set duration >= {np.ceil(plan * 10) / 10:.4g})"
        )
    return notes, warnings


def echo_plan(scenario, label: str) -> None:
    """Print :func:`plan_lines`: notes on stdout, warnings on stderr."""
    notes, warnings = plan_lines(scenario)
    for n in notes:
        echo(n)
    for w in warnings:
        echo(f"omnikin: warning: {printable(label)}: {w}", err=True)
