"""``omnikin animate`` on a swerve scenario (issue 22, item 5): each module drawn at its angle of
the frame, from the run's module angles."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

import omnikin
from omnikin.cli import main
from omnikin.figures.animation import _Renderer
from omnikin.kinematics.swerve import SwerveRobot
from omnikin.simulation.swerve_plant import simulate_swerve

EXAMPLES = Path(omnikin.__file__).parent / "data" / "examples"


def test_each_module_is_drawn_at_its_angle_of_the_frame():
    robot = SwerveRobot.square(0.3, radius=0.05, steering_rate_limit=2.0)
    res = simulate_swerve(
        robot, omnikin.ExponentialController(1.0), (0.0, 1.0, 0.5), (0, 0, 0), 1.0, 0.01
    )
    render = _Renderer(res, trail=True, title=None, dpi=40)
    for k in (0, 30, 99):
        pieces = render.module_pieces(k)
        for i in range(4):
            rect, tick = pieces[2 * i], pieces[2 * i + 1]
            np.testing.assert_allclose(tick[0], robot.positions[i], atol=1e-15)
            d = tick[1] - tick[0]
            assert math.atan2(d[1], d[0]) == pytest.approx(res.module_angles[k, i], abs=1e-12)
            assert np.hypot(*(rect[0] - rect[1])) == pytest.approx(2 * 0.05, rel=1e-12)  # 2r
    # the modules turn during the run (steering at 2 rad/s towards the strafe), so do the frames
    assert abs(res.module_angles[30, 0] - res.module_angles[0, 0]) > 0.5
    assert not np.array_equal(render.frame(0), render.frame(30))


def test_omnikin_animate_writes_a_swerve_run(capsys, tmp_path):
    data = yaml.safe_load((EXAMPLES / "scenarios" / "swerve_square_eight.yaml").read_text())
    data["robot"] = str(EXAMPLES / "robots" / "swerve_square.yaml")
    data["duration"] = 2.0
    scenario = tmp_path / "s.yaml"
    scenario.write_text(yaml.safe_dump(data))
    out = tmp_path / "run.gif"
    status = main(["animate", str(scenario), "--out", str(out), "--fps", "5"])
    assert status == 0
    assert capsys.readouterr().out.strip() == f"wrote {out} (10 frames at 5 fps)"
    with Image.open(out) as gif:
        assert gif.n_frames == 10
