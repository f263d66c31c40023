"""A body-twist limiter and command timeout with ros2_controllers' semantics, as a Controller
wrapper for users who run omnikin's law behind a ros2 stack.

ros2's ``mecanum_drive_controller`` limits each axis of the commanded body twist
(``linear.x``, ``linear.y``, ``angular.z``) with control_toolbox's ``RateLimiter``.  Per axis and
per step, with v the new value, v₀ and v₁ the last two limited values and dt the period, it
applies, in this order:

1. **jerk** — only while |acceleration| grows, i.e. when (Δv − Δv₀)·Δv > 0 with Δv = v − v₀,
   Δv₀ = v₀ − v₁ (control_toolbox#240): Δv − Δv₀ is clamped to [min_jerk, max_jerk]·dt²;
2. **acceleration** — v − v₀ is clamped to a band that depends on the sign of the *previous*
   value v₀: [max_deceleration, max_acceleration]·dt if v₀ > 0,
   [max_acceleration_reverse, max_deceleration_reverse]·dt if v₀ < 0, and
   [max_acceleration_reverse, max_acceleration]·dt if v₀ = 0;
3. **velocity** — v is clamped to [min_velocity, max_velocity].

NaN switches a limit off: a NaN ``max_*`` disables its stage; a NaN ``min_velocity`` /
``min_jerk`` is −max; a NaN ``max_acceleration_reverse`` is −max_acceleration; a NaN
``max_deceleration`` is max_acceleration_reverse.  **Surprising rules of ros2 kept here** (set
``ros2_reverse_default=False`` for the documented behaviour instead):

* a NaN ``max_deceleration_reverse`` defaults to **+max_acceleration**, not to −max_deceleration
  as the parameter description suggests (ros2_controllers#2029, control_toolbox#671): driving
  backwards, the robot may then slow down only as fast as it may speed up forwards;
* the band is chosen by the sign of v₀, so a command that crosses zero in one step is limited by
  the deceleration band all the way to the other side;
* per-axis limits act on the twist, not on the wheels: they do not keep the direction of motion
  (a diagonal command whose x is limited but whose y is not bends), and they do not bound wheel
  speeds (ros2_controllers#1346, #470) — omnikin's wheel limits still apply after this wrapper.

Command timeout (``reference_timeout`` T, ros2 mecanum semantics): the inner law's command is
the "message"; with ``message_period`` P a new message arrives every P seconds (``None``: every
step).  A message older than T is dropped and the reference becomes zero, which the limiter then
brakes to (within its deceleration limits); T = 0 uses each message for one control cycle only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import number, show
from ..errors import SimulationError
from .controller import (
    ControlOutput,
    ControlStep,
    Controller,
    check_controller,
    controller_name,
)

__all__ = ["AxisLimits", "TwistLimiter", "LimitedController", "limit_axis"]

_NAN = math.nan
_SIGNS = {
    "max_velocity": 1,
    "max_acceleration": 1,
    "max_deceleration_reverse": 1,
    "max_jerk": 1,
    "min_velocity": -1,
    "max_deceleration": -1,
    "max_acceleration_reverse": -1,
    "min_jerk": -1,
}


@dataclass(frozen=True)
class AxisLimits:
    """ros2_controllers' limits of one twist axis (units of the axis: m/s or rad/s, per s, per
    s²).  NaN = not set.  ``max_*`` ≥ 0 except ``max_deceleration`` and
    ``max_acceleration_reverse`` (≤ 0), ``min_*`` ≤ 0 — as ros2 validates them.

    >>> AxisLimits(max_velocity=1.0, max_acceleration=2.0).band(0.5, False)
    (-2.0, 2.0)

    Parameters
    ----------
    max_velocity, min_velocity : float
        Bounds of the axis's velocity (NaN: off).
    max_acceleration, min_acceleration : float
        Bounds of its change per second (NaN: off).
    max_jerk, min_jerk : float
        Bounds of the change of the acceleration per second (NaN: off).

    Examples
    --------
    >>> AxisLimits(max_velocity=0.5).max_velocity
    0.5
    """

    max_velocity: float = _NAN
    min_velocity: float = _NAN
    max_acceleration: float = _NAN
    max_deceleration: float = _NAN
    max_acceleration_reverse: float = _NAN
    max_deceleration_reverse: float = _NAN
    max_jerk: float = _NAN
    min_jerk: float = _NAN

    def __post_init__(self) -> None:
        for key, sign in _SIGNS.items():
            value = getattr(self, key)
            if isinstance(value, (str, bytes, bool)):
                raise SimulationError(f"{key} = {show(value)}: must be a number or NaN (off)")
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise SimulationError(
                    f"{key} = {show(value)}: must be a number or NaN (off)"
                ) from None
            if math.isinf(v) or (not math.isnan(v) and v * sign < 0):
                raise SimulationError(
                    f"{key} = {show(value)}: must be {'>=' if sign > 0 else '<='} 0 or NaN (off)"
                )
            object.__setattr__(self, key, v)

    def band(self, v0: float, ros2_reverse_default: bool = True):
        """(dv_min, dv_max) per second for a previous value v0, with ros2's defaults."""
        amax = self.max_acceleration
        areverse = (
            -amax if math.isnan(self.max_acceleration_reverse) else self.max_acceleration_reverse
        )
        dec = areverse if math.isnan(self.max_deceleration) else self.max_deceleration
        if math.isnan(self.max_deceleration_reverse):
            drev = amax if ros2_reverse_default else -dec
        else:
            drev = self.max_deceleration_reverse
        if v0 > 0.0:
            return dec, amax
        if v0 < 0.0:
            return areverse, drev
        return areverse, amax


