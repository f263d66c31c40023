"""The ``Controller`` interface: what a control law receives at each step and what it returns.

Every plant (the ideal plant of :func:`omnikin.simulate`, the batch engine's general path, the
MuJoCo plant of :func:`omnikin.physics.closed_loop`) runs one closed loop,
:func:`omnikin.simulation.loop.run_closed_loop`, and that loop talks to a controller only
through this interface.  A law is therefore one class with two methods:

``start(robot, dt) -> state``
    The controller's memory at t = 0 (any object; ``None`` for a memoryless law).  Raise
    :class:`~omnikin.errors.SimulationError` here if the law cannot run with this robot and
    sample time (for instance a gain that makes the sampled loop diverge): the run is refused
    before any step.

``step(s: ControlStep, state) -> ControlOutput``
    The wheel command for sample k.  ``s`` carries the time, the pose the controller sees, the
    reference and its rate at t_k, the tracking error, the target itself (so that a predictive
    law can look ahead with ``s.target.evaluate(future_times)``), the robot, dt, the previous
    command and the wheel-speed limit.  Return ``ControlOutput(wheel_speeds, state)``, or
    ``ControlOutput(wheel_speeds, state, flag)`` with a non-zero ``flag`` to report a step on
    which the law did not do what it should (an optimiser that did not converge, say); the
    flags are kept in :attr:`SimulationResult.controller_flags`.

Optional attributes, read by the loop when present:

``wrap_heading`` (default ``True``)
    Wrap the heading error e_θ to (−π, π].  ``False`` is the paper's literal behaviour.
``name`` (default: the class name)
    A label for figures and tables.
``kernel_law`` (default ``None``)
    A :class:`KernelLaw` declaring that the batch engine's compiled kernels implement this law
    exactly (the paper's two laws do); any other controller runs on the batch engine's general
    path, with the same results.

After ``step`` the loop applies the run's wheel-speed limit (the whole vector scaled so that
max|u_i| ≤ limit, which keeps the direction of travel) before the command reaches the plant: a
law may saturate its own command (and should, if it keeps an integral), but need not.

Examples
--------
A proportional law on the body-frame error, written from scratch:

>>> import numpy as np
>>> import omnikin
>>> from omnikin.control import ControlOutput
>>> class BodyP:
...     def __init__(self, gain):
...         self.gain = gain
...     def start(self, robot, dt):
...         return None
...     def step(self, s, state):
...         v = s.reference_velocity - self.gain * s.error          # world (ẋ, ẏ, θ̇)
...         return ControlOutput(s.robot.wheel_speeds(v, s.pose[2]), state)
>>> res = omnikin.simulate(omnikin.presets.three_omni(), BodyP(2.0),
...                        omnikin.StaticTarget((1.0, 0.0, 0.0)), (0.0, 0.0, 0.0),
...                        duration=5.0, dt=0.01)
>>> round(res.metrics().settling_time, 2)
1.94
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np

from ..errors import SimulationError

__all__ = [
    "Controller",
    "ControlStep",
    "ControlOutput",
    "KernelLaw",
    "check_controller",
    "controller_name",
    "wraps_heading",
]


class ControlStep(NamedTuple):
    """What a controller receives at sample k (t_k = k·dt).

    Attributes
    ----------
    k : int
        The sample index.
    t : float
        t_k [s].
    dt : float
        The sample time [s]; the command is held over [t_k, t_k + dt).
    pose : (3,) ndarray
        The pose (x, y, θ) the controller sees [m, m, rad]: the true pose of the plant, or a
        state estimate when the run has an estimator.  θ is continuous (not wrapped).
    reference : (3,) ndarray
        x*(t_k), the target pose at t_k.
    reference_velocity : (3,) ndarray
        ẋ*(t_k), world frame.
    error : (3,) ndarray
        e = pose − x*(t_k) (Eq.31), e_θ wrapped to (−π, π] unless the controller's
        ``wrap_heading`` is ``False``.
    target : Target
        The target itself, for laws that look ahead (``target.evaluate(times)``).
    robot : Robot
        The robot the controller commands (its model of the plant).
    previous_command : (n,) ndarray
        u_{k−1} as sent to the plant after the limits [rad/s]; zeros at k = 0 (the robot starts
        at rest).
    wheel_speed_limit : float or None
        The run's wheel-speed limit [rad/s] (``None``: none).
    wheel_acceleration_limit : float or None
        The run's wheel acceleration limit [rad/s²] (``None``: none): the command sent may
        differ from ``previous_command`` by at most this·dt per wheel.
    module_angles : (n,) ndarray or None
        Where a swerve robot's modules point now [rad] (its steering encoders: the plant's
        ``module_angles()``); ``None`` for other robots and plants that do not say.
    """

    k: int
    t: float
    dt: float
    pose: np.ndarray
    reference: np.ndarray
    reference_velocity: np.ndarray
    error: np.ndarray
    target: Any
    robot: Any
    previous_command: np.ndarray
    wheel_speed_limit: float | None
    wheel_acceleration_limit: float | None = None
    module_angles: np.ndarray | None = None


class ControlOutput(NamedTuple):
    """What a controller returns from ``step``.

    Attributes
    ----------
    wheel_speeds : (n,) array_like
        The wheel command u [rad/s] before the run's wheel-speed limit.
    state : object
        The controller's memory for the next step.
    flag : int
        0 for a normal step; any other value marks the step (kept per step in the result).
    """

    wheel_speeds: Any
    state: Any
    flag: int = 0


class KernelLaw(NamedTuple):
    """A law the batch engine's compiled kernels implement: u = G(θ)·v with
    v = ẋ* − g₁·e + g₂·I (I the error integral, held while saturated if ``anti_windup``).

    ``kind`` is ``"exponential"`` (g₂ unused) or ``"pi"``; ``gain_names`` are the controller
    fields that hold g₁ (and g₂), which a batch may vary per run.
    """

    kind: str
    gain_names: tuple
    gains: tuple
    anti_windup: bool
    wrap_heading: bool


@runtime_checkable
class Controller(Protocol):
    """A control law: ``start(robot, dt) -> state`` and ``step(s, state) -> ControlOutput``
    (see the module documentation)."""

    def start(self, robot, dt: float) -> Any:
        """The controller's memory at t = 0; raise SimulationError if the law cannot run."""
        ...

    def step(self, s: ControlStep, state) -> ControlOutput:
        """The wheel command at sample ``s.k`` and the memory for the next step."""
        ...


def check_controller(controller) -> None:
    """Refuse an object that does not implement :class:`Controller`."""
    if not all(callable(getattr(controller, m, None)) for m in ("start", "step")):
        raise SimulationError(
            f"controller = {type(controller).__name__} object: must implement the "
            f"omnikin.control.Controller interface (methods start(robot, dt) and "
            f"step(s, state)), like omnikin.ExponentialController"
        )


def wraps_heading(controller) -> bool:
    """Whether the loop wraps this controller's heading error (its ``wrap_heading``, default
    ``True``)."""
    return bool(getattr(controller, "wrap_heading", True))


def controller_name(controller) -> str:
    """The controller's ``name``, or its class name."""
    name = getattr(controller, "name", None)
    return name if isinstance(name, str) and name else type(controller).__name__
