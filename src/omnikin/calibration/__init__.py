"""Calibration of a robot's geometry from logs with ground truth (docs/real-data.md).

* :mod:`~omnikin.calibration.model` — the parameters (radii, size scale, tracker pose, wheel
  positions, drive and roller angles) and the robot they describe;
* :mod:`~omnikin.calibration.fit` — :func:`calibrate`: robust least squares on relative motion
  over stretches of path (or on the integrated path, as OptiOdom), standard errors;
* :mod:`~omnikin.calibration.identify` — what the logs can identify (SVD of the Jacobian);
* :mod:`~omnikin.calibration.slip` — per-wheel residuals and slip on real logs.

Importing this package loads scipy only when :func:`calibrate` runs.
"""

from .fit import Calibration, calibrate, evaluate
from .model import DEFAULT_FIT, FIT_KINDS, parse_fit

__all__ = ["calibrate", "Calibration", "evaluate", "DEFAULT_FIT", "FIT_KINDS", "parse_fit"]
