"""Figures of what a robot can do under wheel limits, and of timed trajectories.

Every ``plot_*`` function takes ``ax=`` (a matplotlib Axes; a 3-D one for
:func:`plot_feasible_polytope`) and returns the artists it drew; none calls ``plt.show()``.
:func:`limits_figure` and :func:`trajectory_figure` build whole figures with
``matplotlib.figure.Figure`` (no pyplot state).  matplotlib is imported only here.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "plot_feasible_polygon",
    "plot_feasible_slices",
    "plot_feasible_polytope",
    "plot_trajectory_speed",
    "plot_trajectory_wheels",
    "limits_figure",
    "trajectory_figure",
]

_WHEEL_COLORS = [
    "tab:blue",
    "tab:orange",
    "tab:green",
    "tab:red",
    "tab:purple",
    "tab:brown",
    "tab:pink",
    "tab:gray",
    "tab:olive",
    "tab:cyan",
]


def _closed(poly: np.ndarray) -> np.ndarray:
    return np.vstack([poly, poly[:1]]) if len(poly) else poly


def plot_feasible_polygon(region, ax, *, omega: float = 0.0, label: str | None = None):
    """The polygon of translational body speeds (v_x, v_y) at yaw rate ``omega``, with the top
    speed forward, sideways, in the fastest and in the slowest direction marked (ω = 0)."""
    poly = region.translation_polygon(omega)
    artists = []
    if len(poly):
        c = _closed(poly)
        artists += ax.fill(c[:, 0], c[:, 1], color="tab:blue", alpha=0.15)
        artists += ax.plot(
            c[:, 0],
            c[:, 1],
            color="tab:blue",
            lw=1.5,
            label=label or f"feasible (v_x, v_y) at ω = {omega:g} rad/s",
        )
    if omega == 0.0:
        fast, slow = region.fastest_direction(), region.slowest_direction()
        # forward last, on top and dashed: it often lies on "fastest" or "slowest" (a four
        # mecanum robot is fastest forward) and would hide under them
        marks = [
            ("fastest", fast.angle, fast.speed, "tab:red", "-", 2.6, 2),
            ("slowest", slow.angle, slow.speed, "tab:purple", "-", 2.6, 2),
            ("sideways", math.pi / 2, region.top_speed(math.pi / 2), "tab:orange", "-", 1.2, 3),
            ("forward", 0.0, region.top_speed(0.0), "tab:green", "--", 1.6, 4),
        ]
        for name, ang, speed, color, ls, lw, z in marks:
            x, y = speed * math.cos(ang), speed * math.sin(ang)
            artists += ax.plot(
                [0, x],
                [0, y],
                color=color,
                lw=lw,
                ls=ls,
                zorder=z,
                label=f"{name}: {speed:.3g} m/s at {math.degrees(ang):.1f}°",
            )
            artists += ax.plot([x], [y], marker="o", color=color, ms=4, zorder=z)
    artists += ax.plot([0], [0], marker="+", color="k", ms=8)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("v_x (body, forward) [m/s]")
    ax.set_ylabel("v_y (body, left) [m/s]")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="lower left")
    return artists


def plot_feasible_slices(region, ax, *, fractions=(0.0, 0.25, 0.5, 0.75, 0.95)):
    """Slices of the region at yaw rates ω = fraction·ω_max: the translational speeds left while
    turning (they shrink to a point at ω_max, the top yaw rate of any twist)."""
    import matplotlib

    wmax = region.max_yaw_rate
    cmap = matplotlib.colormaps["viridis"]
    artists = []
    for f in fractions:
        for sign in (1.0,) if f == 0 else (1.0, -1.0):
            poly = region.translation_polygon(sign * f * wmax)
            if not len(poly):
                continue
            c = _closed(poly)
            lab = f"ω = {f * wmax:.3g} rad/s" if sign > 0 else None
            artists += ax.plot(
                c[:, 0], c[:, 1], color=cmap(f), lw=1.2, ls="-" if sign > 0 else "--", label=lab
            )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("v_x [m/s]")
    ax.set_ylabel("v_y [m/s]")
    ax.set_title(f"slices at ±ω (dashed: −ω); ω_max = {wmax:.3g} rad/s", fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="lower left")
    return artists


def plot_feasible_polytope(region, ax):
    """The 3-D polytope of feasible body twists (v_x, v_y, ω) on a 3-D Axes."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    faces = region.faces()
    coll = Poly3DCollection(faces, facecolor="tab:blue", edgecolor="k", alpha=0.25, lw=0.5)
    ax.add_collection3d(coll)
    v = region.vertices
    pts = ax.scatter(v[:, 0], v[:, 1], v[:, 2], color="k", s=6)
    for i, axis in enumerate("xyz"):
        lo, hi = float(v[:, i].min()), float(v[:, i].max())
        getattr(ax, f"set_{axis}lim")(lo, hi)
    ax.set_xlabel("v_x [m/s]")
    ax.set_ylabel("v_y [m/s]")
    ax.set_zlabel("ω [rad/s]", labelpad=10)
    # zoom < 1 leaves room for the axis labels: constrained layout does not see a 3-D axes'
    # z label, which at 0.85 fell outside the figure
    ax.set_box_aspect(None, zoom=0.75)
    return [coll, pts]


