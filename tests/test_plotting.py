"""Figure functions: the right panels, one line per wheel, no pyplot state, atomic files."""

from __future__ import annotations


from pathlib import Path

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg", force=True)

from omnikin import presets
from omnikin.control import ExponentialController, PIController
from omnikin.figures.run import paper_figure, plot_result, plot_wheel_speeds
from omnikin.simulation import simulate
from omnikin.targets import StaticTarget, paper_moving_target


def _run(robot, controller, target=None, duration=2.0):
    target = target or StaticTarget((1.0, -0.5, 0.7))
    return simulate(robot, controller, target, (0.0, 0.0, 0.0), duration, 0.01)


@pytest.mark.parametrize(
    "factory",
    [presets.three_omni, presets.four_mecanum, presets.six_omni],
    ids=["three_omni", "four_mecanum", "six_omni"],
)
def test_one_labelled_line_per_wheel(factory):
    robot = factory()
    res = _run(robot, ExponentialController(0.8))
    from matplotlib.figure import Figure

    ax = Figure().subplots()
    lines = plot_wheel_speeds(res, ax)
    assert len(lines) == robot.n_wheels
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert labels == [f"u{i + 1} (W{i + 1})" for i in range(robot.n_wheels)]
    np.testing.assert_array_equal(lines[2].get_ydata(), res.wheel_speeds[:, 2])


def test_paper_figure_has_six_panels_in_the_paper_order():
    robot = presets.four_mecanum()
    a = _run(robot, ExponentialController(0.8))
    b = _run(robot, PIController(0.8, 0.4))
    fig = paper_figure(a, b, title="test")
    axes = fig.axes
    assert len(axes) == 6
    titles = [ax.get_title() for ax in axes]
    for letter, title in zip("abcdef", titles):
        assert title.startswith(f"({letter})")
    assert "model-based" in titles[0] and "P-I" in titles[3]
    assert axes[0].get_xlabel() == "x [m]" and axes[0].get_ylabel() == "y [m]"
    assert axes[1].get_xlabel() == "t [s]" and "rad/s" in axes[1].get_ylabel()
    assert axes[2].get_xlabel() == "t [s]"
    # equal axis scaling on the posture panels
    assert axes[0].get_aspect() == 1.0 and axes[3].get_aspect() == 1.0
    # errors panel: e_x, e_y, e_theta
    assert [ln.get_label() for ln in axes[2].get_lines()][:3] == ["e_x [m]", "e_y [m]", "e_θ [rad]"]


def test_moving_target_draws_the_target_path():
    res = _run(presets.three_omni(), ExponentialController(0.8), paper_moving_target("three_omni"))
    axes = plot_result(res)
    labels = [ln.get_label() for ln in axes[0].get_lines()]
    assert "target path x*(t)" in labels
    path = next(ln for ln in axes[0].get_lines() if ln.get_label() == "target path x*(t)")
    np.testing.assert_allclose(path.get_xdata(), res.reference[:, 0])


def test_plot_on_given_axes_uses_no_pyplot_and_without_axes_makes_a_pyplot_figure():
    """Given axes: no pyplot figure is made.  No axes: the figure is a pyplot figure (so a
    notebook's inline backend shows it), and nothing calls plt.show()."""
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    plt.close("all")
    res = _run(presets.three_omni(), ExponentialController(0.8))
    plot_result(res, Figure().subplots(1, 3))
    assert plt.get_fignums() == []
    shown = []
    original = plt.show
    plt.show = lambda *a, **k: shown.append(1)
    try:
        axes = res.plot(title="run")
    finally:
        plt.show = original
    assert plt.get_fignums() == [axes[0].figure.number] and shown == []
    assert axes[0].figure._suptitle.get_text() == "run"
    plt.close("all")


def _inside(ax, bbox):
    a = ax.get_window_extent()
    return bbox.x0 < a.x1 - 1 and bbox.x1 > a.x0 + 1 and bbox.y0 < a.y1 - 1 and bbox.y1 > a.y0 + 1


