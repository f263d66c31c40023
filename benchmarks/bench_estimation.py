"""Benchmark of state estimation and slip detection (issue 13): drift of each estimator and the
slip detector's detection rate and false alarms.

    python benchmarks/bench_estimation.py [--quick] [--no-mujoco]

1. Drift: final and RMS position error of wheel odometry, odometry with gyro heading and the
   Kalman filter (with the absolute pose sensor), as a fraction of the path length, on the
   paper's three moving targets (12 s, ideal plant), on a 60 s run with slip events (ideal
   plant), and on a 20 s run in MuJoCo (the paper's targets ask for wheel speeds far beyond
   what the roller model resolves, so a slower circle there).
2. Detection: injected slips of 10 %, 20 % and 50 % lasting 0.2 s on four-mecanum and six-omni
   (one every 1.5 s on a random wheel, 60 s per size); detected if flagged within the slip or
   the following window + hold time; false alarms per minute in slip-free 60 s runs with the
   default encoders (2048 counts/rev, no noise) and with 1e-3 rad of encoder noise per sample.

Prints tables and writes ``benchmarks/results/estimation.json`` (atomically).  Not a test.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import omnikin
from omnikin import presets
from omnikin.files import atomic_write_text
from omnikin.sensing import (
    Gyro,
    GyroOdometry,
    KalmanFilter,
    PoseSensor,
    Sensors,
    SlipDetector,
    WheelEncoders,
    WheelOdometry,
)
from omnikin.simulation.plant import PlantImperfections, SlipEvent

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "estimation.json"
DT = 0.01
#: The sensors of the drift study: default encoders, a MEMS-class gyro, a 10 Hz camera fix.
GYRO = Gyro(noise_density=2e-4, bias=2e-3, bias_drift=1e-5)
CAMERA = PoseSensor(rate=10.0, noise=(0.01, 0.01, 0.005), latency=0.05)
ENCODERS = WheelEncoders(2048, noise=1e-3)
ESTIMATORS = (
    ("odometry", WheelOdometry()),
    ("odometry+gyro", GyroOdometry()),
    ("EKF+pose", KalmanFilter()),
)
PAPER = (
    ("Fig.10 three-omni circle", presets.three_omni, "three_omni", (0.2, 0.2, -math.pi / 6)),
    ("Fig.11 four-mecanum eight", presets.four_mecanum, "four_mecanum", (0.2, 0.2, 0.0)),
    ("Fig.12 six-omni sinusoid", presets.six_omni, "six_omni", (0.2, 0.2, 0.0)),
)
#: A slower figure-eight for long runs: up to ~1 m/s, wheel speeds up to ~25 rad/s.
EIGHT = omnikin.TrajectoryTarget.from_expressions(
    x="2*sin(2*pi*t/20)", y="sin(4*pi*t/20)", theta="0.5*sin(2*pi*t/15)"
)


def drift(res) -> dict:
    d = np.hypot(*(res.estimate[:, :2] - res.pose[:, :2]).T)
    path = float(np.sum(np.hypot(*np.diff(res.pose[:, :2], axis=0).T)))
    return {
        "path_m": path,
        "final_m": float(d[-1]),
        "rms_m": float(np.sqrt(np.mean(d**2))),
        "final_frac": float(d[-1] / path),
        "rms_frac": float(np.sqrt(np.mean(d**2)) / path),
        "heading_final_rad": float(abs(res.estimate[-1, 2] - res.pose[-1, 2])),
    }


def slip_events(rng, robot, duration, every, sizes, length):
    events, t = [], 1.0
    while t + length < duration - 0.5:
        events.append(
            SlipEvent(
                int(rng.integers(1, robot.n_wheels + 1)),
                round(t + rng.uniform(0, every - length - 0.3), 2),
                length,
                float(rng.choice(sizes)),
            )
        )
        t += every
    return tuple(events)


def run_drift(quick: bool, mujoco: bool) -> list:
    rows = []
    dur = 4.0 if quick else 12.0
    for label, make, name, x0 in PAPER:
        robot = make()
        for est_name, est in ESTIMATORS:
            sensors = Sensors(
                ENCODERS, GYRO, CAMERA if est_name.startswith("EKF") else None, seed=1
            )
            res = omnikin.simulate(
                robot,
                omnikin.ExponentialController(0.8),
                omnikin.paper_moving_target(name),
                x0,
                dur,
                DT,
                sensors=sensors,
                estimator=est,
            )
            rows.append(
                {
                    "case": label,
                    "plant": "ideal",
                    "duration_s": dur,
                    "estimator": est_name,
                    **drift(res),
                }
            )
    long = 20.0 if quick else 60.0
    robot = presets.four_mecanum()
    events = slip_events(np.random.default_rng(3), robot, long, 3.0, (0.1, 0.2, 0.3, 0.5), 0.5)
    for est_name, est in ESTIMATORS:
        sensors = Sensors(ENCODERS, GYRO, CAMERA if est_name.startswith("EKF") else None, seed=2)
        res = omnikin.simulate(
            robot,
            omnikin.ExponentialController(2.0),
            EIGHT,
            (0, 0, 0),
            long,
            DT,
            sensors=sensors,
            estimator=est,
            slip_detector=SlipDetector(),
            imperfections=PlantImperfections(slip_events=events),
        )
        rows.append(
            {
                "case": f"four-mecanum eight, {len(events)} slip events",
                "plant": "ideal",
                "duration_s": long,
                "estimator": est_name,
                **drift(res),
            }
        )
    if mujoco:
        try:
            from omnikin.physics import closed_loop, load_model
        except ImportError:
            mujoco = False
    if mujoco:
        mdur = 5.0 if quick else 20.0
        pm = load_model(robot)
        slow = omnikin.TrajectoryTarget.from_expressions(x="sin(2*pi*t/10)", y="1-cos(2*pi*t/10)")
        for est_name, est in ESTIMATORS:
            sensors = Sensors(
                ENCODERS, GYRO, CAMERA if est_name.startswith("EKF") else None, seed=3
            )
            t0 = time.perf_counter()
            res = closed_loop(
                pm,
                omnikin.ExponentialController(2.0),
                slow,
                (0, 0, 0),
                mdur,
                DT,
                sensors=sensors,
                estimator=est,
            )
            rows.append(
                {
                    "case": "four-mecanum circle r = 1 m (physics' own slip)",
                    "plant": "mujoco",
                    "duration_s": mdur,
                    "estimator": est_name,
                    "wall_s": time.perf_counter() - t0,
                    **drift(res),
                }
            )
    return rows


def run_detection(quick: bool) -> list:
    rows = []
    dur = 20.0 if quick else 60.0
    # "spinning": turning while it drives a slow circle, so every wheel keeps turning
    # (|u| ≥ ~5 rad/s) and "10 % of a wheel's speed" is a slip at all (the residual scales with
    # the wheel's speed); "crossing": a faster circle at a swaying heading, where wheel speeds
    # pass through zero (slips of a wheel near standstill are not seen)
    targets = {
        "spinning": omnikin.TrajectoryTarget.from_expressions(
            x="0.5*sin(2*pi*t/10)", y="0.5-0.5*cos(2*pi*t/10)", theta="2*t"
        ),
        "crossing": omnikin.TrajectoryTarget.from_expressions(
            x="1.5*sin(2*pi*t/8)", y="1.5-1.5*cos(2*pi*t/8)", theta="0.3*sin(2*pi*t/8)"
        ),
    }
    for tname, target in targets.items():
        rows += _detection(target, tname, dur)
    return rows


def _detection(target, tname, dur) -> list:
    rows = []
    for robot in (presets.four_mecanum(), presets.six_omni()):
        for size in (0.1, 0.2, 0.5):
            events = slip_events(
                np.random.default_rng(int(size * 100)), robot, dur, 1.5, (size,), 0.2
            )
            det = SlipDetector()
            res = omnikin.simulate(
                robot,
                omnikin.ExponentialController(2.0),
                target,
                (0, 0, 0),
                dur,
                DT,
                sensors=Sensors(seed=4),
                estimator=WheelOdometry(),
                slip_detector=det,
                imperfections=PlantImperfections(slip_events=events),
            )
            late = det.window + det.hold_time + DT
            hit, named, slow, hit_fast = 0, 0, 0, 0
            for e in events:
                inside = (res.t >= e.start) & (res.t < e.start + e.duration + late)
                speed = np.abs(res.wheel_speeds[inside, e.wheel - 1]).mean()
                slow += speed < 5.0
                flags = res.slip[inside]
                hit += bool(np.any(flags != 0))
                hit_fast += bool(np.any(flags != 0)) and speed >= 5.0
                named += bool(np.any(flags == e.wheel))
            covered = np.zeros(res.t.size, dtype=bool)
            for e in events:
                covered |= (res.t >= e.start) & (res.t < e.start + e.duration + late)
            onsets = np.flatnonzero((res.slip[1:] != 0) & (res.slip[:-1] == 0)) + 1
            false = int(np.sum(~covered[onsets]))
            rows.append(
                {
                    "robot": robot.name,
                    "target": tname,
                    "slip": size,
                    "duration_s": 0.2,
                    "events": len(events),
                    "detected": hit,
                    "rate": hit / len(events),
                    "wheel_named": named,
                    "events_wheel_below_5rad_s": int(slow),
                    "rate_wheel_at_least_5rad_s": hit_fast / max(1, len(events) - slow),
                    "min_wheel_speed": float(np.abs(res.wheel_speeds[100:]).min()),
                    "false_alarms_during_run": false,
                    "peak_wheel_speed": float(np.abs(res.wheel_speeds).max()),
                }
            )
        for label, enc in (
            ("default encoders (2048 cpr, no noise)", WheelEncoders()),
            ("2048 cpr + 1e-3 rad noise", WheelEncoders(2048, noise=1e-3)),
        ):
            res = omnikin.simulate(
                robot,
                omnikin.ExponentialController(2.0),
                target,
                (0, 0, 0),
                dur,
                DT,
                sensors=Sensors(enc, seed=5),
                estimator=WheelOdometry(),
                slip_detector=SlipDetector(),
            )
            onsets = int(np.sum((res.slip[1:] != 0) & (res.slip[:-1] == 0)) + (res.slip[0] != 0))
            rows.append(
                {
                    "robot": robot.name,
                    "target": tname,
                    "slip": 0.0,
                    "encoders": label,
                    "minutes": dur / 60,
                    "false_alarms": onsets,
                    "per_minute": onsets / (dur / 60),
                }
            )
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    ap.add_argument("--no-mujoco", action="store_true", help="skip the MuJoCo runs")
    ap.add_argument("--detection-only", action="store_true", help="skip the drift study")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    drift_rows = [] if args.detection_only else run_drift(args.quick, not args.no_mujoco)
    print(
        f"{'case':46s} {'plant':6s} {'T [s]':>5s} {'estimator':14s} {'path [m]':>8s} "
        f"{'final/path':>10s} {'RMS/path':>9s} {'final [m]':>9s}"
    )
    for r in drift_rows:
        print(
            f"{r['case']:46s} {r['plant']:6s} {r['duration_s']:5.0f} {r['estimator']:14s} "
            f"{r['path_m']:8.1f} {r['final_frac']:10.2e} {r['rms_frac']:9.2e} "
            f"{r['final_m']:9.4f}"
        )
    det_rows = run_detection(args.quick)
    print()
    for r in det_rows:
        if r["slip"]:
            print(
                f"{r['target']:8s} {r['robot']:13s} slip {r['slip']:4.0%} x 0.2 s: detected {r['detected']}/"
                f"{r['events']} ({r['rate']:.0%}), wheel named {r['wheel_named']}, events on a "
                f"wheel below 5 rad/s {r['events_wheel_below_5rad_s']} (rate without them "
                f"{r['rate_wheel_at_least_5rad_s']:.0%}), false alarms "
                f"{r['false_alarms_during_run']}, |u| >= {r['min_wheel_speed']:.1f} rad/s"
            )
        else:
            print(
                f"{r['target']:8s} {r['robot']:13s} slip-free {r['minutes']:.1f} min, {r['encoders']}: "
                f"{r['false_alarms']} false alarms ({r['per_minute']:.2f}/min)"
            )
    out = {
        "drift": drift_rows,
        "detection": det_rows,
        "quick": args.quick,
        "python": sys.version.split()[0],
        "wall_s": time.perf_counter() - t0,
    }
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(RESULTS, json.dumps(out, indent=1))
    print(f"\nwrote {RESULTS} ({out['wall_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