def plot_trajectory_speed(traj, ax, *, colorbar: bool = True):
    """The path in the x–y plane coloured by translational speed, with heading arrows."""
    from matplotlib.collections import LineCollection

    p, v = traj.pose, traj.speed
    seg = np.stack([p[:-1, :2], p[1:, :2]], axis=1)
    lc = LineCollection(list(seg), array=0.5 * (v[:-1] + v[1:]), cmap="viridis", lw=2.5)
    ax.add_collection(lc)
    idx = np.unique(np.linspace(0, len(p) - 1, 16).astype(int))
    arrows = ax.quiver(
        p[idx, 0],
        p[idx, 1],
        np.cos(p[idx, 2]),
        np.sin(p[idx, 2]),
        color="0.3",
        angles="xy",
        scale_units="width",
        scale=25,
        width=0.004,
    )
    knots = traj.path.evaluate(traj.path.knots)[0]
    pts = ax.plot(knots[:, 0], knots[:, 1], "o", color="tab:red", ms=4, label="poses")
    ax.autoscale()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"time-optimal: {traj.duration:.3f} s", fontsize=9)
    artists = [lc, arrows, *pts]
    if colorbar:
        artists.append(ax.figure.colorbar(lc, ax=ax, label="speed [m/s]"))
    return artists


def plot_trajectory_wheels(traj, ax, *, accelerations: bool = False):
    """Wheel speeds (or accelerations) against time, with ± the limits dashed."""
    data = traj.wheel_accelerations if accelerations else traj.wheel_speeds
    lim = traj.wheel_acceleration_limit if accelerations else traj.wheel_speed_limit
    artists = []
    for i in range(data.shape[1]):
        artists += ax.plot(
            traj.t, data[:, i], color=_WHEEL_COLORS[i % 10], lw=1.0, label=f"W{i + 1}"
        )
    if lim is not None:
        for value in np.unique(lim):
            artists.append(ax.axhline(value, color="k", ls="--", lw=0.8))
            artists.append(ax.axhline(-value, color="k", ls="--", lw=0.8))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("wheel acceleration [rad/s²]" if accelerations else "wheel speed u [rad/s]")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, ncol=min(data.shape[1], 6), loc="lower right")
    return artists


def limits_figure(region, *, title: str = ""):
    """Three panels: the ω = 0 polygon, slices at several ω, the 3-D polytope."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 4.3), layout="constrained")
    a1 = fig.add_subplot(1, 3, 1)
    a2 = fig.add_subplot(1, 3, 2)
    a3 = fig.add_subplot(1, 3, 3, projection="3d")
    plot_feasible_polygon(region, a1)
    plot_feasible_slices(region, a2)
    plot_feasible_polytope(region, a3)
    if title:
        fig.suptitle(title)
    return fig


def trajectory_figure(traj, *, title: str = ""):
    """The path coloured by speed, the wheel speeds and (if limited) accelerations over time."""
    from matplotlib.figure import Figure

    panels = 3 if traj.wheel_acceleration_limit is not None else 2
    fig = Figure(figsize=(4.6 * panels, 4.2), layout="constrained")
    plot_trajectory_speed(traj, fig.add_subplot(1, panels, 1))
    plot_trajectory_wheels(traj, fig.add_subplot(1, panels, 2))
    if panels == 3:
        plot_trajectory_wheels(traj, fig.add_subplot(1, panels, 3), accelerations=True)
    if title:
        fig.suptitle(title)
    return fig
