"""``omnikin reproduce``: all files written, the report's numbers equal the simulator's."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from omnikin import presets
from omnikin.cli import main
from omnikin.control import ExponentialController, PIController
from omnikin.paper.reproduction import EXPERIMENTS, run_experiment
from omnikin.simulation import simulate
from omnikin.targets import StaticTarget, paper_moving_target


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("out")
    assert main(["reproduce", "--out", str(out)]) == 0
    return out


def test_writes_every_file(reproduced):
    names = {p.name for p in reproduced.iterdir()}
    expected = {f"fig{n:02d}.png" for n in range(7, 13)} | {
        "fig11_literal.png",
        "report.md",
        "report.json",
    }
    assert expected <= names
    assert not [n for n in names if n.startswith(".")], "temporary files left behind"
    for n in expected:
        assert (reproduced / n).stat().st_size > 1000


def test_report_numbers_equal_the_simulator(reproduced):
    numbers = json.loads((reproduced / "report.json").read_text())
    # Fig. 7 with the paper's settings, run directly through the public API
    robot = presets.three_omni()
    target = StaticTarget((7.5, 8.0, math.radians(170)))
    x0 = (0.2, 0.2, math.radians(-90))
    for key, ctrl in (("model_based", ExponentialController(0.8)), ("pi", PIController(0.8, 0.4))):
        res = simulate(robot, ctrl, target, x0, 12.0, 0.01, integrator="euler")
        got = numbers["static"]["fig07"][key]
        assert got["settling_time"]["0.02"] == pytest.approx(res.metrics().settling_time, abs=0)
        assert got["overshoot"] == pytest.approx(res.metrics().overshoot, rel=1e-12)
        np.testing.assert_allclose(got["final_error"], res.metrics().final_error, rtol=1e-12)
    # Fig. 10 moving target, literal vs wrapped heading
    res = simulate(
        robot,
        ExponentialController(0.8, wrap_heading=False),
        paper_moving_target("three_omni"),
        (0.2, 0.2, math.radians(-30)),
        12.0,
        0.01,
        integrator="euler",
    )
    jumps = int(np.sum(np.abs(np.diff(res.error[:, 2])) > math.pi))
    assert (
        numbers["errata"]["heading_wrap"]["fig10"]["model_based"]["heading_error_jumps_literal"]
        == jumps
    )
    assert jumps > 0
    assert (
        numbers["errata"]["heading_wrap"]["fig10"]["model_based"]["heading_error_jumps_wrapped"]
        == 0
    )


def test_report_states_the_claims_and_assumptions(reproduced):
    text = (reproduced / "report.md").read_text()
    for needle in (
        "Assumptions",
        "does not hold",
        "Wheel radius r = 0.05 m",
        "spikes",
        "printed derivatives",
        "Erratum 2",
    ):
        assert needle in text, needle
    assert "nan" not in text.lower().split("nanosecond")[0]


def test_claim_pi_faster_than_model_based_does_not_hold():
    """Sec V.A claims P-I converges at 6 s and the model-based law at 12 s; measured: the
    reverse (model-based 2 % settling ≈ ln 50/0.8 ≈ 4.9 s, P-I ≈ 7.5 s)."""
    model, pi = run_experiment(EXPERIMENTS[0])
    tm, tp = model.metrics().settling_time, pi.metrics().settling_time
    assert tm == pytest.approx(math.log(50) / (-math.log(1 - 0.008) / 0.01), abs=0.011)
    assert tm < tp


def test_reproduce_refuses_a_file_as_out_dir(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["reproduce", "--out", str(f)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
