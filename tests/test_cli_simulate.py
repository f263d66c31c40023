"""``omnikin simulate SCENARIO --out DIR``: one run → ``<stem>.csv`` and ``<stem>.metrics.json``
(strict JSON), exit 0; a bad input → exit 2 with one line on stderr that names the problem, no
traceback, and nothing written."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from omnikin import SimulationError
from omnikin.cli import main
from omnikin.formats.scenario import Scenario, load_scenario
from omnikin.simulation import csv_header

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples" / "scenarios"


def _strict_json(text: str):
    """json.loads that refuses NaN/Infinity (which Python's json would accept)."""

    def refuse(token):
        raise ValueError(f"non-standard JSON token {token}")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize(
    "stem", ["fig07_three_omni_static_model", "fig10_three_omni_circle_pi", "hybrid_limited"]
)
def test_writes_csv_and_metrics(tmp_path, capsys, stem):
    scenario = EXAMPLES / f"{stem}.yaml"
    out = tmp_path / "results" / "nested"  # created on demand
    assert main(["simulate", str(scenario), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert sorted(os.listdir(out)) == [f"{stem}.csv", f"{stem}.metrics.json"]  # no temp files
    assert f"wrote {out / (stem + '.csv')}" in captured.out

    expected = load_scenario(scenario).run()
    lines = (out / f"{stem}.csv").read_text().splitlines()
    assert lines[0] == ",".join(csv_header(expected.n_wheels))
    data = np.loadtxt(out / f"{stem}.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data, expected.table())

    doc = _strict_json((out / f"{stem}.metrics.json").read_text())
    assert doc["metrics"] == json.loads(json.dumps(expected.metrics().to_dict()))
    sc = doc["scenario"]
    assert sc["n_wheels"] == expected.n_wheels and sc["dt"] == 0.01
    assert sc["integrator"] == load_scenario(scenario).integrator


def test_metrics_json_uses_the_settling_band_options(tmp_path, capsys):
    scenario = EXAMPLES / "fig07_three_omni_static_model.yaml"
    assert main(["simulate", str(scenario), "--out", str(tmp_path), "--rel-tol", "0.1"]) == 0
    doc = _strict_json((tmp_path / "fig07_three_omni_static_model.metrics.json").read_text())
    # Euler, λ = 0.8, dt = 0.01: enters 10 % at ⌈ln 10 / −ln 0.992⌉ = 287 steps
    assert doc["metrics"]["settling_time"] == pytest.approx(2.87, abs=1e-9)
    assert doc["metrics"]["rel_tol"] == 0.1
    # a band the run never reaches: settling time inf → null, still strict JSON
    assert (
        main(
            [
                "simulate",
                str(scenario),
                "--out",
                str(tmp_path),
                "--rel-tol",
                "1e-6",
                "--abs-tol",
                "1e-12",
            ]
        )
        == 0
    )
    doc = _strict_json((tmp_path / "fig07_three_omni_static_model.metrics.json").read_text())
    assert doc["metrics"]["settling_time"] is None
    assert "settling time not within the run" in capsys.readouterr().out


def test_the_same_run_through_the_library(tmp_path):
    """The CLI adds nothing of its own: its CSV is the library's ``to_csv``."""
    scenario = EXAMPLES / "fig08_four_mecanum_static_pi.yaml"
    assert main(["simulate", str(scenario), "--out", str(tmp_path)]) == 0
    load_scenario(scenario).run().to_csv(tmp_path / "lib.csv")
    assert (tmp_path / "lib.csv").read_bytes() == (
        tmp_path / "fig08_four_mecanum_static_pi.csv"
    ).read_bytes()


# ------------------------------------------------------------------ bad inputs

BASE = {
    "robot": {"preset": "three_omni"},
    "controller": {"type": "exponential", "gain": 0.8},
    "target": {"type": "static", "x": 7.5, "y": 8.0, "theta_deg": 170},
    "initial_pose": {"x": 0.2, "y": 0.2, "theta_deg": -90},
    "duration": 12,
    "dt": 0.01,
}

BAD = {
    "unknown-key": ({"speed": 3}, r"speed: unknown key"),
    "missing-key": ({"dt": None}, r"missing required key 'dt'"),
    "bad-controller-type": (
        {"controller": {"type": "pid", "gain": 1}},
        r"controller\.type = 'pid': must be one of: exponential, pi",
    ),
    "string-gain": (
        {"controller": {"type": "exponential", "gain": "0.8"}},
        r"controller\.gain = a string of 3 characters: must be a number",
    ),
    "negative-dt": ({"dt": -0.01}, r"dt = -0\.01: must be > 0"),
    "dt-over-duration": ({"dt": 20}, r"dt = 20: must not exceed duration"),
    "unstable-gain": (
        {"controller": {"type": "exponential", "gain": 200}},
        r"controller: the discrete closed loop .* diverges",
    ),
    "bad-integrator": ({"integrator": "rk4"}, r"integrator = 'rk4': must be one of"),
    "bad-target": ({"target": {"type": "circle"}}, r"target\.type = 'circle'"),
    "target-undefined": (
        {"target": {"type": "trajectory", "x": "sqrt(t - 1)", "y": "0"}},
        r"target: .*x\* = nan at t = 0 s",
    ),
    "unsafe-expression": (
        {"target": {"type": "trajectory", "x": "__import__('os').system('ls')", "y": "0"}},
        r"target\.x = .*not an allowed function",
    ),
}


def _scenario(tmp_path: Path, changes: dict) -> Path:
    data = dict(BASE)
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _assert_refused(capsys, status, out_dir: Path, pattern: str):
    captured = capsys.readouterr()
    assert status == 2
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert re.match(r"omnikin: error: " + pattern, lines[0]), lines[0]
    assert "Traceback" not in captured.err and captured.out == ""
    assert not out_dir.exists()  # nothing written, not even the folder


@pytest.mark.parametrize("changes, match", list(BAD.values()), ids=list(BAD))
def test_bad_scenario_exits_2_with_one_line(tmp_path, capsys, changes, match):
    path = _scenario(tmp_path, changes)
    out = tmp_path / "out"
    status = main(["simulate", str(path), "--out", str(out)])
    _assert_refused(capsys, status, out, re.escape(str(path)) + ": " + match)


@pytest.mark.parametrize(
    "text, match",
    [
        ("robot: [unclosed\n", r"line \d+, column \d+"),
        ("dt: 0.01\ndt: 0.02\n", r"line 2, column 1: duplicate key 'dt'"),
        ("\xff\xfe", r"not UTF-8 text"),
    ],
    ids=["not-yaml", "duplicate-key", "not-utf8"],
)
def test_malformed_file_exits_2_with_one_line(tmp_path, capsys, text, match):
    path = tmp_path / "broken.yaml"
    path.write_bytes(text.encode("latin-1"))
    out = tmp_path / "out"
    status = main(["simulate", str(path), "--out", str(out)])
    _assert_refused(capsys, status, out, re.escape(str(path)) + ": .*" + match)


def test_missing_scenario_file(tmp_path, capsys):
    path = tmp_path / "nowhere.yaml"
    out = tmp_path / "out"
    status = main(["simulate", str(path), "--out", str(out)])
    _assert_refused(capsys, status, out, re.escape(str(path)) + ": cannot read")


def test_a_failure_during_the_run_writes_nothing_and_keeps_old_results(
    tmp_path, capsys, monkeypatch
):
    scenario = tmp_path / "fig07.yaml"
    scenario.write_text(yaml.safe_dump(BASE, sort_keys=False))
    out = tmp_path / "out"
    out.mkdir()
    (out / "fig07.csv").write_text("previous\n")

    def diverge(self, progress=None):
        raise SimulationError(
            "the simulation diverged at t = 1 s (step 100): the pose is no longer finite"
        )

    monkeypatch.setattr(Scenario, "run", diverge)
    status = main(["simulate", str(scenario), "--out", str(out)])
    captured = capsys.readouterr()
    assert status == 2
    assert captured.err.splitlines() == [
        "omnikin: error: the simulation diverged at t = 1 s "
        "(step 100): the pose is no longer finite"
    ]
    assert sorted(os.listdir(out)) == ["fig07.csv"]
    assert (out / "fig07.csv").read_text() == "previous\n"


@pytest.mark.parametrize(
    "option, value",
    [("--rel-tol", "-1"), ("--rel-tol", "nan"), ("--abs-tol", "0"), ("--abs-tol", "inf")],
    ids=["rel-negative", "rel-nan", "abs-zero", "abs-inf"],
)
def test_bad_band_option_exits_2(tmp_path, capsys, option, value):
    out = tmp_path / "out"
    status = main(
        [
            "simulate",
            str(EXAMPLES / "fig07_three_omni_static_model.yaml"),
            "--out",
            str(out),
            option,
            value,
        ]
    )
    captured = capsys.readouterr()
    assert status == 2
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert re.fullmatch(
        rf"omnikin: error: .*{option}: {re.escape(repr(float(value)))}: must be a "
        r"finite number > 0.*",
        lines[0],
    ), lines[0]
    assert "Traceback" not in captured.err and not out.exists()


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--rel-tol", "abc"], "--rel-tol"),
        (["--no-such-option"], "--no-such-option"),
        ([], "SCENARIO_FILE"),
    ],
    ids=["option-not-a-number", "unknown-option", "missing-scenario-argument"],
)
def test_usage_errors_exit_2_with_one_line(tmp_path, capsys, args, needle):
    out = tmp_path / "out"
    scenario = [] if not args else [str(EXAMPLES / "fig07_three_omni_static_model.yaml")]
    status = main(["simulate", *scenario, "--out", str(out), *args])
    captured = capsys.readouterr()
    assert status == 2
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("omnikin: error: ") and needle in lines[0], (
        captured.err
    )
    assert not out.exists()
