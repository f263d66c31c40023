"""Time-optimal straight-line moves under the motors' torque-speed lines and traction.

From rest to rest over a distance D along a body direction d, heading held: at every speed v the
drivetrain can accelerate at most a⁺(v) and brake at most b(v) (both from
:func:`~omnikin.motors.dynamics.acceleration_limit`: braking at +v along d is accelerating along
−d).  The fastest move along the line is then bang-bang in the phase plane (Bobrow, Dubowsky
and Gibson 1985; Shin and McKay 1985 for path-constrained time-optimal motion): accelerate at
a⁺ until the speed v_s where the distance to stop at b equals the distance left, then brake at b.
v_s solves x⁺(v_s) + x⁻(v_s) = D with x⁺(v) = ∫₀^v w·dw/a⁺(w) and x⁻(v) = ∫₀^v w·dw/b(w); both
phases are then integrated in time (RK45, rtol 1e-10) and the trajectory is sampled on a grid.
Curved paths and rotation: :mod:`.path_time_optimal`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .._arrays import readonly
from ._deps import scipy_module
from ..errors import SimulationError
from .drivetrain import Drivetrain
from .dynamics import acceleration_limit
from .performance import top_speed

__all__ = ["StraightMove", "straight_line_move"]


@dataclass(frozen=True)
class StraightMove:
    """A time-optimal rest-to-rest move: ``duration`` [s], ``switch_speed`` [m/s] and
    ``switch_time`` [s]; on the sampling grid ``time`` (K,), ``distance``, ``speed``,
    ``acceleration`` (K,) [m, m/s, m/s²], ``wheel_torques`` (K, n) [N·m],
    ``contact_forces`` (K, n) [N] (magnitudes), ``torque_low``/``torque_high`` (K, n) the
    wheels' ranges there and ``traction`` (n,) μ·N_i [N]."""

    direction: float
    distance_goal: float
    duration: float
    switch_speed: float
    switch_time: float
    time: np.ndarray
    distance: np.ndarray
    speed: np.ndarray
    acceleration: np.ndarray
    wheel_torques: np.ndarray
    contact_forces: np.ndarray
    torque_low: np.ndarray
    torque_high: np.ndarray
    traction: np.ndarray


def _limits(dt: Drivetrain, ang: float, v: npt.ArrayLike, sag: bool, braking: bool):
    """(acceleration along d [m/s²], the limit object) at speeds v ≥ 0 along d, accelerating
    (braking=False) or braking (True: the largest deceleration, returned negative)."""
    v = np.atleast_1d(np.asarray(v, dtype=float))
    if braking:
        lim = acceleration_limit(dt, np.full(v.size, ang + math.pi), -v, sag=sag)
        return -lim.acceleration, lim
    lim = acceleration_limit(dt, np.full(v.size, ang), v, sag=sag)
    return lim.acceleration, lim


