"""Reading a log CSV (docs/real-data.md): seconds per 250 000 rows of 8 columns
(t, angle_1..angle_4, x_true, y_true, theta_true) through ``omnikin.formats.logs.read_log``,
best and median of 5 reads of one file written by ``write_log``.  Prints a line with the load.

    PYTHONPATH=src python benchmarks/bench_log_read.py [rows]

Not a test: it reports numbers.
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from omnikin.formats.logs import WheelLog, read_log, write_log

REPEATS = 5


def main() -> int:
    rows = int(sys.argv[1]) if len(sys.argv) > 1 else 250_000
    rng = np.random.default_rng(0)
    t = np.arange(rows) * 0.01
    angles = np.cumsum(rng.normal(0.0, 0.1, size=(rows, 4)), axis=0)
    truth = np.column_stack([np.cos(t), np.sin(t), np.unwrap(t % (2 * np.pi))])
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        path = write_log(Path(tmp) / "log.csv", WheelLog(t=t, angles=angles, truth=truth))
        size = path.stat().st_size
        times = []
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            log = read_log(path)
            times.append(time.perf_counter() - t0)
        assert np.array_equal(log.angles, angles) and np.array_equal(log.t, t)
    scale = 250_000 / rows
    print(
        f"read_log: {rows} rows x 8 columns ({size / 1e6:.1f} MB): best {min(times):.2f} s, "
        f"median {statistics.median(times):.2f} s over {REPEATS} reads "
        f"({min(times) * scale:.2f}-{statistics.median(times) * scale:.2f} s per 250 000 rows); "
        f"load average {load:.1f} -> {os.getloadavg()[0]:.1f}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
