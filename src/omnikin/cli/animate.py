"""``omnikin animate SCENARIO.yaml --out FILE.gif`` (or ``FILE.mp4``)."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ._common import check_output_dir, check_output_files, echo, use_agg_backend
from ._lists import Whole
from .._checks import show


@click.command()
@click.argument("scenario_file", type=click.Path(dir_okay=False))
@click.option(
    "--out",
    "out_file",
    type=click.Path(dir_okay=False),
    required=True,
    help="File to write: .gif, or .mp4 (needs the 'video' extra: imageio-ffmpeg).",
)
@click.option(
    "--fps",
    type=Whole(1, 60),
    default=15,
    show_default=True,
    help="Frames per second of simulated time (the animation plays in real time).",
)
@click.option("--max-frames", type=Whole(2, 2000), default=240, show_default=True)
def animate(scenario_file: str, out_file: str, fps: int, max_frames: int) -> None:
    """Simulate SCENARIO_FILE and animate the robot, to scale, following its target (a swerve
    robot's modules at their angles)."""
    from ..figures.animation import ANIMATION_FORMATS

    if Path(out_file).suffix.lower().lstrip(".") not in ANIMATION_FORMATS:
        raise click.BadParameter(
            f"{show(out_file)}: must end in {' or '.join('.' + f for f in ANIMATION_FORMATS)}",
            param_hint="--out",
        )
    use_agg_backend()
    from ..figures.animation import animate_result, animation_frames, check_frame_budget
    from ..formats.scenario import load_scenario
    from ..simulation.simulate import time_grid

    scenario = load_scenario(scenario_file, swerve=True)
    check_output_dir(out_file, file=True)
    check_output_files([out_file], inputs=[scenario_file])
    ext = Path(out_file).suffix.lower().lstrip(".")  # frames' memory, before the run
    check_frame_budget(
        len(animation_frames(time_grid(scenario.duration, scenario.dt), fps, max_frames)), ext
    )
    result = scenario.run()
    n = len(animation_frames(result.t, fps, max_frames))
    if sys.stderr.isatty():
        with click.progressbar(length=n, label=f"drawing {n} frames", file=sys.stderr) as bar:
            done = [0]

            def progress(k, _total):
                bar.update(k - done[0])
                done[0] = k

            animate_result(
                result,
                out_file,
                fps=fps,
                max_frames=max_frames,
                title=scenario.name,
                progress=progress,
            )
    else:
        animate_result(result, out_file, fps=fps, max_frames=max_frames, title=scenario.name)
    echo(f"wrote {out_file} ({n} frames at {fps} fps)")
