"""Odd inputs and environments end in a clean error, never "internal error": huge YAML integers,
maths text in names, matplotlibrc, symlink loops, near-overflow values, a closed pipe
(docs/hardening.md, second round, class 4)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
import yaml
from hostile_cli import (
    ROBOT,
    SHORT_SCENARIO,
    SRC,
    cli,
    refused,
    run_omnikin,
    scenario_file,
)
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import ConfigError, SimulationError, presets
from omnikin.control import ExponentialController
from omnikin.files import parse_yaml
from omnikin.simulation.batch import simulate_batch


# ------------------------------------------------------------ class 4: no internal error
@pytest.mark.parametrize("digits", [4001, 4301, 10_000])
def test_huge_yaml_integers_are_a_clean_error(tmp_path, capsys, digits):
    with pytest.raises(ConfigError, match=f"an integer of {digits} digits is not accepted"):
        parse_yaml("x: " + "7" * digits)
    p = tmp_path / "r.yaml"
    p.write_text(
        "wheels:\n  - {x: " + "9" * digits + ", y: 0, radius: 0.05, alpha_deg: 0, beta_deg: 0}\n"
    )
    refused(capsys, "check", p, match=f"an integer of {digits} digits")


MATHTEXT = ["$\\frac{$", "$x^{$", "a$b\\$"]


@pytest.mark.parametrize("text", MATHTEXT)
def test_maths_text_in_names_file_names_and_titles_is_printed_as_written(tmp_path, capsys, text):
    data = {**SHORT_SCENARIO, "duration": 0.05, "name": text}
    scen = tmp_path / f"s{text.replace('/', '_')}.yaml"
    scen.write_text(yaml.safe_dump(data))
    status, out, err = cli(capsys, "simulate", scen, "--out", tmp_path / "o")
    assert status == 0, err
    csv = next((tmp_path / "o").glob("*.csv"))
    status, out, err = cli(capsys, "plot", csv, "--out", tmp_path / "p.png", "--title", text)
    assert status == 0, err
    status, out, err = cli(capsys, "plot", csv, "--out", tmp_path / "q.png")
    assert status == 0, err
    status, out, err = cli(
        capsys, "animate", scen, "--out", tmp_path / "a.gif", "--max-frames", "2"
    )
    assert status == 0, err


def test_a_local_matplotlibrc_and_an_odd_mplbackend_cannot_break_the_cli(tmp_path):
    (tmp_path / "matplotlibrc").write_text(
        "text.usetex: True\nfont.size: banana\nbackend: nonsense\n"
    )
    scen = scenario_file(tmp_path, duration=0.05, name="$\\frac{$")
    proc = run_omnikin(
        "simulate", scen, "--out", tmp_path, cwd=tmp_path, env={"MPLBACKEND": "no-such-backend"}
    )
    assert proc.returncode == 0, proc.stderr
    proc = run_omnikin(
        "plot",
        tmp_path / "s.csv",
        "--out",
        tmp_path / "p.png",
        "--title",
        "$\\frac{$",
        cwd=tmp_path,
        env={"MPLBACKEND": "no-such-backend"},
    )
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "p.png").stat().st_size > 1000


def test_the_cli_rc_context_is_restored_after_the_command(tmp_path, capsys):
    import matplotlib

    before = matplotlib.rcParams["text.parse_math"]
    scen = scenario_file(tmp_path, duration=0.05)
    assert cli(capsys, "animate", scen, "--out", tmp_path / "a.gif", "--max-frames", "2")[0] == 0
    assert matplotlib.rcParams["text.parse_math"] == before


@pytest.mark.parametrize("where", ["out-is-loop", "loop-inside-out", "out-file-is-loop"])
def test_symlink_loops_as_outputs_are_a_clean_error(tmp_path, capsys, where):
    scen = scenario_file(tmp_path, duration=0.05)
    loop = tmp_path / "loop"
    os.symlink(loop, loop)
    if where == "out-is-loop":
        refused(capsys, "simulate", scen, "--out", loop, match=r"loop")
    elif where == "loop-inside-out":
        out = tmp_path / "o"
        out.mkdir()
        os.symlink(out / "s.csv", out / "s.csv")
        refused(capsys, "simulate", scen, "--out", out, match=r"loop")
    else:
        gif = tmp_path / "a.gif"
        os.symlink(gif, gif)
        refused(capsys, "animate", scen, "--out", gif, match=r"loop")


@pytest.mark.parametrize("value", ["1.7e308", "-1.7976931348623157e308", "1e200", "-1e101"])
def test_csv_values_near_the_float_limit_are_refused_by_plot(tmp_path, capsys, value):
    from omnikin.simulation import csv_header

    p = tmp_path / "r.csv"
    p.write_text(
        ",".join(csv_header(3))
        + "\n"
        + "0,0,0,0,0,0,0,0,0,0,0,0,0\n"
        + f"0.01,{value},0,0,0,0,0,0,0,0,0,0,0\n"
    )
    refused(capsys, "plot", p, "--out", tmp_path / "p.png", match=r"cannot be plotted")
    assert not (tmp_path / "p.png").exists()


@given(
    st.floats(min_value=1e9, max_value=1.7e308, allow_nan=False), st.integers(0, 2), st.booleans()
)
@settings(max_examples=40, deadline=None)
def test_far_poses_in_simulate_batch_are_refused_not_overflowing(big, axis, negative):
    pose = [0.0, 0.0, 0.0]
    pose[axis] = -big if negative else big
    if big <= 1e9:
        return
    with pytest.raises(SimulationError, match=r"initial_poses\[0\]: must lie within 1e\+09"):
        simulate_batch(
            presets.four_mecanum(),
            ExponentialController(1.0),
            targets=[1, 0, 0],
            initial_poses=pose,
            duration=0.1,
            dt=0.01,
            backend="numpy",
        )
    with pytest.raises(SimulationError, match=r"targets\[0\]: must lie within 1e\+09"):
        simulate_batch(
            presets.four_mecanum(),
            ExponentialController(1.0),
            targets=pose,
            initial_poses=[0, 0, 0],
            duration=0.1,
            dt=0.01,
            backend="numpy",
        )


def test_a_closed_pipe_ends_quietly_with_status_0():
    code = (
        "import sys, os; sys.argv=['omnikin','check',%r,'--json']; r, w = os.pipe(); "
        "os.close(r); os.dup2(w, 1); from omnikin.cli import main; rc = main(); "
        "os.write(2, b'rc=%%d' %% rc)" % str(ROBOT)
    )
    proc = subprocess.run(
        [sys.executable, "-c", code],
        env={**os.environ, "PYTHONPATH": str(SRC)},
        capture_output=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.decode().strip() == "rc=0", proc.stderr
