r"""Decoupled translation and heading control under wheel limits (the paper's future work, Sec VI).

The paper's laws drive the pose error to zero with one gain on all three axes and, when a wheel
limit binds, the whole command is scaled down: translation and heading slow down together.  At
the corners of the Fig. 11 figure-8 the tangent heading θ* whips round at up to 37 rad/s and
takes most of the wheels' capacity from the translation.  This law gives the two loops their own
gains, smooths the heading reference without delaying it, and shares the wheel capacity with
translation first.

The law (e = x − x*, Eq.31; θ continuous; w(·) wraps to (−π, π])
----------------------------------------------------------------------------------------------
*Heading reference.*  First the target's heading averaged over a window W centred on now, read
ahead along the target at the loop's own sample times (h = dt·min(round(W/(2·dt)), k) at step k,
so the window never reaches before t = 0; θ* unwrapped over the window):

    θ_w(t) = 1/(2h) ∫_{t−h}^{t+h} θ*(τ) dτ,      θ̇_w(t) = (θ*(t+h) − θ*(t−h)) / (2h)

(the trapezoidal rule on the samples t ± j·dt; θ_w = θ* for W = 0 or h = 0).  A centred
average has no lag: θ_w = θ* wherever θ* is linear in t, and at a figure-8 corner the turn
starts before the corner and ends after it, at a fraction of θ*'s peak rate.  The law reads the
target in blocks ahead and keeps them in its state (:mod:`omnikin.control.read_ahead`), so most
steps cost no target evaluation.  Then a rate-limited follower (state θ_r, θ_r,0 = θ_0), with
k̄_r = min(k_r, 1/dt):

    θ̇_r = clip(θ̇_w − k̄_r·w(θ_r − θ_w), −ω_r,max, ω_r,max),      θ_r,k+1 = θ_r,k + dt·θ̇_r

Translation and heading loops:

    v = ṗ* − k_p·e_xy                 (world frame, m/s)
    ω = θ̇_r − k_θ·w(θ − θ_r)          (rad/s)

Wheel command u = G(θ)·(v, ω) (Eq.27) = a + b·ω with a = G_b[:, :2]·R(θ)ᵀ·v (the translation's
share) and b = G_b[:, 2] (the heading's, independent of θ).  The wheels can take any u in the box
B = {lo ≤ u ≤ hi} of the speed limit L and the acceleration limit a_max
(:func:`omnikin.control.capacity.wheel_bounds`).

*Allocation, translation first.*  The commands the wheels can take, u = s·a + ω'·b ∈ B with
s ∈ [0, 1] the part of the translation served and ω' the heading rate, form a convex polygon in
(s, ω').  The law sends

1. s* = the largest s of the polygon with ω' between 0 and ω
   (:func:`~omnikin.control.capacity.largest_scale`, exact): the translation keeps its direction
   and loses as little speed as the wheels allow — 1 when it fits — and the heading may give up
   any part of its command for it, but is never turned against its loop or faster than it asks;
   only if no such point exists (the wheels are still turning the other way), over every ω';
2. ω* = ω clipped to the heading rates [ω_lo, ω_hi] that still fit with s* (within the same
   band; a 1-D interval: :func:`~omnikin.control.capacity.line_interval`) — the heading gets
   what is left, all of its command when that fits;
3. u = s*·a + ω*·b.  When no s ∈ [0, 1] fits at all (the wheels are moving too fast for one step
   of a_max to reach any such command), u = u_{k−1} + r·(a + b·ω − u_{k−1}) with the largest
   r ∈ [0, 1] in B — never beyond a limit.

Step 1 lets the heading rate be anything between 0 and the loop's, so the translation is not held
back by the heading's share of the acceleration budget: wheels already turning for the heading
keep turning while they carry the translation.  It never spins the robot up to make room (that
costs the translation on the next steps).  Each step's flag (:attr:`omnikin.SimulationResult.controller_flags`) is
0, or ``LIMITED`` (3) when the translation had to be scaled (s* < 1): the target cannot be
tracked within the limits there.

With no limit binding the law is two exponential loops, ė_xy = −k_p·e_xy, and the heading
follows θ_r at rate k_θ.  Why the window matters: a mecanum robot whose heading lags its motion
loses up to √2 of its translational capacity (its wheels add |v_x| + |v_y| of the body
velocity), and a rate-limited reference lags every corner; the centred window turns the robot
early instead, so a tangent heading stays in step with the path.

Parameters
----------
kp : float
    k_p > 0 [1/s], translation gain (default 1.5).
heading_gain : float
    k_θ > 0 [1/s], heading gain (default 3).
heading_window : float
    W ≥ 0 [s], the centred window of the heading reference (default 0.4 s; 0: none).
reference_gain : float
    k_r > 0 [1/s], how fast θ_r catches θ_w (default 50, capped at 1/dt).
max_heading_rate : float
    ω_r,max > 0 [rad/s], the rate limit of the heading reference (default 40).
wrap_heading : bool
    Wrap the heading error (default ``True``).
steering, steering_slack : bool, float
    On a swerve robot whose modules have a steering rate limit ρ_i (and a loop that reads their
    angles: :attr:`omnikin.control.ControlStep.module_angles`), ``steering=True`` makes the
    command steerable: the allocated command is blended with the previous one
    (:func:`omnikin.control.swerve_capacity.steer_blend`) so that no module is asked to point
    further than ρ_i·dt from where it points now, within a slack δ = ``steering_slack``·L
    [rad/s] (L the speed limit; default 0.02).  Default ``False``: the plant steers each
    module at its rate and it pushes only its aligned component meanwhile.  On the example
    swerve robots (``benchmarks/bench_swerve_control.py``) steering cuts the commanded
    misalignment beyond the modules' reach 2–10× but costs 1.8–7.6× the position RMS: the
    decoupled law's blend keeps the previous command's speed while the modules turn, so it
    rounds the path's corners; :class:`~omnikin.control.mpc.MPCController` plans with the
    same wedges at about the same tracking (docs/swerve.md).

The defaults were chosen on the Fig. 11 figure-8 with 150–350 rad/s wheel limits and 2000–6000
rad/s² and checked on the other Sec V scenarios (docs/real-robot.md gives the measurements).

Examples
--------
>>> import omnikin
>>> from omnikin.control.decoupled import DecoupledController
>>> res = omnikin.simulate(omnikin.presets.four_mecanum(), DecoupledController(),
...                        omnikin.StaticTarget((1.0, 0.5, 1.0)), (0.0, 0.0, 0.0),
...                        duration=6.0, dt=0.01, wheel_speed_limit=40.0,
...                        wheel_acceleration_limit=400.0)
>>> bool(abs(res.wheel_speeds).max() <= 40.0)
True
>>> bool(abs(res.error[-1]).max() < 1e-3)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import flag, number
from ..errors import SimulationError
from ..geometry import wrap_scalar
from ..kinematics.swerve_command import SwerveCommandModel
from .capacity import clip_to_bounds, largest_scale, line_interval, wheel_bounds
from .controller import ControlOutput, ControlStep
from .read_ahead import target_poses
from .swerve_capacity import (
    SIDES,
    exact_scale,
    from_rows,
    guard,
    polygon_rows,
    shrink,
    steer_blend,
    wedge_slack,
)

__all__ = [
    "DecoupledController",
    "DecoupledState",
    "window_heading",
    "window_average",
    "swerve_allocate",
    "LIMITED",
]

#: The step flag of a step on which the wheel limits could not carry the translation the loop
#: asked for (s* < 1): the target is not trackable there, reported per step, never silently.
LIMITED = 3


def window_average(samples, dt: float):
    """(mean, rate) of the heading samples θ*(t − h), …, θ*(t + h), dt apart (an odd number,
    already unwrapped): the trapezoidal mean and (θ*(t+h) − θ*(t−h))/(2h).

    >>> window_average(np.array([1.0, 1.5, 2.0, 2.5, 3.0]), 0.1)      # linear: no lag
    (2.0, 5.0)
    """
    th = np.asarray(samples, dtype=float)
    steps = th.size - 1
    mean = float((np.sum(th) - 0.5 * (th[0] + th[-1])) / steps)
    return mean, float((th[-1] - th[0]) / (steps * dt))


def window_heading(target, t: float, heading: float, window: float, dt: float):
    """(θ_w, θ̇_w) at time t = k·dt (module documentation): the target's heading averaged over
    ``window`` [s] centred on t, sampled dt apart, with its rate (``None`` when the window is
    empty).  ``heading`` is θ*(t) as the loop sees it; the samples are unwrapped next to it.

    >>> import omnikin
    >>> turn = omnikin.TrajectoryTarget.from_expressions("t", "0", theta="2*t")
    >>> [round(v, 12) for v in window_heading(turn, 1.0, 2.0, 0.2, 0.01)]   # linear: no lag
    [2.0, 2.0]
    """
    n = min(round(0.5 * window / dt), round(t / dt))
    if n <= 0:
        return heading, None
    pose, _ = target.evaluate(t + dt * np.arange(-n, n + 1))
    th = np.unwrap(np.asarray(pose, dtype=float)[:, 2])
    return window_average(th + (heading - th[n]), dt)


@dataclass(frozen=True)
class DecoupledState:
    """The law's memory: the rate-limited heading reference θ_r [rad] (``None`` before the first
    step), and the block of the target read ahead
    (:func:`omnikin.control.read_ahead.target_poses`)."""

    heading_reference: float | None = None
    block: tuple | None = None


@dataclass(frozen=True)
class DecoupledController:
    """Decoupled translation/heading law under wheel limits (see the module documentation for
    the equations).

    Parameters
    ----------
    kp : float
        Translation gain [1/s].
    heading_gain : float
        Heading gain [1/s].
    heading_window : float
        Width of the window of the target's heading averaged around now [s].
    reference_gain : float
        How fast the heading reference follows the windowed target heading [1/s].
    max_heading_rate : float
        The largest heading rate the law asks for [rad/s].
    wrap_heading : bool
        Wrap the heading error.
    steering : bool
        On a swerve robot, keep each module's command within its steering reach ρ_i·dt of its
        angle (module documentation).
    steering_slack : float
        δ as a fraction of the wheel-speed limit, in (0, 1].

    Examples
    --------
    >>> import omnikin
    >>> res = omnikin.simulate(omnikin.presets.four_mecanum(), DecoupledController(),
    ...                        (1.0, 0.0, 0.5), (0.0, 0.0, 0.0), 3.0, 0.01, wheel_speed_limit=30.0)
    >>> bool(abs(res.pose[-1] - [1.0, 0.0, 0.5]).max() < 0.05)
    True
    """

    kp: float = 1.5
    heading_gain: float = 3.0
    heading_window: float = 0.4
    reference_gain: float = 50.0
    max_heading_rate: float = 40.0
    wrap_heading: bool = True
    steering: bool = False
    steering_slack: float = 0.02

    def __post_init__(self) -> None:
        for key in ("kp", "heading_gain", "reference_gain", "max_heading_rate"):
            object.__setattr__(self, key, number(key, getattr(self, key), low=0.0))
        object.__setattr__(
            self,
            "heading_window",
            number(
                "heading_window",
                self.heading_window,
                low=0.0,
                low_open=False,
                high=60.0,
                high_open=False,
            ),
        )
        object.__setattr__(self, "wrap_heading", flag("wrap_heading", self.wrap_heading))
        object.__setattr__(self, "steering", flag("steering", self.steering))
        object.__setattr__(
            self,
            "steering_slack",
            number("steering_slack", self.steering_slack, low=0.0, high=1.0, high_open=False),
        )

    @property
    def name(self) -> str:
        return "decoupled"

    def start(self, robot, dt: float) -> DecoupledState:
        """Refuses a ``dt`` with which either loop of the ideal plant diverges
        (k·dt ≥ 2 for k = k_p, k_θ)."""

        for key in ("kp", "heading_gain"):
            if getattr(self, key) * dt >= 2.0:
                raise SimulationError(
                    f"{key} = {getattr(self, key):g}: with dt = {dt:g} s the sampled loop "
                    f"diverges ({key}*dt must be < 2): reduce the gain or dt"
                )
        return DecoupledState()

    def step(self, s: ControlStep, state: DecoupledState) -> ControlOutput:
        """u_k (module documentation); the new state carries θ_r,k+1."""
        th = float(s.pose[2])
        th_w, rate_w = float(s.reference[2]), float(s.reference_velocity[2])
        block = state.block
        n = min(round(0.5 * self.heading_window / s.dt), s.k)
        if n > 0:
            poses, block = target_poses(s, block, -n, 2 * n + 1)
            ahead = np.unwrap(poses[:, 2])
            th_w, rate_w = window_average(ahead + (th_w - ahead[n]), s.dt)
        th_r = th if state.heading_reference is None else state.heading_reference
        k_r = min(self.reference_gain, 1.0 / s.dt)
        rate = rate_w - k_r * wrap_scalar(th_r - th_w)
        rate = min(max(rate, -self.max_heading_rate), self.max_heading_rate)
        vx = float(s.reference_velocity[0]) - self.kp * float(s.error[0])
        vy = float(s.reference_velocity[1]) - self.kp * float(s.error[1])
        c, sn = math.cos(th), math.sin(th)
        gb = s.robot.body_jacobian
        a = gb[:, 0] * (c * vx + sn * vy) + gb[:, 1] * (-sn * vx + c * vy)
        omega = rate - self.heading_gain * wrap_scalar(th - th_r)
        swerve = isinstance(s.robot, SwerveCommandModel)
        allocate = swerve_allocate if swerve else self.allocate
        u, scale = allocate(
            a,
            gb[:, 2],
            omega,
            s.previous_command,
            s.wheel_speed_limit,
            s.wheel_acceleration_limit,
            s.dt,
        )
        if swerve and self.steering and s.module_angles is not None:
            rates = s.robot.swerve.steering_rate_limits
            if np.isfinite(rates).any():
                u, share = steer_blend(
                    u,
                    s.previous_command,
                    s.module_angles,
                    rates * s.dt,
                    wedge_slack(self.steering_slack, s, u),
                    s.wheel_acceleration_limit,
                    s.dt,
                )
                scale = min(scale, share)
        return ControlOutput(
            u, DecoupledState(th_r + s.dt * rate, block), LIMITED if scale < 1.0 else 0
        )

    @staticmethod
    def allocate(a, b, omega: float, previous, speed_limit, accel_limit, dt: float):
        """The allocation of the module documentation: ``(u, s*)`` with u ∈ B (s* = 0 for the
        last-resort step towards the command)."""
        u = a + b * omega
        if speed_limit is None and accel_limit is None:
            return u, 1.0
        lo, hi = wheel_bounds(previous, speed_limit, accel_limit, dt)
        if np.all(u >= lo) and np.all(u <= hi):
            return u, 1.0
        # the heading rate between 0 and ω (one more row of the box: 0·s + 1·ω'), else any
        rows = (
            np.append(a, 0.0),
            np.append(b, 1.0),
            np.append(lo, min(0.0, omega)),
            np.append(hi, max(0.0, omega)),
        )
        for aa, bb, ll, hh in (rows, (a, b, lo, hi)):
            scale = largest_scale(aa, bb, ll, hh)
            if scale is not None:
                w_lo, w_hi = line_interval(scale * aa, bb, ll, hh)
                if w_lo <= w_hi:
                    w = min(max(omega, w_lo), w_hi)
                else:  # s* on the polygon's edge: rounding only
                    w = 0.5 * (w_lo + w_hi) if math.isfinite(w_lo + w_hi) else 0.0
                return clip_to_bounds(scale * a + b * w, lo, hi), scale
        p = np.asarray(previous, dtype=float)
        r = min(max(line_interval(p, u - p, lo, hi)[1], 0.0), 1.0)
        return clip_to_bounds(p + r * (u - p), lo, hi), 0.0


def swerve_allocate(a, b, omega: float, previous, speed_limit, accel_limit, dt: float):
    """:meth:`DecoupledController.allocate` on a swerve robot: the same allocation on y = N·u,
    the module discs replaced by their inscribed 16-gons
    (:mod:`omnikin.control.swerve_capacity`), u recovered exactly from y; from that feasible
    scale the exact discs' largest scale and heading rate
    (:func:`~omnikin.control.swerve_capacity.exact_scale`, bisection), then
    :func:`~omnikin.control.swerve_capacity.guard` (rounding only).  Returns ``(u, s*)``."""
    if speed_limit is None and accel_limit is None:
        return a + b * omega, 1.0
    rows = polygon_rows(np.asarray(a).size // 2, SIDES)
    c = shrink(SIDES)
    y, scale = DecoupledController.allocate(
        rows @ a,
        rows @ b,
        omega,
        rows @ np.asarray(previous, dtype=float),
        None if speed_limit is None else float(speed_limit) * c,
        None if accel_limit is None else float(accel_limit) * c,
        dt,
    )
    exact = exact_scale(a, b, omega, previous, speed_limit, accel_limit, dt, scale)
    if exact is not None and exact[1] >= scale:
        return guard(exact[0], previous, speed_limit, accel_limit, dt), exact[1]
    return guard(from_rows(y, SIDES), previous, speed_limit, accel_limit, dt), scale
