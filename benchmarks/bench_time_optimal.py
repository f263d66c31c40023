"""Time-optimal trajectories: omnikin vs WPILib's TrajectoryGenerator, and feasibility accuracy.

Run ``python benchmarks/bench_time_optimal.py`` (robotpy-wpimath and toppra installed).  Prints
the numbers of docs/limits.md and writes results/time_optimal.json:

1. ``max_speed`` vs min_i L_i/|g_i·d| on random robots (worst relative difference);
2. on WPILib's own tangent-heading paths, a four-mecanum robot, the same wheel speed limit
   (L rad/s = r·L m/s for WPILib): total times of WPILib (``TrajectoryGenerator`` +
   ``MecanumDriveKinematicsConstraint``) and omnikin (``time_optimal_trajectory`` through WPILib's
   own path points, tangent heading); omnikin's peak wheel speed on a 1 ms grid; WPILib's
   trajectory replayed through omnikin's kinematics (its peak wheel speed, and the share of time
   its busiest wheel is below 90 % of the limit);
3. with a wheel acceleration limit α: WPILib can only bound the path's acceleration (set to r·α,
   the straight-line equivalent); its peak wheel acceleration on the replay vs omnikin's time under
   |u̇_i| ≤ α;
4. planning time of a 1000-pose path (target ≤ 100 ms), best of 10 (the load average is printed:
   the machine is shared).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

import omnikin
from omnikin import Robot, Wheel, presets

L1, L2, R = 0.25, 0.1, 0.05  # the paper's four mecanum robot (Table I)
LIMIT = 60.0  # rad/s  (3 m/s at the rim)
ACC = 300.0  # rad/s² (15 m/s² at the rim)
PLAN_TARGET_MS = 100.0


def random_robot(rng) -> Robot:
    while True:
        n = int(rng.integers(3, 9))
        wheels = []
        for i in range(n):
            phi = 2 * math.pi * (i + rng.uniform(0, 0.8)) / n
            rho = rng.uniform(0.1, 1.0)
            beta = 0.0 if rng.uniform() < 0.3 else rng.uniform(-1.3, 1.3)
            wheels.append(
                Wheel(
                    rho * math.cos(phi),
                    rho * math.sin(phi),
                    rng.uniform(-math.pi, math.pi),
                    beta,
                    rng.uniform(0.02, 0.2),
                )
            )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                robot = Robot(wheels)
            except omnikin.GeometryError:
                continue
        if robot.condition_number < 1e3:
            return robot


def max_speed_accuracy(count: int = 2000) -> float:
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(count):
        robot = random_robot(rng)
        d = rng.normal(size=3)
        lim = rng.uniform(10, 100, robot.n_wheels)
        g = robot.inverse_jacobian(0.0)
        ref = min(li / abs(gi @ d) for li, gi in zip(lim, g))
        worst = max(worst, abs(robot.max_speed(d, lim) - ref) / ref)
    return worst


# ------------------------------------------------------------------ WPILib
def wpilib_paths():
    from wpimath.geometry import Pose2d, Rotation2d, Translation2d

    return {
        "S-curve (3 m)": (
            Pose2d(0, 0, Rotation2d(0)),
            [Translation2d(1, 1), Translation2d(2, -1)],
            Pose2d(3, 0, Rotation2d(0)),
        ),
        "quarter turn (2 m radius)": (
            Pose2d(0, 0, Rotation2d(0)),
            [Translation2d(2 * math.sin(math.pi / 4), 2 - 2 * math.cos(math.pi / 4))],
            Pose2d(2, 2, Rotation2d(math.pi / 2)),
        ),
        "straight (4 m)": (
            Pose2d(0, 0, Rotation2d(0)),
            [Translation2d(2, 0)],
            Pose2d(4, 0, Rotation2d(0)),
        ),
        "diagonal slalom (5 m)": (
            Pose2d(0, 0, Rotation2d(0.5)),
            [Translation2d(1.5, 1.2), Translation2d(3, 0.3), Translation2d(4, 1.5)],
            Pose2d(5, 2.5, Rotation2d(0.8)),
        ),
    }


def wpilib_trajectory(start, interior, end, max_accel_mps2: float):
    from wpimath.geometry import Translation2d
    from wpimath.kinematics import MecanumDriveKinematics
    from wpimath.trajectory import TrajectoryConfig, TrajectoryGenerator
    from wpimath.trajectory.constraint import MecanumDriveKinematicsConstraint

    kin = MecanumDriveKinematics(
        Translation2d(L1, L2),
        Translation2d(L1, -L2),
        Translation2d(-L1, L2),
        Translation2d(-L1, -L2),
    )
    config = TrajectoryConfig(10.0 * R * LIMIT, max_accel_mps2)  # only the constraint limits v
    config.addConstraint(MecanumDriveKinematicsConstraint(kin, R * LIMIT))
    return TrajectoryGenerator.generateTrajectory(start, interior, end, config)


def replay(traj, robot, dt=1e-3):
    """WPILib's trajectory (robot facing the tangent) through omnikin's kinematics, 1 ms grid."""
    t = np.arange(0.0, traj.totalTime(), dt)
    u = np.empty((t.size, robot.n_wheels))
    for k, tk in enumerate(t):
        s = traj.sample(float(tk))
        th = s.pose.rotation().radians()
        vel = [s.velocity * math.cos(th), s.velocity * math.sin(th), s.velocity * s.curvature]
        u[k] = robot.wheel_speeds(vel, th)
    return t, u


def path_points(traj) -> np.ndarray:
    pts = np.array([[s.pose.X(), s.pose.Y()] for s in traj.states()])
    keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9])
    return pts[keep]


def compare_wpilib() -> list[dict]:
    robot = presets.four_mecanum(l1=L1, l2=L2, radius=R)
    rows = []
    for name, (start, interior, end) in wpilib_paths().items():
        row = {"path": name}
        for case, wp_acc, om_acc in (("speed", 1e6, None), ("accel", R * ACC, ACC)):
            wp = wpilib_trajectory(start, interior, end, wp_acc)
            pts = path_points(wp)
            om = omnikin.time_optimal_trajectory(
                robot, pts, wheel_speed_limit=LIMIT, wheel_acceleration_limit=om_acc
            )
            tt = np.arange(0.0, om.duration, 1e-3)
            u, du = om.wheel_state(tt)
            t, uw = replay(wp, robot)
            busiest = np.max(np.abs(uw), axis=1) / LIMIT
            moving = np.linalg.norm(uw, axis=1) > 1e-6
            row[case] = {
                "wpilib_s": wp.totalTime(),
                "omnikin_s": om.duration,
                "ratio": wp.totalTime() / om.duration,
                "omnikin_peak_u": float(np.abs(u).max() / LIMIT),
                "omnikin_peak_du": None if om_acc is None else float(np.abs(du).max() / om_acc),
                "wpilib_peak_u": float(busiest.max()),
                "wpilib_below_90pct": float(np.mean(busiest[moving] < 0.9)),
                "wpilib_peak_du": float(np.max(np.abs(np.diff(uw, axis=0)) / 1e-3) / ACC),
                "omnikin_active": float(
                    np.mean(
                        np.maximum(
                            np.abs(u).max(axis=1) / LIMIT,
                            0.0 if om_acc is None else np.abs(du).max(axis=1) / om_acc,
                        )
                        >= 0.95
                    )
                ),
            }
        rows.append(row)
    return rows


def planning_time() -> tuple[float, float, int]:
    robot = presets.four_mecanum(l1=L1, l2=L2, radius=R)
    s = np.linspace(0.0, 60.0, 1000)
    poses = np.column_stack([0.3 * s * np.cos(s / 5), 0.3 * s * np.sin(s / 5), 0.5 * np.sin(s)])
    omnikin.time_optimal_trajectory(robot, poses[:20], wheel_speed_limit=LIMIT)  # imports
    best = {}
    for acc in (None, ACC):
        times = []
        for _ in range(10):
            t0 = time.perf_counter()
            traj = omnikin.time_optimal_trajectory(
                robot, poses, wheel_speed_limit=LIMIT, wheel_acceleration_limit=acc
            )
            times.append(time.perf_counter() - t0)
        best[acc] = min(times) * 1e3
    return best[None], best[ACC], traj.grid.size


def main() -> int:
    acc = max_speed_accuracy()
    print(
        f"max_speed vs min_i L_i/|g_i.d| on 2000 random robots: worst relative difference "
        f"{acc:.2e} (target <= 1e-12: {'yes' if acc <= 1e-12 else 'NO'})"
    )
    rows = compare_wpilib()
    print(
        f"\nfour mecanum (l1={L1}, l2={L2}, r={R}), wheel limit {LIMIT:g} rad/s "
        f"({R * LIMIT:g} m/s for WPILib), robot facing its direction of travel"
    )
    print(
        f"{'path':28s} {'WPILib [s]':>10s} {'omnikin [s]':>11s} {'ratio':>6s} "
        f"{'omnikin max|u|/L':>16s} {'WPILib max|u|/L':>15s} {'WPILib <90% L':>13s}"
    )
    for r in rows:
        c = r["speed"]
        print(
            f"{r['path']:28s} {c['wpilib_s']:10.3f} {c['omnikin_s']:11.3f} {c['ratio']:6.3f} "
            f"{c['omnikin_peak_u']:16.5f} {c['wpilib_peak_u']:15.3f} "
            f"{100 * c['wpilib_below_90pct']:12.0f}%"
        )
    print(
        f"\nwith wheel accelerations limited to {ACC:g} rad/s² (WPILib: path acceleration "
        f"{R * ACC:g} m/s², all it can express)"
    )
    print(
        f"{'path':28s} {'WPILib [s]':>10s} {'omnikin [s]':>11s} {'ratio':>6s} "
        f"{'omnikin max|du|/a':>17s} {'WPILib max|du|/a':>16s} {'omnikin >=95% of a limit':>24s}"
    )
    for r in rows:
        c = r["accel"]
        print(
            f"{r['path']:28s} {c['wpilib_s']:10.3f} {c['omnikin_s']:11.3f} {c['ratio']:6.3f} "
            f"{c['omnikin_peak_du']:17.4f} {c['wpilib_peak_du']:16.3f} "
            f"{100 * c['omnikin_active']:23.1f}%"
        )
    v_ms, a_ms, grid = planning_time()
    print(
        f"\nplanning a 1000-pose path: {v_ms:.1f} ms (speed limit), {a_ms:.1f} ms (speed and "
        f"acceleration), {grid} grid points; target <= {PLAN_TARGET_MS:g} ms: "
        f"{'yes' if max(v_ms, a_ms) <= PLAN_TARGET_MS else 'NO'} (load average "
        f"{os.getloadavg()[0]:.2f})"
    )
    out = Path(__file__).parent / "results"
    out.mkdir(exist_ok=True)
    (out / "time_optimal.json").write_text(
        json.dumps(
            {
                "max_speed_worst_relative": acc,
                "wpilib": rows,
                "plan_1000_ms_speed": v_ms,
                "plan_1000_ms_accel": a_ms,
                "grid_points": grid,
            },
            indent=2,
        )
        + "\n"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
