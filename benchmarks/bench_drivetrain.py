"""Drivetrain analysis speed: the acceleration LP's two solvers, the speed-domain profile against
the time integration, the report of ``omnikin drivetrain``, and the dynamic plant (a closed-loop
run on the motors, what a drivetrain study runs per case) against the ideal plant.

    python benchmarks/bench_drivetrain.py [--quick]

Prints a table and writes ``results/drivetrain.json``.  Every ratio compares two things timed in
this run (best of the repeats).  Not a test: it reports numbers.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from omnikin import presets
from omnikin.formats.robot_file import load_robot
from omnikin.motors import DCMotor
from omnikin.motors import dynamics as dy
from omnikin.motors.drivetrain import Drivetrain
from omnikin.motors.performance import analyse, speed_profile, sprint

ROOT = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).resolve().parent / "results"


def _best(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one repeat each")
    repeats = 1 if parser.parse_args().quick else 3
    frc = Drivetrain(
        presets.four_mecanum(l1=0.26, l2=0.28, radius=0.0762),
        DCMotor.from_name("kraken-x60"),
        mass=55.0,
        gearing=6.75,
        mu=1.1,
        current_limit=60.0,
    )
    rng = np.random.default_rng(1)
    ang = rng.uniform(-np.pi, np.pi, 3840)
    speed = rng.uniform(0.0, 6.0, 3840)
    t_vertex, lim_v = _best(lambda: dy.acceleration_limit(frc, ang, speed, sag=False), repeats)
    old = dy.VERTEX_WHEEL_LIMIT
    dy.VERTEX_WHEEL_LIMIT = 0
    try:
        t_highs, lim_h = _best(lambda: dy.acceleration_limit(frc, ang, speed, sag=False), repeats)
    finally:
        dy.VERTEX_WHEEL_LIMIT = old
    agree = float(
        np.nanmax(np.abs(lim_v.acceleration - lim_h.acceleration) / np.abs(lim_h.acceleration))
    )
    directions = np.radians(np.arange(0, 360, 15))
    t_profile, pr = _best(lambda: speed_profile(frc, directions), repeats)
    t_sprint, sp = _best(lambda: sprint(frc, directions, rtol=1e-8), 1)
    diff = float(np.max(np.abs(pr.time_to_distance(5.0) / sp.time_to_distance(5.0) - 1)))
    six = Drivetrain(
        load_robot(ROOT / "examples" / "robots" / "six_omni.yaml"),
        DCMotor.from_name("neo"),
        mass=30.0,
        gearing=12.0,
    )
    t_four, _ = _best(lambda: analyse(frc, 24), repeats)
    t_six, _ = _best(lambda: analyse(six, 12), 1)
    import omnikin

    neo = Drivetrain(
        presets.four_mecanum(l1=0.26, l2=0.28, radius=0.0762),
        DCMotor.from_name("neo"),
        mass=30.0,
        gearing=8.45,
    )
    args = (neo.robot, omnikin.ExponentialController(3.0), (0.6, 0.3, 0.3), (0, 0, 0), 2.0, 0.01)
    t_motors, _ = _best(lambda: omnikin.simulate(*args, drivetrain=neo), 1)
    t_ideal, _ = _best(lambda: omnikin.simulate(*args), repeats)
    steps = 200 * neo.robot.n_wheels
    rows = {
        "LP, 3840 problems, four wheels: vertex enumeration [s]": t_vertex,
        "LP, same, block-diagonal HiGHS [s]": t_highs,
        "  ratio vertex / HiGHS": t_vertex / t_highs,
        "  largest relative difference of the accelerations": agree,
        "24 sprints, speed profile [s]": t_profile,
        "24 sprints, time integration (rtol 1e-8) [s]": t_sprint,
        "  ratio profile / integration": t_profile / t_sprint,
        "  largest relative difference of the 5 m times": diff,
        "report, four mecanum, 24 directions [s]": t_four,
        "report, six omni, 12 directions [s]": t_six,
        "closed loop on the motors, 200 steps, four wheels [s]": t_motors,
        "  wheel-steps per second on the motors": steps / t_motors,
        "  ratio motors / ideal plant": t_motors / t_ideal,
    }
    width = max(len(k) for k in rows)
    for k, v in rows.items():
        print(f"{k:<{width}}  {v:.4g}")
    RESULTS.mkdir(exist_ok=True)
    out = RESULTS / "drivetrain.json"
    out.write_text(json.dumps(rows, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
