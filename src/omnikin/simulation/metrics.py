"""Performance metrics of a run, all computable online (the batch engine uses the same
definitions).  Errors are e = x − x* (Eq.31) in (m, m, rad)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

__all__ = [
    "DEFAULT_REL_TOL",
    "DEFAULT_ABS_TOL",
    "Metrics",
    "compute_metrics",
    "settling_bands",
    "estimate_metrics",
    "SLIP_CODES",
]

#: Default settling band, relative to each component's initial error |e_c(0)| ...
DEFAULT_REL_TOL = 0.02
#: ... but never tighter than this absolute floor (1 mm, 1 mrad).
DEFAULT_ABS_TOL = 1e-3


def settling_bands(
    initial_error, rel_tol: float = DEFAULT_REL_TOL, abs_tol: float = DEFAULT_ABS_TOL
) -> np.ndarray:
    """Per-component band max(rel_tol·|e_c(0)|, abs_tol), shape (..., 3)."""
    return np.maximum(rel_tol * np.abs(np.asarray(initial_error, dtype=float)), abs_tol)


@dataclass(frozen=True)
class Metrics:
    """Scalar summaries of one run.

    Attributes
    ----------
    settling_time : float
        Earliest sample time after which every component stays within its band
        ``max(rel_tol·|e_c(0)|, abs_tol)`` until the end of the run; ``inf`` if the last sample is
        outside the band.  ``0`` if the run starts inside.
    settling_time_components : tuple of 3 floats
        The same per component (x, y, θ).
    overshoot : float
        Largest fraction by which a component crosses zero to the other side of its initial
        error: max_c max_t(−sign(e_c(0))·e_c(t)) / |e_c(0)|, over components with
        |e_c(0)| > abs_tol; 0 if none crosses.
    iae : float
        Integral of the error norm ∫‖e(t)‖ dt (rectangle rule over the samples) [m·s, rad·s mixed].
    iae_components, rms_error : tuples of 3 floats
        ∫|e_c| dt and the root-mean-square error per component.
    peak_wheel_speed : float
        max over samples and wheels of |u_i| [rad/s].
    final_error : tuple of 3 floats
        e at the last sample.
    rel_tol, abs_tol : float
        The band used for the settling times.

    Examples
    --------
    >>> import omnikin
    >>> res = omnikin.simulate(omnikin.presets.three_omni(), omnikin.ExponentialController(1.0),
    ...                        (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 8.0, 0.01)
    >>> m = res.metrics()
    >>> round(m.settling_time, 2), m.overshoot == 0.0
    (3.9, True)
    """

    settling_time: float
    settling_time_components: tuple
    overshoot: float
    iae: float
    iae_components: tuple
    rms_error: tuple
    peak_wheel_speed: float
    final_error: tuple
    rel_tol: float
    abs_tol: float

    def to_dict(self) -> dict:
        """Plain data for JSON (``inf`` becomes ``None``)."""
        from ..files import json_safe

        out = json_safe(asdict(self))
        assert isinstance(out, dict)  # json_safe maps a dict to a dict
        return out


def _settling(t, error, band) -> np.ndarray:
    """Per component: t of the first sample after the last one outside the band."""
    outside = np.abs(error) > band  # (K, 3)
    k = error.shape[0]
    out = np.zeros(3)
    for c in range(3):
        idx = np.nonzero(outside[:, c])[0]
        if idx.size == 0:
            out[c] = t[0]
        elif idx[-1] == k - 1:
            out[c] = np.inf
        else:
            out[c] = t[idx[-1] + 1]
    return out


def compute_metrics(
    t, error, wheel_speeds, *, rel_tol: float = DEFAULT_REL_TOL, abs_tol: float = DEFAULT_ABS_TOL
) -> Metrics:
    """Metrics of a run from its sample times (K,), errors (K, 3) and wheel speeds (K, n)."""
    t = np.asarray(t, dtype=float)
    e = np.asarray(error, dtype=float)
    u = np.asarray(wheel_speeds, dtype=float)
    dt = float(t[1] - t[0]) if t.size > 1 else 0.0
    e0 = e[0]
    band = settling_bands(e0, rel_tol, abs_tol)
    ts = _settling(t, e, band)
    moving = np.abs(e0) > abs_tol
    sign = np.sign(e0)
    crossing = np.max(-sign * e, axis=0) / np.where(moving, np.abs(e0), 1.0)
    overshoot = float(np.max(np.where(moving, np.maximum(crossing, 0.0), 0.0)))
    return Metrics(
        settling_time=float(np.max(ts)),
        settling_time_components=tuple(float(x) for x in ts),
        overshoot=overshoot,
        iae=float(np.sum(np.linalg.norm(e, axis=1)) * dt),
        iae_components=tuple(float(x) for x in np.sum(np.abs(e), axis=0) * dt),
        rms_error=tuple(float(x) for x in np.sqrt(np.mean(e**2, axis=0))),
        peak_wheel_speed=float(np.max(np.abs(u))) if u.size else 0.0,
        final_error=tuple(float(x) for x in e[-1]),
        rel_tol=float(rel_tol),
        abs_tol=float(abs_tol),
    )


#: What the CSV's ``slip`` column (and ``SimulationResult.slip``) holds, written beside the
#: numbers in ``metrics.json``.
SLIP_CODES = (
    "0: no slip detected; i >= 1: wheel i (W1 first) slipping; -1: slip detected, no wheel named"
)


def estimate_metrics(result) -> dict | None:
    """How well the estimate the controller saw followed the truth, and what the slip detector
    flagged, for a run with an estimator (``None`` without one).

    Returns
    -------
    dict or None
        ``estimate_error``: RMS, max and final position error [m] and heading error [rad] of
        x̂ − x; ``slip``: the number of flagged steps, the first flagged time [s] (``None`` if
        none) and the wheels named, with :data:`SLIP_CODES`.

    Examples
    --------
    >>> import omnikin
    >>> from omnikin.sensing import Sensors, WheelEncoders, WheelOdometry
    >>> res = omnikin.simulate(omnikin.presets.four_mecanum(), omnikin.ExponentialController(1.0),
    ...                        (1.0, 0.0, 0.0), (0, 0, 0), 1.0, 0.01,
    ...                        sensors=Sensors(encoders=WheelEncoders(), seed=1),
    ...                        estimator=WheelOdometry())
    >>> m = estimate_metrics(res)
    >>> m["estimate_error"]["final_position"] < 1e-3, m["slip"]["flagged_steps"]
    (True, 0)
    """
    est = getattr(result, "estimate", None)
    if est is None:
        return None
    est, pose = np.asarray(est, dtype=float), np.asarray(result.pose, dtype=float)
    d = est - pose
    pos = np.hypot(d[:, 0], d[:, 1])
    head = np.abs(np.angle(np.exp(1j * d[:, 2])))
    slip = getattr(result, "slip", None)
    flags = np.zeros(pose.shape[0], dtype=int) if slip is None else np.asarray(slip).astype(int)
    hit = np.nonzero(flags != 0)[0]
    return {
        "estimate_error": {
            "rms_position": float(np.sqrt(np.mean(pos**2))),
            "max_position": float(pos.max()),
            "final_position": float(pos[-1]),
            "rms_heading": float(np.sqrt(np.mean(head**2))),
            "max_heading": float(head.max()),
            "final_heading": float(head[-1]),
            "units": "m, rad; estimate minus truth",
        },
        "slip": {
            "flagged_steps": int(hit.size),
            "first_time": None if hit.size == 0 else float(result.t[hit[0]]),
            "wheels_named": sorted({int(w) for w in flags[hit] if w > 0}),
            "codes": SLIP_CODES,
        },
    }