def limit_axis(
    v: float, v0: float, v1: float, dt: float, lim: AxisLimits, ros2_reverse_default: bool = True
) -> float:
    """One axis through jerk, then acceleration, then velocity limits (module documentation).

    >>> limit_axis(5.0, 0.0, 0.0, 0.1, AxisLimits(max_velocity=1.0, max_acceleration=2.0))
    0.2
    """
    if not math.isnan(lim.max_jerk):
        dv, dv0 = v - v0, v0 - v1
        if (dv - dv0) * dv > 0.0:
            jmin = -lim.max_jerk if math.isnan(lim.min_jerk) else lim.min_jerk
            da = min(max(dv - dv0, jmin * dt * dt), lim.max_jerk * dt * dt)
            v = v0 + dv0 + da
    if not math.isnan(lim.max_acceleration):
        lo, hi = lim.band(v0, ros2_reverse_default)
        v = v0 + min(max(v - v0, lo * dt), hi * dt)
    if not math.isnan(lim.max_velocity):
        vmin = -lim.max_velocity if math.isnan(lim.min_velocity) else lim.min_velocity
        v = min(max(v, vmin), lim.max_velocity)
    return v


@dataclass(frozen=True)
class TwistLimiter:
    """Per-axis limits of the body twist (``linear_x`` [m/s], ``linear_y`` [m/s],
    ``angular_z`` [rad/s]); ``ros2_reverse_default`` keeps ros2's default for an unset
    ``max_deceleration_reverse`` (+max_acceleration; module documentation).

    Parameters
    ----------
    linear_x, linear_y, angular_z : AxisLimits
        The limits of each axis (default: none).

    Examples
    --------
    >>> TwistLimiter(linear_x=AxisLimits(max_velocity=0.2)).linear_x.max_velocity
    0.2
    """

    linear_x: AxisLimits = field(default_factory=AxisLimits)
    linear_y: AxisLimits = field(default_factory=AxisLimits)
    angular_z: AxisLimits = field(default_factory=AxisLimits)
    ros2_reverse_default: bool = True

    def __post_init__(self) -> None:
        for key in ("linear_x", "linear_y", "angular_z"):
            if not isinstance(getattr(self, key), AxisLimits):
                raise SimulationError(f"{key} = {getattr(self, key)!r}: must be an AxisLimits")

    @classmethod
    def from_wheel_limits(
        cls, robot, wheel_speed_limit=None, wheel_acceleration_limit=None
    ) -> TwistLimiter:
        """Per-axis limits that a wheel limit allows along each axis alone.

        For each body axis e (v_x, v_y, ω) the velocity limit is the largest s with every
        |g_i·s e| ≤ L_i (:meth:`omnikin.Robot.max_speed`), the acceleration limit the same with
        the wheel acceleration limit (the map u = G_b·ξ is linear, so it holds for du/dt as for
        u).  A motion along several axes at once can still need more than a wheel gives: the
        loop's wheel limits apply after the limiter.

        Parameters
        ----------
        robot : Robot or SwerveRobot
        wheel_speed_limit : float or array_like, optional
            [rad/s], one value or one per wheel (a swerve robot: one value, each module's
            spin); ``None``: no velocity limits.
        wheel_acceleration_limit : float or array_like, optional
            [rad/s²]; ``None``: no acceleration limits.

        Returns
        -------
        TwistLimiter
            Velocity limits in m/s (rad/s for ω) and acceleration limits in m/s² (rad/s²),
            symmetric (``min_*`` unset = −max).

        Examples
        --------
        >>> from omnikin import presets
        >>> lim = TwistLimiter.from_wheel_limits(presets.four_mecanum(l1=0.25, l2=0.1,
        ...                                      radius=0.05), 60.0, 600.0)
        >>> round(lim.linear_x.max_velocity, 12), round(lim.linear_x.max_acceleration, 12)
        (3.0, 30.0)
        """
        from ..kinematics.swerve import SwerveRobot

        if isinstance(robot, SwerveRobot):  # a module's spin |u_i| is bounded, not a component
            from ..kinematics.swerve_command import SwerveCommandModel

            model = SwerveCommandModel(robot)

            def top(e, limit):
                return float(limit) / model.command_peak(model.body_wheel_speeds(e))
        else:

            def top(e, limit):
                return float(robot.max_speed(e, limit))

        axes = []
        for e in np.eye(3):
            kw = {}
            if wheel_speed_limit is not None:
                kw["max_velocity"] = top(e, wheel_speed_limit)
            if wheel_acceleration_limit is not None:
                kw["max_acceleration"] = top(e, wheel_acceleration_limit)
            axes.append(AxisLimits(**kw))
        return cls(*axes)

    def limit(self, twist, previous, before_previous, dt: float) -> np.ndarray:
        """The limited body twist (3,) given the last two limited twists."""
        axes = (self.linear_x, self.linear_y, self.angular_z)
        return np.array(
            [
                limit_axis(
                    float(twist[i]),
                    float(previous[i]),
                    float(before_previous[i]),
                    dt,
                    axes[i],
                    self.ros2_reverse_default,
                )
                for i in range(3)
            ]
        )


