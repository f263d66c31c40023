"""Issue 25, item 12: a study's fingerprint holds the content of every file it reads (scenario,
robot, recorded path), not their names; a resume after one of them changed is refused, naming
the file, and the cases run on the samples read when the study was loaded (a worker never reads
the file again)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from omnikin.cli import main
from omnikin.errors import ConfigError
from omnikin.study import load_study, open_store, run_study

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
GAINS = "[0.5, 1.0, 1.5, 2.0]"


@pytest.fixture
def study(tmp_path):
    """A study of four gains, one chunk each, over a scenario in a sub-folder that names its
    robot and a recorded lap relatively."""
    sub = tmp_path / "sub"
    sub.mkdir()
    shutil.copy(EXAMPLES / "robots" / "three_omni.yaml", sub / "robot.yaml")
    lines = (EXAMPLES / "paths" / "recorded_lap.csv").read_text().splitlines()[:41]
    (sub / "lap.csv").write_text("\n".join(lines) + "\n")
    (sub / "lap.yaml").write_text(
        "robot: robot.yaml\ncontroller: {type: exponential, gain: 2.0}\n"
        "target: {type: recorded, file: lap.csv}\ninitial_pose: {x: 0, y: 0, theta_deg: 0}\n"
        "duration: 1.5\ndt: 0.01\n"
    )
    spec = tmp_path / "s.yaml"
    spec.write_text(
        f"name: lap\nscenario: sub/lap.yaml\nparameters:\n"
        f"  controller.gain: {{grid: {GAINS}}}\nmetrics: [mean_error, final_error]\n"
        f"chunk_size: 1\n"
    )
    return spec


def _edit_lap(spec: Path) -> None:
    """Move the lap's second sample 1 cm sideways (same file name, same size)."""
    lap = spec.parent / "sub" / "lap.csv"
    lines = lap.read_text().splitlines()
    t, x, y, th = lines[2].split(",")
    lines[2] = ",".join([t, x, f"{float(y) + 0.01:.6f}", th])
    lap.write_text("\n".join(lines) + "\n")


def _run(args, capsys):
    status = main([str(a) for a in args])
    return status, capsys.readouterr()


def test_a_changed_recorded_path_is_refused_on_resume_by_name(study, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(study.parent / "sub")  # where the scenario's names point, too
    out = tmp_path / "o"
    args = ["study", study, "--out", out, "--in-process", "--no-plot", "--format", "csv"]
    status, _ = _run(args, capsys)
    assert status == 0
    full = (out / "results.csv").read_text()
    chunks = sorted((out / "chunks").iterdir())
    assert len(chunks) == 4
    for p in chunks[2:]:  # killed after two chunks
        p.unlink()
    (out / "results.csv").unlink()
    saved = {p.name: p.read_bytes() for p in (out / "chunks").iterdir()}
    manifest = (out / "manifest.json").read_bytes()

    _edit_lap(study)
    status, cap = _run(args, capsys)
    assert status == 2
    assert cap.err == (
        f"omnikin: error: --out {out}: sub/lap.csv changed since this folder's "
        f"results were computed (this study reads it): resuming would mix "
        f"results of the old and the new file; restore the file, or use another "
        f"--out folder\n"
    )
    assert {p.name: p.read_bytes() for p in (out / "chunks").iterdir()} == saved
    assert (out / "manifest.json").read_bytes() == manifest
    assert not (out / "results.csv").exists()

    # in a new folder the edited study runs, and its rows differ from the old ones
    status, _ = _run(
        ["study", study, "--out", tmp_path / "new", "--in-process", "--no-plot", "--format", "csv"],
        capsys,
    )
    assert status == 0
    assert (tmp_path / "new" / "results.csv").read_text() != full


def test_a_changed_robot_file_is_refused_on_resume(study, tmp_path, capsys):
    out = tmp_path / "o"
    args = ["study", study, "--out", out, "--in-process", "--no-plot", "--format", "csv"]
    assert _run(args, capsys)[0] == 0
    robot = study.parent / "sub" / "robot.yaml"
    robot.write_text(robot.read_text().replace("radius: 0.05", "radius: 0.06"))
    assert "0.06" in robot.read_text()
    status, cap = _run(args, capsys)
    assert status == 2 and "sub/robot.yaml changed since this folder's results" in cap.err


def test_the_fingerprint_is_of_the_content_not_the_names(study, tmp_path):
    first = load_study(study)
    names = [Path(name).name for name, _ in first.inputs]
    assert names == ["lap.yaml", "robot.yaml", "lap.csv"]
    assert all(len(digest) == 64 for _, digest in first.inputs)

    moved = tmp_path / "elsewhere"
    shutil.copytree(tmp_path, moved, ignore=shutil.ignore_patterns("elsewhere"))
    assert load_study(moved / "s.yaml").fingerprint == first.fingerprint  # same bytes

    _edit_lap(moved / "s.yaml")
    edited = load_study(moved / "s.yaml")
    assert edited.fingerprint != first.fingerprint
    changed = [a for a, b in zip(first.inputs, edited.inputs) if a[1] != b[1]]
    assert [Path(n).name for n, _ in changed] == ["lap.csv"]

    with pytest.raises(ConfigError, match=r"lap\.csv changed since this folder's results"):
        open_store(tmp_path / "o", first, "csv")  # begun by the first
        open_store(tmp_path / "o", edited, "csv", create=False)
    manifest = json.loads((tmp_path / "o" / "manifest.json").read_text())
    assert [e["sha256"] for e in manifest["inputs"]] == [d for _, d in first.inputs]


def test_cases_run_on_the_samples_read_when_the_study_was_loaded(study, tmp_path, monkeypatch):
    """Run from another folder (the scenario's relative names still resolve) and with the
    recorded file edited after loading: the workers use what the study read and
    fingerprinted."""
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    spec = load_study(study)
    reference = run_study(spec, tmp_path / "a", fmt="csv").table
    _edit_lap(study)
    after = run_study(spec, tmp_path / "b", fmt="csv").table
    assert list(reference["status"]) == ["ok"] * 4
    for k in ("mean_error", "final_error"):
        np.testing.assert_array_equal(after[k], reference[k])
    edited = run_study(load_study(study), tmp_path / "c", fmt="csv").table
    assert not np.array_equal(edited["mean_error"], reference["mean_error"])
