"""An estimator of :mod:`omnikin.sensing` fed by a real robot's log (``omnikin.formats.logs``):
the sensing side of :mod:`omnikin.kinematics.replay` (kinematics does not know sensing)."""

from __future__ import annotations

import numpy as np

from .._checks import number
from ..kinematics.replay import heading_of
from ..kinematics.robot import Robot

__all__ = ["replay_estimator"]


def replay_estimator(
    robot: Robot, log, estimator, *, sensors=None, fix_every: int | None = None, slip_detector=None
):
    """Run an estimator of :mod:`omnikin.sensing` over a log, sample by sample.

    Parameters
    ----------
    robot : Robot
    log : WheelLog
    estimator : object with ``start(robot, dt, initial_pose, sensors)``
        :class:`~omnikin.sensing.WheelOdometry`, :class:`~omnikin.sensing.GyroOdometry`,
        :class:`~omnikin.sensing.KalmanFilter` or a user's own.
    sensors : omnikin.sensing.Sensors, optional
        What the estimator may assume (noise levels for the Kalman filter); default: exact
        encoders, a gyro if the log has one, pose fixes if ``fix_every`` is given.
    fix_every : int, optional
        Feed the ground truth as an absolute pose fix every this many samples.
    slip_detector : omnikin.sensing.SlipDetector, optional
        Run on the wheel angles; its flags go to the estimator.

    Returns
    -------
    estimate : ndarray, shape (N, 3)
        The estimator's pose after each sample (body frame = tracked frame: no offset).
    flags : ndarray of int, shape (N,)
        The slip detector's flags (zeros without one).
    """
    from ..sensing.sensors import Gyro, PoseSensor, SensorReading, Sensors, WheelEncoders

    log.require_wheels(robot.n_wheels)
    dt = float(np.median(np.diff(log.t)))
    gyro = (
        heading_of(log, "gyro", np.zeros(3))
        if (log.gyro_theta is not None or log.gyro_rate is not None)
        else None
    )
    if fix_every is not None:
        fix_every = int(number("fix_every", fix_every, low=1, low_open=False))
        log.require_truth("pose fixes are taken from it")
    if sensors is None:
        sensors = Sensors(
            encoders=WheelEncoders(counts_per_revolution=None),
            gyro=None if gyro is None else Gyro(),
            pose=None if fix_every is None else PoseSensor(rate=1.0 / (fix_every * dt)),
        )
    start = log.truth[0] if log.truth is not None else np.zeros(3)
    running = estimator.start(robot, dt, tuple(start), sensors)
    monitor = None if slip_detector is None else slip_detector.start(robot, dt)
    out = np.empty((len(log), 3))
    flags = np.zeros(len(log), dtype=int)
    for k in range(len(log)):
        fix = None
        if fix_every is not None and k > 0 and k % fix_every == 0:
            assert log.truth is not None  # log.require_truth above
            fix = np.array(log.truth[k])
        reading = SensorReading(
            np.array(log.angles[k]),
            None if gyro is None else float(gyro[k] - gyro[0]),
            fix,
            k if fix is not None else -1,
        )
        if monitor is not None:
            flags[k] = monitor.update(reading.wheel_angles)
        pose, _ = running.update(k, reading, int(flags[k]))
        out[k] = pose
    return out, flags
