"""One registry of laws (omnikin.control.registry): one name per law, user laws usable from
scenario files and ``compare``, and no internal error for a law that needs parameters."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import omnikin
from omnikin.cli import main
from omnikin.control import ControlOutput
from omnikin.control.registry import (
    ALIASES,
    CONTROLLERS,
    canonical_name,
    default_controller,
    register_controller,
)
from omnikin.formats import scenario as scenario_file
from omnikin.paper.comparison import compare, controller_for

FIG07 = omnikin.data.example_path("scenarios") / "fig07_three_omni_static_model.yaml"


@dataclasses.dataclass(frozen=True)
class HalfGain:
    """u = G(θ)(ẋ* − k e): the model-based law with its own name."""

    k: float = 1.0

    def start(self, robot, dt):
        return None

    def step(self, s, state):
        v = s.reference_velocity - self.k * s.error
        return ControlOutput(s.robot.wheel_speeds(v, s.pose[2]), state)


@pytest.fixture
def half_gain():
    register_controller("half_gain", HalfGain)
    yield
    del CONTROLLERS["half_gain"]


def test_scenario_files_and_compare_share_one_registry():
    assert scenario_file.CONTROLLERS is CONTROLLERS
    assert set(CONTROLLERS) >= {"exponential", "pi", "decoupled", "mpc"}


def test_compare_exponential_by_its_scenario_name(tmp_path, capsys):
    """0.1 ended in 'internal error: TypeError: ... missing ... gain'."""
    out = tmp_path / "cmp"
    assert (
        main(
            [
                "compare",
                str(FIG07),
                "--controllers",
                "exponential,pi",
                "--no-figure",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    rows = json.loads((out / f"{FIG07.stem}.compare.json").read_text())["rows"]
    assert [r["controller"] for r in rows] == ["exponential", "pi"]


def test_old_name_model_is_the_exponential_law():
    assert ALIASES["model"] == "exponential" and canonical_name("model") == "exponential"
    sc = omnikin.load_scenario(FIG07)
    table = compare(sc, ["model"], transient=1.0)
    assert table.names == ("exponential",)
    with pytest.raises(omnikin.SimulationError, match="each controller may appear only once"):
        compare(sc, ["model", "exponential"])


def test_a_user_law_in_a_scenario_file_and_in_compare(half_gain, tmp_path, capsys):
    text = FIG07.read_text().replace("{type: exponential, gain: 0.8}", "{type: half_gain, k: 0.8}")
    assert "half_gain" in text
    (tmp_path / "robots").symlink_to(omnikin.data.example_path("robots"))
    (tmp_path / "s").mkdir()
    path = tmp_path / "s" / "mine.yaml"
    path.write_text(text)
    sc = omnikin.load_scenario(path)
    assert sc.controller == HalfGain(k=0.8)
    mine = sc.run()
    paper = omnikin.load_scenario(FIG07).run()  # the same law written as ExponentialController
    np.testing.assert_allclose(mine.pose, paper.pose, rtol=0, atol=1e-12)
    assert controller_for("half_gain", sc) is sc.controller
    assert (
        main(
            [
                "compare",
                str(path),
                "--controllers",
                "half_gain,exponential",
                "--no-figure",
                "--out",
                str(tmp_path / "o"),
            ]
        )
        == 0
    )


def test_a_law_that_needs_parameters_says_so(tmp_path):
    @dataclasses.dataclass(frozen=True)
    class NeedsGain:
        k: float
        start = HalfGain.start
        step = HalfGain.step

    register_controller("needs_gain", NeedsGain)
    try:
        with pytest.raises(
            omnikin.SimulationError, match="controller 'needs_gain' needs parameters .*default="
        ):
            default_controller("needs_gain")
        register_controller("needs_gain", NeedsGain, default=lambda: NeedsGain(2.0), replace=True)
        assert default_controller("needs_gain") == NeedsGain(2.0)
    finally:
        del CONTROLLERS["needs_gain"]


@pytest.mark.parametrize(
    "name, cls, match",
    [
        ("Bad", HalfGain, "must be a lower-case identifier"),
        ("exponential", HalfGain, "already registered"),
        ("model", HalfGain, "already registered"),
        ("plain", dict, "must be a dataclass with start"),
    ],
)
def test_register_refuses(name, cls, match):
    with pytest.raises(omnikin.SimulationError, match=match):
        register_controller(name, cls)


def test_unknown_name_lists_the_registered_ones():
    with pytest.raises(
        omnikin.SimulationError, match="'lqr': expected one of exponential, pi, decoupled, mpc"
    ):
        canonical_name("lqr")


def test_compare_names_what_it_compares_with_each_law_s_gains(tmp_path, capsys):
    fig11 = omnikin.data.example_path("scenarios") / "fig11_four_mecanum_eight_model.yaml"
    assert (
        main(
            [
                "compare",
                str(fig11),
                "--controllers",
                "exponential,pi",
                "--no-figure",
                "--wheel-speed-limit",
                "1800rpm",
                "--wheel-acceleration-limit",
                "3000",
                "--transient",
                "1",
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith(
        "four mecanum, figure-8, model-based: exponential vs pi, "
        "four-mecanum, |u| ≤ 188.5 rad/s, |du/dt| ≤ 3000 rad/s²"
    )
    rows = {line.split()[0]: line for line in out if line.startswith(("exponential", "pi "))}
    assert rows["exponential"].split()[1] == "moving" and rows["exponential"].endswith("gain=0.8")
    assert rows["pi"].endswith("kp=0.8, ki=0.4")
    data = json.loads((tmp_path / f"{fig11.stem}.compare.json").read_text())
    assert data["target_moving"] is True
    assert data["wheel_speed_limit"] == pytest.approx(1800 * 2 * np.pi / 60, rel=1e-15)
    assert [r["gains"] for r in data["rows"]] == ["gain=0.8", "kp=0.8, ki=0.4"]


@pytest.mark.parametrize(
    "args, match",
    [
        (["--wheel-speed-limit", "500rpn"], "is not a wheel speed: give a number in rad/s, rpm"),
        (["--wheel-speed-limit", "60,60"], "one value for every wheel"),
        (["--wheel-speed-limit", "-5"], "must be > 0"),
        (["--wheel-acceleration-limit", "1_000"], "is not a wheel acceleration"),
    ],
)
def test_compare_limit_options_refuse(tmp_path, capsys, args, match):
    assert main(["compare", str(FIG07), "--no-figure", "--out", str(tmp_path / "o"), *args]) == 2
    assert match in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_limits_takes_rpm(capsys):
    robot = str(omnikin.data.example_path("robots") / "four_mecanum.yaml")
    assert main(["limits", robot, "--wheel-speed-limit", "573rpm"]) == 0
    rpm = capsys.readouterr().out
    assert main(["limits", robot, "--wheel-speed-limit", repr(573 * 2 * np.pi / 60)]) == 0
    assert capsys.readouterr().out == rpm
