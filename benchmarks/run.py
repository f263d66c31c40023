"""Run omnikin's performance benchmarks and write ``benchmarks/results/performance.json``.

    python benchmarks/run.py [--quick]

The same as ``omnikin bench --out benchmarks/results`` (the code lives in
:mod:`omnikin.bench.suite`, so that an installed omnikin can benchmark itself): single-command IK/FK
against robotpy-wpimath, the paper-literal loop, batch throughput of ``simulate_batch`` and the
``import omnikin`` time, every ratio measured in this run.  Not a test: it reports numbers.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from omnikin.bench.suite import format_table, run_benchmarks, write_report

RESULTS = Path(__file__).resolve().parent / "results"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, 2000 robots")
    args = parser.parse_args()
    report = run_benchmarks(args.quick)
    print(format_table(report))
    print(f"wrote {write_report(report, RESULTS)}")


if __name__ == "__main__":
    main()
