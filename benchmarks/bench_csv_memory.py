"""Peak traced memory of writing and reading a result CSV (docs/hardening.md, budgets).

Run: ``PYTHONPATH=src python benchmarks/bench_csv_memory.py [samples] [wheels]``.  Prints the
file size, the peak memory of ``to_csv`` (streamed), of ``to_csv_text`` (one string, for
comparison) and of ``from_csv``, per byte of CSV, and checks that the round trip is exact.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
import tracemalloc

import numpy as np

from omnikin.simulation import SimulationResult


def _peak(fn):
    tracemalloc.start()
    t0 = time.perf_counter()
    out = fn()
    elapsed = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return out, peak, elapsed


def main(samples: int = 100_000, wheels: int = 8) -> None:
    table = np.random.default_rng(0).standard_normal((samples, 10 + wheels))
    res = SimulationResult(
        t=np.arange(samples) * 0.01,
        pose=table[:, 1:4],
        reference=table[:, 4:7],
        reference_velocity=None,
        error=table[:, 7:10],
        wheel_speeds=table[:, 10:],
        saturation=None,
        dt=0.01,
        integrator=None,
        robot=None,
        controller=None,
        target=None,
    )
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "r.csv")
        _, write_peak, write_s = _peak(lambda: res.to_csv(path))
        size = os.path.getsize(path)
        _, text_peak, _ = _peak(res.to_csv_text)
        back, read_peak, read_s = _peak(lambda: SimulationResult.from_csv(path))
    print(f"{samples} samples x {wheels} wheels: CSV {size / 1e6:.1f} MB")
    print(
        f"to_csv (streamed): peak {write_peak / 1e6:.1f} MB ({write_peak / size:.2f} B per CSV "
        f"byte), {write_s:.2f} s traced"
    )
    print(
        f"to_csv_text (one string): peak {text_peak / 1e6:.1f} MB ({text_peak / size:.2f} B "
        f"per CSV byte)"
    )
    print(
        f"from_csv: peak {read_peak / 1e6:.1f} MB ({read_peak / size:.2f} B per CSV byte), "
        f"{read_s:.2f} s traced; round trip exact: {np.array_equal(back.table(), res.table())}"
    )


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
