"""``omnikin plot`` writes PNG, SVG or PDF by the extension, without the CSV name as a title."""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

from omnikin.cli import main

FIG07 = str(
    Path(__file__).resolve().parents[1] / "examples/scenarios/fig07_three_omni_static_model.yaml"
)
MAGIC = {"png": b"\x89PNG", "svg": b"<?xml", "pdf": b"%PDF"}


@pytest.fixture(scope="module")
def run_csv(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    assert main(["simulate", FIG07, "--out", str(out)]) == 0
    return next(out.glob("*.csv"))


@pytest.mark.parametrize("ext", ["png", "svg", "pdf"])
def test_plot_writes_each_format_by_its_extension(run_csv, tmp_path, ext):
    out = tmp_path / f"run.{ext}"
    assert main(["plot", str(run_csv), "--out", str(out)]) == 0
    assert out.read_bytes().startswith(MAGIC[ext])
    if ext == "svg":
        assert run_csv.stem not in out.read_text(encoding="utf-8")  # no file name as title


def test_plot_refuses_an_unknown_extension(run_csv, tmp_path, capsys):
    assert main(["plot", str(run_csv), "--out", str(tmp_path / "run.jpg")]) == 2
    assert "must end in .png, .svg or .pdf" in capsys.readouterr().err
    assert not (tmp_path / "run.jpg").exists()
