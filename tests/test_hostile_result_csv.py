"""Hostile and broken result CSVs given to ``plot``: exit 2, one line, nothing read past the size
limit (docs/hardening.md)."""

from __future__ import annotations

import re
import time

import pytest
from hostile_cli import (
    HANG_GUARD,
    RESULT_CSV_HEADER,
    RESULT_CSV_ROW,
    assert_refused,
    write,
)

from omnikin.simulation import result as result_module

# ------------------------------------------------------------------------ result CSVs (plot)
CSV_FILES = {
    "not-a-result": ("hello,world\n1,2\n", r"header is not an omnikin result header"),
    "huge-header-line": ("t," * 1_000_000, r"header is not an omnikin result header"),
    "million-columns": (
        RESULT_CSV_HEADER.rstrip("\n") + "," + ",".join(f"u_{i}" for i in range(4, 10**5)) + "\n",
        r"header is not an omnikin result header",
    ),
    "non-utf8": (RESULT_CSV_HEADER.encode() + b"\xff\xfe\n", r"not UTF-8 text$"),
    "nan-value": (
        RESULT_CSV_HEADER + RESULT_CSV_ROW + RESULT_CSV_ROW.replace("0,0,0,0", "0,nan,0,0", 1),
        r"contains non-finite values$",
    ),
    "overflowing-value": (
        RESULT_CSV_HEADER + RESULT_CSV_ROW + RESULT_CSV_ROW.replace("0,0,0,0", "0,1e400,0,0", 1),
        r"contains non-finite values$",
    ),
    "boolean-value": (
        RESULT_CSV_HEADER + RESULT_CSV_ROW + RESULT_CSV_ROW.replace("0,0,0,0", "0,true,0,0", 1),
        r"not numeric CSV$",
    ),
    "ragged-row": (RESULT_CSV_HEADER + RESULT_CSV_ROW + "1,2,3\n", r"not numeric CSV$"),
    "one-row": (
        RESULT_CSV_HEADER + RESULT_CSV_ROW,
        r"expected at least 2 rows of 13 columns, got shape \(1, 13\)$",
    ),
    "header-only": (
        RESULT_CSV_HEADER,
        r"expected at least 2 rows of 13 columns, got shape \(0, 13\)$",
    ),
    "empty": ("", r"header is not an omnikin result header"),
}


@pytest.mark.parametrize("content, match", CSV_FILES.values(), ids=CSV_FILES.keys())
def test_hostile_result_csv(tmp_path, capsys, content, match):
    csv = write(tmp_path / "run.csv", content)
    png = tmp_path / "out" / "run.png"
    start = time.perf_counter()
    assert_refused(
        capsys, ["plot", csv, "--out", png], re.escape(str(csv)) + ": " + match, out=png.parent
    )
    assert time.perf_counter() - start < 1.0 * HANG_GUARD


def test_result_csv_over_the_size_limit_is_refused_before_reading(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(result_module, "MAX_CSV_BYTES", 1000)
    csv = write(tmp_path / "run.csv", RESULT_CSV_HEADER + RESULT_CSV_ROW * 100)
    size = csv.stat().st_size
    assert_refused(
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
    assert_refused(capsys, ["plot", path, "--out", "run.png"], match)
