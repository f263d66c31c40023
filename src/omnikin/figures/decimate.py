"""Fewer points for a drawn line, the same picture: per-bucket extremes (min/max decimation).

A panel of a figure is a few hundred pixels wide: a line of 10⁶ samples draws no more than a
line of a few thousand that keeps, in every run of consecutive samples, the first, the last and
the samples where each coordinate is smallest and largest.  The envelope (every peak, every
spike), the start and the end are kept exactly; matplotlib's renderer, whose memory grows with
the points of a jagged line far faster than the data (about 15 bytes per CSV byte for
``omnikin plot`` of 10⁵ noisy samples), draws a bounded number of them.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_LINE_POINTS", "envelope_indices"]

#: Most points of one drawn line: ~1000 buckets of 4 (a panel is ~450-1700 pixels wide).
MAX_LINE_POINTS = 4096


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
    per = 2 * m + 2                            # first, last, argmin and argmax of each column
    buckets = max(1, max_points // per)
    size = -(-k // buckets)                    # ceil: the last bucket may be shorter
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
