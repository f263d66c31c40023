"""The numbers docs/swerve.md quotes for control and sensing on swerve robots, in one run: the
exponential law, the decoupled law and MPC on the three example swerve robots tracking a figure-8
and a circle under a tight module limit (position and heading RMS error, peak module spin over
the limit), and the swerve EKF against dead reckoning with two skids, and slip detection per
module; then the decoupled law and MPC with and without their steering wedges
(``steering=True``) on the figure-8 and a spinning drive (tracking, and the share of the
commanded contact speed pointing beyond the modules' reach).  No target is asserted; run ``python benchmarks/bench_swerve_control.py``."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

import omnikin
from omnikin.control.decoupled import DecoupledController
from omnikin.control.mpc import MPCController
from omnikin.formats.robot_file import load_robot
from omnikin.kinematics.swerve_command import SwerveCommandModel
from omnikin.sensing import (
    Gyro,
    KalmanFilter,
    PoseSensor,
    Sensors,
    SlipDetector,
    WheelEncoders,
    WheelOdometry,
)
from omnikin.simulation.plant import SlipEvent
from omnikin.simulation.swerve_plant import simulate_swerve
from omnikin.targets import TrajectoryTarget

ROBOTS = Path(omnikin.__file__).parent / "data" / "examples" / "robots"
NAMES = ["swerve_square", "swerve_three", "swerve_six_long"]
FIGURE_8 = TrajectoryTarget.from_expressions("sin(0.8*t)", "0.5*sin(1.6*t)", theta="0.8*t")
CIRCLE = TrajectoryTarget.from_expressions("cos(0.6*t)", "sin(0.6*t)", theta="0.6*t + 1.5708")
SENSE_CIRCLE = TrajectoryTarget.from_expressions("cos(0.5*t)", "sin(0.5*t)", theta="0.5*t")
DT = 0.01


def needed(robot, target, duration=10.0):
    model = SwerveCommandModel(robot)
    pose, vel = target.evaluate(np.arange(0.0, duration, DT))
    return max(model.command_peak(model.wheel_speeds(v, p[2])) for p, v in zip(pose, vel))


def run(robot, ctrl, target, lim):
    """One 10 s run under the module limit L and 10·L/s; (result, wall time, position RMS,
    heading RMS)."""
    x0 = tuple(target.evaluate(np.array([0.0]))[0][0])
    t0 = time.perf_counter()
    res = simulate_swerve(
        robot, ctrl, target, x0, 10.0, DT, wheel_speed_limit=lim, wheel_acceleration_limit=10 * lim
    )
    wall = time.perf_counter() - t0
    e = res.error
    pos = math.sqrt(float(np.mean(e[:, 0] ** 2 + e[:, 1] ** 2)))
    return res, wall, pos, math.sqrt(float(np.mean(e[:, 2] ** 2)))


def tracking() -> None:
    print(
        "target     robot            law          L [rad/s]  pos RMS [m]  head RMS [rad]  "
        "peak/L - 1   s/run"
    )
    for tname, target in (("figure-8", FIGURE_8), ("circle", CIRCLE)):
        for name in NAMES:
            robot = load_robot(ROBOTS / f"{name}.yaml", swerve=True)
            lim = 0.8 * needed(robot, target)
            for law, ctrl in (
                ("exponential", omnikin.ExponentialController(1.5)),
                ("decoupled", DecoupledController()),
                ("mpc", MPCController(horizon=20)),
            ):
                res, wall, pos, head = run(robot, ctrl, target, lim)
                peak = float(res.module_speeds.max()) / lim - 1.0
                print(
                    f"{tname:10s} {name:16s} {law:12s} {lim:9.2f}  {pos:11.4f}  {head:14.4f}  "
                    f"{peak:10.1e}  {wall:6.2f}"
                )


def aligned(robot):
    model = SwerveCommandModel(robot)
    pose, vel = SENSE_CIRCLE.evaluate(np.array([0.0]))
    return tuple(pose[0]), model.module_states(model.wheel_speeds(vel[0], pose[0][2])).angles


def sensing() -> None:
    noisy = dict(
        encoders=WheelEncoders(noise=1e-3), gyro=Gyro(noise_density=1e-3), pose=PoseSensor()
    )
    skids = [
        SlipEvent(wheel=1, start=3.0, duration=1.0, fraction=0.3),
        SlipEvent(wheel=2, start=8.0, duration=1.0, fraction=-0.3),
    ]
    print("\nrobot            estimate RMS [m], two skids, 12 s: odometry   EKF   EKF+detector")
    for name in NAMES:
        robot = load_robot(ROBOTS / f"{name}.yaml", swerve=True)
        x0, a0 = aligned(robot)
        out = []
        for est, det in (
            (WheelOdometry(), None),
            (KalmanFilter(), None),
            (KalmanFilter(), SlipDetector()),
        ):
            res = simulate_swerve(
                robot,
                omnikin.ExponentialController(1.0),
                SENSE_CIRCLE,
                x0,
                12.0,
                0.02,
                module_angles=a0,
                sensors=Sensors(**noisy, seed=1),
                estimator=est,
                slip_detector=det,
                slip_events=skids,
            )
            d = res.estimate - res.pose
            out.append(math.sqrt(float(np.mean(d[:, 0] ** 2 + d[:, 1] ** 2))))
        print(f"{name:16s} {out[0]:10.4f} {out[1]:8.4f} {out[2]:8.4f}")
    print(
        "\nrobot            module  first flag after slip start [s]  named right (share of "
        "flags in the slip)   flags on 3 clean runs"
    )
    for name in NAMES:
        robot = load_robot(ROBOTS / f"{name}.yaml", swerve=True)
        x0, a0 = aligned(robot)
        clean = 0
        for seed in range(3):
            res = simulate_swerve(
                robot,
                omnikin.ExponentialController(1.0),
                SENSE_CIRCLE,
                x0,
                8.0,
                DT,
                module_angles=a0,
                sensors=Sensors(**noisy, seed=seed),
                estimator=KalmanFilter(),
                slip_detector=SlipDetector(),
            )
            clean += int(np.count_nonzero(res.slip))
        for module in range(1, robot.n_modules + 1):
            res = simulate_swerve(
                robot,
                omnikin.ExponentialController(1.0),
                SENSE_CIRCLE,
                x0,
                6.0,
                DT,
                module_angles=a0,
                sensors=Sensors(**noisy),
                estimator=KalmanFilter(),
                slip_detector=SlipDetector(),
                slip_events=[SlipEvent(wheel=module, start=4.0, duration=1.0, fraction=0.3)],
            )
            flagged = np.flatnonzero(res.slip)
            inside = res.slip[(res.t >= 4.0) & (res.t < 5.0)]
            right = float(np.mean(inside[inside != 0] == module)) if np.any(inside) else 0.0
            first = res.t[flagged[0]] - 4.0 if flagged.size else math.inf
            print(f"{name:16s} {module:6d}  {first:31.2f}  {right:38.3f}   {clean}")


SPIN = TrajectoryTarget.from_expressions("0.5*t", "0", theta="3*t")


def beyond_reach(res, robot) -> float:
    """The share of the commanded contact speed pointing beyond the modules' reach: Σ|u_i|·
    sin(max(0, |a(u_i) − a_i| − ρ_i·dt)) / Σ|u_i| (angles mod π, a_i the module's angle)."""
    c = res.command.reshape(len(res.t), -1, 2)
    speed = np.hypot(c[..., 0], c[..., 1])
    off = np.abs(
        (np.arctan2(c[..., 1], c[..., 0]) - res.module_angles + math.pi / 2) % math.pi - math.pi / 2
    )
    beyond = np.maximum(0.0, off - robot.steering_rate_limits * DT)
    return float(np.sum(speed * np.sin(beyond)) / np.sum(speed))


def steering() -> None:
    """The laws with and without the steering wedges (``steering=True``), same runs."""
    print(
        "\nsteering   robot            law         steering  pos RMS [m]  head RMS [rad]  "
        "beyond reach   s/run"
    )
    for tname, target in (("figure-8", FIGURE_8), ("spin", SPIN)):
        for name in NAMES:
            robot = load_robot(ROBOTS / f"{name}.yaml", swerve=True)
            lim = 0.8 * needed(robot, target)
            for law, make in (
                ("decoupled", lambda st: DecoupledController(steering=st)),
                ("mpc", lambda st: MPCController(horizon=20, steering=st)),
            ):
                for st in (False, True):
                    res, wall, pos, head = run(robot, make(st), target, lim)
                    print(
                        f"{tname:10s} {name:16s} {law:11s} {'on' if st else 'off':8s}  "
                        f"{pos:11.4f}  {head:14.4f}  {beyond_reach(res, robot):12.5f}  "
                        f"{wall:6.2f}"
                    )


if __name__ == "__main__":
    tracking()
    sensing()
    steering()
