"""One registry of target types, one name per type.

A target type registered here works wherever a target is named in a file: scenario files
(``target: {type: NAME, ...}``) and so ``omnikin simulate``, ``compare`` and studies, which read
them.  The built-in names:

==========  ==============================================  ===============================
name        made by                                          keys
==========  ==============================================  ===============================
static      :class:`~omnikin.StaticTarget`                   x, y, theta_deg | theta_rad
trajectory  :class:`~omnikin.TrajectoryTarget`               x, y, theta (expressions in t)
paper       :func:`~omnikin.paper_moving_target`             name, formulas
waypoints   :mod:`omnikin.planning` (timed by the limits)    points
recorded    :class:`~omnikin.RecordedTarget`                 file
==========  ==============================================  ===============================

A user's factory is a dataclass or a function: its parameters are the keys the file may give
(read by their annotated type: ``float``, ``int``, ``bool`` and ``str``; other values are passed
as parsed), and it returns a :class:`~omnikin.Target` (``evaluate(t)``).

Examples
--------
>>> import dataclasses
>>> import numpy as np
>>> from omnikin.targets.registry import TARGETS, register_target
>>> @dataclasses.dataclass(frozen=True)
... class Line:
...     speed: float = 0.5
...     def evaluate(self, t):
...         t = np.asarray(t, dtype=float)
...         zero = np.zeros_like(t)
...         return (np.column_stack([self.speed * t, zero, zero]),
...                 np.column_stack([self.speed + zero, zero, zero]))
>>> register_target("line", Line)
>>> from omnikin.formats.scenario import target_from_mapping
>>> from omnikin.formats.schema import Field
>>> target_from_mapping({"type": "line", "speed": 0.25}, Field("s.yaml", "target"))
Line(speed=0.25)
>>> del TARGETS["line"]
"""

from __future__ import annotations

import re
from collections.abc import Callable

from .._checks import show
from ..errors import SimulationError
from .base import StaticTarget
from .trajectory import TrajectoryTarget, paper_moving_target

__all__ = ["TARGETS", "PLANNED", "register_target", "target_names", "target_factory"]

#: name → factory of the target (a class or a function; see the module documentation).  The
#: built-in three are parsed by :func:`omnikin.formats.scenario.target_from_mapping` itself
#: (angles in degrees, expressions), the others from their parameters.
TARGETS: dict[str, Callable[..., object]] = {
    "static": StaticTarget,
    "trajectory": TrajectoryTarget,
    "paper": paper_moving_target,
}

#: Names of the targets planned from the robot's wheel limits (:mod:`omnikin.planning`); taken.
PLANNED: tuple[str, ...] = ("waypoints", "recorded")

_NAME = re.compile(r"[a-z][a-z0-9_]{0,39}")


def register_target(name: str, factory: Callable[..., object], *, replace: bool = False) -> None:
    """Make a target type known by ``name`` to scenario files (and so ``compare`` and studies).

    Parameters
    ----------
    name : str
        Lower-case identifier (``[a-z][a-z0-9_]*``, at most 40 characters).
    factory : callable
        A dataclass or function returning an object with ``evaluate(t) -> (pose (K, 3),
        velocity (K, 3))`` [m, m, rad and their rates]; its parameters are the keys
        ``target: {type: name, ...}`` may give.
    replace : bool
        Allow replacing a registered type of the same name (never a built-in one).

    Raises
    ------
    SimulationError
        A bad name, a factory that is not callable, or a name already taken.

    Examples
    --------
    >>> register_target("static", StaticTarget)
    Traceback (most recent call last):
    ...
    omnikin.errors.SimulationError: target type 'static' is already registered (pass replace=True to replace it)
    """
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise SimulationError(
            f"target type {show(name)}: must be a lower-case identifier "
            f"([a-z][a-z0-9_]*, at most 40 characters)"
        )
    if not callable(factory):
        raise SimulationError(
            f"target type {name!r}: factory = {show(factory)}: must be a class or function "
            f"returning a target with evaluate(t)"
        )
    builtin = name in PLANNED or name in ("static", "trajectory", "paper")
    if name in TARGETS or name in PLANNED:
        if not replace:
            raise SimulationError(
                f"target type {name!r} is already registered (pass replace=True to replace it)"
            )
        if builtin:
            raise SimulationError(f"target type {name!r} is built in: it cannot be replaced")
    TARGETS[name] = factory


def target_names() -> tuple[str, ...]:
    """The registered names, built-in first.

    Examples
    --------
    >>> target_names()[:5]
    ('static', 'trajectory', 'paper', 'waypoints', 'recorded')
    """
    builtin = ("static", "trajectory", "paper")
    return builtin + PLANNED + tuple(n for n in TARGETS if n not in builtin)


def target_factory(name: str) -> Callable[..., object]:
    """The factory registered as ``name``.

    Raises
    ------
    SimulationError
        ``name`` is not registered (the message lists the names).

    Examples
    --------
    >>> target_factory("static").__name__
    'StaticTarget'
    """
    if not isinstance(name, str) or name not in TARGETS:
        raise SimulationError(
            f"target type {show(name)}: expected one of {', '.join(target_names())}"
        )
    return TARGETS[name]
