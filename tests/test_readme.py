"""The Python examples of the README and of the guide pages run and print what they say."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: pages whose every ``python`` block is a complete, runnable example
PAGES = [README] + [
    ROOT / "docs" / f"{name}.md"
    for name in ("getting-started", "controllers", "figures", "performance", "on-robot")
]


def _python_blocks() -> list[tuple[str, str]]:
    return [
        (page.name, block)
        for page in PAGES
        for block in re.findall(
            r"```python\n(.*?)```", page.read_text(encoding="utf-8"), flags=re.S
        )
    ]


def test_readme_has_a_quick_start_with_two_commands():
    text = README.read_text(encoding="utf-8")
    block = re.search(r"## Quick start\n+```bash\n(.*?)```", text, flags=re.S)
    assert block is not None
    lines = [ln for ln in block.group(1).splitlines() if ln.strip()]
    assert len(lines) == 2
    assert "reproduce" in lines[0] and "pytest" in lines[1]


@pytest.mark.parametrize("index", range(len(_python_blocks())))
def test_readme_python_example_runs(index, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    page, code = _python_blocks()[index]
    exec(compile(code, f"{page} block {index}", "exec"), {})
    printed = capsys.readouterr().out.split()
    # the settling time the README quotes is the one the code prints
    quoted = re.search(r"settling_time\)\s+# 2 % band: ([0-9.]+) s", code)
    if quoted:
        assert printed[0] == quoted.group(1)
