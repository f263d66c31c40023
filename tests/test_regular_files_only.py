"""Only regular files are read: FIFOs, devices and ``/dev/stdin`` are refused without waiting
(docs/hardening.md, second round, class 3)."""

from __future__ import annotations

import os
import re
import time

import pytest
from hostile_cli import (
    refused,
    run_omnikin,
)

from omnikin import ConfigError
from omnikin.files import read_yaml
from omnikin.simulation import SimulationResult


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
    refused(capsys, *args, match=re.escape(str(fifo)) + ": not a regular file")
    assert time.perf_counter() - t0 < 10


def test_dev_stdin_from_a_pipe_is_refused_and_from_a_big_file_is_capped(tmp_path):
    proc = run_omnikin("check", "/dev/stdin", input="wheels: []\n")
    assert proc.returncode == 2 and "not a regular file" in proc.stderr, proc.stderr
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * 2_000_000)
    with open(big, "rb") as fh:
        proc = run_omnikin("check", "/dev/stdin", stdin=fh)
    assert proc.returncode == 2 and "the limit is 1000000 bytes" in proc.stderr, proc.stderr


def test_a_device_is_refused_by_every_reader(tmp_path):
    with pytest.raises(ConfigError, match="/dev/zero: not a regular file"):
        read_yaml("/dev/zero")
    with pytest.raises(ConfigError, match="/dev/zero: not a regular file"):
        SimulationResult.from_csv("/dev/zero")
