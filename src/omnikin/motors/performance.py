"""What a drivetrain can do, in every direction: top speed, acceleration, sprints, current draw.

Only numpy is needed for up to four wheels (:func:`analyse`, :func:`speed_profile`,
:func:`top_speed`); :func:`sprint` and larger robots need scipy.

Every answer comes from :func:`omnikin.motors.dynamics.acceleration_limit`, the largest
acceleration along a body direction at a given speed under the motors' torque-speed lines at the
sagging battery voltage, the current limit and traction.  A *sprint* in a direction is the
straight-line run from rest with that acceleration at every instant (the best a driver or a
controller can do without turning): v̇ = a*(v), integrated with scipy's RK45 (rtol 1e-10).

Definitions: *top speed* is the speed where a*(v) reaches 0 (the first wheel at its motors'
zero-torque speed, or the rolling resistance balanced); *time to top speed* and its distance are
to 99 % of it; *wheel_speed_limit* is each wheel's no-load speed at the battery's open-circuit
voltage; *wheel_acceleration_limit* is the largest bound A on every |u̇_i| such that the robot
can accelerate from rest in every direction at the rate A allows (min over directions of
a*(0)·max_i |g_i·d|), i.e. what to give the kinematic limiters so they never ask for more than
the motors and the floor can give.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from .._arrays import readonly
from ..errors import SimulationError
from .drivetrain import Drivetrain
from ._deps import scipy_module
from .dynamics import acceleration_limit, rotation_limit

__all__ = [
    "DEFAULT_DIRECTIONS",
    "PROFILE_POINTS",
    "TOP_FRACTION",
    "DrivetrainReport",
    "SpeedProfile",
    "Sprint",
    "analyse",
    "speed_profile",
    "sprint",
    "top_speed",
]

#: "Time to top speed" is the time to this fraction of it.
TOP_FRACTION = 0.99
#: Directions analysed unless told otherwise (every 15°).
DEFAULT_DIRECTIONS = 24


def _angles(directions: int | npt.ArrayLike) -> np.ndarray:
    if isinstance(directions, (int, np.integer)) and not isinstance(directions, bool):
        if not 1 <= directions <= 720:
            raise SimulationError(f"directions = {directions}: must be 1 to 720")
        return 2 * np.pi * np.arange(directions) / directions
    a = np.atleast_1d(np.asarray(directions, dtype=float))
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)):
        raise SimulationError("directions: must be a count or a list of finite angles [rad]")
    return a


def _illinois(f, lo, hi, f_lo, f_hi, tol, maxiter=100):
    """Vectorised regula falsi (Illinois) for f(x) = 0 with f(lo) > 0 ≥ f(hi)... any signs
    opposite; returns x with |hi − lo| ≤ tol or |f| tiny."""
    lo, hi, f_lo, f_hi = (np.array(v, dtype=float) for v in (lo, hi, f_lo, f_hi))
    side = np.zeros_like(lo)
    x = lo.copy()
    for _ in range(maxiter):
        den = f_hi - f_lo
        x = np.where(
            den != 0, hi - f_hi * (hi - lo) / np.where(den != 0, den, 1.0), 0.5 * (lo + hi)
        )
        x = np.clip(x, np.minimum(lo, hi), np.maximum(lo, hi))
        fx = f(x)
        same_as_lo = np.sign(fx) == np.sign(f_lo)
        lo = np.where(same_as_lo, x, lo)
        f_lo = np.where(same_as_lo, fx, f_lo)
        hi = np.where(same_as_lo, hi, x)
        f_hi = np.where(same_as_lo, f_hi, fx)
        f_hi = np.where(same_as_lo & (side > 0), 0.5 * f_hi, f_hi)
        f_lo = np.where(~same_as_lo & (side < 0), 0.5 * f_lo, f_lo)
        side = np.where(same_as_lo, 1.0, -1.0)
        if np.all((np.abs(hi - lo) <= tol) | (fx == 0)):
            break
    return x


def top_speed(
    dt: Drivetrain, directions: int | npt.ArrayLike = DEFAULT_DIRECTIONS, *, sag: bool = True
) -> np.ndarray:
    """Top speed [m/s] along each body direction (angles [rad] or a count of equally spaced
    ones): the speed where the largest acceleration falls to zero."""
    ang = _angles(directions)
    d = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=-1)
    rows = np.abs(d @ dt.robot.body_jacobian.T)
    v_kin = np.min(dt.wheel_free_speed / np.maximum(rows, 1e-300), axis=1)

    def acc(v):  # NaN (cannot even hold the motion) counts as "too fast"
        return np.nan_to_num(acceleration_limit(dt, ang, v, sag=sag).acceleration, nan=-1.0)

    a_top = acc(v_kin)
    if np.all(a_top >= 0):  # open circuit, no losses: exactly the kinematic limit
        return v_kin
    a0 = acc(np.zeros_like(v_kin))
    if np.any(a0 <= 0):
        return np.where(a0 <= 0, 0.0, v_kin)
    out = _illinois(acc, np.zeros_like(v_kin), v_kin, a0, a_top, 1e-12 * v_kin)
    return np.where(a_top >= 0, v_kin, out)


@dataclass(frozen=True)
class Sprint:
    """Straight-line runs from rest, one per body direction (angles ``directions`` [rad]).

    ``time`` [s] shape (K,), ``speed`` [m/s] and ``distance`` [m] shape (D, K) sampled on it;
    ``top_speed`` (D,) [m/s]; ``solution`` the scipy dense output (state: D distances then D
    speeds).
    """

    directions: np.ndarray
    top_speed: np.ndarray
    time: np.ndarray
    speed: np.ndarray
    distance: np.ndarray
    solution: Callable[[float], np.ndarray] = field(repr=False)

    def _first_time(self, index: int, values: np.ndarray) -> np.ndarray:
        brentq = scipy_module("optimize", "Sprint times").brentq

        out = np.full(len(self.directions), math.nan)
        for j, target in enumerate(values):
            series = self.speed[j] if index else self.distance[j]
            k = int(np.searchsorted(series, target))  # both rise monotonically
            if k >= len(self.time) or not math.isfinite(target):
                continue
            if k == 0:
                out[j] = self.time[0]
                continue
            row = index * len(self.directions) + j
            out[j] = brentq(
                lambda t, row=row, target=target: self.solution(t)[row] - target,
                self.time[k - 1],
                self.time[k],
                xtol=1e-14,
                rtol=1e-14,
            )
        return out

    def time_to_distance(self, distance: float) -> np.ndarray:
        """Time [s] to cover ``distance`` [m] in each direction (NaN beyond the run)."""
        return self._first_time(0, np.full(len(self.directions), float(distance)))

    def time_to_speed(self, speed) -> np.ndarray:
        """Time [s] to reach ``speed`` [m/s] (scalar or per direction; NaN if never)."""
        return self._first_time(
            1, np.broadcast_to(np.asarray(speed, dtype=float), (len(self.directions),))
        )

    def speed_at(self, t) -> np.ndarray:
        """Speeds [m/s], shape (D,) at time ``t`` [s] (within the run)."""
        return np.asarray(self.solution(float(t)))[len(self.directions) :]


def sprint(
    dt: Drivetrain,
    directions: int | npt.ArrayLike = DEFAULT_DIRECTIONS,
    *,
    distance: float = 5.0,
    sag: bool = True,
    rtol: float = 1e-10,
    samples: int = 400,
) -> Sprint:
    """Sprint from rest along each body direction until every direction has covered
    ``distance`` [m] and reached :data:`TOP_FRACTION` of its top speed.

    Raises
    ------
    SimulationError
        A direction in which the drivetrain cannot move at all (zero acceleration from rest).
    """
    solve_ivp = scipy_module("integrate", "omnikin.motors.performance.sprint").solve_ivp
    ang = _angles(directions)
    nd = len(ang)
    v_top = top_speed(dt, ang, sag=sag)
    a0 = acceleration_limit(dt, ang, 0.0, sag=sag).acceleration
    if np.any(a0 <= 0) or np.any(v_top <= 0):
        raise SimulationError(
            "the drivetrain cannot accelerate from rest in some direction "
            "(check the current limit, the rolling resistance and mu)"
        )
    tau = v_top / a0  # time constant of the approach, at the least
    t_end = float(np.max(distance / v_top + 8.0 * tau))

    def rhs(_t, y):
        v = np.clip(y[nd:], 0.0, None)
        a = acceleration_limit(dt, ang, v, sag=sag).acceleration
        return np.concatenate([v, a])

    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        np.zeros(2 * nd),
        method="RK45",
        rtol=rtol,
        atol=1e-12 * float(np.max(v_top)),
        dense_output=True,
    )
    if not sol.success:
        raise SimulationError(f"the sprint could not be integrated: {sol.message}")
    t = np.linspace(0.0, t_end, samples)
    y = sol.sol(t)
    return Sprint(
        readonly(ang),
        readonly(v_top),
        readonly(t),
        readonly(np.maximum.accumulate(y[nd:], axis=1)),
        readonly(np.maximum.accumulate(y[:nd], axis=1)),
        sol.sol,
    )


#: The speed profile samples v = v_top·(1 − e^(−s)) on this many s from 0 to S_END.
PROFILE_POINTS = 160
#: Last s of the profile: 1 − e^(−S_END) = 99.99 % of top speed.
S_END = math.log(1e4)


@dataclass(frozen=True)
class SpeedProfile:
    """Sprints from rest computed in the speed domain: t(v) = ∫dv/a*(v), x(v) = ∫v·dv/a*(v).

    With v = v_top·(1 − e^(−s)) the integrands are smooth and bounded up to the top speed (near
    it a*(v) ≈ (v_top − v)/τ, so dt ≈ τ·ds): a uniform grid in s and Simpson's rule give the
    run to 99.99 % of top speed from one batch of :func:`acceleration_limit` calls.  Agrees with
    :func:`sprint` (the time integration) to about 1e-4 (a test checks it).

    Arrays of shape (D, K): ``speed`` [m/s], ``time`` [s], ``distance`` [m], ``acceleration``
    [m/s²], ``battery_current`` [A], ``bus_voltage`` [V]; ``binding`` (D, K) strings.
    """

    directions: np.ndarray
    top_speed: np.ndarray
    speed: np.ndarray
    time: np.ndarray
    distance: np.ndarray
    acceleration: np.ndarray
    battery_current: np.ndarray
    bus_voltage: np.ndarray
    binding: tuple

    def time_to_distance(self, distance: float) -> np.ndarray:
        """Time [s] to cover ``distance`` [m] (beyond the profile: at its last speed)."""
        out = np.empty(len(self.directions))
        for j in range(len(out)):
            x, t = self.distance[j], self.time[j]
            out[j] = (
                np.interp(distance, x, t)
                if distance <= x[-1]
                else t[-1] + (distance - x[-1]) / self.speed[j, -1]
            )
        return out

    def time_to_speed(self, speed) -> np.ndarray:
        """Time [s] to reach ``speed`` [m/s] (scalar or per direction; NaN above the profile)."""
        target = np.broadcast_to(np.asarray(speed, dtype=float), (len(self.directions),))
        return np.array(
            [
                np.interp(v, self.speed[j], self.time[j]) if v <= self.speed[j, -1] else math.nan
                for j, v in enumerate(target)
            ]
        )

    def distance_at_time(self, t) -> np.ndarray:
        """Distance [m] covered at time ``t`` [s] in each direction."""
        return np.array(
            [
                np.interp(t, self.time[j], self.distance[j])
                if t <= self.time[j, -1]
                else self.distance[j, -1] + (t - self.time[j, -1]) * self.speed[j, -1]
                for j in range(len(self.directions))
            ]
        )

    def speed_at_time(self, t) -> np.ndarray:
        """Speed [m/s] at time ``t`` [s] in each direction."""
        return np.array(
            [np.interp(t, self.time[j], self.speed[j]) for j in range(len(self.directions))]
        )


def _cumulative_simpson(y: np.ndarray, h: float) -> np.ndarray:
    """∫ y ds from the first sample to each sample along the last axis (uniform step h, at least
    3 samples): each interval by the parabola through it and its neighbour (h/12·(5y₀ + 8y₁ −
    y₂), the last one mirrored), exact for quadratics."""
    inner = h / 12.0 * (5.0 * y[..., :-2] + 8.0 * y[..., 1:-1] - y[..., 2:])
    last = h / 12.0 * (-y[..., -3] + 8.0 * y[..., -2] + 5.0 * y[..., -1])
    steps = np.concatenate([inner, last[..., None]], axis=-1)
    return np.concatenate([np.zeros(y.shape[:-1] + (1,)), np.cumsum(steps, axis=-1)], axis=-1)


def speed_profile(
    dt: Drivetrain,
    directions: int | npt.ArrayLike = DEFAULT_DIRECTIONS,
    *,
    sag: bool = True,
    points: int = PROFILE_POINTS,
) -> SpeedProfile:
    """Sprints from rest in every direction, in the speed domain (:class:`SpeedProfile`)."""
    ang = _angles(directions)
    nd = len(ang)
    v_top = top_speed(dt, ang, sag=sag)
    if np.any(v_top <= 0):
        raise SimulationError(
            "the drivetrain cannot accelerate from rest in some direction "
            "(check the current limit, the rolling resistance and mu)"
        )
    s = np.linspace(0.0, S_END, points)
    v = v_top[:, None] * (1.0 - np.exp(-s))[None, :]  # (D, K)
    lim = acceleration_limit(dt, np.repeat(ang, points), v.ravel(), sag=sag)
    a = lim.acceleration.reshape(nd, points)
    if not np.all(a > 0):
        raise SimulationError(
            "the drivetrain stops accelerating below its top speed in some "
            "direction (a torque range that does not contain zero)"
        )
    dv_ds = v_top[:, None] * np.exp(-s)[None, :]
    t = _cumulative_simpson(dv_ds / a, s[1] - s[0])
    x = _cumulative_simpson(v * dv_ds / a, s[1] - s[0])
    shape = (nd, points)
    return SpeedProfile(
        readonly(ang),
        readonly(v_top),
        readonly(v),
        readonly(t),
        readonly(x),
        readonly(a),
        readonly(lim.battery_current.reshape(shape)),
        readonly(lim.bus_voltage.reshape(shape)),
        tuple(tuple(lim.binding[j * points : (j + 1) * points]) for j in range(nd)),
    )


@dataclass(frozen=True)
class DrivetrainReport:
    """Everything ``omnikin drivetrain`` prints, per direction (angles [deg] in the body frame)."""

    directions_deg: np.ndarray
    top_speed: np.ndarray
    acceleration: np.ndarray
    binding: tuple
    acceleration_at_half_speed: np.ndarray
    binding_at_half_speed: tuple
    time_to_top_speed: np.ndarray
    distance_to_top_speed: np.ndarray
    distance: float
    time_to_distance: np.ndarray
    peak_battery_current: np.ndarray
    min_bus_voltage: np.ndarray
    rotation_rate: float
    wheel_speed_limit: np.ndarray
    wheel_acceleration_limit: float
    profile: SpeedProfile = field(repr=False)

    def to_dict(self) -> dict:
        key = f"time_to_{self.distance:g}m"
        return {
            "directions_deg": self.directions_deg.tolist(),
            "top_speed": self.top_speed.tolist(),
            "acceleration": self.acceleration.tolist(),
            "binding": list(self.binding),
            "acceleration_at_half_speed": self.acceleration_at_half_speed.tolist(),
            "binding_at_half_speed": list(self.binding_at_half_speed),
            "time_to_top_speed": self.time_to_top_speed.tolist(),
            "distance_to_top_speed": self.distance_to_top_speed.tolist(),
            key: self.time_to_distance.tolist(),
            "peak_battery_current": self.peak_battery_current.tolist(),
            "min_bus_voltage": self.min_bus_voltage.tolist(),
            "rotation_rate": self.rotation_rate,
            "wheel_speed_limit": self.wheel_speed_limit.tolist(),
            "wheel_acceleration_limit": self.wheel_acceleration_limit,
            "top_fraction": TOP_FRACTION,
        }


def analyse(
    dt: Drivetrain,
    directions: int | npt.ArrayLike = DEFAULT_DIRECTIONS,
    *,
    distance: float = 5.0,
    sag: bool = True,
) -> DrivetrainReport:
    """The full report: sprints in every direction and what they imply (module docstring).

    Examples
    --------
    >>> from omnikin import presets
    >>> from omnikin.motors import DCMotor, Drivetrain
    >>> dt = Drivetrain(presets.four_mecanum(l1=0.3, l2=0.3, radius=0.0762),
    ...                 DCMotor.from_name("kraken-x60"), mass=55.0, gearing=6.75, mu=1.1)
    >>> rep = analyse(dt, 4)
    >>> rep.top_speed.round(3).tolist()        # forward, left, back, right [m/s]
    [7.022, 7.022, 7.022, 7.022]
    >>> rep.binding[0], round(float(rep.acceleration[0]), 3)     # μg/√2: rollers at 45°
    ('traction', 7.628)
    """
    pr = speed_profile(dt, directions, sag=sag)
    ang = pr.directions
    rest = acceleration_limit(dt, ang, 0.0, sag=sag)
    half = acceleration_limit(dt, ang, 0.5 * pr.top_speed, sag=sag)
    t_top = pr.time_to_speed(TOP_FRACTION * pr.top_speed)
    x_top = np.array([np.interp(t, pr.time[j], pr.distance[j]) for j, t in enumerate(t_top)])
    t_goal = pr.time_to_distance(distance)
    peak = np.empty(len(ang))
    vmin = np.empty(len(ang))
    for j in range(len(ang)):
        on = pr.distance[j] <= distance
        on[: max(1, int(np.argmin(on)) + 1)] = True  # up to the first sample past it
        peak[j] = np.max(pr.battery_current[j][on])
        vmin[j] = np.min(pr.bus_voltage[j][on])
    d = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=-1)
    wheel_rate = np.max(np.abs(d @ dt.robot.body_jacobian.T), axis=1)
    return DrivetrainReport(
        directions_deg=readonly(np.round(np.degrees(ang), 9)),
        top_speed=pr.top_speed,
        acceleration=readonly(rest.acceleration),
        binding=tuple(rest.binding),
        acceleration_at_half_speed=readonly(half.acceleration),
        binding_at_half_speed=tuple(half.binding),
        time_to_top_speed=readonly(t_top),
        distance_to_top_speed=readonly(x_top),
        distance=float(distance),
        time_to_distance=readonly(t_goal),
        peak_battery_current=readonly(peak),
        min_bus_voltage=readonly(vmin),
        rotation_rate=rotation_limit(dt),
        wheel_speed_limit=readonly(dt.wheel_free_speed),
        wheel_acceleration_limit=float(np.min(rest.acceleration * wheel_rate)),
        profile=pr,
    )
