"""Replay and calibration speed (issue 21): dead reckoning of a whole log at once (target
≥ 1e6 samples/s, and equal to a per-sample omnikin.Odometry loop to 1e-12 m), and the
calibration of a 100-run data set (target ≤ 30 s).  Prints the measured numbers.

The 100 runs are OptiOdom's omni3 runs (../shared/data/realdata, see bench_optiodom.py) repeated
until there are 100, when the data is there; otherwise 100 synthetic runs of the same length
(60 s at 25 Hz) of the shipped omni3 robot with perturbed radii.
"""

from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from omnikin import Odometry, presets
from omnikin.calibration import calibrate
from omnikin.formats.logs import WheelLog
from omnikin.kinematics.replay import body_to_tracker, dead_reckon

sys.path.insert(0, str(Path(__file__).resolve().parent))


def replay_speed() -> bool:
    robot = presets.four_mecanum()
    rng = np.random.default_rng(0)
    n = 2_000_000
    angles = np.cumsum(rng.normal(0.0, 0.1, (n, 4)), axis=0)
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        poses = dead_reckon(robot, angles, (1.0, 2.0, 0.3))[0]
        best = min(best, time.perf_counter() - t0)
    rate = n / best
    k = 20_000
    odo = Odometry.start(robot, (1.0, 2.0, 0.3))
    t0 = time.perf_counter()
    for i in range(1, k + 1):
        odo = odo.update(angles[i] - angles[i - 1])
    loop_rate = k / (time.perf_counter() - t0)
    diff = float(np.max(np.abs(np.array(odo.pose) - poses[k])))
    ok = rate >= 1e6 and diff <= 1e-12
    print(
        f"replay: {n} samples in {best:.3f} s = {rate:.3g} samples/s (target >= 1e6); the "
        f"Odometry loop {loop_rate:.3g} samples/s ({rate / loop_rate:.0f}x slower); after "
        f"{k} samples the two differ by {diff:.2g} m (target <= 1e-12): "
        f"{'yes' if ok else 'NO'}"
    )
    return ok


def hundred_runs():
    try:
        import bench_optiodom

        sets = bench_optiodom.load(bench_optiodom.DEFAULT)
        runs = [
            lg
            for s in sets.values()
            if s["kind"] == "omni3" and s["path"] != "joystick"
            for lg in s["runs"]
        ]
        meta = next(s["meta"] for s in sets.values() if s["kind"] == "omni3")
        from omnikin.interop.optiodom import optiodom_robot

        if runs:
            return optiodom_robot(meta), (runs * (100 // len(runs) + 1))[:100], "OptiOdom omni3"
    except (ImportError, OSError, StopIteration):
        pass
    from omnikin.formats.robot_file import load_robot
    from omnikin.data import example_path
    from omnikin import Robot, Wheel

    robot = load_robot(example_path("robots") / "optiodom_omni3.yaml")
    true = Robot(
        [
            Wheel(w.x * 0.98, w.y * 0.98, w.alpha, w.beta, w.radius * k)
            for w, k in zip(robot.wheels, (1.02, 0.985, 1.01))
        ]
    )
    runs = []
    dt, n = 0.04, 1500
    t = np.arange(n) * dt
    for j in range(100):
        tw = np.stack([0.2 + 0 * t, 0.05 * np.sin(t + j), 0.25 * np.cos(t / (5 + j % 7))], 1)
        angles = np.vstack([np.zeros(3), np.cumsum(true.body_wheel_speeds(tw[:-1]) * dt, 0)])
        truth = body_to_tracker(dead_reckon(true, angles)[0], (0.03, -0.02, 0.01))
        runs.append(WheelLog(t=t, angles=angles, truth=truth, source=f"syn{j}"))
    return robot, runs, "synthetic"


def calibration_speed() -> bool:
    robot, runs, what = hundred_runs()
    samples = sum(len(r) for r in runs)
    t0 = time.perf_counter()
    cal = calibrate(robot, runs)
    wall = time.perf_counter() - t0
    ok = wall <= 30.0
    print(
        f"calibration of {len(runs)} runs ({what}, {samples} samples, {cal.residuals} "
        f"residuals, {len(cal.names)} parameters, {len(runs)} start headings in closed form): "
        f"{wall:.2f} s "
        f"(target <= 30 s): {'yes' if ok else 'NO'}"
    )
    return ok


def main() -> int:
    ok = replay_speed() & calibration_speed()
    print(f"load average {os.getloadavg()[0]:.2f}")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
