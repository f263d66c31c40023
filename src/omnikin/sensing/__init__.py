"""Sensors, state estimation and slip detection: a robot that does not know its pose.

* :mod:`~omnikin.sensing.sensors` — wheel encoders, gyro, absolute pose sensor (seeded noise);
* :mod:`~omnikin.sensing.estimators` — wheel odometry, odometry with gyro heading, an EKF;
* :mod:`~omnikin.sensing.slip` — slip detection from the least-squares residual;
* :mod:`~omnikin.sensing.pipeline` — how the closed loop runs them.

Pass ``sensors=``, ``estimator=`` (and ``slip_detector=``) to :func:`omnikin.simulate`; the
controller then sees the estimate.  See docs/estimation.md.
"""

from .estimators import ESTIMATORS, GyroOdometry, KalmanFilter, WheelOdometry
from .pipeline import Observation, SensingLoop
from .sensors import Gyro, PoseSensor, SensorReading, Sensors, SensorSuite, WheelEncoders
from .slip import SlipDetector

__all__ = [
    "WheelEncoders",
    "Gyro",
    "PoseSensor",
    "Sensors",
    "SensorReading",
    "SensorSuite",
    "WheelOdometry",
    "GyroOdometry",
    "KalmanFilter",
    "ESTIMATORS",
    "SlipDetector",
    "SensingLoop",
    "Observation",
]
