"""A bug inside omnikin exits 1 with one short line and the ``--debug`` hint; ``--debug`` shows
the traceback; warnings from outside omnikin stay one line (docs/hardening.md)."""

from __future__ import annotations

import re
import subprocess
import sys
import warnings
from pathlib import Path

import pytest
from hostile_cli import (
    FIG07,
    alias_bomb,
    cli,
    write,
)

from omnikin import ConfigError
from omnikin.cli import main
from omnikin.formats.scenario import Scenario


# ======================================================== internal bugs and --debug
def test_an_internal_bug_exits_1_with_a_short_line_and_the_debug_hint(
    tmp_path, capsys, monkeypatch
):
    def bug(self, progress=None):
        raise ZeroDivisionError("x" * 5000)

    monkeypatch.setattr(Scenario, "run", bug)
    status, out, err = cli(capsys, "simulate", FIG07, "--out", tmp_path / "out")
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
    bad = write(tmp_path / "bad.yaml", alias_bomb())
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
    status, _, err = cli(capsys, "simulate", FIG07, "--out", tmp_path / "out")
    assert status == 2
    assert err.splitlines() == [
        "omnikin: warning: a multi-line \\x1b[2J warning",
        "omnikin: error: stop here",
    ]
