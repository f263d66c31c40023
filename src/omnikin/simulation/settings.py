"""``RunSettings``: the settings of one closed-loop run, validated once.

Every entry point that runs a closed loop — :func:`omnikin.simulate`,
:func:`omnikin.simulate_batch`, :func:`omnikin.physics.closed_loop`, :class:`omnikin.Scenario`
and the studies — takes ``settings=RunSettings(...)``.  The older keyword form
(``duration, dt, integrator=..., wheel_speed_limit=...``) still works: it builds a
:class:`RunSettings` on the way in (:func:`run_settings`), so each value is checked in one place,
:func:`check_settings`, and the lower layers receive the checked value, never the six keywords.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import describe, number, show
from ..errors import SimulationError
from .plant import INTEGRATORS

__all__ = [
    "RunSettings",
    "run_settings",
    "check_settings",
    "check_acceleration_limit",
    "time_grid",
    "MAX_STEPS",
]

#: The most samples one run may have (guards against a dt typo: 1e-9 s over an hour).
MAX_STEPS = 10_000_000


def time_grid(duration: float, dt: float) -> np.ndarray:
    """t_k = k·dt for k = 0 … K−1 with t_{K−1} < duration (tolerant of rounding in duration/dt)."""
    k = duration / dt
    n = int(round(k)) if abs(k - round(k)) < 1e-9 * max(1.0, k) else int(math.ceil(k))
    return np.arange(n) * dt


def check_settings(
    duration, dt, integrator: str = "exact", wheel_speed_limit=None, motor_time_constant=None
):
    """Validate run settings before any step; returns (duration, dt, limit, motor τ).
    (The wheel acceleration limit is checked by :func:`check_acceleration_limit`.)
    :class:`RunSettings` calls it; nothing else needs to."""
    duration = number("duration", duration, low=0.0)
    dt = number("dt", dt, low=0.0)
    if dt > duration:
        raise SimulationError(f"dt = {dt!r} s is longer than duration = {duration!r} s")
    if duration / dt > MAX_STEPS:
        raise SimulationError(
            f"duration/dt = {duration / dt:.3g} steps; at most {MAX_STEPS} are allowed in one run"
        )
    if integrator not in INTEGRATORS:
        raise SimulationError(
            f"integrator = {show(integrator)}: must be one of {', '.join(INTEGRATORS)}"
        )
    limit = (
        None
        if wheel_speed_limit is None
        else number("wheel_speed_limit", wheel_speed_limit, low=0.0)
    )
    tau = (
        None
        if motor_time_constant is None
        else number("motor_time_constant", motor_time_constant, low=0.0)
    )
    return duration, dt, limit, tau


def check_acceleration_limit(value) -> float | None:
    """The wheel acceleration limit [rad/s²] as a finite number > 0, or None."""
    return None if value is None else number("wheel_acceleration_limit", value, low=0.0)


@dataclass(frozen=True)
class RunSettings:
    """The settings of a closed-loop run, checked once when the value is made.

    Parameters
    ----------
    duration : float
        Length of the run [s]; the samples are t_k = k·dt with t_k < duration.
    dt : float
        Control period [s], at most ``duration`` (and at most 10⁷ samples per run).
    integrator : str
        ``"exact"`` (zero-order hold + SE(2) exponential, default) or ``"euler"`` (the paper's
        forward Euler step ẋ = G†u).
    wheel_speed_limit : float or None
        u_max [rad/s], the same for every wheel: the command vector is scaled as a whole so that
        max|u_i| ≤ u_max (None: no limit).
    wheel_acceleration_limit : float or None
        a_max [rad/s²]: the command changes by at most a_max·dt per wheel and step.
    motor_time_constant : float or None
        τ [s] of a first-order motor lag (None: ideal motors, as in the paper).

    Raises
    ------
    SimulationError
        A value that cannot work, naming it: ``dt = 2.0 s is longer than duration = 1.0 s``,
        ``wheel_speed_limit = -1.0: must be > 0``, an unknown integrator, too many steps.

    Examples
    --------
    >>> import omnikin
    >>> settings = omnikin.RunSettings(duration=4.0, dt=0.01, wheel_speed_limit=20.0)
    >>> settings.n_steps, settings.wheel_speed_limit
    (400, 20.0)
    >>> res = omnikin.simulate(omnikin.presets.three_omni(), omnikin.ExponentialController(0.8),
    ...                        (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), settings=settings)
    >>> res.t.size
    400
    >>> omnikin.RunSettings(1.0, 2.0)
    Traceback (most recent call last):
    ...
    omnikin.errors.SimulationError: dt = 2.0 s is longer than duration = 1.0 s
    """

    duration: float
    dt: float
    integrator: str = "exact"
    wheel_speed_limit: float | None = None
    wheel_acceleration_limit: float | None = None
    motor_time_constant: float | None = None

    def __post_init__(self) -> None:
        duration, dt, limit, tau = check_settings(
            self.duration,
            self.dt,
            self.integrator,
            self.wheel_speed_limit,
            self.motor_time_constant,
        )
        accel = check_acceleration_limit(self.wheel_acceleration_limit)
        for name, value in (
            ("duration", duration),
            ("dt", dt),
            ("wheel_speed_limit", limit),
            ("wheel_acceleration_limit", accel),
            ("motor_time_constant", tau),
        ):
            object.__setattr__(self, name, value)

    @property
    def n_steps(self) -> int:
        """Samples per run, K (the size of :meth:`time_grid`)."""
        return int(self.time_grid().size)

    def time_grid(self) -> np.ndarray:
        """The sample times t_k = k·dt < duration [s], shape (K,)."""
        return time_grid(self.duration, self.dt)


#: The keyword form's defaults (what a call without ``settings=`` gets).
_DEFAULTS = {
    "integrator": "exact",
    "wheel_speed_limit": None,
    "wheel_acceleration_limit": None,
    "motor_time_constant": None,
}


def run_settings(settings=None, duration=None, dt=None, **keywords) -> RunSettings:
    """The :class:`RunSettings` of a call: ``settings`` itself, or one built from the keyword
    form (``duration``, ``dt`` and any of ``integrator``, ``wheel_speed_limit``,
    ``wheel_acceleration_limit``, ``motor_time_constant``).

    Raises :class:`~omnikin.SimulationError` for a ``settings`` that is not a RunSettings, for
    both forms at once (a keyword away from its default beside ``settings``), and for a keyword
    form without ``duration`` or ``dt``.
    """
    unknown = set(keywords) - set(_DEFAULTS)
    if unknown:  # pragma: no cover - a programming error of a caller inside the library
        raise TypeError(f"run_settings: unknown keyword {sorted(unknown)[0]!r}")
    if settings is not None:
        if not isinstance(settings, RunSettings):
            raise SimulationError(
                f"settings = {describe(settings)}: must be an omnikin.RunSettings "
                f"(e.g. RunSettings(duration=5.0, dt=0.01))"
            )
        given = [
            k
            for k, v in {"duration": duration, "dt": dt, **keywords}.items()
            if v is not None and v != _DEFAULTS.get(k)
        ]
        if given:
            raise SimulationError(
                f"settings and {', '.join(given)}: give the run settings once, either as "
                f"settings=RunSettings(...) or as keywords"
            )
        return settings
    if duration is None or dt is None:
        missing = " and ".join(k for k, v in (("duration", duration), ("dt", dt)) if v is None)
        raise SimulationError(
            f"{missing}: missing; give duration and dt [s], or settings=RunSettings(duration, dt)"
        )
    return RunSettings(duration, dt, **{k: keywords.get(k, d) for k, d in _DEFAULTS.items()})
