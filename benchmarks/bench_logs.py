"""Robot logs in and out (docs/logs.md): how fast bags and .wpilog files are read and written, and
how well the clock offset is recovered on synthetic streams.

1. ``write_bag``: a 200 s four-mecanum run (20 000 samples × 5 topics), rosbag2 MCAP; messages/s.
2. ``bag_to_log``: the same bag read back (JointState + Odometry), with the offset fit;
   messages/s, and the fit.
3. ``wpilog_to_log``: a 10 min match log (wheels 50 Hz as a struct, Pose2d 100 Hz, gyro);
   records/s and the fitted latency (40 ms).
4. ``fit_time_offset``: offsets recovered on wheels at 100 Hz and a tracker at 120 Hz, clean and
   with 1 mm / 1 mrad tracker noise: the error, in µs.

Usage: python benchmarks/bench_logs.py [--quick]
"""

from __future__ import annotations

import struct
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import omnikin
from omnikin import presets
from omnikin.formats.align import align_streams, resample, wheel_rates_from_truth
from omnikin.interop.bag_write import write_bag
from omnikin.interop.bags import bag_to_log
from omnikin.interop.wpilog import wpilog_to_log


def motion(t):
    return np.column_stack(
        [
            0.6 * np.sin(0.5 * t) + 0.2 * np.sin(1.7 * t + 0.3),
            0.4 * np.sin(0.37 * t + 1.0) + 0.1 * np.cos(2.3 * t),
            0.8 * np.sin(0.29 * t) + 0.3 * np.sin(1.1 * t + 0.5),
        ]
    )


def streams(robot, delta, duration, noise, seed, wheel_hz=100.0, tracker_hz=120.0):
    rng = np.random.default_rng(seed)
    fine = np.arange(0.0, duration + 1.0, 1e-3)
    pose = motion(fine)
    u = wheel_rates_from_truth(robot, fine, pose)
    angles = np.vstack([np.zeros(robot.n_wheels), np.cumsum(0.5 * (u[1:] + u[:-1]) * 1e-3, 0)])
    tt = np.arange(0.5, duration, 1 / tracker_hz)
    tw = np.arange(0.5, duration, 1 / wheel_hz) + 0.0031
    truth = resample(fine, pose, tt) + noise * rng.standard_normal((tt.size, 3))
    return tw - delta, resample(fine, angles, tw), tt, truth, fine, pose, angles


def write_wpilog(path, robot, duration):
    import wpiutil
    import wpiutil.log as wpilog
    import wpiutil.wpistruct as wpistruct
    from wpimath.geometry import Pose2d, Rotation2d

    _, _, _, _, fine, pose, angles = streams(robot, 0.0, duration, 0.0, 0)
    tw, tp = np.arange(0.1, duration, 0.02), np.arange(0.1, duration, 0.01)
    a, p = resample(fine, angles, tw), resample(fine, pose, tp)
    log = wpiutil.DataLogWriter(str(path))
    log.addSchema(
        "struct:MecanumDriveWheelPositions",
        "structschema",
        "double frontLeft;double frontRight;double rearLeft;double rearRight",
        0,
    )
    wheels = wpilog.RawLogEntry(
        log, "/Drive/WheelPositions", "", "struct:MecanumDriveWheelPositions", 0
    )
    log.addStructSchema(Pose2d, 0)
    poses = wpilog.RawLogEntry(log, "/Mocap/Pose", "", "struct:Pose2d", 0)
    r = robot.radii
    for k, t in enumerate(tw):
        d = a[k] * r  # robot order FL, RL, RR, FR → WPILib's
        wheels.append(struct.pack("<4d", d[0], d[3], d[1], d[2]), int(t * 1e6))
        if k % 1000 == 999:
            log.flush()  # robotpy's writer hangs on a full buffer
    for k, t in enumerate(tp):
        poses.append(
            wpistruct.pack(Pose2d(p[k, 0], p[k, 1], Rotation2d(p[k, 2]))), int((t + 0.04) * 1e6)
        )
        if k % 2000 == 1999:
            log.flush()
    log.flush()
    log.stop()
    return tw.size + tp.size


def main(quick: bool) -> None:
    robot = presets.four_mecanum()
    duration = 40.0 if quick else 200.0
    run = omnikin.simulate(
        robot,
        omnikin.ExponentialController(0.8),
        omnikin.StaticTarget((1.0, 0.5, 2.3)),
        (0.0, 0.0, 0.0),
        duration=duration,
        dt=0.01,
    )
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        t0 = time.perf_counter()
        bag = write_bag(run, folder / "run.bag")
        t1 = time.perf_counter()
        n = run.t.size
        print(
            f"write_bag      {5 * n:>8} messages in {t1 - t0:6.2f} s: "
            f"{5 * n / (t1 - t0):>8.0f} messages/s"
        )
        t0 = time.perf_counter()
        conv = bag_to_log(bag, robot, wheels_topic="/joint_states", truth_topic="/odom")
        t1 = time.perf_counter()
        print(
            f"bag_to_log     {2 * n:>8} messages in {t1 - t0:6.2f} s: "
            f"{2 * n / (t1 - t0):>8.0f} messages/s ({conv.aligned.offset})"
        )
        try:
            records = write_wpilog(folder / "m.wpilog", robot, 60.0 if quick else 600.0)
        except ImportError:
            print("wpilog_to_log  skipped (robotpy-wpiutil not installed)")
        else:
            sel = ",".join(
                f"/Drive/WheelPositions.{f}"
                for f in ("frontLeft", "rearLeft", "rearRight", "frontRight")
            )
            t0 = time.perf_counter()
            _, aligned, _ = wpilog_to_log(
                folder / "m.wpilog", robot, wheel_entries=sel, truth_entry="/Mocap/Pose"
            )
            t1 = time.perf_counter()
            print(
                f"wpilog_to_log  {records:>8} records  in {t1 - t0:6.2f} s: "
                f"{records / (t1 - t0):>8.0f} records/s ({aligned.offset}; true +40 ms)"
            )
    print("offset fit, wheels 100 Hz, tracker 120 Hz (8.3 ms), 30 s:")
    for noise in (0.0, 1e-3):
        errors = []
        for seed, delta in enumerate((0.0, 0.0537, -0.0213, 0.1999)):
            tw, angles, tt, truth, *_ = streams(robot, delta, 30.0, noise, seed)
            a = align_streams(tw, angles, tt, truth, robot=robot, max_offset=0.3)
            errors.append(abs(a.offset_applied - delta) * 1e6)
        print(
            f"  tracker noise {noise * 1e3:g} mm/mrad: largest error "
            f"{max(errors):8.2f} µs over offsets 0, 53.7, -21.3, 199.9 ms"
        )


if __name__ == "__main__":
    main("--quick" in sys.argv[1:])
