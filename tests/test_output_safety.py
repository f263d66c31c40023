"""Issue 25, items 10 and 11: an output never overwrites an input, and a closed stdout never
skips the work.

Class 10: every command that writes files checks every output path against every file it read
(the files named on the command line and those named inside them: a scenario's robot file, a
recorded target's CSV, a study's scenario), by resolved name and by inode (hard links, symbolic
links, ``./x``), before any work: exit 2, one line naming both paths, nothing written, the input
unchanged.  Class 11: with the reader of stdout gone before the command prints anything, the
command still does all its work (files written) and exits with its own status.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from omnikin.cli import main
from omnikin.errors import ConfigError
from omnikin.files import atomic_write_text, read_yaml, recording_reads

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
EXAMPLES = ROOT / "examples"
DATA = ROOT / "tests" / "data"
DEMO_JOINTS = (
    "front_left_wheel_joint,rear_left_wheel_joint,rear_right_wheel_joint,front_right_wheel_joint"
)


def _digests(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` (links as themselves) → SHA-256 of its bytes."""
    out = {}
    for p in sorted(folder.rglob("*")):
        if p.is_symlink():
            out[str(p.relative_to(folder))] = "-> " + os.readlink(p)
        elif p.is_file():
            out[str(p.relative_to(folder))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


@pytest.fixture
def work(tmp_path, monkeypatch):
    """A folder with a robot file, a ros2 parameter file, a URDF, a recorded lap and a
    scenario that names the robot and the lap (relative names); the test runs inside it."""
    shutil.copy(EXAMPLES / "robots" / "three_omni.yaml", tmp_path / "robot.yaml")
    shutil.copy(EXAMPLES / "robots" / "four_mecanum.yaml", tmp_path / "R.yaml")
    shutil.copy(DATA / "ros2" / "omni_wheel_drive_controller.yaml", tmp_path / "P.yaml")
    shutil.copy(DATA / "urdf" / "mecanum_demo.urdf", tmp_path / "U.urdf")
    lines = (EXAMPLES / "paths" / "recorded_lap.csv").read_text().splitlines()[:41]
    (tmp_path / "lap.csv").write_text("\n".join(lines) + "\n")  # 2 s of the lap
    (tmp_path / "lap.yaml").write_text(
        "robot: robot.yaml\ncontroller: {type: exponential, gain: 2.0}\n"
        "target: {type: recorded, file: lap.csv}\ninitial_pose: {x: 0, y: 0, theta_deg: 0}\n"
        "duration: 1.5\ndt: 0.01\n"
    )
    (tmp_path / "run.csv").write_text(
        "t,x,y,theta,x_ref,y_ref,theta_ref,e_x,e_y,e_theta,u_1\n"
        "0,0,0,0,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0,0,0,0,0\n"
    )
    (tmp_path / "sub").mkdir()
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _link(kind: str, target: str, name: str) -> None:
    if kind == "hard":
        os.link(target, name)
    elif kind == "soft":
        os.symlink(target, name)


_NEEDS_MUJOCO = pytest.mark.skipif(
    importlib.util.find_spec("mujoco") is None,
    reason="omnikin physics needs MuJoCo (omnikin[physics])",
)

#: (id, links to make: (kind, existing input, new name), argv, output named, input named)
CLASH = [
    (
        "export-wpilib-same-name",
        [],
        ["export", "wpilib", "R.yaml", "--out", "R.yaml"],
        "R.yaml",
        "R.yaml",
    ),
    (
        "export-wpilib-hard-link",
        [("hard", "R.yaml", "h.json")],
        ["export", "wpilib", "R.yaml", "--out", "h.json"],
        "h.json",
        "R.yaml",
    ),
    (
        "export-ros2-dot-slash",
        [],
        ["export", "ros2", "R.yaml", "--out", "./R.yaml"],
        "R.yaml",
        "R.yaml",
    ),
    (
        "export-ros2-symlink",
        [("soft", "R.yaml", "s.yaml")],
        ["export", "ros2", "R.yaml", "--out", "s.yaml"],
        "s.yaml",
        "R.yaml",
    ),
    ("import-ros2-same-name", [], ["import-ros2", "P.yaml", "--out", "P.yaml"], "P.yaml", "P.yaml"),
    (
        "import-ros2-hard-link",
        [("hard", "P.yaml", "sub/robot.yaml")],
        ["import-ros2", "P.yaml", "--out", "sub/robot.yaml"],
        "robot.yaml",
        "P.yaml",
    ),
    (
        "import-urdf-symlink",
        [("soft", "../U.urdf", "sub/u.yaml")],
        ["import-urdf", "U.urdf", "--wheels", DEMO_JOINTS, "--mecanum", "--out", "sub/u.yaml"],
        "u.yaml",
        "U.urdf",
    ),
    ("simulate-recorded-csv", [], ["simulate", "lap.yaml", "--out", "."], "lap.csv", "lap.csv"),
    (
        "simulate-robot-hard-link",
        [("hard", "robot.yaml", "sub/lap.csv")],
        ["simulate", "lap.yaml", "--out", "sub"],
        "lap.csv",
        "robot.yaml",
    ),
    (
        "simulate-log-symlink",
        [("soft", "../lap.csv", "sub/run.mcap")],
        ["simulate", "lap.yaml", "--out", "sub", "--log", "sub/run.mcap"],
        "run.mcap",
        "lap.csv",
    ),
    (
        "compare-recorded-hard-link",
        [("hard", "lap.csv", "sub/lap.compare.csv")],
        ["compare", "lap.yaml", "--out", "sub", "--no-figure", "--controllers", "model"],
        "lap.compare.csv",
        "lap.csv",
    ),
    (
        "sweep-robot-hard-link",
        [("hard", "robot.yaml", "sub/lap.sweep.csv")],
        ["sweep", "lap.yaml", "--lambda", "1:2:2", "--out", "sub", "--no-plot"],
        "lap.sweep.csv",
        "robot.yaml",
    ),
    (
        "animate-recorded-symlink",
        [("soft", "../lap.csv", "sub/a.gif")],
        ["animate", "lap.yaml", "--out", "sub/a.gif"],
        "a.gif",
        "lap.csv",
    ),
    (
        "check-draw-symlink",
        [("soft", "../R.yaml", "sub/r.png")],
        ["check", "R.yaml", "--out", "sub/r.png"],
        "r.png",
        "R.yaml",
    ),
    (
        "limits-json-hard-link",
        [("hard", "R.yaml", "sub/l.json")],
        ["limits", "R.yaml", "--wheel-speed-limit", "60", "--json", "sub/l.json"],
        "l.json",
        "R.yaml",
    ),
    (
        "limits-figure-symlink",
        [("soft", "../R.yaml", "sub/l.png")],
        ["limits", "R.yaml", "--wheel-speed-limit", "60", "--out", "sub/l.png"],
        "l.png",
        "R.yaml",
    ),
    (
        "plot-symlink",
        [("soft", "../run.csv", "sub/p.png")],
        ["plot", "run.csv", "--out", "sub/p.png"],
        "p.png",
        "run.csv",
    ),
    (
        "physics-json-hard-link",
        [("hard", "R.yaml", "sub/ph.json")],
        ["physics", "R.yaml", "--json", "sub/ph.json"],
        "ph.json",
        "R.yaml",
    ),
    (
        "physics-figure-hard-link",
        [("hard", "R.yaml", "sub/R_physics_moving.png")],
        ["physics", "R.yaml", "--out", "sub"],
        "R_physics_moving.png",
        "R.yaml",
    ),
]


def _case(c):
    return pytest.param(*c[1:], id=c[0], marks=_NEEDS_MUJOCO if "physics" in c[0] else ())


@pytest.mark.parametrize("links, argv, output, source", [_case(c) for c in CLASH])
def test_an_output_never_overwrites_an_input(work, capsys, links, argv, output, source):
    for kind, target, name in links:
        _link(kind, target, name)
    before = _digests(work)
    assert main(argv) == 2
    captured = capsys.readouterr()
    err = [ln for ln in captured.err.splitlines() if not ln.startswith("omnikin: warning: ")]
    assert len(err) == 1 and "Traceback" not in captured.err, captured.err
    assert re.search(
        rf"omnikin: error: --\w+ \S*{re.escape(output)}: would overwrite the "
        rf"input \S*{re.escape(source)}: choose another --\w+$",
        err[0],
    ), err[0]
    assert _digests(work) == before  # nothing written, nothing replaced
    assert "wrote" not in captured.out


def test_a_study_never_writes_over_a_file_it_read(work, capsys):
    """A study's scenario file named like one of the study's outputs, in its --out folder."""
    (work / "o").mkdir()
    shutil.copy(work / "lap.yaml", work / "o" / "summary.md")
    for name in ("robot.yaml", "lap.csv"):
        shutil.copy(work / name, work / "o" / name)
    (work / "o" / "s.yaml").write_text(
        "scenario: summary.md\nparameters:\n  controller.gain: {grid: [1.0, 2.0]}\n"
    )
    before = _digests(work)
    assert main(["study", "o/s.yaml", "--out", "o", "--in-process", "--no-plot"]) == 2
    err = capsys.readouterr().err
    assert re.fullmatch(
        r"omnikin: error: --out \S*summary\.md: would overwrite the input "
        r"\S*summary\.md: choose another --out\n",
        err,
    ), err
    assert _digests(work) == before


def test_a_study_never_writes_chunks_where_an_input_lies(work, capsys):
    spec = work / "s.yaml"
    spec.write_text("scenario: lap.yaml\nparameters:\n  controller.gain: {grid: [1.0, 2.0]}\n")
    assert main(["study", str(spec), "--out", "o", "--in-process", "--no-plot"]) == 0
    capsys.readouterr()
    (work / "lap.yaml").write_text(
        (work / "lap.yaml").read_text().replace("file: lap.csv", "file: o/chunks/lap.csv")
    )
    shutil.copy(work / "lap.csv", work / "o" / "chunks" / "lap.csv")
    spec.write_text(spec.read_text().replace("[1.0, 2.0]", "[1.0, 3.0]"))
    shutil.rmtree(work / "o2", ignore_errors=True)
    before = _digests(work)
    assert main(["study", str(spec), "--out", "o", "--in-process", "--no-plot"]) == 2
    err = capsys.readouterr().err
    assert re.fullmatch(
        r"omnikin: error: --out \S*chunks: holds the input \S*lap\.csv, which "
        r"the command could overwrite: choose another --out\n",
        err,
    ), err
    assert _digests(work) == before


def test_every_atomic_write_refuses_a_file_read_in_the_block(tmp_path):
    """The backstop behind the CLI's checks: inside recording_reads no atomic writer replaces
    a file that was read, by any of its names."""
    src = tmp_path / "r.yaml"
    src.write_text("a: 1\n")
    os.link(src, tmp_path / "hard.yaml")
    os.symlink(src, tmp_path / "soft.yaml")
    with recording_reads() as log:
        assert read_yaml(src) == {"a": 1}
        for name in ("r.yaml", "hard.yaml", "soft.yaml"):
            with pytest.raises(
                ConfigError,
                match=rf"{name}: would overwrite an input of this "
                rf"command \(.*r\.yaml\)",
            ):
                atomic_write_text(tmp_path / name, "a: 2\n")
        atomic_write_text(tmp_path / "other.yaml", "a: 3\n")  # anything else: written
    assert [f.path for f in log.files] == [str(src)]
    assert log.files[0].sha256 == hashlib.sha256(b"a: 1\n").hexdigest()
    assert src.read_text() == "a: 1\n"
    atomic_write_text(src, "a: 4\n")  # outside the block: an ordinary write
    assert src.read_text() == "a: 4\n"


# ------------------------------------------------------------ class 11: a closed stdout
def _closed_stdout(args, cwd):
    """Run ``python -m omnikin ARGS`` whose stdout is a pipe whose reader has gone."""
    r, w = os.pipe()
    os.close(r)
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "omnikin", *map(str, args)],
            stdout=w,
            stderr=subprocess.PIPE,
            cwd=cwd,
            timeout=300,
            check=False,
            env={**os.environ, "PYTHONPATH": str(SRC), "MPLBACKEND": "Agg"},
        )
    finally:
        os.close(w)
    return proc.returncode, proc.stderr.decode()


