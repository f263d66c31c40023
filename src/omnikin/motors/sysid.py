"""k_S, k_V, k_A of each wheel from a logged run, as WPILib's SysId fits them.

The feedforward model V = k_S·sgn(u) + k_V·u + k_A·u̇ is a first-order system; with the voltage
held over each sample period T (what a motor controller does) it is exactly

    u_{k+1} = α·u_k + β·V_k + γ·sgn(u_k),    α = e^(−T·k_V/k_A), β = (1 − α)/k_V, γ = −β·k_S,

and SysId's ordinary least squares on (u_k, V_k, sgn u_k) → u_{k+1} gives k_V = (1 − α)/β,
k_S = −γ/β, k_A = −k_V·T/ln α (WPILib ``sysid`` FeedforwardAnalysis, the discrete-time OLS).
Samples where a wheel's speed changes sign within the period are left out (the friction term
switches inside them).

Currents instead of voltages
    A log with each wheel's measured motor current I_i (``current_<i>``, summed over its m
    motors) and no voltages is fitted on the voltage the motors had, V_i = R·I_i/m + G·u_i/K_v
    (the DC motor's armature equation, K_v its speed constant [rad/s per V], G the reduction,
    R its winding resistance: WPILib's ``DCMotor.getVoltage(torque, speed)`` with
    torque = K_t·I): :func:`voltages_from_currents`, which needs the drivetrain's motor and
    gearing.  The identity holds whatever limited the current (a current limit, battery sag), so
    the fit sees the friction and inertia the motor model does not know.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from .._checks import finite_array, number
from ..errors import SimulationError

__all__ = [
    "FeedforwardFit",
    "fit_feedforward",
    "fit_logs",
    "voltages_from_currents",
    "PERIOD_JITTER",
    "PERIOD_SPREAD",
]


@dataclass(frozen=True)
class FeedforwardFit:
    """Per wheel: ``k_s`` [V], ``k_v`` [V per rad/s], ``k_a`` [V per rad/s²], shape (n,), and the
    fit's ``r_squared`` and residual RMS ``rms`` [rad/s] of the predicted next speed."""

    k_s: np.ndarray
    k_v: np.ndarray
    k_a: np.ndarray
    r_squared: np.ndarray
    rms: np.ndarray

    def to_dict(self) -> dict:
        return {
            "k_s": self.k_s.tolist(),
            "k_v": self.k_v.tolist(),
            "k_a": self.k_a.tolist(),
            "r_squared": self.r_squared.tolist(),
            "rms": self.rms.tolist(),
        }


def fit_feedforward(wheel_speeds, voltages, period: float) -> FeedforwardFit:
    """Fit k_S, k_V, k_A per wheel from speeds u_k [rad/s] and the voltages V_k [V] held over
    each ``period`` [s]; both shape (K, n) (or (K,) for one wheel).

    Parameters
    ----------
    wheel_speeds, voltages : array_like
        (K, n) samples, one row per period.
    period : float
        The sample period T [s].

    Returns
    -------
    FeedforwardFit

    Raises
    ------
    SimulationError
        Arrays of different shapes, fewer than 10 usable samples, or data that do not determine
        a stable first-order model (α outside (0, 1)).

    Examples
    --------
    >>> import numpy as np
    >>> ks, kv, ka, T = 0.2, 0.1, 0.01, 0.01
    >>> a = np.exp(-T * kv / ka)
    >>> v = np.r_[np.full(50, 6.0), np.full(50, 3.0)]
    >>> u = [0.0]
    >>> for vk in v[:-1]:
    ...     u.append(a * u[-1] + (1 - a) / kv * (vk - ks))
    >>> fit = fit_feedforward(np.array(u[1:]), v[1:], T)
    >>> [round(float(x[0]), 9) for x in (fit.k_s, fit.k_v, fit.k_a)]
    [0.2, 0.1, 0.01]
    """
    u, v = _pair(wheel_speeds, voltages)
    period = number("period", period, low=0.0)
    return _fit([(u, v)], period)


