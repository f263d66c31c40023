"""Short reprs of results: one line, no array dumps, for runs, runs read back from CSV, and
batches."""

from __future__ import annotations

import numpy as np

import omnikin
from omnikin import SimulationResult, presets
from omnikin.simulation.reprs import batch_html, batch_repr, result_html, result_repr


def _run():
    return omnikin.simulate(
        presets.four_mecanum(),
        omnikin.PIController(0.8, 0.4),
        omnikin.StaticTarget((-5.0, -8.0, np.pi / 2)),
        (0.2, 0.2, -0.5236),
        12.0,
        0.01,
    )


def test_result_repr_is_one_line_with_the_facts():
    res = _run()
    m = res.metrics()
    text = repr(res)
    assert text == result_repr(res)
    assert text.startswith(
        "SimulationResult(4-wheel mecanum robot 'four-mecanum', "
        "PIController(kp=0.8, ki=0.4), static target (-5 m, -8 m, 1.571 rad), "
        "1200 samples at dt = 0.01 s; settling "
    )
    assert f"settling {m.settling_time:.4g} s" in text
    assert f"peak |u| {m.peak_wheel_speed:.4g} rad/s" in text
    assert "\n" not in text and "array" not in text and len(text) < 250
    assert res._repr_html_() == result_html(res) and "<td" in res._repr_html_()


def test_result_read_back_from_csv_says_what_is_not_stored(tmp_path):
    res = _run()
    res.to_csv(tmp_path / "r.csv")
    back = SimulationResult.from_csv(tmp_path / "r.csv")
    assert repr(back).startswith(
        "SimulationResult(robot not stored, controller not stored, "
        "target not stored, 1200 samples at dt = 0.01 s; settling "
    )
    assert "samples" in back._repr_html_()


def test_batch_repr_summarises_the_runs():
    b = omnikin.simulate_batch(
        presets.four_mecanum(),
        omnikin.ExponentialController(0.8),
        targets=np.ones((5, 3)),
        initial_poses=np.zeros((5, 3)),
        duration=12.0,
        dt=0.01,
        gains={"gain": np.linspace(0.2, 2.0, 5)},
    )
    text = batch_repr(b)
    st = b.settling_time[np.isfinite(b.settling_time)]
    assert text.startswith(
        "BatchResult(5 runs, 4-wheel mecanum robot 'four-mecanum', "
        "ExponentialController, λ 0.2 … 2, static targets, 1200 at dt = "
        "0.01 s, exact integrator, "
    )
    assert f"median {np.median(st):.4g} s" in text
    assert f", {int((~np.isfinite(b.settling_time)).sum())} never" in text
    assert "\n" not in text and len(text) < 300
    assert "<table>" in batch_html(b)
