"""k_S, k_V, k_A of each wheel from a logged run, as WPILib's SysId fits them.

The feedforward model V = k_S·sgn(u) + k_V·u + k_A·u̇ is a first-order system; with the voltage
held over each sample period T (what a motor controller does) it is exactly

    u_{k+1} = α·u_k + β·V_k + γ·sgn(u_k),    α = e^(−T·k_V/k_A), β = (1 − α)/k_V, γ = −β·k_S,

and SysId's ordinary least squares on (u_k, V_k, sgn u_k) → u_{k+1} gives k_V = (1 − α)/β,
k_S = −γ/β, k_A = −k_V·T/ln α (WPILib ``sysid`` FeedforwardAnalysis, the discrete-time OLS).
Samples where a wheel's speed changes sign within the period are left out (the friction term
switches inside them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from .._checks import finite_array, number
from ..errors import SimulationError

__all__ = ["FeedforwardFit", "fit_feedforward", "fit_logs", "PERIOD_JITTER", "PERIOD_SPREAD"]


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


def _pair(wheel_speeds, voltages):
    u = np.asarray(
        finite_array("wheel_speeds", wheel_speeds, None, "wheel", error=SimulationError),
        dtype=float,
    )
    v = np.asarray(
        finite_array("voltages", voltages, None, "wheel", error=SimulationError), dtype=float
    )
    if u.ndim == 1:
        u, v = u[:, None], v[:, None] if v.ndim == 1 else v
    if u.shape != v.shape or u.ndim != 2:
        raise SimulationError(
            f"wheel_speeds {u.shape} and voltages {v.shape}: must have one "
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


def fit_logs(logs) -> tuple[FeedforwardFit, float]:
    """Fit k_S, k_V, k_A per wheel from logged tests (:class:`omnikin.formats.logs.WheelLog`
    with ``speed_<i>`` and ``voltage_<i>`` columns), as WPILib's SysId does from its four
    tests (quasistatic and dynamic, forward and backward): one OLS over all of them.

    Parameters
    ----------
    logs : sequence of WheelLog
        One log per test, the same wheels, each sampled at a near-constant period.

    Returns
    -------
    (FeedforwardFit, float)
        The fit and the sample period T used [s] (the median step of the logs).

    Raises
    ------
    ConfigError
        A log without speed or voltage columns, logs of different wheel counts, or sample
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
    for log in logs:
        lacking = [
            f"{col}_1 .. {col}_{log.n_wheels}"
            for col, name in (("speed", "speeds"), ("voltage", "voltages"))
            if getattr(log, name, None) is None
        ]
        if lacking:
            raise ConfigError(
                f"{log.source}: header: no {' and no '.join(lacking)} columns; SysId needs "
                f"each wheel's measured speed [rad/s] and commanded voltage [V]"
            )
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
    return _fit([(log.speeds, log.voltages) for log in logs], period), period
