"""Physics validation: a roller-level MuJoCo model generated from any robot.

:func:`build_model` writes MJCF for any :class:`~omnikin.Robot` (omni, mecanum or mixed wheels,
any radii), :func:`load_model` compiles it; :func:`open_loop` checks the kinematics u = G_b·ξ
against the simulated chassis, :func:`closed_loop` runs the paper's controllers on it, and
:func:`corrected_robot` offers the finite-roller correction of the mecanum gain (sinc(π/N)).

Importing this package does not import MuJoCo; compiling or running a model does (install it with
``pip install "omnikin[physics]"``, or ``pip install -e ".[physics]"`` from a checkout).  See
``docs/physics.md``.
"""

from .model import (
    DEFAULT_ROLLERS,
    MAX_ROLLERS,
    MIN_ROLLERS,
    PhysicsModel,
    PhysicsOptions,
    PhysicsUnavailableError,
    build_model,
    compile_model,
    corrected_robot,
    load_model,
    roller_axis,
    roller_gain,
)
from .validate import (
    OpenLoopReport,
    TwistCase,
    closed_loop,
    comparison_figure,
    default_twists,
    open_loop,
    plot_comparison,
    twist_error,
)

__all__ = [
    "DEFAULT_ROLLERS",
    "MIN_ROLLERS",
    "MAX_ROLLERS",
    "PhysicsOptions",
    "PhysicsModel",
    "PhysicsUnavailableError",
    "build_model",
    "compile_model",
    "load_model",
    "roller_axis",
    "roller_gain",
    "corrected_robot",
    "TwistCase",
    "OpenLoopReport",
    "default_twists",
    "twist_error",
    "open_loop",
    "closed_loop",
    "plot_comparison",
    "comparison_figure",
]
