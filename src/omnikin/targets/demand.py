r"""What a target asks of the wheels: the wheel speeds and accelerations of following it exactly,
against the limits, known before any run.

A robot on the target's pose and moving with it turns its wheels at u*(t) = G(θ*(t))·ẋ*(t)
(Eq.27); between samples dt apart its wheels change by u*(t_k) − u*(t_{k−1}), the acceleration
the simulator's per-step limit compares with a_max·dt.  A target whose u* passes the wheel-speed
limit L, or whose change passes a_max, cannot be followed there by any controller — the run
still happens (the paper's scenarios on a real robot are such runs), and every controller then
reports those steps (the saturation factor of the paper's laws, the ``LIMITED`` flag of the
decoupled law and MPC).  :func:`wheel_demand` says so before the run, in one line.

The first step is apart: the robot starts at rest (u = 0 before the first command), so a target
that starts moving asks for u*(0) at once; that jump is reported as ``start_speed``, not as an
acceleration of the target.  A robot holding still needs no wheel speed at all in the kinematic
model, so a static target is always within any limit > 0.  A demand beyond a limit by no more
than :data:`ROUNDING` (1e-6) of it is within it: a time-optimal plan touches its limit by design,
and its samples land on the limit up to rounding.

>>> import omnikin
>>> fast = omnikin.TrajectoryTarget.from_expressions("4*t", "0")          # 4 m/s along x
>>> d = wheel_demand(omnikin.presets.four_mecanum(), fast, [0.0, 0.5, 1.0],
...                  wheel_speed_limit=50.0)
>>> round(d.peak_speed, 9), d.over_speed_fraction
(80.0, 1.0)
>>> d.message()
'the target needs wheel speeds up to 80 rad/s (t = 0 s) against the limit of 50 rad/s: beyond it at 100% of the samples'
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import apart, number
from ..errors import SimulationError
from .base import as_times

__all__ = ["ROUNDING", "WheelDemand", "wheel_demand"]

#: A demand beyond a limit by at most this fraction of the limit is rounding, not beyond it.
ROUNDING = 1e-6


@dataclass(frozen=True)
class WheelDemand:
    """The wheels' demand of following a target exactly (module documentation).

    Attributes
    ----------
    peak_speed : float
        max over samples and wheels of |u*| [rad/s], at ``peak_speed_time`` [s].
    peak_acceleration : float
        max of |u*(t_k) − u*(t_{k−1})|/dt over k ≥ 1 [rad/s²] (0 for one sample), at
        ``peak_acceleration_time``.
    start_speed : float
        max |u*(t_0)| [rad/s]: the jump from rest the first command would need.
    over_speed_fraction, over_acceleration_fraction : float
        The fraction of samples (of steps k ≥ 1) beyond the speed (acceleration) limit; 0 without
        that limit.
    wheel_speed_limit, wheel_acceleration_limit : float or None
        The limits compared with.

    Examples
    --------
    >>> import numpy as np, omnikin
    >>> d = wheel_demand(omnikin.presets.four_mecanum(), omnikin.StaticTarget((1.0, 0.0, 0.0)),
    ...                  np.arange(0.0, 1.0, 0.01))
    >>> d.peak_speed
    0.0
    """

    peak_speed: float
    peak_speed_time: float
    peak_acceleration: float
    peak_acceleration_time: float
    start_speed: float
    over_speed_fraction: float
    over_acceleration_fraction: float
    wheel_speed_limit: float | None
    wheel_acceleration_limit: float | None

    @property
    def within_limits(self) -> bool:
        """Whether a robot on the target can follow it without passing a limit (the start-up
        jump from rest aside)."""
        return self.over_speed_fraction == 0.0 and self.over_acceleration_fraction == 0.0

    def to_dict(self) -> dict:
        return dict(self.__dict__)

    def message(self) -> str:
        """One line: what the target needs beyond the limits ('' when within them)."""
        parts = []
        if self.over_speed_fraction > 0.0:
            peak, lim = apart([self.peak_speed, self.wheel_speed_limit], start=4)
            parts.append(
                f"wheel speeds up to {peak} rad/s (t = "
                f"{self.peak_speed_time:.4g} s) against the limit of "
                f"{lim} rad/s: beyond it at "
                f"{_share(self.over_speed_fraction)} of the samples"
            )
        if self.over_acceleration_fraction > 0.0:
            peak, lim = apart([self.peak_acceleration, self.wheel_acceleration_limit], start=4)
            parts.append(
                f"wheel accelerations up to {peak} rad/s² (t = "
                f"{self.peak_acceleration_time:.4g} s) against the limit of "
                f"{lim} rad/s²: beyond it at "
                f"{_share(self.over_acceleration_fraction)} of the steps"
            )
        return ("the target needs " + "; and ".join(parts)) if parts else ""


def _share(fraction: float) -> str:
    """A fraction as a percentage that is never '0%' for a fraction > 0."""
    return f"{fraction:.0%}" if fraction >= 0.005 else f"{fraction:.2g} (under 1%)"


def wheel_demand(
    robot,
    target,
    t,
    *,
    wheel_speed_limit: float | None = None,
    wheel_acceleration_limit: float | None = None,
) -> WheelDemand:
    """The demand of following ``target`` exactly at the sample times ``t`` (evenly spaced, as
    the simulator's; module documentation).

    Parameters
    ----------
    robot : Robot
    target : Target
        Anything with ``evaluate(t)``.
    t : array_like, shape (K,)
        Sample times [s].
    wheel_speed_limit, wheel_acceleration_limit : float, optional
        The limits to judge the demand against [rad/s, rad/s²].

    Returns
    -------
    WheelDemand
        Peak wheel speed and acceleration, when, and the share of samples beyond the limits.

    Examples
    --------
    >>> import numpy as np, omnikin
    >>> circle = omnikin.TrajectoryTarget.from_expressions(x="cos(t)", y="sin(t)")
    >>> d = wheel_demand(omnikin.presets.four_mecanum(), circle, np.arange(0, 6, 0.01),
    ...                  wheel_speed_limit=60.0)
    >>> d.peak_speed < 60.0
    True

    Raises
    ------
    SimulationError
        A limit that is not a number > 0, fewer than one sample, or a target that is not finite.
    """
    limit = (
        None
        if wheel_speed_limit is None
        else number("wheel_speed_limit", wheel_speed_limit, low=0.0)
    )
    accel = (
        None
        if wheel_acceleration_limit is None
        else number("wheel_acceleration_limit", wheel_acceleration_limit, low=0.0)
    )
    times = as_times(t)
    if times.size == 0:
        raise SimulationError("t: expected at least one sample time")
    pose, vel = target.evaluate(times)
    pose, vel = np.asarray(pose, dtype=float), np.asarray(vel, dtype=float)
    if not (np.all(np.isfinite(pose)) and np.all(np.isfinite(vel))):
        raise SimulationError("the target is not finite at the sample times")
    u = robot.wheel_speeds(vel, pose[:, 2])  # (K, n), Eq.27
    # what a limit bounds: |u_i| per wheel, or a model's own magnitudes (a swerve module's
    # spin |(u_ix, u_iy)|, and the change of its command as a disc)
    size = getattr(robot, "magnitudes", np.abs)
    speed = np.max(size(u), axis=1)
    k_speed = int(np.argmax(speed))
    if times.size > 1:
        dt = float(times[1] - times[0])
        change = np.max(size(np.diff(u, axis=0)), axis=1) / dt
        k_acc = int(np.argmax(change))
        peak_acc, acc_time = float(change[k_acc]), float(times[k_acc + 1])
    else:
        change = np.zeros(0)
        peak_acc, acc_time = 0.0, float(times[0])
    over_speed = 0.0 if limit is None else float(np.mean(speed > limit * (1.0 + ROUNDING)))
    over_acc = (
        0.0
        if accel is None or change.size == 0
        else float(np.mean(change > accel * (1.0 + ROUNDING)))
    )
    return WheelDemand(
        float(speed[k_speed]),
        float(times[k_speed]),
        peak_acc,
        acc_time,
        float(speed[0]),
        over_speed,
        over_acc,
        limit,
        accel,
    )
