"""Jupyter: a notebook executed by a real kernel shows ``result.plot()`` as an image and the
results as short reprs (no array dumps)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

SRC = str(Path(__file__).resolve().parents[1] / "src")

CELLS = [
    "import omnikin\nfrom omnikin import presets\n"
    "robot = presets.four_mecanum()\n"
    "result = omnikin.simulate(robot, omnikin.ExponentialController(0.8),\n"
    "                          omnikin.StaticTarget((1.0, -0.5, 0.7)), (0, 0, 0), 4.0, 0.01)",
    "result",
    "robot",
    "axes = result.plot(title='four mecanum')",
]


def _kernel_name() -> str:
    from jupyter_client.kernelspec import KernelSpecManager, NoSuchKernel

    try:
        KernelSpecManager().get_kernel_spec("python3")
    except NoSuchKernel:
        pytest.skip("no python3 Jupyter kernel is installed")
    return "python3"


@pytest.fixture(scope="module")
def executed():
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in CELLS])
    env_path = os.environ.get("PYTHONPATH", "")
    os.environ["PYTHONPATH"] = SRC + (os.pathsep + env_path if env_path else "")
    try:
        client = nbclient.NotebookClient(
            nb,
            kernel_name=_kernel_name(),
            timeout=120,
            resources={"metadata": {"path": str(Path.cwd())}},
        )
        client.execute()
    finally:
        if env_path:
            os.environ["PYTHONPATH"] = env_path
        else:
            os.environ.pop("PYTHONPATH", None)
    return nb


def _data(cell) -> dict:
    out = {}
    for o in cell.outputs:
        assert o.output_type != "error", "".join(o.get("traceback", []))
        out.update(o.get("data", {}))
    return out


def test_plot_without_axes_shows_an_image(executed):
    data = _data(executed.cells[3])
    assert "image/png" in data, data.keys()
    assert len(data["image/png"]) > 1000  # base64 of a real figure, not an empty one


def test_simulation_result_has_a_short_repr_and_an_html_table(executed):
    data = _data(executed.cells[1])
    text = data["text/plain"]
    assert text.startswith(
        "SimulationResult(4-wheel mecanum robot 'four-mecanum', "
        "ExponentialController(λ=0.8), static target (1 m, -0.5 m, 0.7 rad)"
    )
    assert "array(" not in text and len(text) < 300 and "\n" not in text
    assert "<table>" in data["text/html"] and "settling time" in data["text/html"]


def test_robot_repr_is_short_with_a_wheel_table(executed):
    data = _data(executed.cells[2])
    assert data["text/plain"] == "Robot('four-mecanum', 4 wheels: mecanum)"
    html = data["text/html"]
    assert html.count("<tr>") == 5 and "<td>W4</td><td>mecanum</td><td>0.25</td>" in html
    assert "condition number 2.857" in html
