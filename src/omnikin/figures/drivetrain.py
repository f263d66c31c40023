"""Figures of a drivetrain report: top speed and acceleration per direction (polar), and the
sprints' speed against time."""

from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

if TYPE_CHECKING:
    from matplotlib.projections.polar import PolarAxes

__all__ = ["drivetrain_figure"]

_BINDING_COLORS = {
    "traction": "tab:red",
    "motor": "tab:blue",
    "motor+traction": "tab:purple",
    "none": "tab:gray",
}


def drivetrain_figure(report, *, title: str = "", curves=(0.0, 45.0, 90.0)):
    """Three panels: top speed [m/s] and acceleration from rest [m/s²] per body direction
    (polar, points coloured by the limit that binds), and speed against time of the sprints
    in the directions ``curves`` [deg] (those of the report closest to them).

    Returns the matplotlib Figure (never shown)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 4.4))
    ang = np.radians(report.directions_deg)
    closed = np.append(ang, ang[0])
    # (add_subplot is typed as returning Axes; projection="polar" makes a PolarAxes)
    ax1 = cast("PolarAxes", fig.add_subplot(1, 3, 1, projection="polar"))
    ax1.plot(closed, np.append(report.top_speed, report.top_speed[0]), color="tab:green")
    ax1.set_title("top speed [m/s]", fontsize=10)
    ax2 = cast("PolarAxes", fig.add_subplot(1, 3, 2, projection="polar"))
    acc = report.acceleration
    ax2.plot(closed, np.append(acc, acc[0]), color="0.5", lw=1)
    for kind, colour in _BINDING_COLORS.items():
        pick = np.array([b == kind for b in report.binding])
        if pick.any():
            ax2.scatter(ang[pick], acc[pick], s=14, color=colour, label=f"{kind} limited", zorder=3)
    ax2.set_title("acceleration from rest [m/s²]", fontsize=10)
    ax2.legend(loc="lower left", fontsize=7, bbox_to_anchor=(-0.15, -0.18))
    for ax in (ax1, ax2):
        ax.set_theta_zero_location("N")  # forward (+x) up, left (+y) to the left: CCW
        ax.set_ylim(bottom=0)
    ax3 = fig.add_subplot(1, 3, 3)
    pr = report.profile
    for deg in curves:
        j = int(np.argmin(np.abs((report.directions_deg - deg + 180) % 360 - 180)))
        ax3.plot(pr.time[j], pr.speed[j], label=f"{report.directions_deg[j]:g} deg")
        t5 = report.time_to_distance[j]
        if np.isfinite(t5):
            ax3.plot([t5], [np.interp(t5, pr.time[j], pr.speed[j])], "k.", ms=5)
    ax3.set_xlabel("time [s]")
    ax3.set_ylabel("speed [m/s]")
    ax3.set_title(f"sprints from rest (dots: {report.distance:g} m)", fontsize=10)
    ax3.set_xlim(0, float(np.nanmax(report.time_to_top_speed)) * 1.1)
    ax3.grid(alpha=0.3)
    ax3.legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.subplots_adjust(left=0.03, right=0.98, bottom=0.14, top=0.84, wspace=0.3)
    return fig
