"""Wall time of ``omnikin reproduce`` (target ≤ 10 s on the 2-core machine), as a user runs it:
a fresh interpreter, imports included.  Prints a line and writes results/reproduce.json."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RUNS = 3
TARGET_S = 10.0


def main() -> int:
    times = []
    for _ in range(RUNS):
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            subprocess.run(
                [sys.executable, "-m", "omnikin", "reproduce", "--out", out],
                check=True,
                capture_output=True,
            )
            times.append(time.perf_counter() - t0)
            simulated = json.loads((Path(out) / "report.json").read_text())["settings"][
                "simulation_seconds"
            ]
    best, worst = min(times), max(times)
    print(
        f"omnikin reproduce: best {best:.2f} s, worst {worst:.2f} s over {RUNS} runs "
        f"(simulations {simulated:.2f} s of the last); target <= {TARGET_S:g} s: "
        f"{'yes' if worst <= TARGET_S else 'NO'}; load average {os.getloadavg()[0]:.2f}"
    )
    out_dir = Path(__file__).parent / "results"
    out_dir.mkdir(exist_ok=True)
    (out_dir / "reproduce.json").write_text(
        json.dumps(
            {
                "seconds": times,
                "best": best,
                "worst": worst,
                "target": TARGET_S,
                "simulation_seconds": simulated,
            },
            indent=2,
        )
        + "\n"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
