"""One swerve command at a time, as fast as Python allows: module states as tuples of floats.

:meth:`SwerveRobot.module_states_tuple <omnikin.kinematics.swerve.SwerveRobot.module_states_tuple>`
is the control-loop entry point (a robot program calls it 50–250 times a second, as robotpy's
``SwerveDrive4Kinematics.toSwerveModuleStates``).  This module builds, once per robot, a
plain-Python function with the module positions and radii written into the code as exact float
literals (``repr`` round-trips): per module two products, ``math.hypot``, ``math.atan2`` and a
division, no array and no object but the result tuples.  The arithmetic is
:meth:`~omnikin.kinematics.swerve.SwerveRobot.module_states`'s (speeds |w_i|/r_i, angles atan2
wrapped to (−π, π], a module slower than the rest speed at the contact keeps its previous angle);
the tests hold the two equal to the last bit.

The function returns ``None`` for anything that is not one finite command of plain real numbers
(or previous angles that are not n such numbers in (−π, π]), so that the caller falls back to the
general path, which raises the proper errors.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from .fast import ENTRY_TYPES  # the entries the fast paths accept (plain reals, not bool)

__all__ = ["tuple_module_states"]


def _lit(x) -> str:
    v = float(x)
    if not math.isfinite(v):
        raise ValueError(f"{v!r}: not a finite module parameter")
    return f"({v!r})"


def tuple_module_states(modules, rest_speed: float) -> Callable:
    """``f(vx, vy, omega, previous)`` → ``(speeds, angles)``, two tuples of n floats, for one
    body twist (v_x, v_y, ω) [m/s, m/s, rad/s] given as three real numbers; ``previous`` is
    None (modules at rest get angle 0) or the n angles [rad] in (−π, π] modules at rest keep.
    Anything else returns ``None``.

    Parameters
    ----------
    modules : sequence of SwerveModule
    rest_speed : float
        [m/s] at the contact; slower is at rest.

    Returns
    -------
    callable

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> f = tuple_module_states(SwerveRobot.square(0.3, radius=0.05).modules, 1e-6)
    >>> speeds, angles = f(0.0, 1.0, 0.0, None)
    >>> [round(s, 9) for s in speeds], [round(math.degrees(a), 9) for a in angles]
    ([20.0, 20.0, 20.0, 20.0], [90.0, 90.0, 90.0, 90.0])
    >>> f(0.0, float("nan"), 0.0, None) is None
    True
    """
    n = len(modules)
    rest = _lit(rest_speed)
    prev = ", ".join(f"p{i}" for i in range(n))
    lines = [
        "def module_states_tuple(vx, vy, w, previous):",
        "    if not (vx.__class__ in _E and vy.__class__ in _E and w.__class__ in _E",
        "            and vx - vx == 0.0 and vy - vy == 0.0 and w - w == 0.0):",
        "        return None",
        "    if previous is None:",
        f"        {prev}, = {', '.join(['0.0'] * n)},",
        "    else:",
        "        if previous.__class__ is not tuple and previous.__class__ is not list:",
        "            return None",
        f"        if len(previous) != {n}:",
        "            return None",
        f"        {prev}, = previous",
        "        if not ("
        + " and ".join(f"p{i}.__class__ in _E and _MPI < p{i} <= _PI" for i in range(n))
        + "):",
        "            return None",
    ]
    speeds, angles = [], []
    for i, m in enumerate(modules):
        x, y, r = _lit(m.x), _lit(m.y), _lit(m.radius)
        lines += [
            f"    cx = vx - w * {y}",
            f"    cy = vy + w * {x}",
            f"    v{i} = _hypot(cx, cy)",
            f"    if v{i} > {rest}:",
            f"        p{i} = _atan2(cy, cx)",
            f"        if p{i} == _MPI:",
            f"            p{i} = _PI",
        ]
        speeds.append(f"v{i} / {r}")
        angles.append(f"p{i}")
    lines.append(f"    return ({', '.join(speeds)},), ({', '.join(angles)},)")
    namespace = {
        "_hypot": math.hypot,
        "_atan2": math.atan2,
        "_E": ENTRY_TYPES,
        "_PI": math.pi,
        "_MPI": -math.pi,
    }
    # the source is fixed text and the reprs of finite floats only: compiling it runs nothing else
    exec(compile("\n".join(lines), "<omnikin.kinematics.swerve_fast>", "exec"), namespace)
    return namespace["module_states_tuple"]
