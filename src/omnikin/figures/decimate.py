"""Fewer points for a drawn line, the same picture: per-bucket extremes (min/max decimation).

A panel of a figure is a few hundred pixels wide: a time series of 10⁶ samples draws no more than a
line of a few thousand that keeps, in every run of consecutive samples, the first, the last and
the samples where each coordinate is smallest and largest.  The envelope (every peak, every
spike), the start and the end are kept exactly; matplotlib's renderer, whose memory grows with
the points of a jagged line far faster than the data (about 15 bytes per CSV byte for
``omnikin plot`` of 10⁵ noisy samples), draws a bounded number of them.

An x-y path is another matter: a run that laps the same circle a hundred times must be drawn
whole (buckets of consecutive samples would turn each lap into a polygon), and it costs the
renderer little, because its segments are short.  :func:`path_indices` keeps every sample of a
path up to :data:`MAX_PATH_LENGTH` sizes of its bounding box long, and draws only a longer one
(noise: each segment crosses the panel) through its per-bucket extremes.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_LINE_POINTS", "MAX_PATH_LENGTH", "envelope_indices", "path_indices"]

#: Most points of one drawn line: ~1000 buckets of 4 (a panel is ~450-1700 pixels wide).
MAX_LINE_POINTS = 4096
#: Longest x-y path drawn whole, in sizes of its bounding box (the renderer's memory grows with
#: the drawn length): a smooth run of 100 laps is ~300, 4096 random points ~2000.
MAX_PATH_LENGTH = 2000.0


def envelope_indices(columns, max_points: int = MAX_LINE_POINTS) -> np.ndarray:
    """Increasing indices of the samples to draw of the (K,) or (K, m) ``columns`` (the
    coordinates of one line, in sample order): all of them when K ≤ ``max_points``, else per
    bucket of consecutive samples its first and last and, per column, its argmin and argmax —
    at most ``max_points`` indices, the first and the last sample always among them.

    >>> y = np.sin(np.linspace(0, 20, 100_000)); y[31_337] = 5.0   # one spike
    >>> keep = envelope_indices(y, 1000)
    >>> len(keep) <= 1000, int(keep[0]), int(keep[-1]), 31_337 in keep
    (True, 0, 99999, True)
    >>> float(y[keep].min()) == float(y.min()), len(envelope_indices(y[:500], 1000))
    (True, 500)
    """
    data = np.asarray(columns, dtype=float)
    data = data.reshape(len(data), -1)
    k, m = data.shape
    if k <= max_points:
        return np.arange(k)
    per = 2 * m + 2  # first, last, argmin and argmax of each column
    buckets = max(1, max_points // per)
    size = -(-k // buckets)  # ceil: the last bucket may be shorter
    buckets = -(-k // size)
    starts = np.arange(buckets) * size
    picks = [starts, np.minimum(starts + size - 1, k - 1)]
    pad = buckets * size - k
    for j in range(m):
        col = data[:, j]
        lo = np.pad(col, (0, pad), mode="edge").reshape(buckets, size)
        picks.append(starts + lo.argmin(axis=1))
        picks.append(starts + lo.argmax(axis=1))
    return np.unique(np.minimum(np.concatenate(picks), k - 1))


def path_indices(
    x, y, max_points: int = MAX_LINE_POINTS, max_length: float = MAX_PATH_LENGTH
) -> np.ndarray:
    """Increasing indices of the samples to draw of the x-y path (``x``, ``y``): all of them
    when there are at most ``max_points`` or the path is at most ``max_length`` times the
    larger side of its bounding box long, else :func:`envelope_indices` of both coordinates.

    >>> s = np.linspace(0, 200 * np.pi, 200_000)        # 100 laps of the unit circle
    >>> len(path_indices(np.cos(s), np.sin(s)))         # 314 box sizes: drawn whole
    200000
    >>> noise = np.random.default_rng(0).standard_normal((2, 200_000))
    >>> len(path_indices(*noise)) <= MAX_LINE_POINTS
    True
    """
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    k = x.size
    if k <= max_points:
        return np.arange(k)
    size = max(float(np.ptp(x)), float(np.ptp(y)))
    if size == 0.0 or float(np.sum(np.hypot(np.diff(x), np.diff(y)))) <= max_length * size:
        return np.arange(k)
    return envelope_indices(np.column_stack((x, y)), max_points)
