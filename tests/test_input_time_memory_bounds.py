"""Big and hostile files are refused in bounded time and memory, measured in the library and for
the whole command (docs/hardening.md, Time and memory)."""

from __future__ import annotations

import re
import subprocess
import sys
import time
import tracemalloc

import pytest
from hostile_cli import (
    alias_bomb,
    flow_list,
    write,
)

from omnikin import ConfigError
from omnikin.files import MAX_FILE_BYTES, MAX_NODES, read_yaml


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
    "alias-bomb": (alias_bomb(), MAX_FILE_BYTES, r"aliases \(\*a0\) are not accepted", 0.5, 2),
    "over-size-5MB": (
        "#" * 5_000_000,
        MAX_FILE_BYTES,
        r"file is 5000000 bytes; the limit is 1000000 bytes$",
        0.05,
        0.1,
    ),
    "nested-1MB": ("[" * (MAX_FILE_BYTES - 1), MAX_FILE_BYTES, r"nesting", 0.5, 4),
    "list-500k-under-limit": (
        flow_list((MAX_FILE_BYTES - 20) // 2),
        MAX_FILE_BYTES,
        rf"more than {MAX_NODES} values",
        1.0,
        16,
    ),
    "list-1M-entries-2MB": (
        flow_list(1_000_000),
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
    path = write(tmp_path / "big.yaml", text)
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
    tiny = write(tmp_path / "tiny.yaml", "42\n")
    proc, _, baseline = _child("check", tiny)
    assert proc.returncode == 2
    for name in ("alias-bomb", "list-500k-under-limit", "nested-1MB"):
        path = write(tmp_path / f"{name}.yaml", BIG_INPUTS[name][0])
        proc, took, rss = _child("check", path)
        assert proc.returncode == 2, proc.stderr
        assert (
            proc.stderr.startswith(f"omnikin: error: {path}: ") and proc.stderr.count("\n") == 1
        ), proc.stderr
        assert rss - baseline < 32e6, f"{name}: {(rss - baseline) / 1e6:.1f} MB over baseline"
        assert took < 5.0, f"{name}: {took:.2f} s including interpreter start"
