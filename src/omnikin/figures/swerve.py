"""Figures of swerve robots: the robot from above (modules at their angles) and its exact
feasible translations at several yaw rates.  Plot functions take ``ax=``/return a Figure and
never call ``plt.show()``."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["plot_swerve_robot", "swerve_limits_figure"]


def plot_swerve_robot(robot, ax, *, states=None, labels: bool = True):
    """The swerve robot seen from above in the body frame: outline, each module's steering
    circle, its wheel along the module angle (``states``: :class:`ModuleStates`, default all
    at 0) with an arrow for positive spin, the body axes and the names M1..Mn.

    >>> from matplotlib.figure import Figure
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> robot = SwerveRobot.square(0.3, 0.05)
    >>> artists = plot_swerve_robot(robot, Figure().subplots(), states=robot.module_states([0, 0, 1]))
    """
    from .robot import robot_outline

    outline = robot_outline(robot)
    reach = float(np.max(np.linalg.norm(outline, axis=1)))
    angles = np.zeros(robot.n_modules) if states is None else np.asarray(states.angles)
    artists = list(ax.plot(outline[:, 0], outline[:, 1], color="black", lw=1.4, label="body"))
    ring = np.linspace(0.0, 2.0 * math.pi, 49)
    for i, (m, a) in enumerate(zip(robot.modules, angles)):
        c = np.array([m.x, m.y])
        r = m.radius
        artists += ax.plot(
            c[0] + 1.1 * r * np.cos(ring),
            c[1] + 1.1 * r * np.sin(ring),
            color="gray",
            lw=0.8,
            ls=":",
            label="steering circle" if i == 0 else None,
        )
        ex, ey = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
        rect = np.array(
            [
                c + sx * r * ex + sy * 0.35 * r * ey
                for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1), (1, 1))
            ]
        )
        artists += ax.plot(
            rect[:, 0], rect[:, 1], color="tab:blue", lw=1.4, label="wheel" if i == 0 else None
        )
        artists.append(
            ax.annotate(
                "",
                xy=c + 1.8 * r * ex,
                xytext=c,
                arrowprops={"arrowstyle": "->", "color": "tab:green", "lw": 1.2},
            )
        )
        if labels:
            out = c / max(float(np.linalg.norm(c)), 1e-12)
            artists.append(
                ax.text(
                    *(c + out * 2.6 * r),
                    f"M{i + 1}\n{math.degrees(a):.0f}°",
                    ha="center",
                    va="center",
                    fontsize="small",
                )
            )
    artists += ax.plot([], [], color="tab:green", lw=1.2, label="drive (+u)")
    for vec, colour, name in (((0.35 * reach, 0), "black", "x"), ((0, 0.35 * reach), "gray", "y")):
        artists.append(
            ax.annotate(
                "",
                xy=vec,
                xytext=(0, 0),
                arrowprops={"arrowstyle": "->", "color": colour, "lw": 1.0},
            )
        )
        artists.append(ax.text(1.06 * vec[0], 1.06 * vec[1], name, fontsize="small"))
    lim = 1.35 * reach
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (forward)")
    ax.set_ylabel("y [m] (left)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize="small")
    return artists


def swerve_limits_figure(region, *, title: str = "", fractions=(0.0, 0.25, 0.5, 0.75, 0.95)):
    """The exact feasible translations (body frame) at yaw rates ω = fraction × the top rotation
    rate: a :class:`matplotlib.figure.Figure` with one closed boundary per ω."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.5, 5.5), layout="constrained")
    ax = fig.subplots()
    top = region.max_rotation_rate
    for f in fractions:
        b = region.translation_boundary(f * top, 360)
        b = np.vstack([b, b[:1]])
        ax.plot(b[:, 0], b[:, 1], lw=1.4, label=f"ω = {f * top:.3g} rad/s ({100 * f:.0f} %)")
    ax.set_aspect("equal")
    ax.set_xlabel("v_x [m/s] (forward)")
    ax.set_ylabel("v_y [m/s] (left)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize="small")
    ax.set_title(title or "feasible translations (exact: one disc per module)", fontsize="medium")
    return fig
