"""The figure of one odometry replay: paths overlaid, and position and heading error over time.

matplotlib is imported when a figure is drawn, never at ``import omnikin``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["replay_figure"]


def replay_figure(replays, labels=None, *, title: str | None = None):
    """A matplotlib figure of one or more :class:`~omnikin.kinematics.replay.Replay` of the
    same log (e.g. nominal and calibrated): left the paths (truth and estimates), right the
    position error [m] and heading error [deg] against time.  Returns the figure (never shown).
    """
    from matplotlib.figure import Figure

    replays = list(replays) if isinstance(replays, (list, tuple)) else [replays]
    labels = list(labels) if labels is not None else ["odometry"] * len(replays)
    fig = Figure(figsize=(11, 4.8), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=(1.1, 1.0))
    ax = fig.add_subplot(grid[:, 0])
    ep = fig.add_subplot(grid[0, 1])
    eh = fig.add_subplot(grid[1, 1], sharex=ep)
    first = replays[0]
    if first.truth is not None:
        ax.plot(first.truth[:, 0], first.truth[:, 1], color="black", lw=1.6, label="ground truth")
    for r, label in zip(replays, labels):
        (line,) = ax.plot(r.estimate[:, 0], r.estimate[:, 1], lw=1.2, label=label)
        ax.plot(r.estimate[-1, 0], r.estimate[-1, 1], "o", color=line.get_color(), ms=4)
        if r.truth is not None:
            ep.plot(r.t - r.t[0], r.position_error, color=line.get_color(), lw=1.0, label=label)
            eh.plot(r.t - r.t[0], np.degrees(r.heading_error), color=line.get_color(), lw=1.0)
    if first.truth is not None:
        ax.plot(first.truth[0, 0], first.truth[0, 1], "ks", ms=5, label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ep.set_ylabel("position error [m]")
    ep.grid(alpha=0.3)
    eh.set_ylabel("heading error [deg]")
    eh.set_xlabel("t [s]")
    eh.grid(alpha=0.3)
    if len(replays) > 1:
        ep.legend(loc="best", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig
