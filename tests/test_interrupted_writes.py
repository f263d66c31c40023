"""Interrupted writes: every file the CLI writes goes to a dot-prefixed temporary name in its
folder and is renamed into place, so an existing output is old or new, never half-written —
also when ``omnikin simulate`` is killed with SIGKILL mid-run or mid-write.

What a kill can leave behind: SIGKILL runs no clean-up, so a run killed between creating its
temporary file and renaming it leaves that file (``.<output>.<random>.<suffix>``, e.g.
``.long.csv.k2j4x9_a.csv``).  It is never taken for an output (outputs are named exactly; the
temporary names are hidden and random), the next run creates its own and succeeds, and the stale
file stays until someone deletes it (omnikin never deletes files it did not create in the same
run).  An exception — disk full, a failing writer — removes the temporary file and keeps the old
output.  Each file is atomic on its own: a run killed between the CSV and the JSON leaves the new
CSV beside the old JSON.
"""

from __future__ import annotations

import gc
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from omnikin.cli import main
from omnikin.simulation import csv_header

SCRIPT = Path(sys.executable).parent / "omnikin"
ROOT = Path(__file__).resolve().parents[1]
FIG07 = ROOT / "examples" / "scenarios" / "fig07_three_omni_static_model.yaml"

#: A run long enough for an 11 MB CSV (40 000 samples × 14 columns) and about a second of work.
LONG = {
    "robot": {"preset": "four_mecanum"},
    "controller": {"type": "exponential", "gain": 0.8},
    "target": {
        "type": "trajectory",
        "x": "1.2 + 0.7*sin(2*pi*t/10)",
        "y": "0.9 + 0.7*sin(4*pi*t/10)",
    },
    "initial_pose": {"x": 0.0, "y": 0.0},
    "duration": 40,
    "dt": 0.001,
}
NEW_STEPS = 40_000
OLD_STEPS = 10_000
OUTPUTS = ("long.csv", "long.metrics.json")
#: Kills at random moments, and kills triggered by what the run has written so far.
RANDOM_KILLS = 8
TEMP_FILE_KILLS = 4
AFTER_CSV_KILLS = 2
SEED = 20261213


def _strict_json(text: str):
    def refuse(token):
        raise ValueError(f"non-standard JSON token {token}")

    return json.loads(text, parse_constant=refuse)


def _scenario(folder: Path, **changes) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "long.yaml"
    path.write_text(yaml.safe_dump({**LONG, **changes}, sort_keys=False))
    return path


