"""Issue 25, item 16: ``omnikin plot`` of a large CSV needs a few bytes of memory per CSV byte
(it needed 12-17 when matplotlib drew every sample of a jagged line).

The bound here is generous (6 bytes per byte, against a baseline process that only imports
what the command imports), so that noise never fails it; the real number, about 3, is what
``benchmarks/bench_plot_memory.py`` prints.  Also: the decimated lines keep every extreme, the
first and the last sample of each line.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from omnikin.figures.decimate import MAX_LINE_POINTS, envelope_indices
from omnikin.simulation.result import csv_header, format_rows

ROOT = Path(__file__).resolve().parents[1]
BOUND = 6.0  # bytes of peak RSS above the baseline per CSV byte

_IMPORTS = (
    "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot, numpy; "
    "import omnikin.cli.plot, omnikin.figures.run, omnikin.simulation.result; "
    "import omnikin.cli._common as c; c.use_agg_backend()"
)
_PLOT = (
    "import sys; from omnikin.cli import main; "
    "assert main(['plot', sys.argv[1], '--out', sys.argv[2]]) == 0"
)
_REPORT = (
    "; import resource, sys; "
    "sys.stderr.write('MAXRSS %d\\n' % resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"
)


def _peak_rss(code: str, *args) -> int:
    proc = subprocess.run(
        [sys.executable, "-c", code + _REPORT, *map(str, args)],
        env={**os.environ, "PYTHONPATH": str(ROOT / "src"), "MPLBACKEND": "Agg"},
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    line = [ln for ln in proc.stderr.splitlines() if ln.startswith("MAXRSS ")][-1]
    return int(line.split()[1]) * (1 if sys.platform == "darwin" else 1024)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="ru_maxrss in KiB on Linux")
def test_plot_of_a_20_mb_csv_needs_a_few_bytes_per_csv_byte(tmp_path):
    rng = np.random.default_rng(0)
    csv = tmp_path / "run.csv"
    wheels, rows = 4, 75_000  # noisy values: the renderer's worst case
    with csv.open("w", encoding="utf-8", newline="\n") as fh:
        fh.write(",".join(csv_header(wheels)) + "\n")
        for start in range(0, rows, 25_000):
            block = rng.standard_normal((25_000, 10 + wheels))
            block[:, 0] = (start + np.arange(25_000)) * 0.01
            fh.write(format_rows(block))
    size = csv.stat().st_size
    assert 18e6 < size < 22e6
    base = _peak_rss(_IMPORTS)
    peak = _peak_rss(_PLOT, csv, tmp_path / "run.png")
    assert (tmp_path / "run.png").stat().st_size > 10_000
    ratio = (peak - base) / size
    assert ratio <= BOUND, (
        f"{ratio:.2f} bytes per CSV byte (peak {peak / 1e6:.0f} MB, "
        f"baseline {base / 1e6:.0f} MB, CSV {size / 1e6:.1f} MB)"
    )


@pytest.mark.parametrize("shape", ["spikes", "noise", "ramp"])
def test_decimation_keeps_every_extreme_and_both_ends(shape):
    rng = np.random.default_rng(1)
    k = 200_003
    t = np.arange(k) * 1e-3
    y = {"spikes": np.sin(t), "noise": rng.standard_normal(k), "ramp": t.copy()}[shape]
    if shape == "spikes":
        y[[7, 99_999, k - 2]] = [9.0, -9.0, 4.0]
    keep = envelope_indices(y)
    assert len(keep) <= MAX_LINE_POINTS
    assert keep[0] == 0 and keep[-1] == k - 1 and np.all(np.diff(keep) > 0)
    # every bucket's extremes: the drawn line spans, bucket by bucket, what the data spans
    per = -(-k // (MAX_LINE_POINTS // 4))
    for start in range(0, k, per):
        part = slice(start, min(start + per, k))
        inside = keep[(keep >= part.start) & (keep < part.stop)]
        assert y[inside].min() == y[part].min() and y[inside].max() == y[part].max()


def test_a_path_keeps_its_extremes_in_x_and_y():
    k = 50_000
    s = np.linspace(0, 40 * np.pi, k)
    xy = np.column_stack((np.cos(s) * s, np.sin(s) * s))
    keep = envelope_indices(xy, 1200)
    assert len(keep) <= 1200
    for j in range(2):
        assert xy[keep, j].min() == xy[:, j].min() and xy[keep, j].max() == xy[:, j].max()


def test_short_lines_are_drawn_whole():
    np.testing.assert_array_equal(
        envelope_indices(np.arange(MAX_LINE_POINTS, dtype=float)), np.arange(MAX_LINE_POINTS)
    )


def _png_pixels(result) -> np.ndarray:
    import io

    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    from omnikin.figures.run import plot_result

    axes = plot_result(result)
    buf = io.BytesIO()
    axes[0].figure.savefig(buf, format="png", dpi=100)
    plt.close(axes[0].figure)
    buf.seek(0)
    return plt.imread(buf)


def test_a_long_run_looks_the_same_as_every_sample_drawn(monkeypatch):
    """60 laps of a circle at 1 kHz with a wobble: the decimated figure and the one of every
    sample differ only by anti-aliasing (no pixel by 0.3 in a channel, fewer than 0.2 % of
    them by 0.1), lap for lap (cutting the path into buckets of time drew polygons)."""
    from omnikin.figures import run as figures_run
    from omnikin.simulation.result import SimulationResult

    k = 60_000
    t = np.arange(k) * 1e-3
    s = 2 * np.pi * t
    pose = np.column_stack((np.cos(s) * (1 + 0.05 * np.sin(0.1 * s)), np.sin(s), s))
    ref = np.column_stack((np.cos(s), np.sin(s), s))
    u = np.column_stack([np.sin(0.3 * t + i) + 0.2 * np.sin(40 * t) for i in range(3)])
    result = SimulationResult(
        t=t,
        pose=pose,
        reference=ref,
        reference_velocity=None,
        error=pose - ref,
        wheel_speeds=u,
        saturation=None,
        dt=1e-3,
        integrator=None,
        robot=None,
        controller=None,
        target=None,
    )
    drawn = _png_pixels(result)
    everything = lambda *a, **k: np.arange(len(np.asarray(a[0])))
    monkeypatch.setattr(figures_run, "envelope_indices", everything)
    monkeypatch.setattr(figures_run, "path_indices", everything)
    whole = _png_pixels(result)
    assert drawn.shape == whole.shape
    diff = np.abs(drawn[..., :3] - whole[..., :3]).max(axis=2)
    assert diff.max() <= 0.3, f"{(diff > 0.3).sum()} pixels differ by more than 0.3"
    assert (diff > 0.1).mean() < 2e-3, f"{(diff > 0.1).sum()} pixels differ by more than 0.1"