@pytest.mark.parametrize(
    "target",
    [StaticTarget((1.0, -0.5, 0.7)), paper_moving_target("three_omni")],
    ids=["static", "moving"],
)
def test_legends_sit_beside_the_panels_not_over_the_data(target):
    from matplotlib.figure import Figure

    res = _run(presets.three_omni(), PIController(0.8, 0.4), target)
    fig = Figure(figsize=(16.5, 4.8), layout="constrained")
    axes = plot_result(res, fig.subplots(1, 3))
    fig.canvas.draw()
    for ax in axes:
        legend = ax.get_legend()
        assert legend is not None
        assert not _inside(ax, legend.get_window_extent())


def test_posture_view_holds_the_overshoot_and_its_arrows():
    """Fig. 7's P-I run overshoots to y = 9.85 m beyond the target at 8 m: the view keeps a
    margin above the highest point (the heading arrows there used to leave the axes)."""
    from matplotlib.figure import Figure

    from omnikin import load_scenario

    root = Path(__file__).resolve().parents[1]
    res = load_scenario(root / "examples/scenarios/fig07_three_omni_static_pi.yaml").run()
    fig = Figure(figsize=(16.5, 4.8), layout="constrained")
    ax = plot_result(res, fig.subplots(1, 3))[0]
    fig.canvas.draw()
    (x0, _), (_, y1) = ax.get_xlim(), ax.get_ylim()
    span = max(np.ptp(res.pose[:, 0]), np.ptp(res.pose[:, 1]))
    assert y1 - res.pose[:, 1].max() >= 0.1 * span
    assert res.pose[:, 0].min() - x0 >= 0.1 * span
    assert ax.get_aspect() == 1.0


@pytest.mark.parametrize(
    "ext, magic",
    [("png", b"\x89PNG"), ("svg", b"<?xml"), ("pdf", b"%PDF")],
    ids=["png", "svg", "pdf"],
)
def test_save_figure_writes_the_format_of_the_extension(tmp_path, ext, magic):
    from matplotlib.figure import Figure

    from omnikin.figures.run import save_figure

    fig = Figure()
    fig.subplots().plot([0, 1], [1, 0])
    path = tmp_path / f"fig.{ext.upper()}"
    assert save_figure(fig, path) == path
    assert path.read_bytes().startswith(magic)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_save_figure_refuses_other_extensions(tmp_path):
    from matplotlib.figure import Figure

    from omnikin import ConfigError
    from omnikin.figures.run import save_figure

    with pytest.raises(
        ConfigError,
        match=r"fig\.jpg: a figure is written as \.png, \.svg, "
        r"\.pdf \(by the extension\); got \.jpg",
    ):
        save_figure(Figure(), tmp_path / "fig.jpg")
    assert list(tmp_path.iterdir()) == []


def test_plot_robot_draws_the_top_rollers_as_an_x_for_the_paper_robot():
    """The paper's four-mecanum robot (β = −45° front-left): its top rollers point at the
    centre (the X pattern); an omni wheel's along its drive direction."""
    from matplotlib.figure import Figure

    from omnikin.figures.robot import roller_axis_top_view, wheel_shapes
    from omnikin.figures.run import plot_robot

    robot = presets.four_mecanum()
    for w, sh in zip(robot.wheels, wheel_shapes(robot)):
        seg = sh.rollers[1]
        d = (seg[1] - seg[0]) / np.linalg.norm(seg[1] - seg[0])
        towards = -sh.centre / np.linalg.norm(sh.centre)
        diagonal = np.array([np.sign(w.x) * 1.0, np.sign(w.y) * 1.0]) / np.sqrt(2)
        assert abs(abs(d @ diagonal) - 1.0) < 1e-12  # along the diagonal ...
        assert abs(d @ towards) > 0.9  # ... which points at the centre
    np.testing.assert_allclose(
        roller_axis_top_view(0.3, 0.0), [np.cos(0.3), np.sin(0.3)], atol=1e-15
    )
    ax = Figure().subplots()
    plot_robot(robot, ax)
    labels = [t.get_text() for t in ax.texts]
    assert [l.split("\n")[0] for l in labels if l.startswith("W")] == ["W1", "W2", "W3", "W4"]
    assert "top rollers" in [ln.get_label() for ln in ax.get_lines()]
