"""One registry of control laws, one name per law.

A law registered here works everywhere a law is named: scenario files (``controller: {type:
NAME, ...}``), ``omnikin compare --controllers NAME,...``, studies (their scenario's
controller) and the designer page.  The built-in names:

=============  ===========================================  ==========================
name           class                                        defaults (``compare``)
=============  ===========================================  ==========================
exponential    :class:`~omnikin.ExponentialController`      λ = 0.8 (the paper's)
pi             :class:`~omnikin.PIController`               k_p = 0.8, k_i = 0.4
decoupled      :class:`~omnikin.DecoupledController`        its own
mpc            :class:`~omnikin.MPCController`              its own (needs OSQP)
limited        :class:`~omnikin.LimitedController`          the scenario's law behind a
                                                            twist limiter whose per-axis
                                                            limits are what the
                                                            scenario's wheel limits allow
                                                            along each axis alone
=============  ===========================================  ==========================

``model`` (the name ``compare`` used in 0.1 for the exponential law) is still accepted there and
means ``exponential``.

Examples
--------
>>> import dataclasses, omnikin
>>> from omnikin.control import ControlOutput
>>> from omnikin.control.registry import register_controller, default_controller, CONTROLLERS
>>> @dataclasses.dataclass(frozen=True)
... class Creep:
...     speed: float = 0.1
...     def start(self, robot, dt):
...         return None
...     def step(self, s, state):
...         return ControlOutput(s.robot.wheel_speeds((self.speed, 0.0, 0.0), s.pose[2]), state)
>>> register_controller("creep", Creep)
>>> default_controller("creep")
Creep(speed=0.1)
>>> default_controller("exponential")
ExponentialController(gain=0.8, wrap_heading=True)
>>> del CONTROLLERS["creep"]
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Callable
from typing import Any

from ..errors import SimulationError
from .controller import Controller
from .decoupled import DecoupledController
from .laws import ExponentialController, PIController
from .mpc import MPCController
from .twist_limiter import LimitedController, TwistLimiter
from .._checks import show

__all__ = [
    "CONTROLLERS",
    "ALIASES",
    "register_controller",
    "default_controller",
    "controller_names",
    "canonical_name",
]

#: name → controller class (a frozen dataclass with ``start`` and ``step``; its fields are the
#: keys a scenario file may give, read by their annotated type).
CONTROLLERS: dict[str, type] = {
    "exponential": ExponentialController,
    "pi": PIController,
    "decoupled": DecoupledController,
    "mpc": MPCController,
    "limited": LimitedController,
}

#: names accepted for a registered law (0.1's ``compare`` names).
ALIASES: dict[str, str] = {"model": "exponential"}

#: name → the default instance for ``compare`` (for classes whose fields all have defaults the
#: class itself is called).
_DEFAULTS: dict[str, Callable[[], Controller]] = {
    "exponential": lambda: ExponentialController(0.8),
    "pi": lambda: PIController(0.8, 0.4),
    "limited": lambda: LimitedController(ExponentialController(0.8)),
}


def _limited_for(scenario) -> Controller:
    """``limited`` for a scenario: its own law (λ = 0.8 if that is itself limited) behind
    :meth:`TwistLimiter.from_wheel_limits` of the scenario's robot and wheel limits."""
    inner = scenario.controller
    if isinstance(inner, LimitedController):
        inner = ExponentialController(0.8)
    limiter = TwistLimiter.from_wheel_limits(
        scenario.robot, scenario.wheel_speed_limit, scenario.wheel_acceleration_limit
    )
    return LimitedController(inner, limiter)


#: name → the instance for a given scenario (``compare`` prefers it to :data:`_DEFAULTS`).
_SCENARIO_DEFAULTS: dict[str, Callable[[Any], Controller]] = {"limited": _limited_for}

_NAME = re.compile(r"[a-z][a-z0-9_]{0,39}")


