"""A gain that converges but flips the sampled error's sign every step (λ·dt > 1) runs with a
warning that says what the gain means (issue 24; issue 14 asked for it)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import omnikin
from omnikin import OmnikinWarning, presets
from omnikin.cli import main

FIG08 = omnikin.data.example_path("scenarios") / "fig08_four_mecanum_static_model.yaml"


def _run(controller, dt=0.01):
    return omnikin.simulate(
        presets.four_mecanum(), controller, (1.0, -0.5, 0.3), (0, 0, 0), duration=1.0, dt=dt
    )


def test_lambda_dt_above_one_warns_and_explains():
    with pytest.warns(
        OmnikinWarning,
        match=r"lambda\*dt = 1\.5 > 1: the sampled error changes "
        r"sign every step .* choose lambda <= 1/dt = 100",
    ):
        res = _run(omnikin.ExponentialController(gain=150.0))
    # it still converges (|1 - λdt| = 0.5), alternating in sign
    e = res.error[:6, 0]
    assert np.all(np.sign(e[1:]) == -np.sign(e[:-1]))


@pytest.mark.parametrize(
    "controller",
    [
        omnikin.ExponentialController(gain=100.0),
        omnikin.ExponentialController(gain=0.8),
        omnikin.PIController(kp=0.8, ki=0.4),
    ],
)
def test_gains_that_decay_monotonically_run_silently(controller):
    with warnings.catch_warnings():
        warnings.simplefilter("error", OmnikinWarning)
        _run(controller)


def test_pi_with_kp_dt_above_one_warns():
    with pytest.warns(OmnikinWarning, match=r"kp\*dt = 1\.2"):
        _run(omnikin.PIController(kp=120.0, ki=0.0))


def test_lambda_dt_of_two_or_more_is_still_refused():
    with pytest.raises(omnikin.SimulationError, match="lambda\\*dt must be < 2"):
        _run(omnikin.ExponentialController(gain=200.0))


def test_the_cli_prints_the_warning(tmp_path, capsys):
    text = FIG08.read_text().replace("gain: 0.8", "gain: 150")
    assert "gain: 150" in text
    (tmp_path / "robots").symlink_to(omnikin.data.example_path("robots"))
    (tmp_path / "s").mkdir()
    scenario = tmp_path / "s" / "fast.yaml"
    scenario.write_text(text)
    assert main(["simulate", str(scenario), "--out", str(tmp_path / "out")]) == 0
    assert "lambda*dt = 1.5 > 1" in capsys.readouterr().err
