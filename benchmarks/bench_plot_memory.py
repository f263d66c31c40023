"""Peak memory of ``omnikin plot`` per byte of the CSV it plots (target ≤ 4 bytes per byte).

Run: ``PYTHONPATH=src python benchmarks/bench_plot_memory.py [MB] [wheels]``.  Writes a result
CSV of about MB megabytes (random finite values, shortest round-trip text, as ``simulate`` writes
them: noisy lines are the renderer's worst case), or takes an existing one
(``bench_plot_memory.py run.csv``, e.g. from ``omnikin simulate``), then runs in fresh interpreters (a) ``omnikin plot CSV --out FILE.png`` and (b) the same
imports without the command (the baseline: Python, numpy, matplotlib, omnikin), each reporting
its peak resident memory (``resource.getrusage(RUSAGE_SELF).ru_maxrss``).  Prints
(a - b) / CSV bytes, the number the target is about.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

TARGET = 4.0
ROOT = Path(__file__).resolve().parents[1]

#: Imports of ``omnikin plot`` without reading anything: the baseline process.
_BASELINE = (
    "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot, numpy; "
    "import omnikin.cli.plot, omnikin.figures.run, omnikin.simulation.result; "
    "import omnikin.cli._common as c; c.use_agg_backend()"
)
_REPORT = (
    "import resource, sys; "
    "sys.stderr.write('MAXRSS %d\\n' % resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"
)


def write_csv(path: Path, megabytes: float, wheels: int) -> int:
    """A result CSV of about ``megabytes`` MB; returns its size in bytes."""
    import numpy as np

    from omnikin.simulation.result import csv_header, format_rows

    rng = np.random.default_rng(0)
    row_bytes = 19 * (10 + wheels)
    rows = int(megabytes * 1e6 / row_bytes)
    with path.open("w", encoding="utf-8", newline="\n") as fh:
        fh.write(",".join(csv_header(wheels)) + "\n")
        for start in range(0, rows, 20_000):
            k = min(20_000, rows - start)
            block = rng.standard_normal((k, 10 + wheels))
            block[:, 0] = (start + np.arange(k)) * 0.01
            fh.write(format_rows(block))
    return path.stat().st_size


def peak_rss(code: str, *args: str) -> int:
    """Peak resident memory in bytes of a fresh interpreter running ``code`` (Linux: KiB)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-c", code + "; " + _REPORT, *args],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr[-2000:])
    line = [ln for ln in proc.stderr.splitlines() if ln.startswith("MAXRSS ")][-1]
    kib = int(line.split()[1])
    return kib * (1 if sys.platform == "darwin" else 1024)


def plot_bytes_per_csv_byte(csv: Path, png: Path) -> tuple[float, int, int]:
    """(peak RSS increase of ``omnikin plot`` over the baseline per CSV byte, plot peak,
    baseline peak)."""
    run = (
        "import sys; from omnikin.cli import main; rc = main(['plot', sys.argv[1], '--out', "
        "sys.argv[2]]); assert rc == 0, rc"
    )
    base = peak_rss(_BASELINE)
    plot = peak_rss(run, str(csv), str(png))
    return (plot - base) / csv.stat().st_size, plot, base


def main(megabytes: float = 30.0, wheels: int = 4, given: Path | None = None) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        csv = Path(tmp) / "run.csv" if given is None else given
        size = write_csv(csv, megabytes, wheels) if given is None else csv.stat().st_size
        ratio, plot, base = plot_bytes_per_csv_byte(csv, Path(tmp) / "run.png")
    what = f"{wheels} wheels, random values" if given is None else csv.name
    print(
        f"omnikin plot of a {size / 1e6:.1f} MB CSV ({what}): peak RSS "
        f"{plot / 1e6:.0f} MB, baseline (imports only) {base / 1e6:.0f} MB: "
        f"{ratio:.2f} bytes per CSV byte; target <= {TARGET:g}: "
        f"{'yes' if ratio <= TARGET else 'NO'}"
    )
    return 0 if ratio <= TARGET else 1


if __name__ == "__main__":
    if len(sys.argv) > 1 and Path(sys.argv[1]).is_file():
        sys.exit(main(given=Path(sys.argv[1])))
    sys.exit(main(*(float(a) if i == 0 else int(a) for i, a in enumerate(sys.argv[1:3]))))