def _simulate(scenario: Path, out: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [str(SCRIPT), "simulate", str(scenario), "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )


def _hidden(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir() if p.name.startswith("."))


def _visible(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir() if not p.name.startswith("."))


@pytest.fixture(scope="module")
def references(tmp_path_factory):
    """Complete outputs of the new (40 000 steps) and the old (10 000 steps) run, and the wall
    time of a new run."""
    base = tmp_path_factory.mktemp("kill")
    new = _scenario(base / "new")
    old = _scenario(base / "old", duration=LONG["duration"] * OLD_STEPS / NEW_STEPS)
    refs = {}
    for label, scenario in (("new", new), ("old", old)):
        out = base / f"ref_{label}"
        start = time.perf_counter()
        proc = _simulate(scenario, out)
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
        refs[f"{label}_seconds"] = time.perf_counter() - start
        refs[label] = {name: (out / name).read_bytes() for name in OUTPUTS}
        assert _visible(out) == sorted(OUTPUTS) and _hidden(out) == []
    # the new outputs are complete: the right header and row count, strict JSON
    new_csv = refs["new"]["long.csv"].decode()
    assert new_csv.splitlines()[0] == ",".join(csv_header(4))
    data = np.loadtxt(new_csv.splitlines()[1:], delimiter=",")
    assert data.shape == (NEW_STEPS, 14) and np.all(np.isfinite(data))
    assert _strict_json(refs["new"]["long.metrics.json"].decode())["scenario"]["duration"] == 40
    assert refs["old"]["long.csv"].count(b"\n") == OLD_STEPS + 1
    refs.update(base=base, new_scenario=new)
    return refs


def _kill_once(refs, out: Path, *, at: float | None = None, when=None) -> dict:
    """Reset ``out`` to the old outputs, start the new run and SIGKILL it ``at`` seconds after
    the start, or as soon as ``when(out)`` is true; return what was found afterwards."""
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    for name, data in refs["old"].items():
        (out / name).write_bytes(data)
    old_csv_inode = (out / "long.csv").stat().st_ino
    proc = _simulate(refs["new_scenario"], out)
    start = time.perf_counter()
    deadline = start + (at if at is not None else 60.0)
    while proc.poll() is None and time.perf_counter() < deadline:
        if when is not None and when(out, old_csv_inode):
            break
        time.sleep(0.0005)
    killed = proc.poll() is None
    if killed:
        os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=60)
    proc.stderr.close()
    state = {
        "killed": killed,
        "after": time.perf_counter() - start,
        "returncode": proc.returncode,
        "hidden": _hidden(out),
        "visible": _visible(out),
    }
    for name in OUTPUTS:
        data = (out / name).read_bytes()
        state[name] = (
            "old"
            if data == refs["old"][name]
            else "new"
            if data == refs["new"][name]
            else "CORRUPT"
        )
    return state


def _temp_file_exists(out: Path, _inode) -> bool:
    return any(p.name.startswith(".long.csv.") for p in out.iterdir())


def _csv_replaced(out: Path, inode) -> bool:
    try:
        return (out / "long.csv").stat().st_ino != inode
    except FileNotFoundError:  # not possible with os.replace; counted as a failure below
        return True


def test_sigkill_at_random_moments_leaves_old_or_complete_outputs(references, tmp_path):
    rng = random.Random(SEED)
    span = references["new_seconds"] * 1.1
    plans = (
        [{"at": rng.uniform(0.05, span)} for _ in range(RANDOM_KILLS)]
        + [{"when": _temp_file_exists} for _ in range(TEMP_FILE_KILLS)]
        + [{"when": _csv_replaced} for _ in range(AFTER_CSV_KILLS)]
    )
    outcomes = []
    for plan in plans:
        state = _kill_once(references, tmp_path / "out", **plan)
        outcomes.append(state)
        # every output is the old file, byte for byte, or the complete new one
        assert state["long.csv"] in ("old", "new"), state
        assert state["long.metrics.json"] in ("old", "new"), state
        assert state["visible"] == sorted(OUTPUTS), state
        # what may be left is a hidden temporary file of one of the outputs, nothing else
        assert all(
            re.fullmatch(r"\.long\.(csv|metrics\.json)\.[A-Za-z0-9_]+\.(csv|json)", name)
            for name in state["hidden"]
        ), state
        if not state["killed"]:
            assert state["returncode"] == 0 and state["long.csv"] == "new", state
        # both are written before either is renamed, the CSV first: a new JSON beside an old
        # CSV cannot happen
        assert not (state["long.csv"] == "old" and state["long.metrics.json"] == "new"), state
    phases = [
        (
            "finished before the kill"
            if not s["killed"]
            else "before the write"
            if s["long.csv"] == "old" and not s["hidden"]
            else "during the CSV write"
            if s["long.csv"] == "old"
            else "between or during the JSON write"
            if s["long.metrics.json"] == "old"
            else "after the writes"
        )
        for s in outcomes
    ]
    summary = ", ".join(f"{p} ({s['after']:.2f} s)" for p, s in zip(phases, outcomes))
    print(f"\n{len(outcomes)} SIGKILLs: {summary}")
    assert "before the write" in phases, summary
    assert "during the CSV write" in phases, summary  # the temporary file was caught
    # the pair is renamed only once both are written, so a kill lands between the two renames
    # only by chance (a window of microseconds): the kills after the CSV's rename see either
    assert set(phases[-AFTER_CSV_KILLS:]) <= {
        "between or during the JSON write",
        "after the writes",
        "finished before the kill",
    }, summary


def test_the_run_after_a_kill_succeeds_and_ignores_the_stale_temporary_file(references, tmp_path):
    out = tmp_path / "out"
    state = _kill_once(references, out, when=_temp_file_exists)
    assert state["killed"] and state["long.csv"] == "old"
    stale = state["hidden"]  # the pair's temporary files: the CSV's, maybe the JSON's too
    assert 1 <= len(stale) <= 2 and any(s.startswith(".long.csv.") for s in stale), state
    stale_bytes = (out / stale[0]).read_bytes()

    proc = _simulate(references["new_scenario"], out)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    for name in OUTPUTS:
        assert (out / name).read_bytes() == references["new"][name]
    assert _visible(out) == sorted(OUTPUTS)
    # the killed run's temporary file is still there, untouched, and nothing else was added
    assert _hidden(out) == stale and (out / stale[0]).read_bytes() == stale_bytes  # untouched
    # and the outputs are what the next command reads
    png = tmp_path / "long.png"
    status = main(["plot", str(out / "long.csv"), "--out", str(png)])
    assert status == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ------------------------------------------------------- exceptions in the middle of a write
def _renames(monkeypatch) -> list[tuple[Path, Path]]:
    """Record every os.replace (the only way atomic_path puts a file in place)."""
    calls: list[tuple[Path, Path]] = []
    real = os.replace

    def spy(src, dst, *args, **kwargs):
        real(src, dst, *args, **kwargs)
        calls.append((Path(src), Path(dst)))

    monkeypatch.setattr(os, "replace", spy)
    return calls


def _assert_renamed_into_place(calls, out: Path, names):
    for name in names:
        srcs = [src for src, dst in calls if dst == out / name]
        assert len(srcs) == 1, f"{name} was not renamed into place: {calls}"
        src = srcs[0]
        assert src.parent == out and src.name.startswith(f".{name}.") and not src.exists()


def _fail_writing(monkeypatch, fragment: str):
    """Make ``Path.write_bytes`` write half of the data and then fail (disk full) for the
    temporary file whose name contains ``fragment``."""
    real = Path.write_bytes

    def half(self, data):
        if fragment in self.name:
            real(self, data[: len(data) // 2])
            raise OSError(28, "No space left on device", str(self))
        return real(self, data)

    monkeypatch.setattr(Path, "write_bytes", half)


def _old_outputs(out: Path, names) -> dict[str, bytes]:
    out.mkdir(parents=True, exist_ok=True)
    old = {}
    for name in names:
        old[name] = f"old {name}\n".encode()
        (out / name).write_bytes(old[name])
    return old


def _assert_disk_full(capsys, status, *, progress: str | None = None):
    """Exit 2 and one error line (after the command's own progress lines, if any)."""
    err = capsys.readouterr().err
    assert status == 2, err
    lines = err.splitlines()
    if progress is not None:
        assert all(re.match(progress, line) for line in lines[:-1]), err
        lines = lines[-1:]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert re.fullmatch(r"omnikin: error: .*: No space left on device", lines[0]), err


STEM = "fig07_three_omni_static_model"


def test_simulate_writes_by_rename(tmp_path, monkeypatch, capsys):
    calls = _renames(monkeypatch)
    assert main(["simulate", str(FIG07), "--out", str(tmp_path)]) == 0
    names = [f"{STEM}.csv", f"{STEM}.metrics.json"]
    _assert_renamed_into_place(calls, tmp_path, names)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names)


@pytest.mark.parametrize(
    "failing, expect_csv",
    [(".csv.", "old"), (".metrics.json.", "old")],
    ids=["csv-write-fails", "json-write-fails"],
)
def test_simulate_disk_full_mid_write_keeps_the_old_file(
    tmp_path, monkeypatch, capsys, failing, expect_csv
):
    """The CSV and the JSON are one pair: a failure writing either keeps both old files."""
    names = [f"{STEM}.csv", f"{STEM}.metrics.json"]
    old = _old_outputs(tmp_path, names)
    if failing == ".csv.":  # the CSV is streamed: fail after its first chunk is written
        from omnikin.simulation import result as result_module

        real = result_module.format_rows
        calls = []

        def half(table):
            calls.append(1)
            if len(calls) > 1:
                raise OSError(28, "No space left on device")
            return real(table)

        monkeypatch.setattr(result_module, "CSV_CHUNK_VALUES", 1300)
        monkeypatch.setattr(result_module, "format_rows", half)
    else:
        _fail_writing(monkeypatch, f"{STEM}{failing}")
    _assert_disk_full(capsys, main(["simulate", str(FIG07), "--out", str(tmp_path)]))
    assert (tmp_path / names[1]).read_bytes() == old[names[1]]  # never half-written
    csv = (tmp_path / names[0]).read_bytes()
    assert (csv == old[names[0]]) == (expect_csv == "old")
    if expect_csv == "new":
        assert csv.count(b"\n") == 1201  # complete
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names)  # no temporary file left


@pytest.fixture()
def result_csv(tmp_path):
    assert main(["simulate", str(FIG07), "--out", str(tmp_path / "run")]) == 0
    return tmp_path / "run" / f"{STEM}.csv"


def _partial_writer(monkeypatch, cls, method: str, magic: bytes):
    """Replace a matplotlib writer by one that writes a few bytes to its path and then fails."""

    def broken(self, path, *args, **kwargs):
        Path(path).write_bytes(magic)
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(cls, method, broken)


def test_plot_writes_by_rename_and_keeps_the_old_png(tmp_path, monkeypatch, capsys, result_csv):
    from matplotlib.figure import Figure

    out = tmp_path / "figs"
    calls = _renames(monkeypatch)
    assert main(["plot", str(result_csv), "--out", str(out / "run.png")]) == 0
    _assert_renamed_into_place(calls, out, ["run.png"])
    good = (out / "run.png").read_bytes()
    assert good[:8] == b"\x89PNG\r\n\x1a\n"
    _partial_writer(monkeypatch, Figure, "savefig", b"\x89PNG\r\n\x1a\nhalf")
    _assert_disk_full(capsys, main(["plot", str(result_csv), "--out", str(out / "run.png")]))
    assert (out / "run.png").read_bytes() == good
    assert sorted(p.name for p in out.iterdir()) == ["run.png"]


def test_animate_writes_by_rename_and_keeps_the_old_gif(tmp_path, monkeypatch, capsys):
    from PIL.Image import Image

    scenario = tmp_path / "short.yaml"
    scenario.write_text(
        yaml.safe_dump(
            {**LONG, "duration": 1, "dt": 0.05, "target": {"type": "static", "x": 1, "y": 1}}
        )
    )
    out = tmp_path / "anim"
    calls = _renames(monkeypatch)
    args = ["animate", str(scenario), "--out", str(out / "run.gif"), "--max-frames", "3"]
    assert main(args) == 0
    _assert_renamed_into_place(calls, out, ["run.gif"])
    good = (out / "run.gif").read_bytes()
    assert good[:6] == b"GIF89a"
    _partial_writer(monkeypatch, Image, "save", b"GIF89a-half")
    _assert_disk_full(capsys, main(args))
    with warnings.catch_warnings():  # the stand-in writer never drew: matplotlib's complaint
        warnings.simplefilter("ignore")
        gc.collect()
    assert (out / "run.gif").read_bytes() == good
    assert sorted(p.name for p in out.iterdir()) == ["run.gif"]


def test_reproduce_writes_by_rename_and_keeps_the_old_report(tmp_path, monkeypatch, capsys):
    """One run: the figures and report.md go in by rename; report.json (the last file) fails
    half-way and the old one stays."""
    old = _old_outputs(tmp_path, ["report.md", "report.json", "fig07.png"])
    calls = _renames(monkeypatch)
    _fail_writing(monkeypatch, ".report.json.")
    _assert_disk_full(
        capsys, main(["reproduce", "--out", str(tmp_path)]), progress=r"simulated fig\d\d: "
    )
    figures = [f"fig{n:02d}.png" for n in range(7, 13)] + ["fig11_literal.png"]
    _assert_renamed_into_place(calls, tmp_path, figures + ["report.md"])
    assert (tmp_path / "report.json").read_bytes() == old["report.json"]
    assert (tmp_path / "report.md").read_bytes() != old["report.md"]
    assert (tmp_path / "fig07.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        figures + ["report.md", "report.json"]
    )
