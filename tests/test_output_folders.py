"""Output folders and output names: a ``--out`` under a file, a file as ``--out``, a read-only
folder, a failing write, and names taken from files that would leave the folder are refused
before any work (docs/hardening.md)."""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import pytest
from hostile_cli import (
    FIG07,
    HANG_GUARD,
    RESULT_CSV_HEADER,
    RESULT_CSV_ROW,
    assert_refused,
    write,
)

from omnikin import ConfigError
from omnikin.cli._common import output_path


# ------------------------------------------------------------------------ output folders
@pytest.mark.parametrize("command", ["simulate", "reproduce", "plot", "animate"])
def test_output_under_a_file_is_refused_before_any_work(tmp_path, capsys, command, monkeypatch):
    import importlib

    simulate_module = importlib.import_module("omnikin.simulation.simulate")

    def no_run(*args, **kwargs):
        raise AssertionError("a closed loop ran before the refusal")

    monkeypatch.setattr(simulate_module, "run_closed_loop", no_run)
    blocker = write(tmp_path / "file.txt", "not a folder\n")
    csv = write(tmp_path / "run.csv", RESULT_CSV_HEADER + RESULT_CSV_ROW + RESULT_CSV_ROW)
    args = {
        "simulate": ["simulate", FIG07, "--out", blocker / "sub"],
        "reproduce": ["reproduce", "--out", blocker / "sub"],
        "plot": ["plot", csv, "--out", blocker / "x.png"],
        "animate": ["animate", FIG07, "--out", blocker / "x.gif"],
    }[command]
    start = time.perf_counter()
    assert_refused(capsys, args, r"--out .*: " + re.escape(str(blocker)) + " is not a folder$")
    assert time.perf_counter() - start < 1.0 * HANG_GUARD  # reproduce has not simulated anything
    assert blocker.read_text() == "not a folder\n"


@pytest.mark.parametrize("command", ["simulate", "reproduce"])
def test_out_that_is_a_file_is_a_usage_error(tmp_path, capsys, command):
    blocker = write(tmp_path / "file.txt", "keep\n")
    args = ["simulate", FIG07] if command == "simulate" else ["reproduce"]
    assert_refused(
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
        assert_refused(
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
    line = assert_refused(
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
    outside = write(tmp_path / "outside.csv", "precious\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / "fig07_three_omni_static_model.csv").symlink_to(outside)
    assert_refused(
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
