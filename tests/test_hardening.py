"""Hostile and broken inputs, tested like a fuzzer would, through the command line.

Every class of bad input (see ``docs/hardening.md``) goes through the commands that read it —
``check`` (robot files), ``simulate`` and ``animate`` (scenario files, and the robot files they
name), ``plot`` (result CSVs), ``reproduce`` (its ``--out`` folder) — and must give exit status 2
and one line ``omnikin: error: <file>: <field> = <value>: <expected>`` on stderr, no traceback,
nothing written; within a second and bounded memory.  Numerical trouble gives an error or a
one-line warning, never NaN or inf in an output file; an internal bug gives exit status 1, a
short line and the ``--debug`` hint.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from omnikin import ConfigError, IllConditionedWarning, Robot, Wheel
from omnikin.targets import expressions as ex
from omnikin.cli import main
from omnikin.simulation import result as result_module
from omnikin.cli._common import output_path
from omnikin.formats.robot_file import MAX_WHEELS, robot_from_mapping
from omnikin.files import MAX_FILE_BYTES, MAX_NESTING, MAX_NODES, read_yaml
from omnikin.kinematics.robot import CONDITION_WARNING_THRESHOLD
from omnikin.formats.scenario import Scenario
from omnikin.simulation import csv_header

#: Time bounds here catch a hang or work done before a refusal, not speed (speed targets are
#: benchmarks): each is the bound on a quiet machine times this slack for a shared, loaded one.
HANG_GUARD = 10

ROOT = Path(__file__).resolve().parents[1]
FIG07 = ROOT / "examples" / "scenarios" / "fig07_three_omni_static_model.yaml"

#: End-to-end properties run the CLI per example: a tenth of the profile's number, at least 40.
E2E_EXAMPLES = max(40, settings.default.max_examples // 10)

TRI = """\
wheels:
  - {x: 0.3, y: 0.0, alpha_deg: 90, beta_deg: 0, radius: 0.05}
  - {x: -0.15, y: 0.26, alpha_deg: -150, beta_deg: 0, radius: 0.05}
  - {x: -0.15, y: -0.26, alpha_deg: -30, beta_deg: 0, radius: 0.05}
"""

BASE = {
    "robot": {"preset": "three_omni"},
    "controller": {"type": "exponential", "gain": 0.8},
    "target": {"type": "static", "x": 1.0, "y": 1.0, "theta_deg": 30},
    "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 0},
    "duration": 2,
    "dt": 0.01,
}


# ------------------------------------------------------------------------------ helpers
def _cli(capsys, *args):
    status = main([str(a) for a in args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _assert_refused(
    capsys, args, pattern: str, *, out: Path | None = None, warning: str | None = None
):
    """Exit 2, one line ``omnikin: error: <pattern>`` on stderr, nothing on stdout, nothing
    written; with ``warning``, exactly one warning line matching it before the error."""
    status, stdout, stderr = _cli(capsys, *args)
    lines = stderr.splitlines()
    if warning is not None:
        assert re.match("omnikin: warning: " + warning, lines[0]), stderr
        lines = lines[1:]
    assert status == 2, stderr
    assert len(lines) == 1, stderr
    assert re.match("omnikin: error: " + pattern, lines[0]), lines[0]
    assert lines[0].isprintable(), lines[0]
    assert "Traceback" not in stderr and stdout == ""
    if out is not None:
        assert not out.exists(), "an output was written for a refused input"
    return lines[0]


def _write(path: Path, content) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path


def _scenario_text(**changes) -> str:
    data = dict(BASE)
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    return yaml.safe_dump(data, sort_keys=False)


def _strict_json(text: str):
    """``json.loads`` that refuses the NaN/Infinity tokens Python's json would accept."""

    def refuse(token):
        raise ValueError(f"non-standard JSON token {token}")

    return json.loads(text, parse_constant=refuse)


def _assert_finite_outputs(out: Path, stem: str, steps: int | None = None, n_wheels: int = 3):
    text = (out / f"{stem}.csv").read_text()
    assert not re.search(r"nan|inf", text, re.I), "non-finite value in the CSV"
    assert text.splitlines()[0] == ",".join(csv_header(n_wheels))
    data = np.loadtxt(out / f"{stem}.csv", delimiter=",", skiprows=1, ndmin=2)
    assert np.all(np.isfinite(data))
    if steps is not None:
        assert data.shape[0] == steps
    return _strict_json((out / f"{stem}.metrics.json").read_text())


def _alias_bomb(levels: int = 12) -> str:
    """The "billion laughs": 9**12 ≈ 2.8e11 strings if the aliases were expanded."""
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, levels)]
    return "\n".join(lines) + "\n"


def _flow_list(n: int, key: str = "wheels") -> str:
    return f"{key}: [" + ",".join(["0"] * n) + "]\n"


