"""``omnikin compare`` and omnikin.paper.comparison: several controllers on one scenario, a metrics
table (CSV + JSON + printed) and a figure; bad input → exit 2, nothing written."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

import omnikin
from omnikin import SimulationError
from omnikin.cli import main
from omnikin.paper.comparison import compare, controller_for
from omnikin.formats.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
FIG11 = ROOT / "examples" / "scenarios" / "fig11_four_mecanum_eight_model.yaml"


def _short(tmp_path, **extra) -> Path:
    data = {
        "robot": {"preset": "four_mecanum"},
        "controller": {"type": "exponential", "gain": 0.8},
        "target": {"type": "trajectory", "x": "0.5*sin(2*t)", "y": "0.5*sin(4*t)"},
        "initial_pose": {"x": 0.1, "y": 0.0, "theta_deg": 0},
        "duration": 0.6,
        "dt": 0.01,
        "wheel_speed_limit": 60,
        "wheel_acceleration_limit": 1500,
        **extra,
    }
    path = tmp_path / "short.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_library_table_measures_each_run(tmp_path):
    sc = load_scenario(_short(tmp_path))
    table = compare(sc, ["exponential", "pi", "decoupled", "mpc"], transient=0.2)
    assert table.names == ("exponential", "pi", "decoupled", "mpc")
    for name in table.names:
        row, res = table.row(name), table.results[name]
        m = res.t >= 0.2
        rms = np.sqrt(np.mean(res.error[m, 0] ** 2 + res.error[m, 1] ** 2))
        assert row.rms_position_error == pytest.approx(rms, rel=1e-12)
        assert row.peak_wheel_speed == pytest.approx(np.max(np.abs(res.wheel_speeds)))
        assert row.speed_limit_excess <= 1e-9 and row.acceleration_limit_excess <= 1e-6
        assert 0.0 <= row.limit_active_time <= 0.6 + 1e-9
        assert row.step_time_median > 0.0
    assert table.row("exponential").flagged_steps == 0
    assert table.to_csv_text().splitlines()[0].startswith("controller,settling_time,")
    assert (
        json.loads(json.dumps(omnikin.files.json_safe(table.to_dict())))["rows"][3]["controller"]
        == "mpc"
    )


def test_model_and_pi_keep_the_scenario_gains(tmp_path):
    sc = load_scenario(_short(tmp_path, controller={"type": "pi", "kp": 1.2, "ki": 0.3}))
    assert controller_for("pi", sc) == omnikin.PIController(1.2, 0.3)
    assert controller_for("exponential", sc) == omnikin.ExponentialController(0.8)
    with pytest.raises(
        SimulationError, match="controller name .lqr.: expected one of exponential, pi"
    ):
        controller_for("lqr", sc)


def test_bad_transient_and_duplicates(tmp_path):
    sc = load_scenario(_short(tmp_path))
    with pytest.raises(SimulationError, match=r"transient = 5\.0: must be >= 0 s and shorter"):
        compare(sc, ["exponential"], transient=5.0)
    with pytest.raises(SimulationError, match="each controller may appear only once"):
        compare(sc, ["exponential", "exponential"])
    with pytest.raises(SimulationError, match=r"controllers = \[\]"):
        compare(sc, [])


def test_cli_writes_table_json_and_figure(tmp_path, capsys):
    out = tmp_path / "cmp"
    assert (
        main(
            [
                "compare",
                str(_short(tmp_path)),
                "--controllers",
                "model,decoupled,mpc",
                "--out",
                str(out),
                "--transient",
                "0.2",
            ]
        )
        == 0
    )
    captured = capsys.readouterr()
    assert "decoupled" in captured.out
    # the figure-8's tangent heading needs 95 rad/s of these 60: said once, and the run goes on
    assert captured.err.count("\n") == 1 and "needs wheel speeds up to 95.5 rad/s" in captured.err
    assert sorted(os.listdir(out)) == [
        "short.compare.csv",
        "short.compare.json",
        "short.compare.png",
    ]
    data = json.loads((out / "short.compare.json").read_text())
    assert [r["controller"] for r in data["rows"]] == ["exponential", "decoupled", "mpc"]
    assert (out / "short.compare.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "args, match",
    [
        (["--controllers", "model,nope"], "controller name 'nope'"),
        (["--controllers", "model,,pi"], "expected names separated by commas"),
        (["--transient", "-1"], "must be a finite number >= 0"),
        (["--transient", "9"], "transient = 9.0: must be >= 0 s and shorter"),
    ],
    ids=["unknown", "empty", "negative", "too-long"],
)
def test_cli_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, args, match):
    out = tmp_path / "cmp"
    assert main(["compare", str(_short(tmp_path)), "--out", str(out), "--no-figure", *args]) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err
    assert not out.exists()


def test_cli_bad_scenario_field_exits_2(tmp_path, capsys):
    path = _short(tmp_path, controller={"type": "mpc", "horizon": 0})
    assert main(["compare", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "controller.horizon = 0: must be >= 1" in capsys.readouterr().err


def test_real_robot_limits_and_report_section(tmp_path):
    from omnikin.paper.real_robot import RealLimits, limit_sweep, real_robot_section

    lim = RealLimits()
    assert lim.wheel_speed_limit == pytest.approx(312 * 2 * np.pi / 60, rel=1e-15)
    assert lim.wheel_acceleration_limit(omnikin.presets.four_mecanum()) == pytest.approx(
        0.6 * 9.81 / 0.05, rel=1e-15
    )
    sweep = limit_sweep(
        _short(tmp_path),
        speed_limits=(40.0, 80.0),
        acceleration_limit=1500.0,
        controllers=("exponential", "decoupled"),
        transient=0.2,
    )
    assert sweep["speed_limits"] == [40.0, 80.0]
    assert all(
        r["peak_wheel_speed"] <= 40.0
        for r in (sweep["rows"]["exponential"][0], sweep["rows"]["decoupled"][0])
    )
    text = real_robot_section({"sweep": sweep})
    assert text.startswith("## The paper on a real robot")
    assert "| 40 | " in text and "| 80 | " in text


def test_time_optimal_lap_stays_within_the_limits():
    pytest.importorskip("toppra")
    from omnikin.paper.real_robot import real_robot_section, time_optimal_lap

    lap = time_optimal_lap(speed_limits=(250.0,), controllers=("exponential",), samples=61)
    assert 1.0 < lap["lap_time"][0] < 2.0  # slower than the paper's 1 s lap
    row = lap["rows"]["exponential"][0]
    assert row["speed_limit_excess"] <= 1e-9 and row["acceleration_limit_excess"] <= 1e-6
    assert row["rms_position_error"] < 0.2
    assert "| 250 | " in real_robot_section({"time_optimal": lap})


def test_real_robot_report_says_what_each_moving_target_asks_of_the_wheels():
    """At the real robot's 32.7 rad/s the paper's moving targets need 8.6× (Fig. 10: a circle
    at constant body-frame wheel speeds, no acceleration), 9.7× (Fig. 11) and ~49× (Fig. 12) the
    limit at their peak; the static targets need nothing and are left out."""
    from omnikin.paper.real_robot import run_real_robot, real_robot_section

    real = run_real_robot(controllers=("exponential",))
    d10, d11 = (
        real["fig10_three_omni_circle_model"]["target_demand"],
        real["fig11_four_mecanum_eight_model"]["target_demand"],
    )
    assert d10["over_speed_fraction"] == 1.0 and d10["peak_acceleration"] < 1e-6
    assert 310.0 < d11["peak_speed"] < 320.0
    assert real["fig07_three_omni_static_model"]["target_demand"]["peak_speed"] == 0.0
    text = real_robot_section({"real": real})
    table = text[text.index("asks of the wheels") :]
    assert "| fig11 | 318 | 9.7 |" in table and "| fig07 |" not in table
