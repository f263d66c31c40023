"""The on-robot control loop (omnikin.control.runtime.DriveLoop): µs per step for the
exponential law with odometry on a four-mecanum robot (static target and a trajectory), and the
control-loop kinematics against robotpy-wpimath in the same run.

Targets (issue 26): DriveLoop step <= 50 µs; Robot.wheel_speeds_tuple <= 0.5x and
world_velocity_tuple <= 0.7x robotpy-wpimath's fromFieldRelativeSpeeds + toWheelSpeeds /
toChassisSpeeds + fromRobotRelativeSpeeds.  Prints lines and writes results/runtime.json.
"""

from __future__ import annotations

import json
import sys
import timeit
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import omnikin
from omnikin.control.runtime import DriveLoop


def _per_call(fn, number=20000, repeat=7) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def main() -> int:
    robot = omnikin.presets.four_mecanum()
    results = {}
    for name, target in (
        ("static", omnikin.StaticTarget((1.0, -0.5, 0.7))),
        ("trajectory", omnikin.TrajectoryTarget.from_expressions(x="cos(t)", y="sin(t)")),
    ):
        loop = DriveLoop(
            robot,
            omnikin.ExponentialController(2.0),
            target,
            dt=0.02,
            duration=60.0,
            wheel_speed_limit=60.0,
        )
        state = {"t": 0.0, "a": [0.0, 0.0, 0.0, 0.0]}

        def step():
            state["t"] += 1e-4
            state["a"][0] += 1e-3
            loop.step(state["t"], state["a"])

        us = _per_call(step, number=5000) * 1e6
        results[f"drive_loop_{name}_us"] = us
        print(
            f"DriveLoop.step, exponential law + odometry, {name} target: {us:.1f} µs (target <= 50)"
        )
    try:
        from wpimath.geometry import Rotation2d, Translation2d
        from wpimath.kinematics import (
            ChassisSpeeds,
            MecanumDriveKinematics,
            MecanumDriveWheelSpeeds,
        )
    except ImportError:
        print("robotpy-wpimath not installed: no ratios")
    else:
        fl, rl, rr, fr = robot.wheels
        kin = MecanumDriveKinematics(*(Translation2d(w.x, w.y) for w in (fl, fr, rl, rr)))
        u = robot.wheel_speeds_tuple(0.3, -0.2, 0.5, 0.7)
        ws = MecanumDriveWheelSpeeds(*(x * fl.radius for x in (u[0], u[3], u[1], u[2])))
        wp_ik = _per_call(
            lambda: kin.toWheelSpeeds(
                ChassisSpeeds.fromFieldRelativeSpeeds(0.3, -0.2, 0.5, Rotation2d(0.7))
            )
        )
        ok_ik = _per_call(lambda: robot.wheel_speeds_tuple(0.3, -0.2, 0.5, 0.7))
        wp_fk = _per_call(
            lambda: ChassisSpeeds.fromRobotRelativeSpeeds(kin.toChassisSpeeds(ws), Rotation2d(0.7))
        )
        ok_fk = _per_call(lambda: robot.world_velocity_tuple(u, 0.7))
        results.update(
            ik_ratio=ok_ik / wp_ik,
            fk_ratio=ok_fk / wp_fk,
            ik_ns=ok_ik * 1e9,
            fk_ns=ok_fk * 1e9,
            wpimath_ik_ns=wp_ik * 1e9,
            wpimath_fk_ns=wp_fk * 1e9,
        )
        print(
            f"IK one command: omnikin wheel_speeds_tuple {ok_ik * 1e9:.0f} ns, wpimath "
            f"{wp_ik * 1e9:.0f} ns: {ok_ik / wp_ik:.2f}x (target <= 0.5)"
        )
        print(
            f"FK one command: omnikin world_velocity_tuple {ok_fk * 1e9:.0f} ns, wpimath "
            f"{wp_fk * 1e9:.0f} ns: {ok_fk / wp_fk:.2f}x (target <= 0.7)"
        )
    out = Path(__file__).resolve().parent / "results"
    out.mkdir(exist_ok=True)
    (out / "runtime.json").write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
