"""Figure functions: the right panels, one line per wheel, no pyplot state, atomic files."""

from __future__ import annotations


import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg", force=True)

from omnikin import presets  # noqa: E402
from omnikin.control import ExponentialController, PIController  # noqa: E402
from omnikin.plotting import paper_figure, plot_result, plot_wheel_speeds  # noqa: E402
from omnikin.simulation import simulate  # noqa: E402
from omnikin.targets import StaticTarget, paper_moving_target  # noqa: E402


def _run(robot, controller, target=None, duration=2.0):
    target = target or StaticTarget((1.0, -0.5, 0.7))
    return simulate(robot, controller, target, (0.0, 0.0, 0.0), duration, 0.01)


@pytest.mark.parametrize("factory", [presets.three_omni, presets.four_mecanum, presets.six_omni],
                         ids=["three_omni", "four_mecanum", "six_omni"])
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


def test_plotting_does_not_use_pyplot():
    import sys

    res = _run(presets.three_omni(), ExponentialController(0.8))
    plot_result(res)
    # the library builds Figures directly; it never needs (or shows) pyplot windows
    if "matplotlib.pyplot" in sys.modules:
        import matplotlib.pyplot as plt

        assert plt.get_fignums() == []
