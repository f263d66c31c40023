"""Figures of a run in the layout of the paper's Figures 7–12, and of a robot.

Every function takes ``ax=`` (a matplotlib Axes) and returns the artists it drew; none calls
``plt.show()``.  :func:`plot_result` without axes makes its figure with pyplot, so that a
notebook (or IPython with a GUI backend) shows it the way it shows every matplotlib figure;
:func:`paper_figure` builds a ``matplotlib.figure.Figure`` directly (no pyplot state).
:func:`save_figure` writes PNG, SVG or PDF by the file extension, atomically.  matplotlib is
imported only inside these functions, never at ``import omnikin``.

Legends sit outside the data area (to the right of each panel), never over the curves.  A time
series of more than :data:`~omnikin.figures.decimate.MAX_LINE_POINTS` samples is drawn through
its per-bucket extremes (:func:`~omnikin.figures.decimate.envelope_indices`), and so is an x-y
path too long to draw whole (:func:`~omnikin.figures.decimate.path_indices`): the same picture,
with the renderer's memory bounded whatever the length of the run.
"""

from __future__ import annotations

import numpy as np

from .decimate import envelope_indices, path_indices

__all__ = [
    "plain_text",
    "plot_posture",
    "plot_wheel_speeds",
    "plot_errors",
    "plot_result",
    "paper_figure",
    "plot_robot",
    "save_figure",
    "FIGURE_FORMATS",
    "plot_estimate",
    "WHEEL_COLORS",
]

#: File extensions :func:`save_figure` writes (matplotlib's format of the same name).
FIGURE_FORMATS = ("png", "svg", "pdf")