# ===================================================================== 1. files, per class
#: Robot files: id → (content, what the message says after "<file>: ").
ROBOT_FILES = {
    "over-size-limit": (
        TRI + "#" * MAX_FILE_BYTES + "\n",
        rf"file is {len(TRI) + MAX_FILE_BYTES + 1} bytes; the limit is "
        rf"{MAX_FILE_BYTES} bytes$",
    ),
    "alias": (
        "wheels:\n  - &w {x: 0.3, y: 0, alpha_deg: 90, beta_deg: 0, radius: 0.05}\n"
        "  - *w\n  - *w\n",
        r"line 3, column 5: aliases \(\*w\) are not accepted",
    ),
    "alias-bomb": (_alias_bomb(), r"line 2, column 10: aliases \(\*a0\) are not accepted"),
    "merge-key": (
        "<<: {name: x}\n" + TRI,
        r"line 1, .*constructor for the tag "
        r"'tag:yaml\.org,2002:merge'",
    ),
    "python-object-tag": (
        "name: !!python/object/apply:os.system ['echo pwned']\n" + TRI,
        r"line 1, column 7: the tag 'tag:yaml\.org,2002:python/object/apply:"
        r"os\.system' is not accepted: files are plain data",
    ),
    "python-name-tag": (
        "name: !!python/name:os.system\n" + TRI,
        r"line 1, .*the tag .*python/name:os\.system' is not accepted",
    ),
    "set-tag": ("name: !!set {a: null}\n" + TRI, r"line 1, .*the tag .*set' is not accepted"),
    "local-tag": ("name: !robot x\n" + TRI, r"line 1, .*the tag '!robot' is not accepted"),
    "tag-directive": (
        "%TAG !e! tag:evil.example,2000:\n---\nname: !e!x 1\n" + TRI,
        r"line 3, .*the tag 'tag:evil\.example,2000:x' is not accepted",
    ),
    "deep-nesting": (
        "name: " + "[" * (MAX_NESTING + 8) + "]" * (MAX_NESTING + 8) + "\n" + TRI,
        rf"line 1, column \d+: nesting deeper than {MAX_NESTING} levels",
    ),
    "very-deep-nesting": ("name: " + "[" * 400_000 + "\n", r"line 1, column \d+: .*nesting"),
    "non-utf8": (b"name: caf\xe9\n" + TRI.encode(), r"not UTF-8 text \(invalid byte at offset 9\)"),
    "utf16": ("\ufeff" + TRI).encode("utf-16-le"),
    "nul-byte": ("name: a\x00b\n" + TRI, r"character #x0000 at offset 7 is not accepted"),
    "multiple-documents": (
        TRI + "---\n" + TRI,
        r"line 5, column 1: expected a single document "
        r"in the stream but found another document$",
    ),
    "not-yaml": ("wheels: [\n", r"line 2, column 1: "),
    "duplicate-key": (
        TRI + "wheels: []\n",
        r"line 5, column 1: duplicate key 'wheels' \(first "
        r"at line 1\)",
    ),
    "boolean-for-number": (
        TRI.replace("radius: 0.05}", "radius: yes}", 1),
        r"wheels\[0\]\.radius = True: must be a number$",
    ),
    "string-for-number": (
        TRI.replace("x: 0.3", "x: '0.3'"),
        r"wheels\[0\]\.x = a string of 3 characters: must be a number$",
    ),
    "octal-looking-number": (
        TRI.replace("x: 0.3", "x: 017"),
        r"wheels\[0\]\.x = a string of 3 characters: must be a number$",
    ),
    "sexagesimal-number": (
        TRI.replace("alpha_deg: 90", "alpha_deg: 1:30"),
        r"wheels\[0\]\.alpha_deg = a string of 4 characters: must be a number$",
    ),
    "null-for-number": (
        TRI.replace("y: 0.0", "y: null"),
        r"wheels\[0\]\.y = None: must be a "
        r"number$",
    ),
    "overflowing-float": (
        TRI.replace("x: 0.3", "x: 1e400"),
        r"wheels\[0\]\.x = inf: must be a finite number$",
    ),
    "nan": (TRI.replace("x: 0.3", "x: .nan"), r"wheels\[0\]\.x = nan: must be a finite number$"),
    "huge-integer": (
        TRI.replace("x: 0.3", "x: 1" + "0" * 400),
        r"wheels\[0\]\.x = 1000.*: must be a finite number of sensible size$",
    ),
    "absurd-distance": (
        TRI.replace("x: 0.3", "x: 1e6"),
        r"wheels\[0\]\.x = 1000000\.0: must be at most 1000 in magnitude$",
    ),
    "negative-radius": (
        TRI.replace("radius: 0.05}", "radius: -0.05}", 1),
        r"wheels\[0\]\.radius = -0\.05: must be > 0$",
    ),
    "ten-thousand-wheels": (
        "wheels:\n" + "- {}\n" * 10_000,
        rf"wheels: has 10000 entries; at most {MAX_WHEELS} are accepted$",
    ),
    "half-a-million-entries": (
        _flow_list((MAX_FILE_BYTES - 20) // 2),
        rf"line 1, column \d+: more than {MAX_NODES} values",
    ),
    "mapping-for-list": (
        "wheels: {front: {x: 0.3}}\n",
        r"wheels = a mapping of 1 key: must be a list$",
    ),
    "list-for-mapping": (
        "wheels:\n  - [0.3, 0, 90, 0, 0.05]\n  - [0, 0, 0, 0, 0]\n  - [1, 1, 1, 1, 1]\n",
        r"wheels\[0\] = a list of 5 entries: must be a mapping",
    ),
    "top-level-list": (
        "- " + TRI.replace("\n", "\n  "),
        r"not a robot file: .*\(it is a list of 1 entry\)$",
    ),
    "top-level-scalar": ("42\n", r"not a robot file: .*\(it is 42\)$"),
    "empty": ("", r"not a robot file: .*\(it is None\)$"),
    "escape-codes-in-name": (
        'name: "\\e]0;owned\\a\\e[2J"\n' + TRI,
        r"name = '\\x1b\]0;owned\\x07\\x1b\[2J': must be printable text",
    ),
    "escape-codes-in-key": ('"\\e[2Jboom": 1\n' + TRI, r"'\\x1b\[2Jboom': unknown key"),
    "lone-surrogate": ('name: "\\ud800"\n' + TRI, r"line 1, .*invalid Unicode character"),
    "degenerate-robot": (
        TRI.replace("alpha_deg: 90", "alpha_deg: 0")
        .replace("alpha_deg: -150", "alpha_deg: 120")
        .replace("alpha_deg: -30", "alpha_deg: -120"),
        r"robot is not omnidirectional",
    ),
}
ROBOT_FILES["utf16"] = (ROBOT_FILES["utf16"], r"not UTF-8 text \(invalid byte at offset 0\)")


@pytest.mark.parametrize("as_json", [False, True], ids=["text", "json"])
@pytest.mark.parametrize("content, match", ROBOT_FILES.values(), ids=ROBOT_FILES.keys())
def test_hostile_robot_file_check(tmp_path, capsys, content, match, as_json):
    path = _write(tmp_path / "robot.yaml", content)
    start = time.perf_counter()
    _assert_refused(
        capsys,
        ["check", path, *(["--json"] if as_json else [])],
        re.escape(str(path)) + ": " + match,
    )
    assert time.perf_counter() - start < 1.0 * HANG_GUARD


@pytest.mark.parametrize("command", ["simulate", "animate"])
@pytest.mark.parametrize("content, match", ROBOT_FILES.values(), ids=ROBOT_FILES.keys())
def test_hostile_robot_file_named_by_a_scenario(tmp_path, capsys, content, match, command):
    robot = _write(tmp_path / "robots" / "robot.yaml", content)
    scenario = _write(tmp_path / "s.yaml", _scenario_text(robot="robots/robot.yaml"))
    out = tmp_path / "out"
    target = ["--out", out] if command == "simulate" else ["--out", out / "s.gif"]
    start = time.perf_counter()
    _assert_refused(
        capsys,
        [command, scenario, *target],
        re.escape(f"{scenario}: robot: {robot}: ") + match,
        out=out,
    )
    assert time.perf_counter() - start < 1.0 * HANG_GUARD


#: Scenario files: id → (content, what the message says after "<file>: ").
SCENARIO_FILES = {
    "over-size-limit": (
        _scenario_text() + "#" * MAX_FILE_BYTES,
        rf"file is \d+ bytes; the limit is {MAX_FILE_BYTES} bytes$",
    ),
    "alias-bomb": (_alias_bomb(), r"line 2, column 10: aliases \(\*a0\) are not accepted"),
    "python-tag": (
        "duration: !!python/object/apply:time.sleep [100]\n",
        r"line 1, .*python/object/apply:time\.sleep' is not accepted",
    ),
    "deep-nesting": (
        "robot: " + "{a: " * 100 + "1" + "}" * 100 + "\n",
        rf"line 1, column \d+: nesting deeper than {MAX_NESTING} levels",
    ),
    "non-utf8": (b"name: \xff\n" + _scenario_text().encode(), r"not UTF-8 text"),
    "duplicate-key": (
        _scenario_text() + "dt: 0.001\n",
        r"line \d+, column 1: duplicate key "
        r"'dt' \(first at line \d+\)",
    ),
    "negative-duration": (_scenario_text(duration=-12), r"duration = -12: must be > 0$"),
    "zero-dt": (_scenario_text(dt=0), r"dt = 0: must be > 0$"),
    "dt-longer-than-duration": (
        _scenario_text(dt=5),
        r"dt = 5: must not exceed duration "
        r"\(2 s\)$",
    ),
    "overflowing-duration": (
        _scenario_text().replace("duration: 2", "duration: 1e400"),
        r"duration = inf: must be a finite number$",
    ),
    "nan-dt": (
        _scenario_text().replace("dt: 0.01", "dt: .nan"),
        r"dt = nan: must be a finite "
        r"number$",
    ),
    "absurd-duration": (
        _scenario_text(duration=1e7),
        r"duration = 10000000\.0: must be at most "
        r"1e\+06 in magnitude$",
    ),
    "too-many-steps": (
        _scenario_text(duration=1e5, dt=1e-5),
        r"dt: duration/dt = 1e\+10 steps; at most 10000000 are allowed",
    ),
    "boolean-gain": (
        _scenario_text(controller={"type": "exponential", "gain": True}),
        r"controller\.gain = True: must be a number$",
    ),
    "string-gain": (
        _scenario_text(controller={"type": "exponential", "gain": "fast"}),
        r"controller\.gain = a string of 4 characters: must be a number$",
    ),
    "absurd-gain": (
        _scenario_text(controller={"type": "exponential", "gain": 1e9}),
        r"controller\.gain = 1000000000\.0: must be at most 1e\+06 in magnitude$",
    ),
    "list-for-controller": (
        _scenario_text(controller=["exponential", 0.8]),
        r"controller = a list of 2 entries: must be a mapping",
    ),
    "list-for-pose": (
        _scenario_text(initial_pose=[0, 0, 0]),
        r"initial_pose = a list of 3 entries: must be a mapping",
    ),
    "mapping-for-duration": (
        _scenario_text(duration={"seconds": 2}),
        r"duration = a mapping of 1 key: must be a number$",
    ),
    "list-for-target": (
        _scenario_text(target=[1, 2]),
        r"target = a list of 2 entries: must be a mapping with a 'type' key",
    ),
    "zero-wheel-limit": (
        _scenario_text(wheel_speed_limit=0),
        r"wheel_speed_limit = 0: must be "
        r"> 0$",
    ),
    "infinite-wheel-limit": (
        _scenario_text().replace("dt: 0.01", "dt: 0.01\nwheel_speed_limit: .inf"),
        r"wheel_speed_limit = inf: must be a finite number$",
    ),
    "negative-motor-lag": (
        _scenario_text(motor_time_constant=-0.05),
        r"motor_time_constant = -0\.05: must be > 0$",
    ),
    "number-for-integrator": (_scenario_text(integrator=4), r"integrator = 4: must be a string$"),
    "absurd-target": (
        _scenario_text(target={"type": "static", "x": 1e300, "y": 0}),
        r"target\.x = 1e\+300: must be at most 1e\+06 in magnitude$",
    ),
    "hundred-wheels-inline": (
        _scenario_text(robot={"wheels": [{} for _ in range(100)]}),
        rf"robot\.wheels: has 100 entries; at most {MAX_WHEELS} are "
        rf"accepted$",
    ),
    "escape-codes-in-robot-path": (
        _scenario_text(robot="\x1b]0;owned\x07.yaml"),
        r"robot = '\\x1b\]0;owned\\x07\.yaml': must be printable",
    ),
    "robot-path-is-a-device": (
        _scenario_text(robot="/dev/zero"),
        r"robot: /dev/zero: not a regular file$",
    ),
    "robot-path-is-a-folder": (_scenario_text(robot="."), r"robot: .*: not a regular file$"),
    "robot-path-missing": (
        _scenario_text(robot="nowhere.yaml"),
        r"robot: .*nowhere\.yaml: cannot read: No such file or directory$",
    ),
}


@pytest.mark.parametrize("command", ["simulate", "animate"])
@pytest.mark.parametrize("content, match", SCENARIO_FILES.values(), ids=SCENARIO_FILES.keys())
def test_hostile_scenario_file(tmp_path, capsys, content, match, command):
    scenario = _write(tmp_path / "s.yaml", content)
    out = tmp_path / "out"
    target = ["--out", out] if command == "simulate" else ["--out", out / "s.gif"]
    start = time.perf_counter()
    _assert_refused(
        capsys, [command, scenario, *target], re.escape(str(scenario)) + ": " + match, out=out
    )
    assert time.perf_counter() - start < 1.0 * HANG_GUARD


_PARITY = {
    k: ROBOT_FILES[k][0]
    for k in (
        "alias",
        "alias-bomb",
        "python-object-tag",
        "local-tag",
        "deep-nesting",
        "duplicate-key",
        "multiple-documents",
        "not-yaml",
        "half-a-million-entries",
    )
}


@pytest.mark.parametrize("text", _PARITY.values(), ids=_PARITY.keys())
def test_the_pure_python_fallback_refuses_the_same(text):
    """Without libyaml the same checks run on PyYAML's own events."""
    from omnikin import files

    for loader in (files._StrictCLoader, files._StrictLoader):
        with pytest.raises(yaml.MarkedYAMLError) as info:
            yaml.load(text, Loader=loader)
        assert info.value.problem_mark is not None


def test_the_pure_python_fallback_reads_the_examples_the_same():
    from omnikin import files

    for path in sorted((ROOT / "examples").rglob("*.yaml")):
        text = path.read_text()
        assert yaml.load(text, Loader=files._StrictLoader) == yaml.load(
            text, Loader=files._StrictCLoader
        ), path


def test_a_million_wheels_through_the_library_is_refused_quickly():
    wheel = {"x": 0.3, "y": 0.0, "alpha_deg": 90, "beta_deg": 0, "radius": 0.05}
    start = time.perf_counter()
    with pytest.raises(
        ConfigError,
        match=rf"^<robot>: wheels: has 1000000 entries; at most "
        rf"{MAX_WHEELS} are accepted$",
    ):
        robot_from_mapping({"wheels": [wheel] * 1_000_000})
    assert time.perf_counter() - start < 0.1 * HANG_GUARD


# ------------------------------------------------------------------------ result CSVs (plot)
HEADER = ",".join(csv_header(3)) + "\n"
ROW = "0,0,0,0,1,1,0,-1,-1,0,1,2,3\n"
CSV_FILES = {
    "not-a-result": ("hello,world\n1,2\n", r"header is not an omnikin result header"),
    "huge-header-line": ("t," * 1_000_000, r"header is not an omnikin result header"),
    "million-columns": (
        HEADER.rstrip("\n") + "," + ",".join(f"u_{i}" for i in range(4, 10**5)) + "\n",
        r"header is not an omnikin result header",
    ),
    "non-utf8": (HEADER.encode() + b"\xff\xfe\n", r"not UTF-8 text$"),
    "nan-value": (
        HEADER + ROW + ROW.replace("0,0,0,0", "0,nan,0,0", 1),
        r"contains non-finite values$",
    ),
    "overflowing-value": (
        HEADER + ROW + ROW.replace("0,0,0,0", "0,1e400,0,0", 1),
        r"contains non-finite values$",
    ),
    "boolean-value": (HEADER + ROW + ROW.replace("0,0,0,0", "0,true,0,0", 1), r"not numeric CSV$"),
    "ragged-row": (HEADER + ROW + "1,2,3\n", r"not numeric CSV$"),
    "one-row": (HEADER + ROW, r"expected at least 2 rows of 13 columns, got shape \(1, 13\)$"),
    "header-only": (HEADER, r"expected at least 2 rows of 13 columns, got shape \(0, 13\)$"),
    "empty": ("", r"header is not an omnikin result header"),
}


@pytest.mark.parametrize("content, match", CSV_FILES.values(), ids=CSV_FILES.keys())
def test_hostile_result_csv(tmp_path, capsys, content, match):
    csv = _write(tmp_path / "run.csv", content)
    png = tmp_path / "out" / "run.png"
    start = time.perf_counter()
    _assert_refused(
        capsys, ["plot", csv, "--out", png], re.escape(str(csv)) + ": " + match, out=png.parent
    )
    assert time.perf_counter() - start < 1.0 * HANG_GUARD


def test_result_csv_over_the_size_limit_is_refused_before_reading(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(result_module, "MAX_CSV_BYTES", 1000)
    csv = _write(tmp_path / "run.csv", HEADER + ROW * 100)
    size = csv.stat().st_size
    _assert_refused(
        capsys,
        ["plot", csv, "--out", tmp_path / "run.png"],
        re.escape(f"{csv}: file is {size} bytes; the limit is 1000 bytes") + "$",
    )


@pytest.mark.parametrize(
    "path, match",
    [
        ("missing.csv", r"missing\.csv: cannot read: No such file or directory$"),
        (
            ".",
            r"Invalid value for 'RESULT_CSV': File '\.' is a directory\. \(see 'omnikin plot "
            r"--help'\)$",
        ),
    ],
    ids=["missing", "directory"],
)
def test_unreadable_result_csv(tmp_path, capsys, monkeypatch, path, match):
    monkeypatch.chdir(tmp_path)
    _assert_refused(capsys, ["plot", path, "--out", "run.png"], match)


# ------------------------------------------------------------------------ output folders
@pytest.mark.parametrize("command", ["simulate", "reproduce", "plot", "animate"])
def test_output_under_a_file_is_refused_before_any_work(tmp_path, capsys, command, monkeypatch):
    import importlib

    simulate_module = importlib.import_module("omnikin.simulation.simulate")

    def no_run(*args, **kwargs):
        raise AssertionError("a closed loop ran before the refusal")

    monkeypatch.setattr(simulate_module, "run_closed_loop", no_run)
    blocker = _write(tmp_path / "file.txt", "not a folder\n")
    csv = _write(tmp_path / "run.csv", HEADER + ROW + ROW)
    args = {
        "simulate": ["simulate", FIG07, "--out", blocker / "sub"],
        "reproduce": ["reproduce", "--out", blocker / "sub"],
        "plot": ["plot", csv, "--out", blocker / "x.png"],
        "animate": ["animate", FIG07, "--out", blocker / "x.gif"],
    }[command]
    start = time.perf_counter()
    _assert_refused(capsys, args, r"--out .*: " + re.escape(str(blocker)) + " is not a folder$")
    assert time.perf_counter() - start < 1.0 * HANG_GUARD  # reproduce has not simulated anything
    assert blocker.read_text() == "not a folder\n"


@pytest.mark.parametrize("command", ["simulate", "reproduce"])
def test_out_that_is_a_file_is_a_usage_error(tmp_path, capsys, command):
    blocker = _write(tmp_path / "file.txt", "keep\n")
    args = ["simulate", FIG07] if command == "simulate" else ["reproduce"]
    _assert_refused(
        capsys,
        [*args, "--out", blocker],
        re.escape(f"Invalid value for '--out': Directory '{blocker}' is a file."),
    )
    assert blocker.read_text() == "keep\n"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_output_folder(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        _assert_refused(
            capsys,
            ["simulate", FIG07, "--out", ro / "sub"],
            r"--out .*: " + re.escape(str(ro)) + " is not writable$",
        )
    finally:
        ro.chmod(0o755)


def test_a_system_error_while_writing_is_exit_2_not_a_crash(tmp_path, capsys, monkeypatch):
    def full(self, data):
        raise OSError(28, "No space left on device", str(self))

    monkeypatch.setattr(Path, "write_bytes", full)
    line = _assert_refused(
        capsys,
        ["simulate", FIG07, "--out", tmp_path],
        r".*/fig07_three_omni_static_model\.metrics\.json: No space left on "
        r"device$",
    )  # the real path, not the hidden temporary file
    assert "internal error" not in line
    assert [p for p in tmp_path.iterdir()] == []  # the temporary file is gone as well


# ------------------------------------------------------------------ names taken from files
@pytest.mark.parametrize(
    "name",
    [
        "..",
        ".",
        "",
        "../escape.csv",
        "a/../../escape.csv",
        "/etc/escape.csv",
        "sub/run.csv",
        "../../etc/passwd",
    ],
    ids=[
        "dotdot",
        "dot",
        "empty",
        "dotdot-file",
        "dotdot-nested",
        "absolute",
        "subfolder",
        "passwd",
    ],
)
def test_output_names_cannot_leave_the_out_folder(tmp_path, name):
    with pytest.raises(
        ConfigError,
        match=rf"^output name {re.escape(repr(name))}: must be a "
        rf"plain file name inside {re.escape(str(tmp_path))}$",
    ):
        output_path(tmp_path, name)


def test_an_output_name_that_is_a_symlink_out_of_the_folder_is_refused(tmp_path, capsys):
    outside = _write(tmp_path / "outside.csv", "precious\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / "fig07_three_omni_static_model.csv").symlink_to(outside)
    _assert_refused(
        capsys,
        ["simulate", FIG07, "--out", out],
        re.escape(
            f"output name 'fig07_three_omni_static_model.csv': would be written outside {out}"
        )
        + "$",
    )
    assert outside.read_text() == "precious\n"


def test_plain_names_stay_inside(tmp_path):
    assert output_path(tmp_path, "run.metrics.json") == tmp_path / "run.metrics.json"
    assert output_path(tmp_path, "..hidden.csv") == tmp_path / "..hidden.csv"


# =========================================================== 1b. time and memory, measured
def _measure(fn):
    """(seconds without tracing, peak traced Python memory [bytes], the result or error)."""
    start = time.perf_counter()
    try:
        fn()
    except ConfigError:
        pass
    seconds = time.perf_counter() - start
    tracemalloc.start()
    try:
        try:
            outcome = fn()
        except ConfigError as exc:
            outcome = exc
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return seconds, peak, outcome


#: id → (file content, max_bytes given to read_yaml, message, seconds, peak MB).  The limits are
#: generous multiples of what the parser needs (docs/hardening.md lists the measured numbers).
BIG_INPUTS = {
    "alias-bomb": (_alias_bomb(), MAX_FILE_BYTES, r"aliases \(\*a0\) are not accepted", 0.5, 2),
    "over-size-5MB": (
        "#" * 5_000_000,
        MAX_FILE_BYTES,
        r"file is 5000000 bytes; the limit is 1000000 bytes$",
        0.05,
        0.1,
    ),
    "nested-1MB": ("[" * (MAX_FILE_BYTES - 1), MAX_FILE_BYTES, r"nesting", 0.5, 4),
    "list-500k-under-limit": (
        _flow_list((MAX_FILE_BYTES - 20) // 2),
        MAX_FILE_BYTES,
        rf"more than {MAX_NODES} values",
        1.0,
        16,
    ),
    "list-1M-entries-2MB": (
        _flow_list(1_000_000),
        3_000_000,
        rf"more than {MAX_NODES} values",
        1.0,
        16,
    ),
    "block-list-under-limit": (
        "wheels:\n" + "- 0\n" * 249_000,
        MAX_FILE_BYTES,
        rf"more than {MAX_NODES} values",
        1.0,
        16,
    ),
    "string-1MB": ("name: " + "x" * (MAX_FILE_BYTES - 10) + "\n", MAX_FILE_BYTES, None, 0.5, 12),
    "newlines-1MB": ("name: x\n" + "\n" * (MAX_FILE_BYTES - 10), MAX_FILE_BYTES, None, 0.5, 6),
}


@pytest.mark.parametrize(
    "text, max_bytes, match, seconds, megabytes", BIG_INPUTS.values(), ids=BIG_INPUTS.keys()
)
def test_big_and_hostile_files_are_bounded_in_time_and_memory(
    tmp_path, text, max_bytes, match, seconds, megabytes
):
    path = _write(tmp_path / "big.yaml", text)
    took, peak, outcome = _measure(lambda: read_yaml(path, max_bytes=max_bytes))
    if match is None:
        assert isinstance(outcome, dict)
    else:
        assert isinstance(outcome, ConfigError)
        assert re.search(match, str(outcome)), outcome
    assert took < seconds, f"{took:.3f} s"
    assert peak < megabytes * 1e6, f"{peak / 1e6:.1f} MB"


_RSS_PROBE = (
    "import resource, sys\n"
    "from omnikin.cli import main\n"
    "status = main(sys.argv[1:])\n"
    "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n"
    "sys.exit(status)\n"
)


def _child(*args):
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", _RSS_PROBE, *map(str, args)],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    return proc, time.perf_counter() - start, int(proc.stdout.split()[-1]) * 1024


def test_the_whole_command_stays_bounded_on_hostile_files(tmp_path):
    """Peak resident memory of a real ``omnikin check`` process on the worst files, compared with
    the same process refusing a three-byte file."""
    tiny = _write(tmp_path / "tiny.yaml", "42\n")
    proc, _, baseline = _child("check", tiny)
    assert proc.returncode == 2
    for name in ("alias-bomb", "list-500k-under-limit", "nested-1MB"):
        path = _write(tmp_path / f"{name}.yaml", BIG_INPUTS[name][0])
        proc, took, rss = _child("check", path)
        assert proc.returncode == 2, proc.stderr
        assert (
            proc.stderr.startswith(f"omnikin: error: {path}: ") and proc.stderr.count("\n") == 1
        ), proc.stderr
        assert rss - baseline < 32e6, f"{name}: {(rss - baseline) / 1e6:.1f} MB over baseline"
        assert took < 5.0, f"{name}: {took:.2f} s including interpreter start"


# ================================================================== 2. expressions, end to end
HOSTILE_EXPRESSIONS = {
    "import": (
        "__import__('os').system('touch {marker}')",
        r"__import__ is not an allowed "
        r"function \(column 1\)",
    ),
    "dunder-walk": (
        "().__class__.__bases__[0].__subclasses__()",
        r"only named functions can be called",
    ),
    "power-tower": ("9**9**9", r"exponent '9\*\*9' is too large"),
    "huge-literal": ("1e400*t", r"number 1e400 is too large"),
    "overflowing-number": (float("inf"), r"must be a finite number$"),
    "too-long": ("t+" * 300 + "t", r"expression of 601 characters; at most 500"),
    "too-deep": (
        "sin(" * 40 + "t" + ")" * 40,
        r"expression is nested more than 24 levels "
        r"deep",
    ),
    "unicode": ("t + π", r"character 'π' is not allowed"),
    "syntax": ("sin(t", r"invalid syntax"),
    "not-a-string": (["t"], r"must be an expression in t \(a string\) or a number"),
    "undefined-in-run": ("log(t - 1)", None),
}


@pytest.mark.parametrize(
    "expression, match", HOSTILE_EXPRESSIONS.values(), ids=HOSTILE_EXPRESSIONS.keys()
)
def test_hostile_expression_in_a_scenario_file(tmp_path, capsys, expression, match):
    marker = tmp_path / "pwned"
    if isinstance(expression, str):
        expression = expression.format(marker=marker)
    scenario = _write(
        tmp_path / "s.yaml",
        _scenario_text(target={"type": "trajectory", "x": expression, "y": "0"}),
    )
    out = tmp_path / "out"
    where = (r"target\.x = .*: " + match) if match else r"target: .*x\* = -?(nan|inf) at t = 0 s"
    start = time.perf_counter()
    _assert_refused(
        capsys,
        ["simulate", scenario, "--out", out],
        re.escape(str(scenario)) + ": " + where,
        out=out,
    )
    assert time.perf_counter() - start < 2.0 * HANG_GUARD
    assert not marker.exists()


def test_fuzzer_regression_constant_fractional_power_runs(tmp_path, capsys):
    scenario = _write(
        tmp_path / "s.yaml",
        _scenario_text(target={"type": "trajectory", "x": "(0.2862**-0.2969)*t", "y": "0.5*t"}),
    )
    status, _, err = _cli(capsys, "simulate", scenario, "--out", tmp_path / "out")
    assert status == 0, err
    _assert_finite_outputs(tmp_path / "out", "s", steps=200)


_UNARY = sorted(name for name, n in ex.FUNCTIONS.items() if n == 1)
_BINARY = sorted(name for name, n in ex.FUNCTIONS.items() if n == 2)
_GRAMMAR = st.recursive(
    st.one_of(
        st.sampled_from(["t", "pi", "e", "t", "1e400", "x", "__import__('os')"]),
        st.floats(-50, 50).map(lambda v: f"{v:.4g}"),
    ),
    lambda c: st.one_of(
        st.tuples(c, st.sampled_from(["+", "-", "*", "/", "**", "%"]), c).map(
            lambda v: f"({v[0]}{v[1]}{v[2]})"
        ),
        st.tuples(st.sampled_from(_UNARY + ["open"]), c).map(lambda v: f"{v[0]}({v[1]})"),
        st.tuples(st.sampled_from(_BINARY), c, c).map(lambda v: f"{v[0]}({v[1]}, {v[2]})"),
    ),
    max_leaves=8,
)


@settings(
    max_examples=E2E_EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(x=_GRAMMAR, y=_GRAMMAR, theta=st.one_of(st.none(), _GRAMMAR))
def test_fuzz_expressions_through_simulate(tmp_path_factory, x, y, theta):
    """Random expressions as a moving target: exit 0 with finite outputs, or exit 2 with one line
    naming the file and the target; never a crash, never NaN in a file."""
    tmp = tmp_path_factory.mktemp("expr")
    target = {"type": "trajectory", "x": x, "y": y, **({} if theta is None else {"theta": theta})}
    scenario = _write(tmp / "s.yaml", _scenario_text(target=target, integrator="exact"))
    out = tmp / "out"
    status, stdout, stderr = _run_quietly("simulate", scenario, "--out", out)
    if status == 0:
        _assert_finite_outputs(out, "s", steps=200)
    else:
        assert status == 2, stderr
        assert stderr.count("\n") == 1 and "Traceback" not in stderr, stderr
        assert re.match(
            re.escape(f"omnikin: error: {scenario}: ") + r"(target|the closed loop)", stderr
        ), stderr
        assert not out.exists()


def _run_quietly(*args):
    """main() with stdout/stderr captured (for hypothesis tests, which cannot use capsys)."""
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in args])
    return status, out.getvalue(), err.getvalue()


# =============================================================================== 3. numerics
@pytest.mark.parametrize(
    "changes, match",
    [
        (
            {"controller": {"type": "exponential", "gain": 200}},
            r"controller: the discrete closed loop of ExponentialController with dt = 0\.01 s diverges "
            r"\(spectral radius 1 >= 1; lambda\*dt must be < 2\): reduce the gains or dt$",
        ),
        (
            {"dt": 1.0, "duration": 12, "controller": {"type": "exponential", "gain": 2.5}},
            r"controller: the discrete closed loop of ExponentialController with dt = 1 s diverges",
        ),
        (
            {"controller": {"type": "pi", "kp": 0.8, "ki": 1000}},
            r"controller: the discrete closed loop of PIController with dt = 0\.01 s diverges .*the "
            r"eigenvalues of \[\[1 - kp\*dt, -ki\*dt\], \[dt, 1\]\] must lie inside the unit circle",
        ),
        ({"wheel_speed_limit": 0}, r"wheel_speed_limit = 0: must be > 0$"),
        (
            {"target": {"type": "trajectory", "x": "0", "y": "0"}},
            r"target: target x\* = '0', y\* = '0': the tangent heading theta\* = atan2\(y\*', x\*'\) "
            r"\(Eq\.48\) is undefined at t = 0 s: the trajectory stops there",
        ),
        (
            {"target": {"type": "trajectory", "x": "t*(t - 1)", "y": "0"}},
            r"target: .*the tangent heading .* is undefined at t = 0\.5 s: the trajectory stops",
        ),
        (
            {
                "duration": 8,
                "target": {"type": "trajectory", "x": "sign(t) - min(t, 6.378)", "y": "43.85"},
            },
            r"target: .*the tangent heading .* is undefined at t = 6\.378 s",
        ),
    ],
    ids=[
        "gain-times-dt-2",
        "dt-too-long",
        "pi-unstable",
        "zero-wheel-limit",
        "target-at-rest",
        "target-stops",
        "target-stops-later",
    ],
)
def test_numerically_impossible_runs_are_refused_before_the_run(tmp_path, capsys, changes, match):
    scenario = _write(tmp_path / "s.yaml", _scenario_text(**changes))
    start = time.perf_counter()
    tracemalloc.start()
    try:
        _assert_refused(
            capsys,
            ["simulate", scenario, "--out", tmp_path / "out"],
            re.escape(str(scenario)) + ": " + match,
            out=tmp_path / "out",
        )
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert time.perf_counter() - start < 3.0 * HANG_GUARD
    assert peak < 50e6  # a stopping trajectory once bisected 2**28 intervals (> 4 GB)


def test_a_trajectory_that_stops_after_the_run_still_runs(tmp_path, capsys):
    scenario = _write(
        tmp_path / "s.yaml",
        _scenario_text(
            duration=5, target={"type": "trajectory", "x": "sign(t) - min(t, 6.378)", "y": "1"}
        ),
    )
    status, _, err = _cli(capsys, "simulate", scenario, "--out", tmp_path / "out")
    assert status == 0, err
    _assert_finite_outputs(tmp_path / "out", "s", steps=500)


def test_divergence_during_the_run_writes_nothing(tmp_path, capsys):
    """λ·dt = 1.99 is stable for a still target, but not while the heading turns 1 rad per step
    (the exact integrator needs λ·dt < φ·cot(φ/2) ≈ 1.92): stopped mid-run, old results kept."""
    scenario = _write(
        tmp_path / "s.yaml",
        _scenario_text(
            controller={"type": "exponential", "gain": 199},
            integrator="exact",
            duration=20,
            target={"type": "trajectory", "x": "cos(t)", "y": "sin(t)", "theta": "100*t"},
        ),
    )
    out = tmp_path / "out"
    _write(out / "s.csv", "old\n")
    _assert_refused(
        capsys,
        ["simulate", scenario, "--out", out],
        r"the closed loop diverged at t = [0-9.]+ s: position error .* m .*: reduce "
        r"the gains or dt$",
        warning=r"ExponentialController: lambda\*dt = 1\.99 > 1",
    )
    assert sorted(p.name for p in out.iterdir()) == ["s.csv"]
    assert (out / "s.csv").read_text() == "old\n"


@pytest.mark.parametrize(
    "changes",
    [
        {"controller": {"type": "exponential", "gain": 199.9}, "integrator": "euler"},
        {"controller": {"type": "pi", "kp": 100, "ki": 2400}, "integrator": "euler"},
        {"wheel_speed_limit": 1e-9},
        {"motor_time_constant": 1e-9},
        {"motor_time_constant": 1e3, "integrator": "exact"},
        {"target": {"type": "static", "x": 1e6, "y": -1e6, "theta_deg": 1e6}},
        {"initial_pose": {"x": 1e9, "y": 1e9, "theta_deg": -1e6}},
    ],
    ids=[
        "gain-dt-just-under-2",
        "pi-near-the-edge",
        "tiny-wheel-limit",
        "tiny-motor-lag",
        "huge-motor-lag",
        "far-target",
        "far-start",
    ],
)
def test_edge_settings_give_finite_outputs_and_strict_json(tmp_path, capsys, changes):
    scenario = _write(tmp_path / "s.yaml", _scenario_text(**changes))
    status, _, err = _cli(capsys, "simulate", scenario, "--out", tmp_path)
    expected = (
        "omnikin: warning: ExponentialController: lambda*dt = 1.999 > 1"
        if changes.get("controller", {}).get("gain") == 199.9
        else None
    )
    assert status == 0 and (
        err == "" if expected is None else err.startswith(expected) and err.count("\n") == 1
    ), err
    doc = _assert_finite_outputs(tmp_path, "s", steps=200)
    assert doc["metrics"]["settling_time"] is None or math.isfinite(doc["metrics"]["settling_time"])


_SETTINGS = st.fixed_dictionaries(
    {
        "integrator": st.sampled_from(["exact", "euler"]),
        "dt": st.sampled_from([0.01, 0.05, 0.2, 0.5]),
        "controller": st.one_of(
            st.builds(lambda g: {"type": "exponential", "gain": g}, st.floats(1e-3, 1e3)),
            st.builds(
                lambda kp, ki, aw: {"type": "pi", "kp": kp, "ki": ki, "anti_windup": aw},
                st.floats(1e-3, 300),
                st.floats(0, 3e3),
                st.booleans(),
            ),
        ),
        "target": st.one_of(
            st.builds(
                lambda x, y, th: {"type": "static", "x": x, "y": y, "theta_deg": th},
                st.floats(-1e6, 1e6),
                st.floats(-1e6, 1e6),
                st.floats(-1e6, 1e6),
            ),
            st.sampled_from(
                [
                    {"type": "paper", "name": n, "formulas": f}
                    for n in ("three_omni", "four_mecanum", "six_omni")
                    for f in ("corrected", "printed")
                ]
            ),
        ),
    },
    optional={
        "wheel_speed_limit": st.floats(1e-6, 1e6),
        "motor_time_constant": st.floats(1e-6, 1e3),
    },
)


@settings(
    max_examples=E2E_EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(changes=_SETTINGS)
def test_fuzz_numerical_settings_through_simulate(tmp_path_factory, changes):
    """Random gains, steps, limits and lags: refused before or during the run (exit 2, one line),
    or finite outputs and strict JSON."""
    tmp = tmp_path_factory.mktemp("num")
    scenario = _write(tmp / "s.yaml", _scenario_text(**changes))
    out = tmp / "out"
    status, _, stderr = _run_quietly("simulate", scenario, "--out", out)
    if status == 0:
        steps = math.ceil(round(2 / changes["dt"], 9))
        _assert_finite_outputs(out, "s", steps=steps)
    else:
        assert status == 2, stderr
        # one error line, after at most the one warning that a gain*dt above 1 alternates
        lines = [
            ln
            for ln in stderr.splitlines()
            if not re.match(r"omnikin: warning: \w+Controller: (lambda|kp)\*dt", ln)
        ]
        assert len(lines) == 1 and len(stderr.splitlines()) <= 2, stderr
        assert "Traceback" not in stderr
        assert re.match(r"omnikin: error: .*(diverge|must be)", lines[0]), stderr
        assert not out.exists() or not any(out.iterdir())


# ------------------------------------------------------------------ near-singular robots
NEARLY_RADIAL = """\
name: nearly-radial
wheels:
  - {x: 0.3, y: 0, alpha_deg: 0.00001, beta_deg: 0, radius: 0.05}
  - {x: 0, y: 0.3, alpha_deg: 90, beta_deg: 0, radius: 0.05}
  - {x: -0.3, y: 0, alpha_deg: 180, beta_deg: 0, radius: 0.05}
"""
WARNING = (
    r"omnikin: warning: robot 'nearly-radial' is nearly singular: condition number of G is "
    r"3\.82e\+07 \(> 1e\+06\); small wheel-speed errors become large motion errors$"
)


def test_near_singular_robot_warns_in_the_library():
    wheels = [
        Wheel(0.3, 0.0, math.radians(1e-5), 0.0, 0.05),
        Wheel(0.0, 0.3, math.pi / 2, 0.0, 0.05),
        Wheel(-0.3, 0.0, math.pi, 0.0, 0.05),
    ]
    with pytest.warns(
        IllConditionedWarning,
        match=r"condition number of G is 3\.82e\+07 "
        r"\(> 1e\+06\)",
    ):
        robot = Robot(wheels, name="nearly-radial")
    assert robot.condition_number > CONDITION_WARNING_THRESHOLD


@pytest.mark.parametrize("as_json", [False, True], ids=["text", "json"])
def test_near_singular_robot_check_reports_and_warns_in_one_line(tmp_path, capsys, as_json):
    path = _write(tmp_path / "r.yaml", NEARLY_RADIAL)
    status, out, err = _cli(capsys, "check", path, *(["--json"] if as_json else []))
    assert status == 0
    assert len(err.splitlines()) == 1 and re.match(WARNING, err), err
    if as_json:
        rep = _strict_json(out)
        assert rep["condition_number"] == pytest.approx(3.81972e7, rel=1e-5)
    else:
        assert "condition number = 3.81972e+07" in out


def test_near_singular_robot_simulates_with_one_warning_line(tmp_path, capsys):
    _write(tmp_path / "r.yaml", NEARLY_RADIAL)
    scenario = _write(tmp_path / "s.yaml", _scenario_text(robot="r.yaml"))
    status, _, err = _cli(capsys, "simulate", scenario, "--out", tmp_path / "out")
    assert status == 0
    assert len(err.splitlines()) == 1 and re.match(WARNING, err), err
    _assert_finite_outputs(tmp_path / "out", "s", steps=200)


# ======================================================== internal bugs and --debug
def test_an_internal_bug_exits_1_with_a_short_line_and_the_debug_hint(
    tmp_path, capsys, monkeypatch
):
    def bug(self, progress=None):
        raise ZeroDivisionError("x" * 5000)

    monkeypatch.setattr(Scenario, "run", bug)
    status, out, err = _cli(capsys, "simulate", FIG07, "--out", tmp_path / "out")
    assert status == 1 and out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and len(lines[0]) < 300, err
    assert re.fullmatch(
        r"omnikin: internal error: ZeroDivisionError: x+\.\.\. \(rerun with "
        r"--debug for the traceback\)",
        lines[0],
    ), lines[0]
    with pytest.raises(ZeroDivisionError, match=r"^x+$"):
        main(["--debug", "simulate", str(FIG07), "--out", str(tmp_path / "out")])


def test_debug_shows_the_traceback_of_an_input_error(tmp_path):
    bad = _write(tmp_path / "bad.yaml", _alias_bomb())
    script = Path(sys.executable).parent / "omnikin"
    plain = subprocess.run(
        [str(script), "check", str(bad)], capture_output=True, text=True, timeout=60, check=False
    )
    assert plain.returncode == 2 and "Traceback" not in plain.stderr
    assert plain.stderr.count("\n") == 1
    debug = subprocess.run(
        [str(script), "--debug", "check", str(bad)],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert debug.returncode == 1
    assert "Traceback" in debug.stderr and "ConfigError" in debug.stderr


def test_warnings_outside_omnikin_stay_one_line(tmp_path, capsys, monkeypatch):
    def noisy(self, progress=None):
        warnings.warn("a\nmulti-line\n\x1b[2J warning", RuntimeWarning, stacklevel=2)
        raise ConfigError("stop here")

    monkeypatch.setattr(Scenario, "run", noisy)
    status, _, err = _cli(capsys, "simulate", FIG07, "--out", tmp_path / "out")
    assert status == 2
    assert err.splitlines() == [
        "omnikin: warning: a multi-line \\x1b[2J warning",
        "omnikin: error: stop here",
    ]
