"""The tangent heading of fast-turning trajectories (docs/hardening.md, item 18): seconds and peak
traced memory of ``TrajectoryTarget.evaluate`` over 200 s at dt = 0.01 s for ``y = sin(t**2)``
(accepted), ``sin(t**4)`` (refused: turns too fast) and ``sin(t**3)`` (reaches the refinement
budget), with x = t.  One fresh target per run; best of ``REPEATS`` runs, memory from one more.

    PYTHONPATH=src python benchmarks/bench_heading.py

Prints a table with the load.  Not a test: it reports numbers.
"""

from __future__ import annotations

import os
import time
import tracemalloc

import numpy as np

from omnikin.errors import SimulationError
from omnikin.targets import TrajectoryTarget

REPEATS = 3
T = np.arange(0.0, 200.0, 0.01)


def _run(y: str) -> str:
    target = TrajectoryTarget.from_expressions("t", y)
    try:
        target.evaluate(T)
    except SimulationError as exc:
        return f"refused: {str(exc)[:60]}..."
    return "accepted"


def main() -> int:
    print(f"load average at start {os.getloadavg()[0]:.1f}")
    print(f"{'y*(t), x* = t, 200 s':<22} {'best s':>7} {'peak MB':>8}  outcome")
    for y in ("sin(t**2)", "sin(t**4)", "sin(t**3)"):
        times = []
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            outcome = _run(y)
            times.append(time.perf_counter() - t0)
        tracemalloc.start()
        _run(y)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        print(f"{y:<22} {min(times):7.2f} {peak / 1e6:8.1f}  {outcome}")
    print(f"load average at end {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