CLOSED = [
    (
        "study",
        ["study", "s.yaml", "--out", "o", "--in-process", "--no-plot"],
        ["o/manifest.json", "o/summary.json", "o/summary.md"],
    ),
    (
        "import-urdf",
        ["import-urdf", "U.urdf", "--wheels", DEMO_JOINTS, "--mecanum", "--out", "u.yaml"],
        ["u.yaml"],
    ),
    ("import-ros2", ["import-ros2", "P.yaml", "--out", "p.yaml"], ["p.yaml"]),
    ("simulate", ["simulate", "lap.yaml", "--out", "o"], ["o/lap.csv", "o/lap.metrics.json"]),
    ("export-ros2", ["export", "ros2", "R.yaml", "--out", "x.yaml"], ["x.yaml"]),
    ("export-wpilib", ["export", "wpilib", "R.yaml", "--out", "x.json"], ["x.json"]),
    (
        "compare",
        ["compare", "lap.yaml", "--out", "o", "--controllers", "model,pi", "--no-figure"],
        ["o/lap.compare.csv", "o/lap.compare.json"],
    ),
]


@pytest.mark.parametrize("args, written", [c[1:] for c in CLOSED], ids=[c[0] for c in CLOSED])
def test_a_closed_stdout_never_skips_the_work(work, args, written):
    (work / "s.yaml").write_text(
        "scenario: lap.yaml\nparameters:\n  controller.gain: {grid: [1.0, 2.0]}\n"
    )
    status, err = _closed_stdout(args, work)
    assert status == 0, err
    assert "Traceback" not in err and "error" not in err, err
    for name in written:
        assert (work / name).is_file() and (work / name).stat().st_size > 0, name
    if args[0] == "study":
        assert len(list((work / "o" / "chunks").iterdir())) == 1
        assert any((work / "o").glob("results.*"))


def test_a_closed_stdout_keeps_a_failure_a_failure(work):
    """Work that cannot be done still exits 2 with its one line on stderr."""
    (work / "bad.yaml").write_text("wheels: 3\n")
    status, err = _closed_stdout(["export", "ros2", "bad.yaml", "--out", "x.yaml"], work)
    assert status == 2 and err.startswith("omnikin: error: bad.yaml: "), err
    assert not (work / "x.yaml").exists()
