"""Helpers of the hostile-input tests (docs/hardening.md): run the command line on a bad input
and check it is refused with one line, write hostile files, build scenarios, read outputs back.

Imported by name (tests/conftest.py puts tests/ on the import path), like ``strategies.py``.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml
from hypothesis import settings

from omnikin.cli import main
from omnikin.simulation import csv_header

#: Time bounds here catch a hang or work done before a refusal, not speed (speed targets are
#: benchmarks): each is the bound on a quiet machine times this slack for a shared, loaded one.
HANG_GUARD = 10

ROOT = Path(__file__).resolve().parents[1]
FIG07 = ROOT / "examples" / "scenarios" / "fig07_three_omni_static_model.yaml"

#: End-to-end properties run the CLI per example: a tenth of the profile's number, at least 40.
E2E_EXAMPLES = max(40, settings.default.max_examples // 10)

TRI = """\
wheels:
  - {x: 0.3, y: 0.0, alpha_deg: 90, beta_deg: 0, radius: 0.05}
  - {x: -0.15, y: 0.26, alpha_deg: -150, beta_deg: 0, radius: 0.05}
  - {x: -0.15, y: -0.26, alpha_deg: -30, beta_deg: 0, radius: 0.05}
"""

BASE_SCENARIO = {
    "robot": {"preset": "three_omni"},
    "controller": {"type": "exponential", "gain": 0.8},
    "target": {"type": "static", "x": 1.0, "y": 1.0, "theta_deg": 30},
    "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 0},
    "duration": 2,
    "dt": 0.01,
}


# ------------------------------------------------------------------------------ helpers
def cli(capsys, *args):
    """Run ``omnikin ARGS`` in this process: (exit status, stdout, stderr)."""
    status = main([str(a) for a in args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def assert_refused(
    capsys, args, pattern: str, *, out: Path | None = None, warning: str | None = None
):
    """Exit 2, one line ``omnikin: error: <pattern>`` on stderr, nothing on stdout, nothing
    written; with ``warning``, exactly one warning line matching it before the error."""
    status, stdout, stderr = cli(capsys, *args)
    lines = stderr.splitlines()
    if warning is not None:
        assert re.match("omnikin: warning: " + warning, lines[0]), stderr
        lines = lines[1:]
    assert status == 2, stderr
    assert len(lines) == 1, stderr
    assert re.match("omnikin: error: " + pattern, lines[0]), lines[0]
    assert lines[0].isprintable(), lines[0]
    assert "Traceback" not in stderr and stdout == ""
    if out is not None:
        assert not out.exists(), "an output was written for a refused input"
    return lines[0]


def write(path: Path, content) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path


def scenario_text(**changes) -> str:
    """:data:`BASE_SCENARIO` as YAML with ``changes`` (a value of None removes the key)."""
    data = dict(BASE_SCENARIO)
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    return yaml.safe_dump(data, sort_keys=False)


def strict_json(text: str):
    """``json.loads`` that refuses the NaN/Infinity tokens Python's json would accept."""

    def refuse(token):
        raise ValueError(f"non-standard JSON token {token}")

    return json.loads(text, parse_constant=refuse)


def assert_finite_outputs(out: Path, stem: str, steps: int | None = None, n_wheels: int = 3):
    text = (out / f"{stem}.csv").read_text()
    assert not re.search(r"nan|inf", text, re.I), "non-finite value in the CSV"
    assert text.splitlines()[0] == ",".join(csv_header(n_wheels))
    data = np.loadtxt(out / f"{stem}.csv", delimiter=",", skiprows=1, ndmin=2)
    assert np.all(np.isfinite(data))
    if steps is not None:
        assert data.shape[0] == steps
    return strict_json((out / f"{stem}.metrics.json").read_text())


def alias_bomb(levels: int = 12) -> str:
    """The "billion laughs": 9**12 ≈ 2.8e11 strings if the aliases were expanded."""
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, levels)]
    return "\n".join(lines) + "\n"


def flow_list(n: int, key: str = "wheels") -> str:
    """A one-line YAML flow list of ``n`` zeros under ``key``."""
    return f"{key}: [" + ",".join(["0"] * n) + "]\n"


def run_quietly(*args):
    """main() with stdout/stderr captured (for hypothesis tests, which cannot use capsys)."""
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in args])
    return status, out.getvalue(), err.getvalue()


#: A result CSV's header and one row, for a three-wheel robot.
RESULT_CSV_HEADER = ",".join(csv_header(3)) + "\n"
RESULT_CSV_ROW = "0,0,0,0,1,1,0,-1,-1,0,1,2,3\n"

# ----------------------------------------------------- the second round's helpers (1 s runs)
SRC = ROOT / "src"
ROBOT = ROOT / "examples" / "robots" / "five_omni_irregular.yaml"

SHORT_SCENARIO = {
    "robot": {"preset": "three_omni"},
    "controller": {"type": "exponential", "gain": 0.8},
    "target": {"type": "static", "x": 1.0, "y": 1.0, "theta_deg": 30},
    "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 0},
    "duration": 1,
    "dt": 0.01,
}
SECRET = "sk-live-0123456789abcdef"


def refused(capsys, *args, match: str) -> str:
    status, out, err = cli(capsys, *args)
    lines = err.splitlines()
    assert status == 2, err
    assert len(lines) == 1 and lines[0].isprintable(), err
    assert "internal error" not in err and "Traceback" not in err
    assert re.search(match, lines[0]), lines[0]
    return lines[0]


def scenario_file(tmp_path, fname="s.yaml", **changes) -> Path:
    """A 1 s scenario (:data:`SHORT_SCENARIO` with ``changes``) written to ``tmp_path/fname``."""
    data = {**SHORT_SCENARIO, **changes}
    p = tmp_path / fname
    p.write_text(yaml.safe_dump(data), encoding="utf-8")
    return p


def run_omnikin(*args, **kw):
    """``python -m omnikin ARGS`` in a fresh process on this tree's sources (text, 120 s)."""
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    env.update(kw.pop("env", {}))
    return subprocess.run(
        [sys.executable, "-m", "omnikin", *map(str, args)],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        **kw,
    )
