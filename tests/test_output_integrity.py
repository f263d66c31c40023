"""Outputs are never destroyed or mismatched: no overwriting of inputs, no colliding names, pairs
written atomically, signals clean up temporaries (docs/hardening.md, second round, class 6)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
import yaml
from hostile_cli import (
    SHORT_SCENARIO,
    SRC,
    refused,
    scenario_file,
)

from omnikin.files import atomic_paths


# ------------------------------------------------------------ class 6: outputs
def test_simulate_never_overwrites_its_own_input(tmp_path, capsys, monkeypatch):
    scen = tmp_path / "run.csv"
    scen.write_text(yaml.safe_dump(SHORT_SCENARIO))
    before = scen.read_bytes()
    monkeypatch.chdir(tmp_path)
    refused(capsys, "simulate", "run.csv", "--out", ".", match=r"would overwrite the input")
    assert scen.read_bytes() == before


@pytest.mark.parametrize("stem", ["x.sweep", "x.metrics"])
def test_simulate_outputs_cannot_take_another_commands_names(tmp_path, capsys, stem):
    scen = tmp_path / f"{stem}.yaml"
    scen.write_text(yaml.safe_dump(SHORT_SCENARIO))
    refused(capsys, "simulate", scen, "--out", tmp_path / "o", match="another command uses")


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

    scen = scenario_file(tmp_path, duration=0.05)
    out = tmp_path / "o"
    out.mkdir()
    (out / "s.csv").write_text("old csv")
    (out / "s.metrics.json").write_text("old json")

    def full(*_a, **_k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(result_module, "format_rows", full)
    line = refused(capsys, "simulate", scen, "--out", out, match="No space left on device")
    assert f"{out / 's.csv'}: No space left" in line, line
    assert (out / "s.csv").read_text() == "old csv"
    assert (out / "s.metrics.json").read_text() == "old json"
    assert sorted(p.name for p in out.iterdir()) == ["s.csv", "s.metrics.json"]


@pytest.mark.parametrize("option", ["--out-dangling", "--json-dangling", "--out-unwritable"])
def test_unusable_outputs_are_refused_before_the_work(tmp_path, capsys, option):
    scen = scenario_file(tmp_path, duration=0.05)
    if option == "--out-dangling":
        os.symlink(tmp_path / "missing" / "deeper", tmp_path / "d")
        refused(capsys, "simulate", scen, "--out", tmp_path / "d", match="symbolic link to nothing")
    elif option == "--json-dangling":
        gif = tmp_path / "a.gif"
        os.symlink(tmp_path / "nowhere" / "a.gif", gif)
        refused(capsys, "animate", scen, "--out", gif, match="symbolic link to a missing")
    else:
        if os.geteuid() == 0:
            pytest.skip("root writes anywhere")
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        refused(capsys, "simulate", scen, "--out", ro / "sub", match="is not writable")


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGHUP"])
def test_sigterm_and_sighup_remove_temporary_files(tmp_path, sig):
    """The run is made long; the signal is sent once the CSV's temporary file exists or the
    run is under way; afterwards no hidden temporary file is left and the old outputs stay."""
    scen = scenario_file(tmp_path, duration=60, dt=0.001)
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
