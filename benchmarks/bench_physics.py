"""Benchmark of the roller-level MuJoCo model: accuracy and speed.

    python benchmarks/bench_physics.py [--quick]

For each robot (the three presets, the example files, a robot with other radii) and N rollers per
wheel it runs the twelve open-loop twists of :func:`omnikin.physics.default_twists` with the
ideal kinematics and with the finite-roller correction, and times the bare stepping of a held
mixed twist.  The process is pinned to one CPU where the OS allows.  Prints a table and writes
``benchmarks/results/physics.json`` (atomically).  Not a test: it reports numbers.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

from omnikin import load_robot, presets
from omnikin.files import atomic_write_text
from omnikin.physics import (
    PhysicsOptions,
    closed_loop,
    corrected_robot,
    default_twists,
    load_model,
    open_loop,
)

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "physics.json"
OMNI_BOUND, MECANUM_BOUND = 0.02, 0.03


def robots():
    ex = ROOT / "examples" / "robots"
    return [
        ("three_omni", presets.three_omni()),
        ("four_mecanum", presets.four_mecanum()),
        ("six_omni", presets.six_omni()),
        ("five_omni_irregular.yaml", load_robot(ex / "five_omni_irregular.yaml")),
        ("mixed_hybrid.yaml", load_robot(ex / "mixed_hybrid.yaml")),
        ("four_mecanum r=0.1 m", presets.four_mecanum(l1=0.3, l2=0.2, radius=0.1)),
        ("three_omni r=0.03 m", presets.three_omni(l=0.2, radius=0.03)),
    ]


def pin_one_core() -> str:
    try:
        cpu = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        return f"pinned to CPU {cpu}"
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return "not pinned"


def stepping_rtf(pm, seconds: float = 5.0, repeats: int = 5) -> float:
    """Simulated / wall time of bare ``mj_step`` calls holding a mixed twist (best of repeats)."""
    import mujoco

    robot = pm.robot
    d = pm.make_data()
    pm.command(d, robot.body_wheel_speeds(default_twists(robot)[10]))
    n = int(round(seconds / pm.timestep))
    mujoco.mj_step(pm.model, d, n // 5)  # settle first
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        mujoco.mj_step(pm.model, d, n)
        best = min(best, time.perf_counter() - t0)
    return seconds / best


def closed_loop_rtf(pm) -> float:
    from omnikin.control.laws import ExponentialController
    from omnikin.targets import StaticTarget

    t0 = time.perf_counter()
    closed_loop(
        pm,
        ExponentialController(gain=0.8),
        StaticTarget((1.0, 0.5, math.pi / 2)),
        (0.0, 0.0, 0.0),
        10.0,
        0.01,
    )
    return 10.0 / (time.perf_counter() - t0)


def run(rollers_list, quick: bool) -> dict:
    rows = []
    for label, robot in robots():
        kind = "omni" if all(w.kind == "omni" for w in robot.wheels) else "mecanum"
        bound = OMNI_BOUND if kind == "omni" else MECANUM_BOUND
        for n in rollers_list:
            pm = load_model(robot, rollers=n)
            plain = open_loop(pm)
            fixed = open_loop(pm, kinematics=corrected_robot(robot, n))
            row = {
                "robot": label,
                "kind": kind,
                "rollers": n,
                "bound": bound,
                "max_error": plain.max_error,
                "max_error_corrected": fixed.max_error,
                "max_slip_error": max(c.slip_error for c in plain.cases),
                "max_tracking_error": max(c.tracking_error for c in plain.cases),
                "max_relative_drift": max(c.relative_drift for c in plain.cases),
                "validation_rtf": plain.real_time_factor,
                "stepping_rtf": stepping_rtf(pm, 2.0 if quick else 5.0, 3 if quick else 5),
                "cases": plain.to_dict()["cases"],
            }
            rows.append(row)
            print(
                f"{label:26s} {kind:8s} N={n:<3d} "
                f"max {row['max_error'] * 100:6.3f} %  "
                f"corrected {row['max_error_corrected'] * 100:6.3f} %  "
                f"(bound {bound * 100:g} %)  slip {row['max_slip_error'] * 100:5.2f} %  "
                f"RTF step {row['stepping_rtf']:6.1f}x  "
                f"validation {row['validation_rtf']:6.1f}x",
                flush=True,
            )
    mec = load_model(presets.four_mecanum())
    return {
        "rows": rows,
        "four_mecanum_stepping_rtf": stepping_rtf(mec),
        "four_mecanum_closed_loop_rtf": closed_loop_rtf(mec),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 12 only, shorter timings")
    ap.add_argument(
        "--rollers",
        type=int,
        nargs="*",
        default=None,
        help="roller counts to test (default 10 12 16)",
    )
    args = ap.parse_args(argv)
    rollers_list = args.rollers or ([12] if args.quick else [10, 12, 16])
    pinned = pin_one_core()
    import mujoco

    t0 = time.perf_counter()
    out = run(rollers_list, args.quick)
    out["meta"] = {
        "mujoco": mujoco.__version__,
        "python": sys.version.split()[0],
        "machine": platform.machine(),
        "cpu": platform.processor() or "unknown",
        "affinity": pinned,
        "wall_time_s": time.perf_counter() - t0,
        "timestep_s": PhysicsOptions().timestep,
    }
    print()
    print("summary (max normalised twist error over 12 twists at 0.5 m/s):")
    print(f"{'robot':26s} " + " ".join(f"{'N=' + str(n):>16s}" for n in rollers_list))
    for label, _ in robots():
        cells = []
        for n in rollers_list:
            r = next(r for r in out["rows"] if r["robot"] == label and r["rollers"] == n)
            cells.append(f"{r['max_error'] * 100:6.2f}→{r['max_error_corrected'] * 100:5.2f} %")
        print(f"{label:26s} " + " ".join(f"{c:>16s}" for c in cells))
    print(
        f"four_mecanum real-time factor, one core: stepping "
        f"{out['four_mecanum_stepping_rtf']:.1f}x, closed loop (100 Hz control) "
        f"{out['four_mecanum_closed_loop_rtf']:.1f}x"
    )
    ok = all(r["max_error"] <= r["bound"] for r in out["rows"] if r["rollers"] >= 10)
    ok = ok and out["four_mecanum_stepping_rtf"] >= 10.0
    out["acceptance_met"] = ok
    atomic_write_text(RESULTS, json.dumps(out, indent=2, allow_nan=False) + "\n")
    print(
        f"acceptance (≤ 2 % omni, ≤ 3 % mecanum at N ≥ 10; ≥ 10x real time): "
        f"{'met' if ok else 'NOT met'}; wrote {RESULTS.relative_to(ROOT)}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
