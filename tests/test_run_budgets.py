"""Every run is bounded before it starts: time and memory budgets for runs, sweeps, animations,
plots and CSV reading, with the estimate and the limit in the message (docs/hardening.md,
second round, class 2)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hostile_cli import (
    refused,
    scenario_file,
)
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import ConfigError, Robot, SimulationError, Wheel, budget, presets
from omnikin.control import ExponentialController
from omnikin.simulation import SimulationResult
from omnikin.simulation.batch import simulate_batch


# ------------------------------------------------------------ class 2: budgets
@pytest.mark.parametrize(
    "call,match",
    [
        (lambda: budget.check_simulation(10**7, 64), r"about 6\.3 GB of memory .* budget is 4 GB"),
        (lambda: budget.check_csv_disk(10**7, 64), r"up to 18 GB of disk .* budget is 4 GB"),
        (lambda: budget.check_sweep(10**5, 10**7, 3), r"10000000 steps .* wheel-steps"),
        (
            lambda: budget.check_animation(2000, 560, 560, scale_value=0.5),
            r"941 MB of memory \(2000 frames",
        ),
        (lambda: budget.check_numba_wheels(300), r"compiling for 300 wheels"),
        (lambda: budget.check_numba_wheels(1024), r"compiling for 1024 wheels"),
        (lambda: budget.check_plot(10, 8000, "w.csv"), r"w\.csv: 8000 wheel columns"),
        (lambda: budget.check_plot(10**7, 64, "w.csv"), r"rows x 74 columns"),
        (lambda: budget.check_physics(10_000, 4), r"4e\+04 roller bodies"),
    ],
    ids=[
        "steps-wheels",
        "csv-disk",
        "sweep",
        "animation",
        "numba-300",
        "numba-1024",
        "plot-wheels",
        "plot-values",
        "physics",
    ],
)
def test_budgets_refuse_with_the_estimate_and_the_limit(call, match):
    with pytest.raises((SimulationError, ConfigError), match=match) as info:
        call()
    assert f"{budget.ENV}=" in str(info.value)


def test_the_budget_scale_raises_every_limit(monkeypatch):
    budget.check_animation(4000, 560, 560, scale_value=4)
    monkeypatch.setenv(budget.ENV, "4")
    budget.check_animation(4000, 560, 560)
    budget.check_numba_wheels(200)
    for bad in ("0", "-1", "nan", "inf", "lots\x1b"):
        monkeypatch.setenv(budget.ENV, bad)
        with pytest.raises(
            SimulationError,
            match=r"OMNIKIN_BUDGET = .*: must be a finite "
            r"number > 0",
        ) as info:
            budget.scale()
        assert "\x1b" not in str(info.value)


def test_a_run_over_the_memory_budget_is_refused_before_any_step(monkeypatch):
    monkeypatch.setenv(budget.ENV, "1e-6")  # 4 kB: a 1 s run at 1 ms needs 144 kB
    t0 = time.perf_counter()
    with pytest.raises(
        SimulationError,
        match=r"run needs about 1\.4e\+02 kB|run needs about "
        r"144 kB",
    ):
        presets.three_omni().wheel_speeds  # noqa: B018 - the robot builds fine
        from omnikin import simulate

        simulate(presets.three_omni(), ExponentialController(1.0), (1, 1, 0), (0, 0, 0), 1.0, 0.001)
    assert time.perf_counter() - t0 < 5


def test_sweep_of_a_huge_grid_is_refused_before_work(tmp_path, capsys):
    scen = scenario_file(tmp_path, duration=100, dt=0.0001)  # 10^6 steps
    refused(
        capsys,
        "sweep",
        scen,
        "--lambda",
        "0.1:1:100000",
        "--no-plot",
        "--out",
        tmp_path / "o",
        match=r"the sweep is 100000 points x 1000000 steps",
    )
    assert not (tmp_path / "o").exists()


def test_animate_max_frames_over_the_budget_is_refused_before_the_run(
    tmp_path, capsys, monkeypatch
):
    monkeypatch.setenv(budget.ENV, "0.1")
    scen = scenario_file(tmp_path, duration=40)
    refused(
        capsys,
        "animate",
        scen,
        "--out",
        tmp_path / "a.gif",
        "--max-frames",
        "2000",
        "--fps",
        "60",
        match=r"animation needs about .* \(2000 frames of 560 x 560 pixels\)",
    )
    assert not (tmp_path / "a.gif").exists()


def _ring(n, r_big=1.0):
    return Robot(
        [
            Wheel(
                r_big * math.cos(2 * math.pi * i / n),
                r_big * math.sin(2 * math.pi * i / n),
                2 * math.pi * i / n + math.pi / 2,
                0.0,
                0.05,
            )
            for i in range(n)
        ]
    )


def test_numba_is_not_compiled_for_hundreds_of_wheels():
    robot = _ring(300)
    with pytest.raises(SimulationError, match=r"compiling for 300 wheels .* backend='numpy'"):
        simulate_batch(
            robot,
            ExponentialController(1.0),
            targets=[0.1, 0, 0],
            initial_poses=[0, 0, 0],
            duration=0.05,
            dt=0.01,
            backend="numba",
        )
    res = simulate_batch(
        robot,
        ExponentialController(1.0),
        targets=[0.1, 0, 0],
        initial_poses=[0, 0, 0],
        duration=0.05,
        dt=0.01,
        backend="auto",
    )
    assert res.backend == "numpy"


def test_a_plot_of_thousands_of_wheel_columns_is_refused_quickly(tmp_path, capsys):
    from omnikin.simulation import csv_header

    n = 8000
    p = tmp_path / "w.csv"
    p.write_text(
        ",".join(csv_header(n))
        + "\n"
        + ("\n".join(",".join(["0"] * (10 + n)) for _ in range(3)))
        + "\n"
    )
    t0 = time.perf_counter()
    refused(capsys, "plot", p, "--out", tmp_path / "w.png", match=r"8000 wheel columns")
    assert time.perf_counter() - t0 < 20  # a hang guard: 77 s before
    assert not (tmp_path / "w.png").exists()


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.lists(
            st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=11, max_size=11
        ),
        min_size=2,
        max_size=6,
    )
)
def test_the_streamed_csv_round_trips_every_bit(tmp_path_factory, rows):
    table = np.array(rows)
    res = SimulationResult(
        t=table[:, 0],
        pose=table[:, 1:4],
        reference=table[:, 4:7],
        reference_velocity=None,
        error=table[:, 7:10],
        wheel_speeds=table[:, 10:],
        saturation=None,
        dt=1.0,
        integrator=None,
        robot=None,
        controller=None,
        target=None,
    )
    p = tmp_path_factory.mktemp("csv") / "r.csv"
    res.to_csv(p)
    back = SimulationResult.from_csv(p)
    assert np.array_equal(back.table(), res.table())
    assert np.array_equal(np.signbit(back.table()), np.signbit(res.table()))
    assert p.read_text() == res.to_csv_text()


def test_to_csv_streams_in_chunks(tmp_path, monkeypatch):
    from omnikin.simulation import result as result_module

    monkeypatch.setattr(result_module, "CSV_CHUNK_VALUES", 26)  # 2 rows of 13 per chunk
    calls = []
    real = result_module.format_rows
    monkeypatch.setattr(result_module, "format_rows", lambda a: calls.append(len(a)) or real(a))
    from omnikin import simulate

    res = simulate(
        presets.three_omni(), ExponentialController(1.0), (1, 1, 0), (0, 0, 0), 0.07, 0.01
    )
    res.to_csv(tmp_path / "r.csv")
    assert calls == [2, 2, 2, 1]
    assert np.array_equal(SimulationResult.from_csv(tmp_path / "r.csv").table(), res.table())


def test_from_csv_memory_is_checked_against_the_budget_before_parsing(tmp_path, monkeypatch):
    from omnikin.simulation import csv_header

    p = tmp_path / "r.csv"
    p.write_text(",".join(csv_header(3)) + "\n" + "0,0,0,0,0,0,0,0,0,0,0,0,0\n" * 1000)
    monkeypatch.setenv(budget.ENV, "1e-5")  # 40 kB < 1000 x 13 x 8 bytes
    with pytest.raises(
        ConfigError,
        match=r"reading it needs about 104 kB of memory \(1000 "
        r"rows x 13 columns\)",
    ):
        SimulationResult.from_csv(p)
