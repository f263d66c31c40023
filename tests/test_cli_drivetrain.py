"""``omnikin drivetrain``: the printed table, --json, the figure, overrides and bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from omnikin.cli import main
from omnikin.motors.drivetrain import GRAVITY

ROBOTS = Path(__file__).resolve().parents[1] / "examples" / "robots"
MECANUM = ROBOTS / "four_mecanum.yaml"
THREE = ROBOTS / "three_omni.yaml"


def _run(capsys, *args):
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def test_prints_the_table_and_implied_limits(capsys):
    status, out, err = _run(
        capsys,
        "drivetrain",
        MECANUM,
        "--motor",
        "kraken-x60",
        "--gearing",
        "6.75",
        "--mass",
        "55",
        "--mu",
        "1.1",
        "--directions",
        "8",
    )
    assert status == 0, err
    lines = out.splitlines()
    assert "1 x kraken-x60 per wheel, 6.75:1, 55 kg, mu 1.1" in lines[0]
    rows = [ln.split() for ln in lines if ln.strip() and ln.split()[0] in {"0", "45", "90"}]
    assert [r[0] for r in rows] == ["0", "45", "90"]
    assert rows[0][3] == "traction"
    # traction-limited mecanum, forward: mu g / sqrt 2
    assert float(rows[0][2]) == pytest.approx(1.1 * GRAVITY / math.sqrt(2), abs=5e-4)
    assert "implied limits: wheel_speed_limit 93.08 rad/s" in out
    assert "rotation rate" in out


def test_json_to_stdout_has_the_documented_keys(capsys):
    status, out, err = _run(
        capsys,
        "drivetrain",
        THREE,
        "--motor",
        "gobilda-5203-312",
        "--mass",
        "6",
        "--mu",
        "0.8",
        "--directions",
        "12",
        "--json",
        "-",
    )
    assert status == 0, err
    rep = json.loads(out)
    for key in ("directions_deg", "top_speed", "acceleration", "time_to_5m"):
        assert len(rep[key]) == 12
    assert rep["directions_deg"][:3] == [0.0, 30.0, 60.0]
    assert isinstance(rep["rotation_rate"], float) and rep["rotation_rate"] > 0
    assert rep["drivetrain"]["motor"] == "gobilda-5203-312"
    # a regular three-omni robot repeats every 120 degrees
    v = np.array(rep["top_speed"])
    np.testing.assert_allclose(v[:4], v[4:8], rtol=1e-9)
    assert all(a <= 0.8 * GRAVITY for a in rep["acceleration"])


def test_drivetrain_section_and_overrides_and_outputs(capsys, tmp_path):
    robot = tmp_path / "r.yaml"
    robot.write_text(
        MECANUM.read_text() + "drivetrain:\n  motor: neo\n  gearing: 8.45\n"
        "  mass: 40\n  current_limit: 50\n"
    )
    js, png = tmp_path / "out" / "r.json", tmp_path / "r.png"
    status, out, err = _run(
        capsys, "drivetrain", robot, "--mass", "45", "--directions", "8", "--json", js, "--out", png
    )
    assert status == 0, err
    assert f"wrote {js}" in out and f"wrote {png}" in out
    rep = json.loads(js.read_text())
    assert rep["drivetrain"]["mass"] == 45.0 and rep["drivetrain"]["current_limit"] == 50.0
    assert rep["drivetrain"]["motor"] == "neo"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "args, message",
    [
        (["--motor", "neo"], r"drivetrain: missing 'mass'"),
        (
            ["--motor", "kraken-x61", "--mass", "50"],
            r"command line: motor: unknown motor 'kraken-x61' \(did you mean kraken-x60\?\); known "
            r"motors: cim",
        ),
        (
            ["--motor", "neo", "--mass", "1500"],
            r"command line: mass = 1500.0: no wheeled robot .* "
            r"1500 lb would be 680.4 kg",
        ),
        (
            ["--motor", "neo", "--mass", "50", "--gearing", "0"],
            r"command line: gearing = 0.0: must "
            r"be > 0",
        ),
        (
            ["--motor", "neo", "--mass", "50", "--mu", "3.5"],
            r"command line: mu = 3.5: must be > 0 "
            r"and <= 3",
        ),
        (["--motor", "neo", "--mass", "-2"], r"command line: mass = -2.0: must be > 0"),
    ],
)
def test_bad_input_one_line_exit_2_nothing_written(capsys, tmp_path, args, message):
    import re

    js = tmp_path / "r.json"
    status, out, err = _run(capsys, "drivetrain", MECANUM, *args, "--json", js)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith("omnikin: error: ")
    assert re.search(message, err), err
    assert not js.exists()


def test_bad_figure_suffix_is_a_usage_error(capsys, tmp_path):
    status, _, err = _run(
        capsys, "drivetrain", MECANUM, "--motor", "neo", "--mass", "50", "--out", tmp_path / "f.gif"
    )
    assert status == 2 and "must end in .png, .svg or .pdf" in err
