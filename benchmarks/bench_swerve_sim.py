"""Swerve simulation timings that docs/swerve.md quotes, in one run: ``omnikin.simulate`` of the
example figure-8 on the ideal swerve plant (per step), a ``simulate_batch`` of 8 runs (the general
path, run by run) against 8 ``simulate`` calls, and the example swerve study.  No target is
asserted; run ``python benchmarks/bench_swerve_sim.py`` (add ``--no-study`` to skip the study)."""

from __future__ import annotations

import os
import sys
import tempfile
import time

import numpy as np

import omnikin
from omnikin.formats.scenario import load_scenario
from omnikin.simulation import simulate_batch

EIGHT = omnikin.data.example_path("scenarios") / "swerve_square_eight.yaml"
STUDY = omnikin.data.example_path("studies") / "swerve_gain_steering.yaml"


def main() -> int:
    sc = load_scenario(EIGHT, swerve=True)
    steps = round(sc.duration / sc.dt)
    t0 = time.perf_counter()
    sc.run()
    one = time.perf_counter() - t0
    print(
        f"simulate, swerve_square_eight ({steps} steps): {one:.2f} s, {one / steps * 1e3:.2f} ms per step"
    )

    rng = np.random.default_rng(0)
    poses = rng.uniform(-0.3, 0.3, (8, 3))
    args = (sc.robot, sc.controller, poses, sc.target, 4.0, sc.dt)
    t0 = time.perf_counter()
    simulate_batch(*args, wheel_speed_limit=sc.wheel_speed_limit)
    batch = time.perf_counter() - t0
    t0 = time.perf_counter()
    for p in poses:
        omnikin.simulate(
            sc.robot,
            sc.controller,
            sc.target,
            p,
            4.0,
            sc.dt,
            wheel_speed_limit=sc.wheel_speed_limit,
        )
    loop = time.perf_counter() - t0
    print(
        f"simulate_batch of 8 runs x 400 steps: {batch:.2f} s; 8 simulate calls {loop:.2f} s "
        f"(ratio {batch / loop:.2f}: the batch is the same loop, run by run)"
    )

    if "--no-study" not in sys.argv:
        from omnikin.study.run import run_study
        from omnikin.study.spec import load_study

        study = load_study(STUDY)
        with tempfile.TemporaryDirectory() as folder:
            t0 = time.perf_counter()
            run = run_study(study, os.path.join(folder, "out"))
            wall = time.perf_counter() - t0
        best = int(np.argmin(run.table["mean_error"]))
        print(
            f"study swerve_gain_steering ({study.n_cases} cases): {wall:.1f} s; best mean error "
            f"{run.table['mean_error'][best] * 1e3:.2f} mm at gain "
            f"{run.table['controller.gain'][best]:g}, steering rate "
            f"{run.table['steering_rate_limit'][best]:g} rad/s"
        )
    print(f"load average {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
