"""Hardening, second round (docs/hardening.md, classes 1-6): nothing from a foreign file in a
message, every run bounded before it starts, only regular files read, no "internal error", no
wrong result with exit 0, outputs never destroyed or mismatched."""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from omnikin import ConfigError, GeometryError, Robot, SimulationError, Wheel, budget, presets
from omnikin._checks import describe, printable
from omnikin.cli import main
from omnikin.formats.robot_file import robot_from_mapping
from omnikin.control import ExponentialController
from omnikin.files import atomic_paths, parse_yaml, read_yaml
from omnikin.simulation import SimulationResult
from omnikin.simulation.batch import simulate_batch

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
ROBOT = ROOT / "examples" / "robots" / "five_omni_irregular.yaml"

BASE = {
    "robot": {"preset": "three_omni"},
    "controller": {"type": "exponential", "gain": 0.8},
    "target": {"type": "static", "x": 1.0, "y": 1.0, "theta_deg": 30},
    "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 0},
    "duration": 1,
    "dt": 0.01,
}
SECRET = "sk-live-0123456789abcdef"


def _cli(capsys, *args):
    status = main([str(a) for a in args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _refused(capsys, *args, match: str) -> str:
    status, out, err = _cli(capsys, *args)
    lines = err.splitlines()
    assert status == 2, err
    assert len(lines) == 1 and lines[0].isprintable(), err
    assert "internal error" not in err and "Traceback" not in err
    assert re.search(match, lines[0]), lines[0]
    return lines[0]


def _scenario(tmp_path, fname="s.yaml", **changes) -> Path:
    data = {**BASE, **changes}
    p = tmp_path / fname
    p.write_text(yaml.safe_dump(data), encoding="utf-8")
    return p


def _subprocess(*args, **kw):
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    env.update(kw.pop("env", {}))
    return subprocess.run(
        [sys.executable, "-m", "omnikin", *map(str, args)],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        **kw,
    )


# ------------------------------------------------------------ class 1: nothing echoed
FOREIGN = {
    "credentials-json": f'{{"api_key": "{SECRET}", "user": "root"}}',
    "shadow-like": f"root:{SECRET}:19000:0:99999:7:::\ndaemon:*:19000:0:99999:7:::\n",
    "string-wheels": f'wheels: "{SECRET}"\n',
    "string-in-wheel": f"wheels:\n  - {{x: '{SECRET}', y: 0, radius: 0.05, alpha_deg: 0, "
    f"beta_deg: 0}}\n",
    "list-top": f"- {SECRET}\n- 2\n",
    "string-radius": "wheels:\n"
    + "".join(
        f"  - {{x: {x}, y: 0.1, radius: '{SECRET}', alpha_deg: 90, beta_deg: 0}}\n"
        for x in (0.1, 0.2, 0.3)
    ),
    "dict-for-number": f"wheels:\n  - {{x: {{k: {SECRET}}}, y: 0, radius: 0.05, alpha_deg: 0,"
    f" beta_deg: 0}}\n",
    "preset-secret": f"preset: {SECRET}\n",
}


@pytest.mark.parametrize("content", FOREIGN.values(), ids=FOREIGN.keys())
@pytest.mark.parametrize("via", ["check", "scenario-robot-path"])
def test_a_foreign_file_is_never_quoted(tmp_path, capsys, content, via):
    secret_file = tmp_path / "secret.json"
    secret_file.write_text(content, encoding="utf-8")
    if via == "check":
        line = _refused(capsys, "check", secret_file, match=re.escape(str(secret_file)))
    else:
        scen = _scenario(tmp_path, robot=str(secret_file))
        line = _refused(
            capsys,
            "simulate",
            scen,
            "--out",
            tmp_path / "o",
            match=re.escape(str(scen)) + ": robot: ",
        )
    said = line.replace(str(tmp_path), "<tmp>")
    assert SECRET not in said and "sk-live" not in said and "root" not in said, line
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "value,expected",
    [
        ("sk-live", "a string of 7 characters"),
        ({"a": 1, "b": 2}, "a mapping of 2 keys"),
        ([1], "a list of 1 entry"),
        (None, "None"),
        (2.5, "2.5"),
        (10**5000, "an integer of about 5001 digits"),
        (b"xy", "a byte string of 2 characters"),
        (object(), "a object object"),
    ],
    ids=["str", "dict", "list", "none", "float", "huge-int", "bytes", "object"],
)
def test_describe_names_the_type_not_the_contents(value, expected):
    assert describe(value).startswith(expected)


@given(st.text(min_size=1, max_size=60))
def test_a_string_where_a_number_belongs_is_never_quoted(text):
    data = {"wheels": [{"x": text, "y": 0.0, "radius": 0.05, "alpha_deg": 0, "beta_deg": 0}] * 3}
    with pytest.raises(ConfigError) as info:
        robot_from_mapping(data, "r.yaml")
    n = len(text)
    assert str(info.value) == (
        f"r.yaml: wheels[0].x = a string of {n} character{'' if n == 1 else 's'}: must be a number"
    )


@given(
    st.text(alphabet=st.characters(min_codepoint=0, max_codepoint=0x2030), min_size=1, max_size=20)
)
def test_escaped_text_is_printable_and_keeps_printable_text(text):
    shown = printable(text)
    assert shown.isprintable()
    if text.isprintable():
        assert shown == text


def test_control_characters_in_a_file_name_are_escaped(tmp_path, capsys):
    bad = tmp_path / "r\x1b]0;owned\x07\x1b[2J.yaml"
    bad.write_text("wheels: 3\n", encoding="utf-8")
    line = _refused(capsys, "check", bad, match=r"\\x1b\]0;owned\\x07")
    assert "\x1b" not in line


def test_a_robot_path_may_leave_the_scenario_folder(tmp_path, capsys):
    """Documented decision: robot: is any regular robot file (../robots/x.yaml is the common
    layout); what protects a foreign file is that nothing of it is quoted."""
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "r.yaml").write_text(ROBOT.read_text(), encoding="utf-8")
    (tmp_path / "scen").mkdir()
    scen = _scenario(tmp_path / "scen", robot="../robots/r.yaml")
    status, out, err = _cli(capsys, "simulate", scen, "--out", tmp_path / "o")
    assert status == 0, err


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
    scen = _scenario(tmp_path, duration=100, dt=0.0001)  # 10^6 steps
    _refused(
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
    scen = _scenario(tmp_path, duration=40)
    _refused(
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
    _refused(capsys, "plot", p, "--out", tmp_path / "w.png", match=r"8000 wheel columns")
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


# ------------------------------------------------------------ class 3: regular files only
@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
@pytest.mark.parametrize("reader", ["plot", "check", "simulate"])
def test_a_fifo_is_refused_without_waiting(tmp_path, capsys, reader):
    fifo = tmp_path / "f.csv"
    os.mkfifo(fifo)
    args = {
        "plot": ("plot", fifo, "--out", tmp_path / "x.png"),
        "check": ("check", fifo),
        "simulate": ("simulate", fifo, "--out", tmp_path / "o"),
    }[reader]
    t0 = time.perf_counter()
    _refused(capsys, *args, match=re.escape(str(fifo)) + ": not a regular file")
    assert time.perf_counter() - t0 < 10


def test_dev_stdin_from_a_pipe_is_refused_and_from_a_big_file_is_capped(tmp_path):
    proc = _subprocess("check", "/dev/stdin", input="wheels: []\n")
    assert proc.returncode == 2 and "not a regular file" in proc.stderr, proc.stderr
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * 2_000_000)
    with open(big, "rb") as fh:
        proc = _subprocess("check", "/dev/stdin", stdin=fh)
    assert proc.returncode == 2 and "the limit is 1000000 bytes" in proc.stderr, proc.stderr


def test_a_device_is_refused_by_every_reader(tmp_path):
    with pytest.raises(ConfigError, match="/dev/zero: not a regular file"):
        read_yaml("/dev/zero")
    with pytest.raises(ConfigError, match="/dev/zero: not a regular file"):
        SimulationResult.from_csv("/dev/zero")


# ------------------------------------------------------------ class 4: no internal error
@pytest.mark.parametrize("digits", [4001, 4301, 10_000])
def test_huge_yaml_integers_are_a_clean_error(tmp_path, capsys, digits):
    with pytest.raises(ConfigError, match=f"an integer of {digits} digits is not accepted"):
        parse_yaml("x: " + "7" * digits)
    p = tmp_path / "r.yaml"
    p.write_text(
        "wheels:\n  - {x: " + "9" * digits + ", y: 0, radius: 0.05, alpha_deg: 0, beta_deg: 0}\n"
    )
    _refused(capsys, "check", p, match=f"an integer of {digits} digits")


MATHTEXT = ["$\\frac{$", "$x^{$", "a$b\\$"]


@pytest.mark.parametrize("text", MATHTEXT)
def test_maths_text_in_names_file_names_and_titles_is_printed_as_written(tmp_path, capsys, text):
    data = {**BASE, "duration": 0.05, "name": text}
    scen = tmp_path / f"s{text.replace('/', '_')}.yaml"
    scen.write_text(yaml.safe_dump(data))
    status, out, err = _cli(capsys, "simulate", scen, "--out", tmp_path / "o")
    assert status == 0, err
    csv = next((tmp_path / "o").glob("*.csv"))
    status, out, err = _cli(capsys, "plot", csv, "--out", tmp_path / "p.png", "--title", text)
    assert status == 0, err
    status, out, err = _cli(capsys, "plot", csv, "--out", tmp_path / "q.png")
    assert status == 0, err
    status, out, err = _cli(
        capsys, "animate", scen, "--out", tmp_path / "a.gif", "--max-frames", "2"
    )
    assert status == 0, err


def test_a_local_matplotlibrc_and_an_odd_mplbackend_cannot_break_the_cli(tmp_path):
    (tmp_path / "matplotlibrc").write_text(
        "text.usetex: True\nfont.size: banana\nbackend: nonsense\n"
    )
    scen = _scenario(tmp_path, duration=0.05, name="$\\frac{$")
    proc = _subprocess(
        "simulate", scen, "--out", tmp_path, cwd=tmp_path, env={"MPLBACKEND": "no-such-backend"}
    )
    assert proc.returncode == 0, proc.stderr
    proc = _subprocess(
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
    scen = _scenario(tmp_path, duration=0.05)
    assert _cli(capsys, "animate", scen, "--out", tmp_path / "a.gif", "--max-frames", "2")[0] == 0
    assert matplotlib.rcParams["text.parse_math"] == before


@pytest.mark.parametrize("where", ["out-is-loop", "loop-inside-out", "out-file-is-loop"])
def test_symlink_loops_as_outputs_are_a_clean_error(tmp_path, capsys, where):
    scen = _scenario(tmp_path, duration=0.05)
    loop = tmp_path / "loop"
    os.symlink(loop, loop)
    if where == "out-is-loop":
        _refused(capsys, "simulate", scen, "--out", loop, match=r"loop")
    elif where == "loop-inside-out":
        out = tmp_path / "o"
        out.mkdir()
        os.symlink(out / "s.csv", out / "s.csv")
        _refused(capsys, "simulate", scen, "--out", out, match=r"loop")
    else:
        gif = tmp_path / "a.gif"
        os.symlink(gif, gif)
        _refused(capsys, "animate", scen, "--out", gif, match=r"loop")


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
    _refused(capsys, "plot", p, "--out", tmp_path / "p.png", match=r"cannot be plotted")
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


# ------------------------------------------------------------ class 5: no wrong result
@pytest.mark.parametrize(
    "value",
    [
        [1j, 0, 0],
        np.array([1 + 1j, 0, 0]),
        [np.True_, 0, 0],
        {"x": 1, "y": 0, "theta": 0},
        "1,0,0",
        [1, "0", 0],
        [np.complex128(1), 0, 0],
    ],
    ids=["complex", "complex-array", "np-true", "dict", "string", "string-entry", "np-complex"],
)
def test_type_gaps_in_the_kinematics_api_are_refused(value):
    robot = presets.three_omni()
    for call in (
        lambda: robot.wheel_speeds(value, 0.0),
        lambda: robot.world_velocity(value, 0.0),
        lambda: robot.residual(value),
        lambda: robot.body_wheel_speeds(value),
    ):
        with pytest.raises(GeometryError, match=r"must be an array of real numbers"):
            call()


@pytest.mark.parametrize("theta", [1j, np.complex128(0.5), np.True_, "0.5"])
def test_complex_or_boolean_headings_are_refused(theta):
    with pytest.raises(GeometryError, match="theta = .*: must be an angle in radians"):
        presets.three_omni().wheel_speeds([1.0, 0.0, 0.0], theta)


@pytest.mark.parametrize("gain", [np.complex128(1.0), 1 + 0j, np.True_, "0.8"])
def test_complex_or_boolean_gains_and_poses_are_refused(gain):
    with pytest.raises(SimulationError, match="must be a number"):
        ExponentialController(gain)
    from omnikin import simulate

    with pytest.raises(SimulationError, match="initial_pose = .*: must be 3 finite numbers"):
        simulate(
            presets.three_omni(), ExponentialController(1.0), (1, 1, 0), [gain, 0, 0], 0.1, 0.01
        )


@pytest.mark.parametrize("small,big", [(1e-6, 1e3), (2e-6, 1e3), (1e-6, 5e2)])
def test_mixed_wheel_scales_are_ill_conditioned_not_immobile(small, big):
    wheels = [
        Wheel(big * math.cos(a), big * math.sin(a), a + math.pi / 2, 0.0, small if i == 1 else big)
        for i, a in enumerate((0.0, 2.1, 4.2))
    ]
    with pytest.raises(
        GeometryError,
        match=r"ill-conditioned .* can produce every planar "
        r"motion",
    ) as info:
        Robot(wheels)
    assert "cannot" not in str(info.value) and "turn 0" not in str(info.value)


def test_a_truly_degenerate_robot_still_says_what_it_cannot_do():
    wheels = [Wheel(x, 0.0, 0.0, 0.0, 0.05) for x in (0.1, 0.2, 0.3)]
    with pytest.raises(GeometryError, match=r"not omnidirectional .* cannot"):
        Robot(wheels)


@settings(max_examples=60, deadline=None)
@given(st.floats(-6, 3), st.floats(-6, 3))
def test_mobility_is_judged_scale_free(log_r, log_d):
    """Scaling every radius or every distance does not change whether a robot can move."""
    r, d = 10.0**log_r, 10.0**log_d
    wheels = [
        Wheel(d * math.cos(a), d * math.sin(a), a + math.pi / 2, 0.0, r) for a in (0.0, 2.0, 4.0)
    ]
    robot = Robot(wheels)
    assert robot.rank == 3


# ------------------------------------------------------------ class 6: outputs
def test_simulate_never_overwrites_its_own_input(tmp_path, capsys, monkeypatch):
    scen = tmp_path / "run.csv"
    scen.write_text(yaml.safe_dump(BASE))
    before = scen.read_bytes()
    monkeypatch.chdir(tmp_path)
    _refused(capsys, "simulate", "run.csv", "--out", ".", match=r"would overwrite the input")
    assert scen.read_bytes() == before


@pytest.mark.parametrize("stem", ["x.sweep", "x.metrics"])
def test_simulate_outputs_cannot_take_another_commands_names(tmp_path, capsys, stem):
    scen = tmp_path / f"{stem}.yaml"
    scen.write_text(yaml.safe_dump(BASE))
    _refused(capsys, "simulate", scen, "--out", tmp_path / "o", match="another command uses")


def test_a_failed_pair_write_keeps_the_old_pair(tmp_path):
    a, b = tmp_path / "r.csv", tmp_path / "r.metrics.json"
    a.write_text("old csv")
    b.write_text("old json")
    with pytest.raises(RuntimeError):
        with atomic_paths(a, b) as (ta, tb):
            ta.write_text("new csv")
            raise RuntimeError("the JSON writer failed")
    assert a.read_text() == "old csv" and b.read_text() == "old json"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "r.metrics.json"]
    with atomic_paths(a, b) as (ta, tb):
        ta.write_text("new csv")
        tb.write_text("new json")
    assert a.read_text() == "new csv" and b.read_text() == "new json"


def test_a_full_disk_names_the_real_path_not_the_temporary(tmp_path, capsys, monkeypatch):
    import errno
    from omnikin.simulation import result as result_module

    scen = _scenario(tmp_path, duration=0.05)
    out = tmp_path / "o"
    out.mkdir()
    (out / "s.csv").write_text("old csv")
    (out / "s.metrics.json").write_text("old json")

    def full(*_a, **_k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(result_module, "format_rows", full)
    line = _refused(capsys, "simulate", scen, "--out", out, match="No space left on device")
    assert f"{out / 's.csv'}: No space left" in line, line
    assert (out / "s.csv").read_text() == "old csv"
    assert (out / "s.metrics.json").read_text() == "old json"
    assert sorted(p.name for p in out.iterdir()) == ["s.csv", "s.metrics.json"]


@pytest.mark.parametrize("option", ["--out-dangling", "--json-dangling", "--out-unwritable"])
def test_unusable_outputs_are_refused_before_the_work(tmp_path, capsys, option):
    scen = _scenario(tmp_path, duration=0.05)
    if option == "--out-dangling":
        os.symlink(tmp_path / "missing" / "deeper", tmp_path / "d")
        _refused(
            capsys, "simulate", scen, "--out", tmp_path / "d", match="symbolic link to nothing"
        )
    elif option == "--json-dangling":
        gif = tmp_path / "a.gif"
        os.symlink(tmp_path / "nowhere" / "a.gif", gif)
        _refused(capsys, "animate", scen, "--out", gif, match="symbolic link to a missing")
    else:
        if os.geteuid() == 0:
            pytest.skip("root writes anywhere")
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        _refused(capsys, "simulate", scen, "--out", ro / "sub", match="is not writable")


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGHUP"])
def test_sigterm_and_sighup_remove_temporary_files(tmp_path, sig):
    """The run is made long; the signal is sent once the CSV's temporary file exists or the
    run is under way; afterwards no hidden temporary file is left and the old outputs stay."""
    scen = _scenario(tmp_path, duration=60, dt=0.001)
    out = tmp_path / "o"
    out.mkdir()
    (out / "s.csv").write_text("old csv")
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "omnikin", "simulate", str(scen), "--out", str(out)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.time() + 60
    while time.time() < deadline and not any(p.name.startswith(".") for p in out.iterdir()):
        time.sleep(0.005)
        if proc.poll() is not None:
            break
    proc.send_signal(getattr(signal, sig))
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + getattr(signal, sig), err
    assert f"terminated ({sig})" in err
    assert sorted(p.name for p in out.iterdir()) == ["s.csv"], list(out.iterdir())
    assert (out / "s.csv").read_text() == "old csv"


# ------------------------------------------------------------ class 5: poles and folding
POLES = {
    "tan": ("tan(t)", 1.5708),
    "reciprocal": ("1/(t - 0.505)", 0.505),
    "inverse-square": ("1/(t**2 - 2)", 1.41421),
    "log-inside": ("log(abs(t - 2.345))", 2.345),
    "sec-of-fast": ("1/cos(3*t)", 0.523599),
    "rate-pole": ("sqrt(abs(t - 1.005))", 1.005),
}


@pytest.mark.parametrize("text,where", POLES.values(), ids=POLES.keys())
def test_a_pole_between_the_samples_is_refused_before_the_run(tmp_path, capsys, text, where):
    scen = _scenario(
        tmp_path, duration=3, target={"type": "trajectory", "x": text, "y": "0", "theta": "0"}
    )
    line = _refused(
        capsys,
        "simulate",
        scen,
        "--out",
        tmp_path / "o",
        match=r"target x\* = .* is unbounded or undefined near t = ",
    )
    at = float(re.search(r"near t = ([0-9.e+-]+) s", line).group(1))
    assert abs(at - where) < 1e-3, line
    assert not (tmp_path / "o").exists()


SMOOTH = st.sampled_from(
    [
        "sin(t**2)",
        "t",
        "cos(3*t) + t",
        "exp(-t)*sin(5*t)",
        "atan(t - 1)",
        "tanh(2*t)",
        "t**3/10",
        "sqrt(t**2 + 1)",
        "2*cos(2*pi*t)",
        "max(t, 1)",
        "abs(t - 0.5)",
        "log(t + 1)",
        "1/(t**2 + 0.5)",
    ]
)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(SMOOTH, SMOOTH, st.floats(0.5, 20.0))
def test_smooth_paths_are_never_refused_by_the_bound_check(x, y, duration):
    from omnikin.targets.expressions import check_target_between_samples, parse_expression
    from omnikin.targets import TrajectoryTarget

    target = TrajectoryTarget(parse_expression(x), parse_expression(y))
    check_target_between_samples(target, 0.0, duration)


@settings(max_examples=40, deadline=None)
@given(st.floats(0.05, 6.0), st.floats(1.0, 4.0))
def test_a_shifted_pole_is_always_found(at, scale):
    from omnikin.targets.expressions import parse_expression, unbounded_between

    e = parse_expression(f"{scale!r}/(t - {at!r})")
    found = unbounded_between(e.value, 0.0, 6.5)
    assert found is not None and abs(found - at) < 1e-6


def test_x_t_y_sin_t_squared_runs(tmp_path, capsys):
    scen = _scenario(
        tmp_path, duration=4, target={"type": "trajectory", "x": "t", "y": "sin(t**2)"}
    )
    status, out, err = _cli(capsys, "simulate", scen, "--out", tmp_path / "o")
    assert status == 0, err


@pytest.mark.parametrize(
    "text,expected",
    [
        ("asin(sin(10**15))", math.asin(math.sin(1e15))),
        ("asin(sin(10**15))*t", math.asin(math.sin(1e15))),
        ("t - 1 + sin(10**15)", math.sin(1e15)),
        ("sin(10**15)*t", math.sin(1e15)),
    ],
)
def test_constant_folding_keeps_its_digits(text, expected):
    from omnikin.targets.expressions import parse_expression

    value = parse_expression(text)(np.array([1.0]))[0]
    assert value == pytest.approx(expected, rel=1e-12, abs=1e-12)