@dataclass(frozen=True)
class _State:
    inner: Any  # the inner law's memory
    v0: np.ndarray
    v1: np.ndarray
    message: np.ndarray | None
    message_time: float
    next_message: float


@dataclass(frozen=True)
class LimitedController:
    """``inner`` behind a ros2-style twist limiter and command timeout.

    Each step: the inner law's wheel command u (the "message", renewed every
    ``message_period`` s) → body twist ξ = G_b†·u → zero if the message is older than
    ``reference_timeout`` → :class:`TwistLimiter` per axis → u' = G_b·ξ'.

    >>> import omnikin
    >>> lim = TwistLimiter(linear_x=AxisLimits(max_velocity=0.2, max_acceleration=0.5))
    >>> c = LimitedController(omnikin.ExponentialController(2.0), lim)
    >>> res = omnikin.simulate(omnikin.presets.four_mecanum(), c,
    ...                        omnikin.StaticTarget((1.0, 0.0, 0.0)), (0.0, 0.0, 0.0),
    ...                        duration=1.0, dt=0.01)
    >>> v = res.robot.body_twist(res.wheel_speeds)[:, 0]
    >>> round(float(v.max()), 3), round(float(abs(np.diff(v)).max() / 0.01), 3)
    (0.2, 0.5)

    Parameters
    ----------
    inner : Controller
        The law whose command is limited.
    limiter : TwistLimiter
        Per-axis limits of the body twist.
    reference_timeout : float, optional
        A message older than this [s] is replaced by zero (ros2's ``cmd_vel_timeout``).
    message_period : float, optional
        The inner law's command is renewed every this many seconds (a ``cmd_vel`` rate).
    """

    inner: Controller
    limiter: TwistLimiter = field(default_factory=TwistLimiter)
    reference_timeout: float | None = None
    message_period: float | None = None

    def __post_init__(self) -> None:
        check_controller(self.inner)
        if not isinstance(self.limiter, TwistLimiter):
            raise SimulationError(f"limiter = {show(self.limiter)}: must be a TwistLimiter")
        if self.reference_timeout is not None:
            object.__setattr__(
                self,
                "reference_timeout",
                number("reference_timeout", self.reference_timeout, low=0.0, low_open=False),
            )
        if self.message_period is not None:
            object.__setattr__(
                self, "message_period", number("message_period", self.message_period, low=0.0)
            )

    @property
    def name(self) -> str:
        return f"{controller_name(self.inner)} + twist limiter"

    @property
    def wrap_heading(self) -> bool:
        return bool(getattr(self.inner, "wrap_heading", True))

    def start(self, robot, dt: float) -> _State:
        z = np.zeros(3)
        return _State(self.inner.start(robot, dt), z, z, None, -math.inf, 0.0)

    def step(self, s: ControlStep, state: _State) -> ControlOutput:
        out = self.inner.step(s, state.inner)
        u, inner_state = out[0], out[1]
        flag = out[2] if len(out) > 2 else 0
        message, t_msg, t_next = state.message, state.message_time, state.next_message
        fresh = self.message_period is None or s.t >= t_next - 1e-12
        if fresh:
            message = s.robot.body_twist(np.asarray(u, dtype=float))
            t_msg = s.t
            if self.message_period is not None:
                t_next = t_next + self.message_period * max(
                    1, math.floor((s.t - t_next) / self.message_period + 1e-9) + 1
                )
        timeout = self.reference_timeout
        stale = timeout is not None and (
            (timeout == 0.0 and not fresh) or (timeout > 0.0 and s.t - t_msg > timeout + 1e-12)
        )
        twist = np.zeros(3) if (stale or message is None) else message
        limited = self.limiter.limit(twist, state.v0, state.v1, s.dt)
        u_out = s.robot.body_wheel_speeds(limited)
        return ControlOutput(
            u_out, _State(inner_state, limited, state.v0, message, t_msg, t_next), flag
        )