def register_controller(
    name: str,
    cls: type,
    *,
    default: Callable[[], Controller] | None = None,
    for_scenario: Callable[[Any], Controller] | None = None,
    replace: bool = False,
) -> None:
    """Make a control law known by ``name`` to scenario files, ``compare``, studies and the page.

    Parameters
    ----------
    name : str
        Lower-case identifier (``[a-z][a-z0-9_]*``, at most 40 characters).
    cls : type
        A dataclass implementing :class:`omnikin.control.Controller` (``start`` and ``step``).
        Its init fields are the keys ``controller: {type: name, ...}`` may give.
    default : callable, optional
        Makes the instance ``compare`` runs; default ``cls()`` (every field needs a default then).
    for_scenario : callable, optional
        ``for_scenario(scenario)`` makes the instance ``compare`` runs on that scenario (e.g. a
        wrapper around the scenario's own law); preferred to ``default`` when given.
    replace : bool
        Allow replacing a registered law of the same name.

    Raises
    ------
    SimulationError
        A bad name, a class that is not a dataclass controller, or a name already taken.

    Examples
    --------
    >>> register_controller("Bad Name", ExponentialController)
    Traceback (most recent call last):
    ...
    omnikin.errors.SimulationError: controller name 'Bad Name': must be a lower-case identifier ([a-z][a-z0-9_]*, at most 40 characters)
    """
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise SimulationError(
            f"controller name {show(name)}: must be a lower-case identifier "
            f"([a-z][a-z0-9_]*, at most 40 characters)"
        )
    if not (
        isinstance(cls, type)
        and dataclasses.is_dataclass(cls)
        and callable(getattr(cls, "start", None))
        and callable(getattr(cls, "step", None))
    ):
        raise SimulationError(
            f"controller {name!r}: {getattr(cls, '__name__', type(cls).__name__)}"
            f" must be a dataclass with start(robot, dt) and step(s, state)"
        )
    if (name in CONTROLLERS or name in ALIASES) and not replace:
        raise SimulationError(
            f"controller name {name!r} is already registered (pass replace=True to replace it)"
        )
    CONTROLLERS[name] = cls
    if default is not None:
        _DEFAULTS[name] = default
    else:
        _DEFAULTS.pop(name, None)
    if for_scenario is not None:
        _SCENARIO_DEFAULTS[name] = for_scenario
    else:
        _SCENARIO_DEFAULTS.pop(name, None)


def canonical_name(name: str) -> str:
    """The registered name for ``name`` (an alias resolved).

    Raises
    ------
    SimulationError
        ``name`` is neither registered nor an alias (the message lists the names).

    Examples
    --------
    >>> canonical_name("model")
    'exponential'
    """
    if not isinstance(name, str):
        raise SimulationError(f"controller name of type {type(name).__name__}: must be text")
    name = ALIASES.get(name, name)
    if name not in CONTROLLERS:
        raise SimulationError(
            f"controller name {show(name)}: expected one of {', '.join(controller_names())}"
        )
    return name


def controller_names() -> tuple[str, ...]:
    """The registered names, built-in first.

    Examples
    --------
    >>> controller_names()[:5]
    ('exponential', 'pi', 'decoupled', 'mpc', 'limited')
    """
    return tuple(CONTROLLERS)


def default_controller(name: str, scenario=None) -> Controller:
    """The law called ``name`` with its default parameters (for ``scenario`` when the law was
    registered with ``for_scenario``).

    Parameters
    ----------
    name : str
        A registered name or alias.
    scenario : Scenario, optional
        The scenario the law will run (``compare``); ``None``: the scenario-free default.

    Returns
    -------
    Controller

    Raises
    ------
    SimulationError
        Unknown name, or a registered class that needs parameters and has no ``default``.

    Examples
    --------
    >>> default_controller("pi")
    PIController(kp=0.8, ki=0.4, wrap_heading=True, anti_windup=True)
    """
    name = canonical_name(name)
    if scenario is not None and name in _SCENARIO_DEFAULTS:
        return _SCENARIO_DEFAULTS[name](scenario)
    make = _DEFAULTS.get(name, CONTROLLERS[name])
    try:
        return make()
    except TypeError as exc:
        raise SimulationError(
            f"controller {name!r} needs parameters ({exc}); register it with "
            f"default=... to give it defaults"
        ) from None
