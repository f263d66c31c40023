"""omnikin as a package, not a checkout: the wheel built from this tree, installed into a fresh
venv and run from a folder outside the repository, finds its examples and serves its page.

The fresh venv borrows the test venv's dependencies through a ``.pth`` line (only the folder is
added, its ``.pth`` files are not run, so the editable omnikin of the test venv stays invisible)
and gets omnikin itself only from the wheel.  ``omnikin examples`` is also tested here.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import sysconfig
import time
import urllib.request
import venv
from pathlib import Path

import pytest

from omnikin.cli import main
from omnikin.data import EXAMPLE_KINDS, example_path

#: builds and runs things outside the interpreter (a wheel and a venv, a C compiler): minutes
pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
#: the environment of the installed package's processes: no PYTHONPATH (it would put a source
#: tree ahead of the wheel)
ENV = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(python, omnikin script, working folder) of a fresh venv with the wheel installed."""
    root = tmp_path_factory.mktemp("wheel")
    dist = root / "dist"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist), str(REPO)],
        check=True,
        cwd=root,
    )
    wheel = next(dist.glob("omnikin-*.whl"))
    env_dir = root / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True,
        capture_output=True,
        text=True,
        env=ENV,
    ).stdout.strip()
    (Path(site) / "_borrowed_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run(
        [str(python), "-m", "pip", "install", "-q", "--no-deps", "--ignore-installed", str(wheel)],
        check=True,
        env=ENV,
    )
    work = root / "elsewhere"
    work.mkdir()
    return python, env_dir / "bin" / "omnikin", work


def _run(installed, *args, timeout=300):
    python, script, work = installed
    return subprocess.run(
        [str(script), *args], cwd=work, capture_output=True, text=True, timeout=timeout, env=ENV
    )


def test_the_wheel_is_what_runs(installed):
    python, _, work = installed
    out = subprocess.run(
        [
            str(python),
            "-c",
            "import omnikin, omnikin.data as d; "
            "print(omnikin.__file__); print(d.example_path('scenarios'))",
        ],
        cwd=work,
        check=True,
        capture_output=True,
        text=True,
        env=ENV,
    ).stdout.split()
    assert all("site-packages" in line and str(REPO) not in line for line in out)
    assert (Path(out[1]) / "fig07_three_omni_static_model.yaml").is_file()


def test_installed_version_is_the_package_version(installed):
    import omnikin

    assert _run(installed, "--version").stdout.strip().endswith(omnikin.__version__)


def test_reproduce_real_robot_from_a_wheel(installed):
    res = _run(installed, "reproduce", "--real-robot", "--out", "out", timeout=900)
    assert res.returncode == 0, res.stderr
    assert (installed[2] / "out" / "report.md").is_file()


def test_compare_and_examples_from_a_wheel(installed):
    res = _run(installed, "examples", "--out", "ex")
    assert res.returncode == 0, res.stderr
    res = _run(
        installed, "compare", "ex/scenarios/fig10_three_omni_circle_model.yaml", "--out", "cmp"
    )
    assert res.returncode == 0, res.stderr
    assert any((installed[2] / "cmp").iterdir())


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_serve_from_a_wheel_lists_the_example_robots(installed):
    port = _free_port()
    python, script, work = installed
    server = subprocess.Popen(
        [str(script), "serve", "--port", str(port)],
        cwd=work,
        env=ENV,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                page = urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=5).read()
                break
            except OSError:
                if time.monotonic() > deadline or server.poll() is not None:
                    raise
                time.sleep(0.2)
        assert b"<html" in page.lower()
        state = json.loads(
            urllib.request.urlopen(f"http://127.0.0.1:{port}/api/initial", timeout=5).read()
        )
        ids = {p["id"] for p in state["presets"]}
        assert {"example:four_mecanum", "example:three_omni"} <= ids
    finally:
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()


# --- omnikin examples (in-process) --------------------------------------------------------------


def test_examples_copies_every_kind(tmp_path, capsys):
    assert main(["examples", "--out", str(tmp_path / "ex")]) == 0
    for kind in EXAMPLE_KINDS:
        shipped = sorted(p.name for p in example_path(kind).iterdir() if p.is_file())
        assert sorted(p.name for p in (tmp_path / "ex" / kind).iterdir()) == shipped
    assert "copied" in capsys.readouterr().out


def test_examples_never_overwrites(tmp_path, capsys):
    target = tmp_path / "ex" / "robots" / "four_mecanum.yaml"
    target.parent.mkdir(parents=True)
    target.write_text("mine")
    assert main(["examples", "--out", str(tmp_path / "ex")]) == 2
    assert "four_mecanum.yaml exists" in capsys.readouterr().err
    assert target.read_text() == "mine"
    assert sorted(p.name for p in target.parent.iterdir()) == ["four_mecanum.yaml"]


def test_examples_of_one_kind(tmp_path):
    assert main(["examples", "--out", str(tmp_path), "--kind", "studies"]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["studies"]