def straight_line_move(
    dt: Drivetrain,
    direction: float,
    distance: float,
    *,
    sag: bool = True,
    grid: float = 1e-3,
    rtol: float = 1e-10,
) -> StraightMove:
    """The time-optimal move of ``distance`` [m] along the body ``direction`` [rad] from rest
    to rest (module docstring), sampled every ``grid`` [s].

    Raises
    ------
    SimulationError
        A distance ≤ 0 or a direction in which the drivetrain cannot move.
    """
    solve_ivp = scipy_module("integrate", "straight_line_move").solve_ivp
    brentq = scipy_module("optimize", "straight_line_move").brentq

    if not (math.isfinite(distance) and distance > 0):
        raise SimulationError(f"distance = {distance!r}: must be a finite number > 0 [m]")
    ang = float(direction)
    v_top = float(top_speed(dt, [ang], sag=sag)[0])
    if v_top <= 0:
        raise SimulationError("the drivetrain cannot move in that direction")

    def acc(v):
        return float(_limits(dt, ang, [max(v, 0.0)], sag, False)[0][0])

    def brk(v):
        return float(-_limits(dt, ang, [max(v, 0.0)], sag, True)[0][0])

    # x⁺(v) with v = v_top(1 − e^(−s)) (bounded integrand up to top speed), x⁻(v) in v
    s_end = math.log(1e6)

    def up(s, y):
        v = v_top * (1.0 - math.exp(-s))
        dv = v_top * math.exp(-s)
        return [v * dv / acc(v)]

    def down(v, y):
        return [v / brk(v)]

    xs = solve_ivp(up, (0.0, s_end), [0.0], rtol=rtol, atol=1e-14, dense_output=True)
    xb = solve_ivp(down, (0.0, v_top), [0.0], rtol=rtol, atol=1e-14, dense_output=True)

    def gap(s):
        v = v_top * (1.0 - math.exp(-s))
        return float(xs.sol(s)[0] + xb.sol(v)[0] - distance)

    s_sw = brentq(gap, 0.0, s_end, xtol=1e-14, rtol=1e-14)
    v_sw = v_top * (1.0 - math.exp(-s_sw))

    def hit_switch(_t, y):
        return y[1] - v_sw

    hit_switch.terminal, hit_switch.direction = True, 1

    def stop(_t, y):
        return y[1]

    stop.terminal, stop.direction = True, -1

    t_guess = 10.0 * (distance / v_top + v_top / acc(0.0) + v_top / brk(0.0))
    ph1 = solve_ivp(
        lambda t, y: [y[1], acc(y[1])],
        (0.0, t_guess),
        [0.0, 0.0],
        rtol=rtol,
        atol=1e-13,
        events=hit_switch,
        dense_output=True,
    )
    if not ph1.t_events[0].size:
        raise SimulationError("the acceleration phase did not reach the switching speed")
    t_sw = float(ph1.t_events[0][0])
    x_sw = float(ph1.y_events[0][0][0])
    ph2 = solve_ivp(
        lambda t, y: [y[1], -brk(max(y[1], 0.0))],
        (t_sw, t_sw + t_guess),
        [x_sw, v_sw],
        rtol=rtol,
        atol=1e-13,
        events=stop,
        dense_output=True,
    )
    t_end = float(ph2.t_events[0][0])
    t = np.arange(0.0, t_end, grid)
    t = np.append(t, t_end) if t[-1] < t_end else t
    y = np.where(t[None, :] <= t_sw, ph1.sol(np.minimum(t, t_sw)), ph2.sol(np.clip(t, t_sw, t_end)))
    x, v = y[0], np.maximum(y[1], 0.0)
    first = t <= t_sw
    a = np.empty_like(t)
    a1, lim1 = _limits(dt, ang, v[first], sag, False)
    a2, lim2 = _limits(dt, ang, v[~first], sag, True)
    a[first], a[~first] = a1, a2
    tau = np.vstack([lim1.wheel_torques, lim2.wheel_torques])
    vb = np.concatenate([lim1.bus_voltage, lim2.bus_voltage])
    d = np.array([math.cos(ang), math.sin(ang), 0.0])
    gb = dt.robot.body_jacobian
    u = v[:, None] * (gb @ d)[None, :]
    bounds = dt.torque_bounds(u, vb[:, None])
    j = np.asarray(dt.wheel_inertia)  # (n,) after Drivetrain.__post_init__
    w = tau - dt.rolling_torque * np.sign(u) - j * (a[:, None] * (gb @ d))
    cb = np.cos([wh.beta for wh in dt.robot.wheels])
    force = np.abs(w) / (dt.robot.radii * cb)
    return StraightMove(
        ang,
        float(distance),
        t_end,
        v_sw,
        t_sw,
        readonly(t),
        readonly(x),
        readonly(v),
        readonly(a),
        readonly(tau),
        readonly(force),
        readonly(bounds.low),
        readonly(bounds.high),
        readonly(dt.mu * dt.normal_forces),
    )
