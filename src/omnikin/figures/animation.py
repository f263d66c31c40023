"""Animation of a run: the robot drawn to scale following its target, as GIF or MP4.

The static parts (axes, grid, the target's path) are drawn once with matplotlib's Agg canvas;
each frame restores that background and draws only the moving artists (blitting), and the pixels
go straight to Pillow (GIF: one shared palette, only the changed rectangle stored per frame) or
to ffmpeg (MP4, H.264, through the optional ``imageio-ffmpeg`` package: ``omnikin[video]``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .robot import robot_outline, to_world, wheel_shapes

__all__ = [
    "robot_outline",
    "animate_result",
    "ANIMATION_FORMATS",
    "animation_frames",
    "check_frame_budget",
]

#: File extensions :func:`animate_result` writes.
ANIMATION_FORMATS = ("gif", "mp4")
#: Colours of a GIF's shared palette (antialiased lines need a few shades of each colour).
GIF_COLORS = 32


def animation_frames(t, fps: int, max_frames: int) -> np.ndarray:
    """Sample indices of the frames: real time at ``fps`` frames per second (one frame per
    1/fps s of simulated time), at most ``max_frames``, always the first and last sample.

    >>> animation_frames(np.arange(0, 12, 0.01), fps=15, max_frames=240)[[0, 1, -1]]
    array([   0,    7, 1199])
    """
    t = np.asarray(t, dtype=float)
    wanted = int(math.floor((t[-1] - t[0]) * fps)) + 1
    n = max(2, min(max_frames, wanted, t.size))
    return np.unique(np.linspace(0, t.size - 1, n).round().astype(int))


def check_frame_budget(n_frames: int, ext: str, dpi: int = 80) -> None:
    """Refuse, before any drawing, a GIF whose frames (all kept until the file is written; a
    7 × 7 inch figure at ``dpi``) exceed the animation budget of :mod:`omnikin.budget`.  An
    MP4 is streamed to ffmpeg one frame at a time."""
    if ext == "gif":
        from ..budget import check_animation

        check_animation(n_frames, 7 * dpi, 7 * dpi)


def _ffmpeg():
    try:
        import imageio_ffmpeg
    except ImportError:
        from ..errors import MissingDependencyError, install_hint

        raise MissingDependencyError(
            f"writing MP4 needs ffmpeg from the imageio-ffmpeg package: {install_hint('video')}"
        ) from None
    return imageio_ffmpeg


def animate_result(
    result,
    path,
    *,
    fps: int = 15,
    max_frames: int = 240,
    trail: bool = True,
    title: str | None = None,
    dpi: int = 80,
    progress=None,
):
    """Write an animation of ``result`` (a SimulationResult) to ``path`` atomically: a GIF or an
    MP4 (H.264), chosen by the extension.

    The robot (outline, wheels along their drive direction, top rollers marked; a swerve run's
    modules at their angles of the frame, from its ``module_angles``) follows the pose; the
    target is drawn with its heading and (for moving targets) its path; a trail shows
    the path so far.  Frames play in real time at ``fps`` (see :func:`animation_frames`), at most
    ``max_frames``.  ``progress(k, K)``, if given, is called after each frame.

    Raises :class:`~omnikin.ConfigError` for another extension and
    :class:`~omnikin.errors.MissingDependencyError` for MP4 without ``imageio-ffmpeg``.
    """
    from ..errors import ConfigError

    ext = Path(path).suffix.lower().lstrip(".")
    if ext not in ANIMATION_FORMATS:
        raise ConfigError(
            f"{path}: an animation is written as "
            f"{' or '.join('.' + f for f in ANIMATION_FORMATS)} (by the "
            f"extension); got {('.' + ext) if ext else 'no extension'}"
        )
    if ext == "mp4":
        ffmpeg = _ffmpeg()  # before any drawing
    frames = animation_frames(result.t, fps, max_frames)
    check_frame_budget(len(frames), ext, dpi)
    render = _Renderer(result, trail=trail, title=title, dpi=dpi)
    from ..files import atomic_path

    with atomic_path(path) as tmp:
        if ext == "gif":
            _write_gif(tmp, render, frames, fps, progress)
        else:
            _write_mp4(tmp, ffmpeg, render, frames, fps, progress)
    return path


class _Renderer:
    """One Agg figure; ``frame(k)`` returns the RGB pixels (H, W, 3) of sample k."""

    def __init__(self, result, *, trail: bool, title: str | None, dpi: int) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        robot = result.robot
        self.outline = robot_outline(robot)
        # a swerve run: each module's wheel drawn at its angle of the frame (no rollers)
        self.angles = getattr(result, "module_angles", None)
        self.shapes = [] if self.angles is not None else wheel_shapes(robot)
        if self.angles is not None:
            self.centres = np.asarray(robot.positions, dtype=float)
            self.half = np.asarray(robot.radii, dtype=float)
        self.pose, self.ref, self.t = result.pose, result.reference, result.t
        self.trail = trail
        # 7 in x 80 dpi = 560 px: a multiple of 16, as H.264 encoders want
        fig = Figure(figsize=(7, 7), dpi=dpi)
        self.canvas = FigureCanvasAgg(fig)
        ax = fig.add_axes((0.1, 0.08, 0.86, 0.84))
        self.reach = reach = float(np.max(np.linalg.norm(self.outline, axis=1))) * 1.3
        pose, ref = self.pose, self.ref
        lo = np.minimum(pose[:, :2].min(axis=0), ref[:, :2].min(axis=0)) - reach
        hi = np.maximum(pose[:, :2].max(axis=0), ref[:, :2].max(axis=0)) + reach
        centre, half = (lo + hi) / 2, float(np.max(hi - lo)) / 2  # square view, equal scales
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(True, alpha=0.3)
        if title:
            ax.set_title(title)
        if np.ptp(ref[:, :2], axis=0).max() > 0:
            ax.plot(ref[:, 0], ref[:, 1], color="tab:red", ls="--", lw=0.8, label="target path")
        # three lines for the whole robot (pieces joined by NaN breaks): few artists per frame
        self.body_pieces = [self.outline, np.array([[0.0, 0.0], [reach / 1.3, 0.0]])]
        self.wheel_pieces = [sh.rect for sh in self.shapes]
        self.roller_pieces = [seg for sh in self.shapes for seg in sh.rollers] or [
            np.full((1, 2), np.nan)
        ]
        (self.body,) = ax.plot([], [], color="black", lw=1.5, animated=True)
        (self.wheels,) = ax.plot([], [], color="tab:blue", lw=1.5, animated=True)
        (self.rollers,) = ax.plot([], [], color="tab:orange", lw=1.0, animated=True)
        (self.trail_line,) = ax.plot(
            [], [], color="tab:blue", lw=0.8, alpha=0.6, label="trail", animated=True
        )
        (self.target,) = ax.plot(
            [], [], marker="*", ms=14, color="tab:red", ls="none", label="target", animated=True
        )
        (self.arrow,) = ax.plot([], [], color="tab:red", lw=1.5, animated=True)
        self.clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", animated=True)
        ax.legend(loc="upper right", fontsize="small")
        self.ax = ax
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(fig.bbox)
        self.artists = [
            self.trail_line,
            self.body,
            self.wheels,
            self.rollers,
            self.target,
            self.arrow,
            self.clock,
        ]

    @property
    def size(self) -> tuple[int, int]:
        w, h = self.canvas.get_width_height()
        return int(w), int(h)

    def module_pieces(self, k: int) -> list:
        """A swerve run's wheels at sample k: a rectangle 2r long along each module's angle
        and a tick from its centre along it (body frame)."""
        assert self.angles is not None
        out = []
        corners = np.array([(1, 1), (-1, 1), (-1, -1), (1, -1), (1, 1)], dtype=float)
        for c, h, a in zip(self.centres, self.half, self.angles[k]):
            ex = np.array([math.cos(a), math.sin(a)])
            ey = np.array([-ex[1], ex[0]])
            out.append(c + corners[:, :1] * h * ex + corners[:, 1:] * 0.35 * h * ey)
            out.append(np.array([c, c + 1.6 * h * ex]))
        return out

    def frame(self, k: int) -> np.ndarray:
        p, r = self.pose[k], self.ref[k]
        if self.angles is not None:
            self.wheel_pieces = self.module_pieces(k)
        for line, pieces in (
            (self.body, self.body_pieces),
            (self.wheels, self.wheel_pieces),
            (self.rollers, self.roller_pieces),
        ):
            line.set_data(*to_world(_joined(pieces), p).T)
        if self.trail:
            self.trail_line.set_data(self.pose[: k + 1, 0], self.pose[: k + 1, 1])
        self.target.set_data([r[0]], [r[1]])
        tip = r[:2] + 0.6 * self.reach * np.array([math.cos(r[2]), math.sin(r[2])])
        self.arrow.set_data([r[0], tip[0]], [r[1], tip[1]])
        self.clock.set_text(f"t = {self.t[k]:.2f} s")
        self.canvas.restore_region(self.background)
        for a in self.artists:
            self.ax.draw_artist(a)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


def _joined(pieces) -> np.ndarray:
    """Polylines (k_i, 2) as one array with a NaN row between them (a line breaks at NaN)."""
    gap = np.full((1, 2), np.nan)
    out = []
    for piece in pieces:
        out += [piece, gap]
    return np.vstack(out[:-1])


def _write_gif(tmp, render, frames, fps, progress) -> None:
    from PIL import Image

    # one palette for every frame, from the first and the last frame (the whole trail) together
    both = np.concatenate([render.frame(int(frames[0])), render.frame(int(frames[-1]))])
    palette = Image.fromarray(both).quantize(GIF_COLORS, method=Image.Quantize.MEDIANCUT)
    images = []
    for i, k in enumerate(frames):
        img = Image.fromarray(render.frame(int(k)))
        images.append(img.quantize(palette=palette, dither=Image.Dither.NONE))
        if progress is not None:
            progress(i + 1, len(frames))
    images[0].save(
        tmp,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=round(1000 / fps),
        loop=0,
        optimize=False,
        disposal=1,
    )


def _write_mp4(tmp, ffmpeg, render, frames, fps, progress) -> None:
    writer = ffmpeg.write_frames(
        str(tmp),
        render.size,
        fps=fps,
        codec="libx264",
        pix_fmt_in="rgb24",
        pix_fmt_out="yuv420p",
        quality=6,
        macro_block_size=16,
        output_params=["-f", "mp4"],
    )
    writer.send(None)
    try:
        for i, k in enumerate(frames):
            writer.send(np.ascontiguousarray(render.frame(int(k))).tobytes())
            if progress is not None:
                progress(i + 1, len(frames))
    finally:
        writer.close()
