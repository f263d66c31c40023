"""``omnikin sweep SCENARIO --lambda a:b:n`` / ``--kp a:b:n --ki a:b:n``: one batch run per gain
point → ``<stem>.sweep.csv`` (each row equal to the scenario simulated with that point's gains)
and ``<stem>.sweep.png``; bad input → exit 2, one line on stderr, nothing written."""

from __future__ import annotations

import dataclasses
import os
import re
from pathlib import Path

import click
import numpy as np
import pytest
import yaml

from omnikin.cli import main
from omnikin.cli import sweep as sweep_cli
from omnikin.study import gain_sweep
from omnikin.cli.sweep import parse_grid
from omnikin.formats.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples" / "scenarios"
MODEL = EXAMPLES / "fig07_three_omni_static_model.yaml"
PI = EXAMPLES / "fig08_four_mecanum_static_pi.yaml"
MOVING = EXAMPLES / "fig10_three_omni_circle_pi.yaml"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _read(path: Path):
    header = path.read_text().splitlines()[0].split(",")
    return header, np.genfromtxt(path, delimiter=",", skip_header=1, ndmin=2)


def _assert_row_is_the_scenario_run(scenario, row: dict):
    """The CSV row of a point equals ``simulate`` of the scenario with that point's gains."""
    gains = {{"lambda": "gain"}.get(k, k): row[k] for k in ("lambda", "kp", "ki") if k in row}
    m = scenario.with_controller(dataclasses.replace(scenario.controller, **gains)).run().metrics()
    np.testing.assert_allclose(row["iae"], m.iae, rtol=1e-12)
    np.testing.assert_allclose(row["peak_wheel_speed"], m.peak_wheel_speed, rtol=1e-12)
    np.testing.assert_allclose(row["overshoot"], m.overshoot, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(
        [row["final_error_x"], row["final_error_y"], row["final_error_theta"]],
        m.final_error,
        rtol=1e-12,
        atol=1e-12,
    )
    assert row["settling_time"] == m.settling_time


def test_lambda_sweep_writes_csv_and_png(tmp_path, capsys):
    out = tmp_path / "sweeps"
    assert main(["sweep", str(MODEL), "--lambda", "0.4:2.0:5", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    stem = MODEL.stem
    assert sorted(os.listdir(out)) == [f"{stem}.sweep.csv", f"{stem}.sweep.png"]  # no temp files
    assert re.search(
        r": 5 gain points x 1200 steps in .* s \((numba|numpy)\); fastest settling "
        r"[\d.]+ s at lambda = 2$",
        captured.out.splitlines()[0],
    )
    header, data = _read(out / f"{stem}.sweep.csv")
    assert header[:5] == ["lambda", "settling_time", "overshoot", "iae", "peak_wheel_speed"]
    np.testing.assert_array_equal(data[:, 0], np.linspace(0.4, 2.0, 5))
    assert np.all(np.diff(data[:, 1]) < 0)  # a larger λ settles sooner ...
    assert np.all(np.diff(data[:, 4]) > 0)  # ... with faster wheels
    scenario = load_scenario(MODEL)
    for i in (0, 4):
        _assert_row_is_the_scenario_run(scenario, dict(zip(header, data[i])))
    assert (out / f"{stem}.sweep.png").read_bytes()[:8] == PNG_MAGIC


def test_pi_grid_is_kp_major_with_heat_maps(tmp_path, capsys):
    assert (
        main(["sweep", str(PI), "--kp", "0.5:2.0:3", "--ki", "0:0.8:2", "--out", str(tmp_path)])
        == 0
    )
    header, data = _read(tmp_path / f"{PI.stem}.sweep.csv")
    assert header[:2] == ["kp", "ki"]
    np.testing.assert_array_equal(data[:, 0], [0.5, 0.5, 1.25, 1.25, 2.0, 2.0])
    np.testing.assert_array_equal(data[:, 1], [0.0, 0.8] * 3)
    scenario = load_scenario(PI)
    _assert_row_is_the_scenario_run(scenario, dict(zip(header, data[3])))
    assert (tmp_path / f"{PI.stem}.sweep.png").read_bytes()[:8] == PNG_MAGIC
    assert "kp = " in capsys.readouterr().out


def test_one_pi_gain_keeps_the_scenarios_other(tmp_path):
    assert main(["sweep", str(PI), "--ki", "0:1:3", "--out", str(tmp_path), "--no-plot"]) == 0
    header, data = _read(tmp_path / f"{PI.stem}.sweep.csv")
    np.testing.assert_array_equal(data[:, 0], [0.8, 0.8, 0.8])  # the file's k_p
    assert os.listdir(tmp_path) == [f"{PI.stem}.sweep.csv"]  # --no-plot


def test_moving_target_scenario(tmp_path):
    assert main(["sweep", str(MOVING), "--kp", "1:3:2", "--out", str(tmp_path), "--no-plot"]) == 0
    header, data = _read(tmp_path / f"{MOVING.stem}.sweep.csv")
    _assert_row_is_the_scenario_run(load_scenario(MOVING), dict(zip(header, data[1])))


def test_backends_agree(tmp_path):
    texts = []
    for backend in ("numpy", "auto"):
        out = tmp_path / backend
        assert (
            main(
                [
                    "sweep",
                    str(MODEL),
                    "--lambda",
                    "0.5:1.5:3",
                    "--out",
                    str(out),
                    "--backend",
                    backend,
                    "--no-plot",
                ]
            )
            == 0
        )
        texts.append(_read(out / f"{MODEL.stem}.sweep.csv")[1])
    np.testing.assert_allclose(texts[0], texts[1], rtol=1e-12, atol=1e-12)


# ------------------------------------------------------------------------- grid parsing
@pytest.mark.parametrize(
    "spec, expected",
    [
        ("0.2:2.0:10", np.linspace(0.2, 2.0, 10)),
        ("0.8", [0.8]),
        ("1:1:1", [1.0]),
        ("3:1:3", [3.0, 2.0, 1.0]),
    ],
)
def test_parse_grid(spec, expected):
    np.testing.assert_array_equal(parse_grid(spec, "lambda"), expected)


@pytest.mark.parametrize(
    "spec, match",
    [
        ("0.2:2.0", r"expected a:b:n"),
        ("0.2:2.0:4:5", r"expected a:b:n"),
        ("a:2:3", r"'a' is not a number"),
        ("0.2:2:x", r"n = 'x' must be a whole number"),
        ("0.2:2:2.5", r"n = '2.5' must be a whole number"),
        ("0.2:2:0", r"n = 0 must be between 1 and"),
        ("-1:2:3", r"-1 must be a finite number > 0"),
        ("0:2:3", r"0 must be a finite number > 0"),
        ("1:inf:3", r"inf must be a finite number"),
        ("1:2:1", r"one point cannot span 1 to 2"),
    ],
)
def test_parse_grid_refuses(spec, match):
    with pytest.raises(click.BadParameter, match=match):
        parse_grid(spec, "lambda")


def test_parse_grid_allows_ki_zero():
    np.testing.assert_array_equal(parse_grid("0:1:3", "ki", allow_zero=True), [0.0, 0.5, 1.0])


# ----------------------------------------------------------------------------- refusals
def _assert_refused(capsys, status, out_dir: Path, pattern: str):
    captured = capsys.readouterr()
    assert status == 2
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert re.match(r"omnikin: error: " + pattern, lines[0]), lines[0]
    assert "Traceback" not in captured.err and captured.out == ""
    assert not out_dir.exists()  # nothing written, not even the folder


@pytest.mark.parametrize(
    "scenario, args, match",
    [
        (MODEL, [], r"nothing to sweep: give --lambda a:b:n"),
        (PI, [], r"nothing to sweep: give --kp a:b:n and/or --ki a:b:n"),
        (
            PI,
            ["--lambda", "1:2:3"],
            r"Invalid value for --lambda: the scenario's controller is P-I: "
            r"sweep --kp and/or --ki",
        ),
        (
            MODEL,
            ["--kp", "1:2:3"],
            r"Invalid value for --kp: the scenario's controller is "
            r"model-based: sweep --lambda",
        ),
        (MODEL, ["--lambda", "0.2:2.0"], r"Invalid value for --lambda: '0.2:2.0': expected a:b:n"),
        (MODEL, ["--lambda", "-1:2:3"], r"Invalid value for --lambda: '-1:2:3': -1 must be"),
        (
            PI,
            ["--ki", "-0.5:1:3"],
            r"Invalid value for --ki: '-0.5:1:3': -0.5 must be a finite "
            r"number >= 0",
        ),
        (
            MODEL,
            ["--lambda", "250:300:3"],
            r"every one of the 3 gain points gives an unstable "
            r"discrete loop with dt = 0.01 s: reduce the gains or dt",
        ),
        (MODEL, ["--lambda", "1:2:3", "--rel-tol", "0"], r"Invalid value for --rel-tol: 0.0"),
        (MODEL, ["--lambda", "1:2:3", "--backend", "gpu"], r"Invalid value for '--backend'"),
    ],
    ids=[
        "model-nothing",
        "pi-nothing",
        "lambda-for-pi",
        "kp-for-model",
        "bad-spec",
        "negative",
        "negative-ki",
        "all-unstable",
        "bad-band",
        "bad-backend",
    ],
)
def test_bad_options_exit_2_with_one_line(tmp_path, capsys, scenario, args, match):
    out = tmp_path / "out"
    status = main(["sweep", str(scenario), "--out", str(out), *args])
    _assert_refused(capsys, status, out, match)


def test_too_many_points(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sweep_cli, "MAX_POINTS", 10)
    out = tmp_path / "out"
    status = main(["sweep", str(PI), "--kp", "1:2:4", "--ki", "0:1:3", "--out", str(out)])
    _assert_refused(capsys, status, out, r"12 gain points: at most 10 per sweep")


def test_bad_scenario_file(tmp_path, capsys):
    out = tmp_path / "out"
    missing = tmp_path / "nowhere.yaml"
    status = main(["sweep", str(missing), "--lambda", "1:2:3", "--out", str(out)])
    _assert_refused(capsys, status, out, re.escape(str(missing)) + ": cannot read")
    bad = tmp_path / "bad.yaml"
    data = yaml.safe_load(MODEL.read_text())
    data["robot"] = {"preset": "three_omni"}
    data["dt"] = -1
    bad.write_text(yaml.safe_dump(data))
    status = main(["sweep", str(bad), "--lambda", "1:2:3", "--out", str(out)])
    _assert_refused(capsys, status, out, re.escape(str(bad)) + r": dt = -1: must be > 0")


def test_chunked_progress_gives_the_same_columns():
    """With a progress callback the sweep runs in chunks; the columns are the same."""
    scenario = load_scenario(MODEL)
    points = {"gain": np.linspace(0.3, 2.5, 600)}
    calls = []
    chunked, _ = gain_sweep.run_sweep(
        scenario,
        points,
        rel_tol=0.02,
        abs_tol=1e-3,
        backend="auto",
        progress=lambda k, n: calls.append((k, n)),
    )
    whole, _ = gain_sweep.run_sweep(scenario, points, rel_tol=0.02, abs_tol=1e-3, backend="auto")
    assert calls[-1] == (600, 600) and len(calls) == 3  # chunks of 256
    assert list(chunked) == list(whole)
    for key in whole:
        np.testing.assert_array_equal(chunked[key], whole[key])


def test_unwritable_out_is_refused_before_running(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    status = main(["sweep", str(MODEL), "--lambda", "1:2:3", "--out", str(blocker / "out")])
    captured = capsys.readouterr()
    assert status == 2 and "is not a folder" in captured.err and captured.out == ""


def test_unstable_points_are_marked_and_the_sweep_goes_on(tmp_path, capsys):
    """λ·dt ≥ 2 diverges: those points are not run, their row says stable = 0 with nan
    metrics, the others are the scenario's runs; one warning line names the first."""
    assert main(["sweep", str(MODEL), "--lambda", "100:300:3", "--out", str(tmp_path)]) == 0
    captured = capsys.readouterr()
    assert captured.err == (
        "omnikin: warning: 2 of 3 gain points give an unstable discrete "
        "loop with dt = 0.01 s (first: lambda = 200); they were not run "
        "and are marked stable = 0 in the CSV\n"
    )
    header, data = _read(tmp_path / f"{MODEL.stem}.sweep.csv")
    assert header[-1] == "stable"
    np.testing.assert_array_equal(data[:, -1], [1, 0, 0])
    assert np.all(np.isnan(data[1:, 1:-1])) and np.all(np.isfinite(data[0, 1:-1]))
    _assert_row_is_the_scenario_run(load_scenario(MODEL), dict(zip(header, data[0])))
    assert (tmp_path / f"{MODEL.stem}.sweep.png").read_bytes()[:8] == PNG_MAGIC


def test_moving_target_sweep_has_a_tracking_metric(tmp_path, capsys):
    """A moving target never settles in the 2 % sense: the sweep adds the RMS position error
    over the second half of the run, equal to the scenario's own run, and draws it."""
    assert main(["sweep", str(MOVING), "--kp", "0.8:3.2:3", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert re.search(r"smallest tracking error [\d.]+ m RMS at kp = 3.2, ki = 0.4", out)
    header, data = _read(tmp_path / f"{MOVING.stem}.sweep.csv")
    row = dict(zip(header, data[1]))
    scenario = load_scenario(MOVING)
    run = scenario.with_controller(dataclasses.replace(scenario.controller, kp=2.0)).run()
    late = run.t >= 0.5 * scenario.duration
    stride = max(1, run.t.size // gain_sweep.TRACKING_SAMPLES)
    keep = np.zeros(run.t.size, dtype=bool)
    keep[::stride] = True
    e = np.hypot(run.error[late & keep, 0], run.error[late & keep, 1])
    np.testing.assert_allclose(row["tracking_rms"], np.sqrt(np.mean(e**2)), rtol=1e-9)
    assert np.all(np.diff(data[:, header.index("tracking_rms")]) < 0)  # stiffer tracks closer
    from matplotlib.figure import Figure  # noqa: F401  (the figure module is importable)

    cols = {k: data[:, i] for i, k in enumerate(header)}
    fig = gain_sweep.sweep_figure(cols, {"kp": data[:, 0], "ki": np.array([0.4])}, "t")
    assert fig.axes[0].get_ylabel() == "RMS position error, 2nd half [m]"