#: One colour per wheel (up to 10 wheels, then cycling).
WHEEL_COLORS = [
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


def plain_text(text) -> str:
    """``text`` as matplotlib should print it: every ``$`` escaped, so that a name or a file
    name such as ``$\\frac{$`` is shown as written and never parsed as maths text.

    >>> plain_text("cost $5 and $x$")
    'cost \\\\$5 and \\\\$x\\\\$'
    """
    return str(text).replace("$", r"\$")


def _is_static(reference) -> bool:
    return bool(np.all(np.ptp(reference, axis=0) == 0.0))


def _line(ax, x, y, **kwargs):
    """``ax.plot(x, y, ...)`` of an x-y path: whole, unless it is so long (noise) that only
    its per-bucket extremes are drawn (:func:`~omnikin.figures.decimate.path_indices`)."""
    keep = path_indices(x, y)
    return ax.plot(x[keep], y[keep], **kwargs)


def _series(ax, t, y, **kwargs):
    """``ax.plot(t, y, ...)`` of a time series through its per-bucket extremes of y (t
    increases: its extremes are a bucket's ends, which are kept)."""
    keep = envelope_indices(y)
    return ax.plot(t[keep], y[keep], **kwargs)


def _legend(ax, **kwargs):
    """A legend beside the panel (right of the axes), so that it never covers the data."""
    return ax.legend(
        loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize="small", **kwargs
    )


def plot_posture(result, ax, *, arrows: int = 14, label: str = "robot"):
    """(a)/(d): the robot's path in the x–y plane with heading arrows, the start, and the target
    (a star with its heading for a static target, its path for a moving one).  Equal axes."""
    pose, ref = result.pose, result.reference
    # heading arrows in data units (1/16 of the drawn span for the robot, 1/12 for the target),
    # their tips added to the data limits: no arrow is clipped at the panel's edge
    xy = np.concatenate([pose[:, :2], ref[:, :2]])
    span = float(np.max(np.ptp(xy, axis=0))) if len(xy) else 0.0
    span = span if span > 0 and np.isfinite(span) else 1.0
    tips = []
    artists = list(_line(ax, pose[:, 0], pose[:, 1], color="tab:blue", lw=1.6, label=label))
    if _is_static(ref):
        artists += ax.plot(
            ref[0, 0], ref[0, 1], marker="*", ms=14, color="tab:red", ls="none", label="target x*"
        )
        u, v = span / 12 * np.cos(ref[0, 2]), span / 12 * np.sin(ref[0, 2])
        artists.append(
            ax.quiver(
                ref[0, 0],
                ref[0, 1],
                u,
                v,
                color="tab:red",
                angles="xy",
                scale_units="xy",
                scale=1.0,
                width=0.006,
            )
        )
        tips.append([ref[0, 0] + u, ref[0, 1] + v])
    else:
        artists += _line(
            ax, ref[:, 0], ref[:, 1], color="tab:red", ls="--", lw=1.0, label="target path x*(t)"
        )
    points = getattr(getattr(getattr(result, "target", None), "path", None), "points", None)
    if points is not None:  # a planned target: the waypoints it was planned through
        artists += ax.plot(
            points[:, 0],
            points[:, 1],
            marker="s",
            ms=7,
            mfc="none",
            mew=1.4,
            color="tab:red",
            ls="none",
            label="waypoints",
            zorder=5,
        )
    idx = np.unique(np.linspace(0, len(pose) - 1, max(arrows, 2)).astype(int))
    u, v = span / 16 * np.cos(pose[idx, 2]), span / 16 * np.sin(pose[idx, 2])
    artists.append(
        ax.quiver(
            pose[idx, 0],
            pose[idx, 1],
            u,
            v,
            color="tab:blue",
            angles="xy",
            scale_units="xy",
            scale=1.0,
            width=0.005,
            label="heading θ",
        )
    )
    tips += np.column_stack([pose[idx, 0] + u, pose[idx, 1] + v]).tolist()
    artists += ax.plot(
        pose[0, 0], pose[0, 1], marker="o", ms=8, color="black", ls="none", label="start x₀"
    )
    est = getattr(result, "estimate", None)
    if est is not None:  # truth against what the controller saw
        artists += _line(
            ax, est[:, 0], est[:, 1], color="tab:green", ls=":", lw=1.4, label="estimate x̂"
        )
    tips = np.asarray(tips, dtype=float).reshape(-1, 2)
    ax.update_datalim(tips[np.all(np.isfinite(tips), axis=1)])
    ax.autoscale_view()
    # margins of 12 % hold an overshoot with room; "datalim" only widens one axis to equal scales
    ax.margins(0.12)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    _legend(ax)
    return artists


def plot_wheel_speeds(result, ax):
    """(b)/(e): wheel control signals u_i(t) [rad/s], one labelled line per wheel."""
    u = result.wheel_speeds
    artists = []
    for i in range(u.shape[1]):
        artists += _series(
            ax,
            result.t,
            u[:, i],
            color=WHEEL_COLORS[i % len(WHEEL_COLORS)],
            lw=1.1,
            label=f"u{i + 1} (W{i + 1})",
        )
    ax.set_xlabel("t [s]")
    ax.set_ylabel("wheel speed u [rad/s]")
    ax.grid(True, alpha=0.3)
    _legend(ax, ncol=2 if u.shape[1] > 8 else 1)
    return artists


def plot_errors(result, ax):
    """(c)/(f): error components e_x, e_y [m] and e_θ [rad] against t (Eq.31)."""
    e = result.error
    artists = []
    for c, (name, color) in enumerate(
        (("e_x [m]", "tab:blue"), ("e_y [m]", "tab:orange"), ("e_θ [rad]", "tab:green"))
    ):
        artists += _series(ax, result.t, e[:, c], color=color, lw=1.2, label=name)
    ax.axhline(0.0, color="black", lw=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("error e = x − x*")
    ax.grid(True, alpha=0.3)
    _legend(ax)
    return artists


def plot_estimate(result, ax):
    """Estimation error against t: ‖(x̂ − x, ŷ − y)‖ [m] and |θ̂ − θ| [rad], the filter's 3σ
    position bound when it has a covariance, and the steps the slip detector flagged (shaded).
    Needs a result with an ``estimate``."""
    est = getattr(result, "estimate", None)
    if est is None:
        raise ValueError("plot_estimate: the result has no estimate (run with an estimator)")
    t = result.t
    d = est - result.pose
    artists = list(
        ax.plot(
            t,
            np.hypot(d[:, 0], d[:, 1]),
            color="tab:blue",
            lw=1.2,
            label="position error ‖x̂ − x‖ [m]",
        )
    )
    artists += ax.plot(
        t,
        np.abs(np.angle(np.exp(1j * d[:, 2]))),
        color="tab:green",
        lw=1.0,
        label="heading error |θ̂ − θ| [rad]",
    )
    cov = getattr(result, "estimate_covariance", None)
    if cov is not None:
        bound = 3.0 * np.sqrt(np.clip(cov[:, 0, 0] + cov[:, 1, 1], 0.0, None))
        artists += ax.plot(t, bound, color="tab:blue", ls="--", lw=0.8, label="3σ position bound")
    slip = getattr(result, "slip", None)
    if slip is not None and np.any(slip != 0):
        artists.append(
            ax.fill_between(
                t,
                0,
                1,
                where=slip != 0,
                color="tab:red",
                alpha=0.15,
                transform=ax.get_xaxis_transform(),
                label="slip flagged",
            )
        )
    ax.set_xlabel("t [s]")
    ax.set_ylabel("estimation error")
    ax.grid(True, alpha=0.3)
    _legend(ax)
    return artists


def plot_result(result, axes=None, *, title: str | None = None):
    """The three panels of one run on ``axes`` (three Axes), or on a new 1×3 figure.

    Without ``axes`` the figure is made with ``matplotlib.pyplot``: a notebook shows it below
    the cell, IPython with a GUI backend opens it, and a script saves it with
    :func:`save_figure` (``axes[0].figure``) or closes it with ``plt.close``.  This function
    never calls ``plt.show()``.  Returns the list of Axes used.
    """
    if axes is None:
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 3, figsize=(16.5, 4.8), layout="constrained")
        if title:
            fig.suptitle(plain_text(title))
    plot_posture(result, axes[0])
    plot_wheel_speeds(result, axes[1])
    plot_errors(result, axes[2])
    return list(axes)


def paper_figure(
    scheme1, scheme2, *, title: str = "", labels=("Scheme 1: model-based", "Scheme 2: P-I")
):
    """A figure in the paper's layout: (a–c) ``scheme1``, (d–f) ``scheme2`` results.

    Returns a ``matplotlib.figure.Figure`` (save it with ``fig.savefig``).
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(17.5, 9.5), layout="constrained", dpi=100)
    axes = fig.subplots(2, 3)
    letters = "abcdef"
    panel = ("posture x(t)", "control signals u(t)", "errors e(t)")
    for row, (res, lab) in enumerate(zip((scheme1, scheme2), labels)):
        plot_result(res, axes[row])
        for col in range(3):
            axes[row, col].set_title(
                f"({letters[3 * row + col]}) {plain_text(lab)}: {panel[col]}", fontsize="medium"
            )
    if title:
        fig.suptitle(plain_text(title), fontsize="large")
    return fig


def plot_robot(robot, ax, *, labels: bool = True):
    """The robot seen from above, in the body frame: outline, each wheel (a rectangle along its
    drive direction α with an arrow for positive spin) and its top rollers (the lines across
    each wheel: an X of lines pointing at the centre is the usual mecanum X pattern; the floor
    rollers are their mirror image), the body axes, and the wheel names W1..Wn.

    Returns the artists drawn.

    >>> from matplotlib.figure import Figure
    >>> from omnikin import presets
    >>> artists = plot_robot(presets.four_mecanum(), Figure().subplots())
    """
    from .robot import robot_outline, wheel_shapes

    outline = robot_outline(robot)
    shapes = wheel_shapes(robot)
    reach = float(np.max(np.linalg.norm(outline, axis=1)))
    artists = list(ax.plot(outline[:, 0], outline[:, 1], color="black", lw=1.4, label="body"))
    for i, (w, sh) in enumerate(zip(robot.wheels, shapes)):
        first = i == 0
        artists += ax.plot(
            sh.rect[:, 0], sh.rect[:, 1], color="tab:blue", lw=1.4, label="wheel" if first else None
        )
        for k, seg in enumerate(sh.rollers):
            artists += ax.plot(
                seg[:, 0],
                seg[:, 1],
                color="tab:orange",
                lw=1.6,
                label="top rollers" if first and k == 0 else None,
            )
        d = sh.drive
        artists.append(
            ax.annotate(
                "",
                xy=d[1],
                xytext=d[0],
                arrowprops=dict(arrowstyle="->", color="tab:green", lw=1.2),
            )
        )
        if labels:
            out = sh.centre / max(float(np.linalg.norm(sh.centre)), 1e-12)
            where = (
                sh.centre + out * 2.2 * w.radius
                if np.linalg.norm(sh.centre) > 0
                else (sh.centre + np.array([0.0, 2.2 * w.radius]))
            )
            artists.append(
                ax.text(
                    *where,
                    f"W{i + 1}\nβ={w.beta_deg:.0f}°",
                    ha="center",
                    va="center",
                    fontsize="small",
                )
            )
    artists += ax.plot([], [], color="tab:green", lw=1.2, label="drive (+u)")
    artists.append(
        ax.annotate(
            "",
            xy=(0.35 * reach, 0),
            xytext=(0, 0),
            arrowprops=dict(arrowstyle="->", color="black", lw=1.0),
        )
    )
    artists.append(
        ax.annotate(
            "",
            xy=(0, 0.35 * reach),
            xytext=(0, 0),
            arrowprops=dict(arrowstyle="->", color="gray", lw=1.0),
        )
    )
    artists.append(ax.text(0.37 * reach, 0, "x", va="center", fontsize="small"))
    artists.append(ax.text(0, 0.37 * reach, "y", ha="center", fontsize="small"))
    lim = 1.35 * reach
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (forward)")
    ax.set_ylabel("y [m] (left)")
    ax.grid(True, alpha=0.3)
    _legend(ax)
    return artists


def save_figure(fig, path, *, dpi: int = 100):
    """Write ``fig`` to ``path`` as PNG, SVG or PDF, chosen by the extension, atomically (a
    temporary file renamed into place: a failed write leaves the old file).

    Raises :class:`~omnikin.ConfigError` for any other extension.  Returns ``path``.
    """
    from pathlib import Path

    from ..errors import ConfigError
    from ..files import atomic_path

    ext = Path(path).suffix.lower().lstrip(".")
    if ext not in FIGURE_FORMATS:
        raise ConfigError(
            f"{path}: a figure is written as "
            f"{', '.join('.' + f for f in FIGURE_FORMATS)} (by the extension); "
            f"got {('.' + ext) if ext else 'no extension'}"
        )
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=ext, bbox_inches="tight")
    return path
