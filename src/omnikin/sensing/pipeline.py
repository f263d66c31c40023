"""The sensing path of one closed-loop run: sensors → slip detector → estimator.

:class:`SensingLoop` is what :func:`omnikin.simulation.loop.run_closed_loop` calls at each
sample when a run has an estimator: it reads the plant's sensors, updates the slip detector on
the encoder angles, feeds both to the estimator and returns the pose the controller sees.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import SimulationError
from .estimators import check_estimator
from .sensors import Sensors, SensorSuite
from .slip import SlipDetector

__all__ = ["Observation", "SensingLoop", "check_sensing"]


class Observation(NamedTuple):
    """The estimate of one sample: pose (3,), covariance (3, 3) or None, slip flag (0, i, −1)."""

    pose: np.ndarray
    covariance: np.ndarray | None
    slip: int


def check_sensing(sensors, estimator, slip_detector) -> None:
    """Refuse an estimator or detector without sensors, and values of the wrong kind."""
    if sensors is not None and not isinstance(sensors, Sensors):
        raise SimulationError(
            f"sensors = {type(sensors).__name__} object: must be an omnikin.sensing.Sensors"
        )
    if slip_detector is not None and not isinstance(slip_detector, SlipDetector):
        raise SimulationError(
            f"slip_detector = {type(slip_detector).__name__} object: must be "
            f"an omnikin.sensing.SlipDetector"
        )
    if estimator is None:
        if sensors is not None or slip_detector is not None:
            raise SimulationError(
                "sensors/slip_detector given without an estimator: pass "
                "estimator= (e.g. omnikin.sensing.WheelOdometry())"
            )
        return
    check_estimator(estimator)
    if sensors is None:
        raise SimulationError(
            f"estimator = {type(estimator).__name__}: needs sensors (pass "
            f"sensors=omnikin.sensing.Sensors(...); in a scenario file the "
            f"key 'sensors:')"
        )


class SensingLoop:
    """Sensors, slip detector and estimator of one run (see the module documentation)."""

    def __init__(
        self,
        robot,
        dt: float,
        initial_pose,
        sensors: Sensors,
        estimator,
        slip_detector: SlipDetector | None = None,
    ) -> None:
        check_sensing(sensors, estimator, slip_detector)
        self.suite = SensorSuite(sensors, robot.n_wheels, dt)
        self.detector = None if slip_detector is None else slip_detector.start(robot, dt)
        self.estimator = estimator.start(robot, dt, initial_pose, sensors)
        self.has_covariance = False

    def observe(self, k: int, plant) -> Observation:
        """The controller's view of sample ``k`` (call once per sample, in order)."""
        reading = self.suite.read(k, plant)
        slip = 0 if self.detector is None else self.detector.update(reading.wheel_angles)
        pose, cov = self.estimator.update(k, reading, slip)
        return Observation(np.asarray(pose, dtype=float), cov, slip)
