"""Slip detection from the least-squares residual of the wheel encoders.

Wheels that roll agree on one rigid motion: their speeds lie in the range of the body Jacobian
G_b (Eq.25), and the residual r = (I − G_b·G_b†)·u (:meth:`omnikin.Robot.residual`) is zero.  A
wheel that slips spins at a speed no rigid motion explains, and leaves r ≠ 0.  The detector

1. takes the encoder angles over a sliding ``window`` (u = (φ_k − φ_{k−W})/(W·dt): quantisation
   errors cancel inside the window, so the noise floor falls as 1/W),
2. flags the step when ‖r‖ > ``threshold`` [rad/s] has held for ``hold_time`` seconds (a
   debounce, like cob_omni_drive_controller's stuck detector),
3. names the wheel when it can: a slip δ on wheel i gives r = (I − P)e_i·δ (P = G_b·G_b†), so the
   wheel is the column of I − P that r matches best (the largest normalised residual
   |r_j|/√(I − P)_jj).  That is only possible when no two columns of I − P are parallel: with
   four wheels I − P has rank 1 and every wheel leaves the same signature (the slip is seen,
   the wheel is not named); with six omni wheels the wheels are told apart.

**With three wheels the residual is identically zero** (G_b is square and invertible, so any
wheel speeds are explained by some rigid motion): slip cannot be detected from the wheels alone,
and :class:`SlipDetector` refuses such a robot.  Add a gyro and an absolute pose sensor to a
Kalman filter instead.

The flag of a step is 0 (no slip), the wheel number i ≥ 1 when it is named, or −1 when slip is
seen but the wheel cannot be named.

>>> from omnikin import presets
>>> det = SlipDetector(threshold=0.2, hold_time=0.0, window=0.01).start(presets.six_omni(), 0.01)
>>> det.identifiable
True
>>> SlipDetector().start(presets.three_omni(), 0.01)
Traceback (most recent call last):
...
omnikin.errors.SimulationError: slip_detector: the robot has 3 wheels, so the least-squares residual is identically zero and slip cannot be detected from the wheels alone (use a gyro and an absolute pose sensor with the Kalman filter)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import number
from ..errors import SimulationError

__all__ = ["SlipDetector", "SlipMonitor"]


@dataclass(frozen=True)
class SlipDetector:
    """Settings of the residual slip detector (see the module documentation).

    Parameters
    ----------
    threshold : float
        ‖r‖ [rad/s] above which the windowed residual counts as slip.
    hold_time : float
        How long [s] the residual must stay above ``threshold`` before the step is flagged.
    window : float
        Length [s] of the window over which the wheel speeds are measured (≥ one step).
    """

    threshold: float = 0.15
    hold_time: float = 0.05
    window: float = 0.1

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "threshold", number("slip_detector.threshold", self.threshold, low=0.0)
        )
        object.__setattr__(
            self,
            "hold_time",
            number("slip_detector.hold_time", self.hold_time, low=0.0, low_open=False),
        )
        object.__setattr__(self, "window", number("slip_detector.window", self.window, low=0.0))

    def start(self, robot, dt: float) -> SlipMonitor:
        """The running detector for ``robot`` sampled every ``dt`` seconds."""
        return SlipMonitor(self, robot, dt)


class SlipMonitor:
    """A :class:`SlipDetector` running on one robot (holds the window and the hold counter)."""

    def __init__(self, config: SlipDetector, robot, dt: float) -> None:
        n = robot.n_wheels
        gb = robot.body_jacobian
        self.projector = np.eye(n) - gb @ robot.body_pseudo_inverse  # I − P
        if n <= 3 or np.max(np.abs(self.projector)) < 1e-9:
            raise SimulationError(
                f"slip_detector: the robot has {n} wheels, so the least-squares residual is "
                f"identically zero and slip cannot be detected from the wheels alone (use a gyro "
                f"and an absolute pose sensor with the Kalman filter)"
            )
        self.config = config
        self.dt = float(dt)
        self.steps = max(1, int(round(config.window / dt)))
        self.hold = int(math.ceil(config.hold_time / dt - 1e-9))
        diag = np.clip(np.diag(self.projector), 0.0, None)
        self.scale = np.where(diag > 1e-12, 1.0 / np.sqrt(np.where(diag > 1e-12, diag, 1.0)), 0.0)
        cols = self.projector * self.scale  # columns of I − P, normalised
        gram = np.abs(cols.T @ cols)
        np.fill_diagonal(gram, 0.0)
        self.identifiable = bool(np.all(diag > 1e-12) and np.max(gram) < 1.0 - 1e-6)
        self.history: list[np.ndarray] = []
        self.count = 0
        self.residual = np.zeros(n)

    def update(self, wheel_angles) -> int:
        """Feed the encoder angles of the next sample; returns this step's flag (0, i or −1)."""
        phi = np.asarray(wheel_angles, dtype=float)
        self.history.append(phi)
        if len(self.history) > self.steps + 1:
            del self.history[0]
        if len(self.history) < 2:
            return 0
        span = (len(self.history) - 1) * self.dt
        r = self.projector @ ((phi - self.history[0]) / span)
        self.residual = r
        if float(np.linalg.norm(r)) > self.config.threshold:
            self.count += 1
        else:
            self.count = 0
        if self.count == 0 or self.count <= self.hold:
            return 0
        if not self.identifiable:
            return -1
        return int(np.argmax(np.abs(r) * self.scale)) + 1
