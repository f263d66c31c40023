"""``omnikin animate``: GIF and MP4 by extension, real-time frames, one shared palette, progress,
atomic files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("matplotlib")
PIL = pytest.importorskip("PIL")

from omnikin import load_scenario
from omnikin.figures.animation import animate_result, animation_frames
from omnikin.cli import main

ROOT = Path(__file__).resolve().parents[1]
FIG07 = ROOT / "examples" / "scenarios" / "fig07_three_omni_static_model.yaml"


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    data = yaml.safe_load(FIG07.read_text())
    data["robot"] = str(ROOT / "examples" / "robots" / "three_omni.yaml")
    data.update(duration=2.0, dt=0.01)
    path = tmp_path_factory.mktemp("s") / "short.yaml"
    path.write_text(yaml.safe_dump(data))
    return path, load_scenario(path).run()


@pytest.mark.parametrize(
    "duration, fps, cap, expected",
    [(12.0, 15, 240, 180), (12.0, 20, 240, 240), (2.0, 15, 240, 30), (0.05, 15, 240, 2)],
    ids=["fig11-default", "capped", "short", "shorter-than-a-frame"],
)
def test_frames_play_in_real_time_up_to_the_cap(duration, fps, cap, expected):
    t = np.arange(0.0, duration, 0.01)
    frames = animation_frames(t, fps, cap)
    assert frames.size == min(expected, t.size) and frames[0] == 0 and frames[-1] == t.size - 1
    assert np.all(np.diff(frames) > 0)


def test_gif_has_the_frames_and_reports_progress(tmp_path, short_run):
    from PIL import Image

    _, res = short_run
    calls = []
    path = animate_result(
        res, tmp_path / "run.gif", fps=10, progress=lambda k, n: calls.append((k, n))
    )
    n = animation_frames(res.t, 10, 240).size
    assert calls == [(k, n) for k in range(1, n + 1)]
    with Image.open(path) as im:
        assert im.format == "GIF" and im.n_frames == n and im.size == (560, 560)
        assert im.info["duration"] == 100
        first = np.asarray(im.convert("RGB"))
        im.seek(n - 1)
        last = np.asarray(im.convert("RGB"))
    assert np.any(first != last)  # the robot moved
    assert [p.name for p in tmp_path.iterdir()] == ["run.gif"]


def test_mp4_is_written_with_ffmpeg(tmp_path, short_run):
    pytest.importorskip("imageio_ffmpeg")
    _, res = short_run
    path = animate_result(res, tmp_path / "run.mp4", fps=10)
    head = path.read_bytes()[:12]
    assert head[4:8] == b"ftyp"  # an ISO-BMFF (MP4) file
    assert [p.name for p in tmp_path.iterdir()] == ["run.mp4"]


def test_cli_animate_by_extension_and_refuses_others(tmp_path, short_run, capsys):
    scenario, _ = short_run
    out = tmp_path / "a.gif"
    assert main(["animate", str(scenario), "--out", str(out)]) == 0
    assert capsys.readouterr().out == f"wrote {out} (30 frames at 15 fps)\n"
    assert out.read_bytes()[:6] == b"GIF89a"
    assert main(["animate", str(scenario), "--out", str(tmp_path / "a.png")]) == 2
    assert "must end in .gif or .mp4" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.gif"]


def test_library_refuses_other_extensions(tmp_path, short_run):
    from omnikin import ConfigError

    with pytest.raises(
        ConfigError,
        match=r"run\.avi: an animation is written as \.gif or \.mp4 "
        r"\(by the extension\); got \.avi",
    ):
        animate_result(short_run[1], tmp_path / "run.avi")
