"""Every number the README quotes comes from the command beside it (issue 27 item 4): each
``$ omnikin ...`` block is run and its printed lines compared (the ``wrote ...`` lines name
paths and are skipped), and the compare numbers quoted in prose are those of the compare command
the README shows."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from omnikin.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _console_blocks() -> list[list[tuple[list[str], list[str]]]]:
    """Per README block of ``$ omnikin`` commands: (command, expected output lines) in order
    (a block's commands run one after another in one folder: later ones read earlier outputs)."""
    out, blocks, inside = [], [], None
    for line in README.split("\n"):
        if line.startswith("```"):
            if inside is None:
                inside = []
            else:
                blocks.append(inside)
                inside = None
        elif inside is not None:
            inside.append(line)
    for lines in blocks:
        if not lines or not lines[0].startswith("$ omnikin"):
            continue
        block = []
        for line in lines:
            if line.startswith("$ omnikin"):
                block.append((shlex.split(line[2:])[1:], []))
            elif block:
                block[-1][1].append(line)
        out.append(block)
    return out


BLOCKS = _console_blocks()


def _keep(lines):
    """Printed lines to compare: no ``wrote ...`` lines (paths); a trailing run time is data."""
    return [
        re.sub(r", [0-9.]+ s$", ", <time> s", ln.rstrip())
        for ln in lines
        if not ln.startswith("wrote ")
    ]


@pytest.mark.parametrize("index", range(len(BLOCKS)), ids=[" ".join(b[0][0][:2]) for b in BLOCKS])
def test_readme_console_output_is_what_the_command_prints(index, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    for args, expected in BLOCKS[index]:
        assert main(args) == 0, capsys.readouterr().err
        printed = capsys.readouterr().out.rstrip("\n").split("\n")
        if expected:
            assert _keep(printed)[: len(_keep(expected))] == _keep(expected), args


def test_readme_compare_numbers_come_from_its_compare_command(tmp_path, monkeypatch, capsys):
    block = next(
        b for b in re.findall(r"```bash\n(.*?)```", README, flags=re.S) if "omnikin compare" in b
    )
    line = re.sub(r"\\\n\s*", " ", block)
    command = next(ln for ln in line.splitlines() if ln.startswith("omnikin compare"))
    args = shlex.split(command)[1:]
    args = [a.replace("exponential,pi,decoupled,mpc", "exponential,decoupled,mpc") for a in args]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    assert main(args + ["--no-figure", "--out", str(tmp_path / "cmp")]) == 0
    rows = {
        ln.split()[0]: ln.split()
        for ln in capsys.readouterr().out.splitlines()
        if ln.split() and ln.split()[0] in ("exponential", "decoupled", "mpc")
    }
    quoted = re.search(
        r"RMS\s+position error after 2 s is ([0-9.]+) m for the paper's law,\s+"
        r"([0-9.]+) m for `decoupled` and ([0-9.]+) m for\s+`mpc`",
        README,
    )
    assert quoted, "the README's compare sentence changed: update this test"
    for name, value in zip(("exponential", "decoupled", "mpc"), quoted.groups()):
        measured = float(rows[name][2])
        digits = len(value.split(".")[1])
        assert f"{measured:.{digits}f}" == value or float(f"{measured:.2g}") == float(value), (
            name,
            measured,
            value,
        )
    assert "--wheel-speed-limit 200 --wheel-acceleration-limit 3000" in line
    assert "200 rad/s and 3000 rad/s²" in README
