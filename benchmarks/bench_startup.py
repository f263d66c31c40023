"""Start-up cost, as a user meets it: ``import omnikin`` and ``omnikin check ROBOT.yaml``, each
in fresh interpreters (the median of several; bytecode cached after the first).  Also what
``check`` imports: python-control must not be among it.  Prints lines and writes
results/startup.json.

Targets: ``import omnikin`` ≤ 150 ms, ``omnikin check`` ≤ 0.6 s.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

RUNS = 7
ROOT = Path(__file__).resolve().parents[1]
ROBOT = ROOT / "examples" / "robots" / "four_mecanum.yaml"
TARGETS = {"import omnikin": 0.150, "omnikin check": 0.6}
HEAVY = ("control", "scipy", "matplotlib", "sympy", "numba", "mujoco")


def _median_wall(args: list[str]) -> tuple[float, list[float]]:
    subprocess.run(args, check=True, capture_output=True)  # warm the bytecode cache
    times = []
    for _ in range(RUNS):
        t0 = time.perf_counter()
        subprocess.run(args, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


def main() -> int:
    py = sys.executable
    cases = {
        "python (empty)": [py, "-c", "pass"],
        "import omnikin": [py, "-c", "import omnikin"],
        "omnikin check": [py, "-m", "omnikin", "check", str(ROBOT)],
    }
    results = {}
    for label, args in cases.items():
        med, times = _median_wall(args)
        results[label] = {"median_s": med, "seconds": times}
        target = TARGETS.get(label)
        verdict = (
            ""
            if target is None
            else (f"; target <= {target:g} s: {'yes' if med <= target else 'NO'}")
        )
        print(
            f"{label}: median {med * 1e3:.0f} ms over {RUNS} fresh processes "
            f"(min {min(times) * 1e3:.0f}, max {max(times) * 1e3:.0f}){verdict}"
        )
    code = (
        "import contextlib, io, sys\nfrom omnikin.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n    main(['check', %r])\n"
        "print(','.join(m for m in %r if m in sys.modules))" % (str(ROBOT), HEAVY)
    )
    loaded = subprocess.run(
        [py, "-c", code], check=True, capture_output=True, text=True
    ).stdout.strip()
    print(
        f"heavy modules loaded by check: {loaded or 'none'}; load average {os.getloadavg()[0]:.2f}"
    )
    results["check_heavy_modules"] = loaded.split(",") if loaded else []
    out_dir = Path(__file__).parent / "results"
    out_dir.mkdir(exist_ok=True)
    (out_dir / "startup.json").write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