def _pair(wheel_speeds, voltages, name: str = "voltages"):
    u = np.asarray(
        finite_array("wheel_speeds", wheel_speeds, None, "wheel", error=SimulationError),
        dtype=float,
    )
    v = np.asarray(finite_array(name, voltages, None, "wheel", error=SimulationError), dtype=float)
    if u.ndim == 1:
        u, v = u[:, None], v[:, None] if v.ndim == 1 else v
    if u.shape != v.shape or u.ndim != 2:
        raise SimulationError(
            f"wheel_speeds {u.shape} and {name} {v.shape}: must have one "
            f"shape (K samples, n wheels)"
        )
    return u, v


def _fit(segments, period: float) -> FeedforwardFit:
    """SysId's OLS over the samples of every segment (a segment's last sample is not paired
    with the next segment's first)."""
    n = segments[0][0].shape[1]
    out = {k: np.empty(n) for k in ("k_s", "k_v", "k_a", "r_squared", "rms")}
    for i in range(n):
        now = np.concatenate([u[:-1, i] for u, _ in segments])
        nxt = np.concatenate([u[1:, i] for u, _ in segments])
        volt = np.concatenate([v[:-1, i] for _, v in segments])
        keep = (np.sign(now) == np.sign(nxt)) & (now != 0.0)
        if keep.sum() < 10:
            raise SimulationError(
                f"wheel W{i + 1}: only {int(keep.sum())} usable samples (at "
                f"least 10 while the wheel turns one way)"
            )
        a = np.column_stack([now[keep], volt[keep], np.sign(now[keep])])
        coef, *_ = np.linalg.lstsq(a, nxt[keep], rcond=None)
        alpha, beta, gamma = (float(c) for c in coef)
        if not (0.0 < alpha < 1.0) or beta == 0.0:
            raise SimulationError(
                f"wheel W{i + 1}: the data do not determine a stable "
                f"first-order model (alpha = {alpha:.4g}); excite it with "
                f"voltage steps and ramps"
            )
        kv = (1.0 - alpha) / beta
        out["k_v"][i] = kv
        out["k_s"][i] = -gamma / beta
        out["k_a"][i] = -kv * period / math.log(alpha)
        res = nxt[keep] - a @ coef
        tot = nxt[keep] - nxt[keep].mean()
        out["r_squared"][i] = 1.0 - float(res @ res) / max(float(tot @ tot), 1e-300)
        out["rms"][i] = float(np.sqrt(np.mean(res**2)))
    return FeedforwardFit(**{k: readonly(val) for k, val in out.items()})


#: Sample periods of one log may differ from its median by at most this fraction …
PERIOD_JITTER = 0.1
#: … and the logs of one fit may have medians that differ by at most this fraction.
PERIOD_SPREAD = 0.01


def voltages_from_currents(wheel_speeds, currents, drivetrain) -> np.ndarray:
    """The voltage each wheel's motors had, V = R·I/m + G·u/K_v, from the wheel speeds u
    [rad/s] and the wheel's measured motor current I [A] (the sum over its m motors).

    Parameters
    ----------
    wheel_speeds, currents : array_like, shape (K, n)
    drivetrain : omnikin.motors.Drivetrain
        Its ``motor`` (R, K_v), ``gearing`` G and ``motors_per_wheel`` m.

    Returns
    -------
    ndarray, shape (K, n)
        [V].

    Examples
    --------
    >>> from omnikin import presets
    >>> from omnikin.motors import DCMotor, Drivetrain
    >>> dt = Drivetrain(presets.four_mecanum(), DCMotor.from_name("neo"), mass=20.0, gearing=8.45)
    >>> m = dt.motor
    >>> # at free speed, drawing the free current, the motor has its nominal voltage
    >>> u = m.free_speed / 8.45
    >>> v = voltages_from_currents([[u, u, u, u]], [[m.free_current] * 4], dt)
    >>> bool(abs(v[0, 0] - m.nominal_voltage) < 1e-12)
    True
    """
    u, i = _pair(wheel_speeds, currents, "currents")
    m = drivetrain.motor
    return m.R * i / drivetrain.motors_per_wheel + drivetrain.gearing * u / m.k_v


