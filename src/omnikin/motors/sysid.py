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

__all__ = ["FeedforwardFit", "fit_feedforward"]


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

    Raises
    ------
    SimulationError
        Arrays of different shapes, fewer than 10 usable samples, or data that do not determine
        a stable first-order model (α outside (0, 1)).
    """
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
    period = number("period", period, low=0.0)
    out = {k: np.empty(u.shape[1]) for k in ("k_s", "k_v", "k_a", "r_squared", "rms")}
    for i in range(u.shape[1]):
        now, nxt, volt = u[:-1, i], u[1:, i], v[:-1, i]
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
