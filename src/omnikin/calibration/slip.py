"""What the wheels' least-squares residual says about a real log: slip, and the sensing models.

Wheels that roll agree on one rigid motion; the part of their increments no rigid motion
explains is the residual r = (I − G_b·G_b†)·Δφ (:meth:`omnikin.Robot.residual`).  On a log:

* :func:`detect_slip` runs :class:`omnikin.sensing.SlipDetector` over the log's wheel angles
  and returns its flags and the slip events (start, end, wheel or −1 when the wheel cannot be
  named);
* :func:`sensing_statistics` estimates the encoder noise and the slip level that the
  sensing models take (:class:`omnikin.sensing.WheelEncoders` ``noise``,
  :class:`omnikin.sensing.KalmanFilter` ``slip_std``) from the residual: an encoder random walk of
  σ per sample leaves E‖r‖² = σ²·(n − 3) per sample; a slip of ``slip_std``·Δφ_i per wheel leaves
  E‖r‖² = slip_std²·Σ_i (I − P)_ii·Δφ_i².

A robot with three wheels has no residual (G_b is square): nothing here can be estimated from
its wheels alone, and both functions say so.  A slip that every wheel shares (the whole robot
skids, or every wheel's effective radius shrinks together) is in the range of G_b: the residual
does not see it — only a calibration against ground truth does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["SlipEvent", "detect_slip", "sensing_statistics"]


@dataclass(frozen=True)
class SlipEvent:
    """A stretch of samples the detector flagged: times [s] and the wheel (1-based; −1: seen,
    not named)."""

    start: float
    end: float
    wheel: int


def _check(robot, log, what: str) -> None:
    log.require_wheels(robot.n_wheels)
    if robot.n_wheels <= 3:
        raise ConfigError(
            f"{log.source}: {what} needs the wheels' least-squares residual, and a "
            f"robot of {robot.n_wheels} wheels has none (its wheels explain any "
            f"motion); use a gyro or ground truth"
        )


def detect_slip(robot, log, detector=None):
    """The slip detector's flags over ``log`` (one per sample) and the events they form.

    Parameters
    ----------
    robot : Robot
    log : WheelLog
    detector : omnikin.sensing.SlipDetector, optional
        Default ``SlipDetector()`` (0.15 rad/s over 0.1 s, held 0.05 s).

    Returns
    -------
    flags : ndarray of int, shape (N,)
    events : list of SlipEvent
    """
    from ..sensing.slip import SlipDetector

    _check(robot, log, "slip detection")
    det = SlipDetector() if detector is None else detector
    monitor = det.start(robot, float(np.median(np.diff(log.t))))
    flags = np.array([monitor.update(a) for a in log.angles], dtype=int)
    events = []
    on = np.flatnonzero(flags != 0)
    if on.size:
        breaks = np.flatnonzero(np.diff(on) > 1)
        starts = np.concatenate([[on[0]], on[breaks + 1]])
        ends = np.concatenate([on[breaks], [on[-1]]])
        for a, b in zip(starts, ends):
            named = flags[a : b + 1][flags[a : b + 1] > 0]
            wheel = int(np.bincount(named).argmax()) if named.size else -1
            events.append(SlipEvent(float(log.t[a]), float(log.t[b]), wheel))
    return flags, events


def sensing_statistics(robot, logs) -> dict:
    """Encoder noise and slip level estimated from the logs' residuals (module docstring).

    Returns
    -------
    dict
        ``encoder_noise`` [rad per sample, random walk], ``slip_std`` [fraction of a wheel's
        increment], ``residual_rms`` [rad per sample], ``samples``.
    """
    logs = list(logs)
    if not logs:
        raise ConfigError("sensing_statistics: no logs given")
    num = den = 0.0
    count = 0
    p = np.eye(robot.n_wheels) - robot.body_jacobian @ robot.body_pseudo_inverse
    diag = np.clip(np.diag(p), 0.0, None)
    for log in logs:
        _check(robot, log, "estimating encoder noise and slip")
        d = np.diff(log.angles, axis=0)
        r = d @ p.T
        num += float(np.sum(r * r))
        den += float(np.sum(d * d * diag))
        count += d.shape[0]
    msq = num / count
    return {
        "encoder_noise": math.sqrt(msq / (robot.n_wheels - 3)),
        "slip_std": math.sqrt(num / den) if den > 0 else 0.0,
        "residual_rms": math.sqrt(msq),
        "samples": count,
    }
