"""Wall time and file size of ``omnikin animate`` on the Fig. 11 run (target ≤ 8 s, ≤ 2 MB),
GIF and MP4, in fresh interpreters as a user runs it.  Prints lines, writes
results/animate.json."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RUNS = 3
ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "examples" / "scenarios" / "fig11_four_mecanum_eight_model.yaml"
TARGET_S, TARGET_BYTES = 8.0, 2_000_000


def main() -> int:
    results = {}
    for ext in ("gif", "mp4"):
        times = []
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / f"eight.{ext}"
            for _ in range(RUNS):
                t0 = time.perf_counter()
                subprocess.run(
                    [sys.executable, "-m", "omnikin", "animate", str(SCENARIO), "--out", str(out)],
                    check=True,
                    capture_output=True,
                )
                times.append(time.perf_counter() - t0)
            size = out.stat().st_size
        worst = max(times)
        ok = worst <= TARGET_S and size <= TARGET_BYTES
        print(
            f"omnikin animate fig11 -> .{ext}: best {min(times):.2f} s, worst {worst:.2f} s "
            f"over {RUNS} runs, {size / 1e6:.2f} MB; target <= {TARGET_S:g} s and "
            f"<= {TARGET_BYTES / 1e6:g} MB: {'yes' if ok else 'NO'}"
        )
        results[ext] = {"seconds": times, "bytes": size}
    print(f"load average {os.getloadavg()[0]:.2f}")
    out_dir = Path(__file__).parent / "results"
    out_dir.mkdir(exist_ok=True)
    (out_dir / "animate.json").write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