def fit_logs(logs, drivetrain=None) -> tuple[FeedforwardFit, float]:
    """Fit k_S, k_V, k_A per wheel from logged tests (:class:`omnikin.formats.logs.WheelLog`
    with ``speed_<i>`` and ``voltage_<i>`` columns, or ``current_<i>`` columns and the
    ``drivetrain``), as WPILib's SysId does from its four tests (quasistatic and dynamic,
    forward and backward): one OLS over all of them.

    Parameters
    ----------
    logs : sequence of WheelLog
        One log per test, the same wheels, each sampled at a near-constant period.
    drivetrain : omnikin.motors.Drivetrain, optional
        The motor model that turns a log's currents into the motors' voltages
        (:func:`voltages_from_currents`); a log with voltages uses them (measured, not modelled).

    Returns
    -------
    (FeedforwardFit, float)
        The fit and the sample period T used [s] (the median step of the logs).

    Raises
    ------
    ConfigError
        A log without speed columns or without voltage columns (and without currents and a
        ``drivetrain``), logs of different wheel counts, or sample
        periods that jitter by more than :data:`PERIOD_JITTER` or differ between logs by more
        than :data:`PERIOD_SPREAD` (one line naming the file).
    SimulationError
        Too few usable samples, or data that do not determine the model.

    Examples
    --------
    >>> import numpy as np
    >>> from omnikin.formats.logs import WheelLog
    >>> ks, kv, ka, T = 0.2, 0.1, 0.01, 0.01
    >>> a = np.exp(-T * kv / ka)
    >>> v = np.r_[np.full(50, 6.0), np.full(50, 3.0)]
    >>> u = [0.0]
    >>> for vk in v[:-1]:
    ...     u.append(a * u[-1] + (1 - a) / kv * (vk - ks))
    >>> log = WheelLog(t=np.arange(100) * T, angles=np.zeros((100, 1)),
    ...                speeds=np.array(u)[:, None], voltages=v[:, None])
    >>> fit, period = fit_logs([log])
    >>> round(float(fit.k_a[0]), 9), period
    (0.01, 0.01)
    """
    from ..errors import ConfigError

    logs = list(logs)
    if not logs:
        raise ConfigError("no logs given: expected one log per SysId test")
    periods = []
    volts = []
    for log in logs:
        lacking = [
            f"{col}_1 .. {col}_{log.n_wheels}"
            for col, name in (("speed", "speeds"), ("voltage", "voltages"))
            if getattr(log, name, None) is None
            and not (name == "voltages" and getattr(log, "currents", None) is not None)
        ]
        if lacking:
            raise ConfigError(
                f"{log.source}: header: no {' and no '.join(lacking)} columns; SysId needs "
                f"each wheel's measured speed [rad/s] and commanded voltage [V] (or measured "
                f"current [A], current_<i>, with the robot's drivetrain)"
            )
        if log.voltages is not None:
            volts.append(log.voltages)
        elif drivetrain is None:
            raise ConfigError(
                f"{log.source}: current_<i> columns without voltages: turning currents into "
                f"the motors' voltages needs the motor model (pass the robot file with its "
                f"drivetrain: section, --robot)"
            )
        elif log.n_wheels != drivetrain.robot.n_wheels:
            raise ConfigError(
                f"{log.source}: {log.n_wheels} wheels, but the drivetrain's robot has "
                f"{drivetrain.robot.n_wheels}"
            )
        else:
            volts.append(voltages_from_currents(log.speeds, log.currents, drivetrain))
        if log.n_wheels != logs[0].n_wheels:
            raise ConfigError(
                f"{log.source}: {log.n_wheels} wheels, but {logs[0].source} has "
                f"{logs[0].n_wheels}: the logs of one fit must share their wheels"
            )
        step = np.diff(log.t)
        med = float(np.median(step))
        worst = float(np.max(np.abs(step - med))) / med
        if worst > PERIOD_JITTER:
            k = int(np.argmax(np.abs(step - med)))
            raise ConfigError(
                f"{log.source}: row {k + 2}, column t: a step of {step[k]:.6g} s against the "
                f"median {med:.6g} s: the fit needs a near-constant sample period (a gap or "
                f"a dropped sample? split the log there)"
            )
        periods.append(med)
    period = float(np.median(periods))
    for log, med in zip(logs, periods):
        if abs(med - period) > PERIOD_SPREAD * period:
            raise ConfigError(
                f"{log.source}: sample period {med:.6g} s, but the logs' median is "
                f"{period:.6g} s: the logs of one fit must share their period"
            )
    return _fit([(log.speeds, v) for log, v in zip(logs, volts)], period), period
