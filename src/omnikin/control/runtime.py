"""A robot's control loop on the robot: encoder angles (or counts), an optional gyro and the
clock in, wheel commands out, the pose estimate kept and slip flagged.

:class:`DriveLoop` is what a robotpy ``TimedRobot.robotPeriodic`` or a ROS 2 timer callback calls
once per cycle (50–250 Hz).  Everything that can be prepared is prepared when it is built: the
robot's single-command kernels (generated code, :mod:`omnikin.kinematics.fast`), the target's
reference sampled on the loop's time grid (linear interpolation between samples) and the law's
gains; a step then creates no NumPy array and runs plain float arithmetic — about 10–20 µs on
this machine for the exponential law with odometry (``python benchmarks/bench_runtime.py``).

The laws run here are the paper's two (:class:`~omnikin.ExponentialController`,
:class:`~omnikin.PIController`), with the arithmetic of their ``command`` and anti-windup;
the estimate is wheel odometry (exact SE(2) steps, :mod:`omnikin.kinematics.odometry`), with the
heading taken from a gyro when one is given.  The slip flag is the least-squares residual of the
wheel increments (rad/s) above ``slip_threshold`` (never raised for three wheels, whose residual
is identically zero).

From robotpy::

    class Robot(wpilib.TimedRobot):
        def robotInit(self):
            robot = omnikin.load_robot("/home/lvuser/py/robot.yaml")
            self.loop = DriveLoop(robot, omnikin.ExponentialController(2.0),
                                  omnikin.StaticTarget((2.0, 1.0, 0.0)), dt=0.02,
                                  duration=15.0, counts_per_revolution=42 * 6.75,
                                  wheel_speed_limit=80.0)
            self.timer = wpilib.Timer(); self.timer.start()

        def robotPeriodic(self):
            counts = [m.getEncoder().getPosition() for m in self.motors]   # robot's wheel order
            u = self.loop.step(self.timer.get(), counts,
                               gyro_heading=math.radians(self.gyro.getAngle()))
            for motor, w in zip(self.motors, u):
                motor.setReference(w, rev.ControlType.kVelocity)            # rad/s at the wheel

From a ROS 2 node (``rclpy``), in the timer callback: ``u = loop.step(now_s, joint_positions)``
then publish ``u`` as a ``std_msgs/Float64MultiArray`` to the wheel velocity controller.

Examples
--------
>>> import omnikin
>>> robot = omnikin.presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
>>> loop = DriveLoop(robot, omnikin.ExponentialController(2.0),
...                  omnikin.StaticTarget((1.0, 0.0, 0.0)), dt=0.02, duration=5.0)
>>> [round(u, 6) for u in loop.step(0.0, [0.0, 0.0, 0.0, 0.0])]    # 2 m/s towards x = 1
[40.0, 40.0, 40.0, 40.0]
>>> loop.pose
(0.0, 0.0, 0.0)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, cast

import numpy as np

from .._checks import number, refuse_unordered, show
from ..errors import SimulationError
from ..geometry import wrap_scalar
from ..kinematics.robot import Robot
from ..targets import StaticTarget
from .laws import ExponentialController, PIController

if TYPE_CHECKING:
    from ..targets.base import Target

__all__ = ["DriveLoop", "MAX_REFERENCE_SAMPLES"]

#: The most samples of a target's reference a loop prepares (duration / dt + 1).
MAX_REFERENCE_SAMPLES = 2_000_000


class DriveLoop:
    """One robot's control loop, stepped by the robot's own clock.

    Parameters
    ----------
    robot : Robot
        The robot (wheel order and signs its own).
    controller : ExponentialController or PIController
        The law.
    target : Target or (x, y, θ)
        What to track; a trajectory target is sampled on the grid k·dt up to ``duration``.
    dt : float
        The loop's nominal period [s] (the P-I integral uses the measured time between steps).
    duration : float
        How long the reference is prepared for [s]; after it, the last reference pose is held.
    initial_pose : (x, y, θ)
        The estimate at the first step [m, m, rad].
    counts_per_revolution : float, optional
        Encoder counts per wheel revolution: ``step`` then takes counts instead of radians.
    wheel_speed_limit : float, optional
        |u_i| ≤ limit [rad/s], the command scaled as a whole (direction kept).
    slip_threshold : float, optional
        Residual [rad/s] above which :attr:`slipping` is set (default: 5 % of the limit, or
        1 rad/s without one).

    Raises
    ------
    SimulationError
        A law other than the paper's two, bad numbers, or a reference too long to prepare.

    Examples
    --------
    >>> import omnikin
    >>> loop = DriveLoop(omnikin.presets.three_omni(), omnikin.PIController(1.0, 0.2),
    ...                  (0.5, 0.0, 0.0), dt=0.01, duration=2.0, wheel_speed_limit=20.0)
    >>> len(loop.step(0.0, [0.0, 0.0, 0.0])), loop.steps
    (3, 1)
    """

    __slots__ = (
        "robot",
        "controller",
        "dt",
        "duration",
        "_ik",
        "_fk",
        "_gb",
        "_n",
        "_ref",
        "_scale",
        "_limit",
        "_slip",
        "_kind",
        "_g1",
        "_g2",
        "_wrap",
        "_last",
        "_t_last",
        "_integral",
        "pose",
        "residual",
        "slipping",
        "steps",
    )

    def __init__(
        self,
        robot: Robot,
        controller: ExponentialController | PIController,
        target: Target | Sequence[float],
        *,
        dt: float,
        duration: float,
        initial_pose: Sequence[float] = (0.0, 0.0, 0.0),
        counts_per_revolution: float | None = None,
        wheel_speed_limit: float | None = None,
        slip_threshold: float | None = None,
    ) -> None:
        if not isinstance(robot, Robot):
            raise SimulationError(f"robot of type {type(robot).__name__}: must be an omnikin.Robot")
        if isinstance(controller, ExponentialController):
            self._kind, self._g1, self._g2 = "exponential", float(controller.gain), 0.0
        elif isinstance(controller, PIController):
            self._kind, self._g1, self._g2 = "pi", float(controller.kp), float(controller.ki)
        else:
            raise SimulationError(
                f"controller of type {type(controller).__name__}: DriveLoop runs "
                f"ExponentialController or PIController"
            )
        self._wrap = bool(controller.wrap_heading)
        self.robot, self.controller = robot, controller
        self.dt = number("dt", dt, low=0.0)
        controller.check_sample_time(self.dt)
        self.duration = number("duration", duration, low=0.0)
        samples = int(math.floor(self.duration / self.dt)) + 1
        if samples > MAX_REFERENCE_SAMPLES:
            raise SimulationError(
                f"duration / dt = {samples - 1} steps: at most "
                f"{MAX_REFERENCE_SAMPLES - 1} reference samples are prepared"
            )
        # (duck-typed: anything with evaluate() is a target, else a pose StaticTarget checks)
        reference = (
            cast("Target", target)
            if hasattr(target, "evaluate")
            else StaticTarget(cast("tuple[float, float, float]", target))
        )
        t = np.arange(samples) * self.dt
        pose, vel = reference.evaluate(t)
        self._ref = [tuple(map(float, p)) + tuple(map(float, v)) for p, v in zip(pose, vel)]
        self._n = robot.n_wheels
        self._gb = tuple(tuple(map(float, row)) for row in robot.body_jacobian)
        self._ik = robot.wheel_speeds_tuple
        self._fk = robot.world_velocity_tuple  # at θ = 0: the body twist G_b†·u
        self._scale = (
            1.0
            if counts_per_revolution is None
            else 2.0 * math.pi / number("counts_per_revolution", counts_per_revolution, low=0.0)
        )
        self._limit = (
            None
            if wheel_speed_limit is None
            else number("wheel_speed_limit", wheel_speed_limit, low=0.0)
        )
        default = 1.0 if self._limit is None else 0.05 * self._limit
        self._slip = (
            default if slip_threshold is None else number("slip_threshold", slip_threshold, low=0.0)
        )
        p0 = tuple(float(x) for x in np.asarray(initial_pose, dtype=float).reshape(3))
        if not all(math.isfinite(x) for x in p0):
            raise SimulationError(f"initial_pose = {p0}: must be three finite numbers")
        self.pose = p0
        self._last: tuple[float, ...] | None = None
        self._t_last: float | None = None  # set with _last
        self._integral = (0.0, 0.0, 0.0)
        self.residual = 0.0
        self.slipping = False
        self.steps = 0

    def reference(self, t: float) -> tuple[float, ...]:
        """(x*, y*, θ*, ẋ*, ẏ*, θ̇*) at time ``t`` [s]: linear between the prepared samples."""
        ref = self._ref
        s = t / self.dt
        if s <= 0.0:
            return ref[0]
        k = int(s)
        if k >= len(ref) - 1:
            last = ref[-1]
            return last[:3] + (0.0, 0.0, 0.0)
        a = s - k
        if a == 0.0:
            return ref[k]
        r0, r1 = ref[k], ref[k + 1]
        return tuple(x0 + a * (x1 - x0) for x0, x1 in zip(r0, r1))

    def step(self, t: float, wheel_angles, gyro_heading: float | None = None) -> tuple:
        """One cycle: update the estimate from the wheels (and gyro), return the wheel command.

        Parameters
        ----------
        t : float
            The robot's clock [s], increasing.
        wheel_angles : sequence of float
            Cumulative wheel angles [rad] (or counts, with ``counts_per_revolution``) in the
            robot's wheel order; positive drives the wheel centre along +α_i.
        gyro_heading : float, optional
            The measured world heading [rad] (gyro plus offset): replaces the wheels' rotation.

        Returns
        -------
        tuple of float
            Wheel speed commands [rad/s], within ``wheel_speed_limit``.

        Raises
        ------
        SimulationError
            Wrong count of angles, a value that is not finite, or time going backwards.
        """
        n = self._n
        k = wheel_angles.__class__
        if k is not list and k is not tuple and k is not np.ndarray:  # not read by its keys
            refuse_unordered(
                "wheel_angles", wheel_angles, "must be a sequence of numbers", error=SimulationError
            )
        if len(wheel_angles) != n:
            raise SimulationError(f"wheel_angles has {len(wheel_angles)} values: expected {n}")
        scale = self._scale
        angles = tuple([float(a) * scale for a in wheel_angles])
        for a in angles:
            if not a - a == 0.0:
                raise SimulationError(f"wheel_angles at t = {show(t)}: must be finite numbers")
        x, y, th = self.pose
        last, t_last = self._last, self._t_last
        if last is not None and t_last is not None:  # (both set by the first step)
            if not t > t_last:
                raise SimulationError(f"t = {show(t)}: must increase (last step at {t_last!r})")
            d = [a - b for a, b in zip(angles, last)]
            bx, by, w = self._fk(d, 0.0)  # the body increment G_b†·Δφ
            res2 = 0.0  # |Δφ − G_b·G_b†·Δφ|²
            for (g0, g1, g2), di in zip(self._gb, d):
                r = di - (g0 * bx + g1 * by + g2 * w)
                res2 += r * r
            self.residual = math.sqrt(res2) / (t - t_last)
            if gyro_heading is not None:
                w = wrap_scalar(float(gyro_heading) - th)
            self.slipping = n > 3 and self.residual > self._slip
            h = 0.5 * w  # exact SE(2) step (see interop/c_export)
            k = 1.0 - h * h / 6.0 + h**4 / 120.0 if abs(h) < 5e-5 else math.sin(h) / h
            c, s = math.cos(th + h), math.sin(th + h)
            x, y, th = x + k * (c * bx - s * by), y + k * (s * bx + c * by), th + w
            self.pose = (x, y, th)
        dt_meas = self.dt if t_last is None else t - t_last
        self._last, self._t_last = angles, t
        rx, ry, rth, vx, vy, vw = self.reference(t)
        ex, ey, eth = x - rx, y - ry, th - rth
        if self._wrap:
            eth = wrap_scalar(eth)
        g = self._g1
        if self._kind == "exponential":
            u = self._ik(vx - g * ex, vy - g * ey, vw - g * eth, th)
        else:
            ix, iy, ith = self._integral
            ki = self._g2
            u = self._ik(vx - g * ex + ki * ix, vy - g * ey + ki * iy, vw - g * eth + ki * ith, th)
        limit = self._limit
        peak = max(abs(v) for v in u)
        saturated = limit is not None and peak > limit
        if isinstance(self.controller, PIController) and not (
            saturated and self.controller.anti_windup
        ):
            ix, iy, ith = self._integral
            self._integral = (ix - dt_meas * ex, iy - dt_meas * ey, ith - dt_meas * eth)
        if saturated and limit is not None:  # (saturated implies a limit)
            f = limit / peak
            u = tuple([v * f for v in u])
        self.steps += 1
        return u
