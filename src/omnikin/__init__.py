"""omnikin — kinematics, control and simulation of omnidirectional (omni/mecanum) wheeled robots.

Implements and checks Siradjuddin et al., "A General Inverse Kinematic Formulation and Control
Schemes for Omnidirectional Robots": the generic inverse kinematics G(θ) of any n-wheel layout
(Eq.24–27), least-squares forward kinematics (Eq.28), the model-based and P-I control laws
(Eq.36, Eq.38) and the paper's simulations.

Frames follow REP-103 (x forward, y left, counter-clockwise positive); SI units; wheel speeds are
wheel spin in rad/s.

Every public name loads on first use (PEP 562): ``import omnikin`` itself loads only this file
and numpy, and ``dir(omnikin)`` lists the public API.  The packages, by job: ``kinematics``
(wheels, robots, odometry, presets), ``targets``, ``control``, ``planning``, ``sensing``,
``simulation``, ``physics``, ``formats`` (files in and out), ``interop`` (URDF, ros2, WPILib,
MCAP), ``figures``, ``paper``, ``study``, ``web`` and ``cli``.

>>> import omnikin
>>> robot = omnikin.presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
>>> robot.wheel_speeds([0.5, 0.0, 0.0], theta=0.0).round(6).tolist()
[10.0, 10.0, 10.0, 10.0]
"""

from __future__ import annotations

import importlib

__version__ = "0.2.0"

#: public name → module that defines it (relative to this package).
_PUBLIC = {
    # kinematics
    "Wheel": "kinematics",
    "Robot": "kinematics",
    "FeasibleRegion": "kinematics",
    "feasible_region": "kinematics",
    "Odometry": "kinematics.odometry",
    "wrap_angle": "geometry",
    "unwrap_angles": "geometry",
    "se2_exp": "geometry",
    # files
    "load_robot": "formats.robot_file",
    "robot_from_mapping": "formats.robot_file",
    "Scenario": "formats.scenario",
    "load_scenario": "formats.scenario",
    # control
    "ExponentialController": "control",
    "PIController": "control",
    "desaturate": "control",
    "DecoupledController": "control.decoupled",
    "MPCController": "control.mpc",
    "LimitedController": "control.twist_limiter",
    "TwistLimiter": "control.twist_limiter",
    "AxisLimits": "control.twist_limiter",
    "register_controller": "control.registry",
    "register_estimator": "sensing.estimators",
    "register_target": "targets.registry",
    "DriveLoop": "control.runtime",
    # targets and planning
    "Target": "targets",
    "StaticTarget": "targets",
    "TrajectoryTarget": "targets",
    "PrintedPaperTarget": "targets",
    "paper_moving_target": "targets",
    "WheelDemand": "targets",
    "wheel_demand": "targets",
    "time_optimal_trajectory": "planning",
    "Trajectory": "planning",
    "RecordedTarget": "planning",
    # simulation
    "simulate": "simulation",
    "simulate_batch": "simulation",
    "RunSettings": "simulation.settings",
    "BatchResult": "simulation",
    "SimulationResult": "simulation",
    "Metrics": "simulation",
    # interop
    "robot_from_urdf": "interop",
    "write_mcap": "interop",
    # errors and warnings
    "OmnikinError": "errors",
    "GeometryError": "errors",
    "ConfigError": "errors",
    "ExpressionError": "errors",
    "SimulationError": "errors",
    "MissingDependencyError": "errors",
    "OmnikinWarning": "errors",
    "IllConditionedWarning": "errors",
    "RollerPatternWarning": "errors",
    "ImplausibleValueWarning": "errors",
}
#: public subpackages and modules reachable as attributes (``omnikin.presets.four_mecanum``).
_MODULES = {
    "presets": "kinematics.presets",
    "conventions": "interop.conventions",
    "kinematics": "kinematics",
    "targets": "targets",
    "control": "control",
    "planning": "planning",
    "sensing": "sensing",
    "simulation": "simulation",
    "physics": "physics",
    "formats": "formats",
    "interop": "interop",
    "figures": "figures",
    "paper": "paper",
    "study": "study",
    "data": "data",
    "motors": "motors",
    "calibration": "calibration",
}

__all__ = [*sorted(_PUBLIC), *sorted(_MODULES), "__version__"]  # noqa: PLE0604 - built from the tables above


def __getattr__(name: str):
    if name in _PUBLIC:
        value = getattr(importlib.import_module(f"{__name__}.{_PUBLIC[name]}"), name)
    elif name in _MODULES:
        value = importlib.import_module(f"{__name__}.{_MODULES[name]}")
    else:
        raise AttributeError(f"module 'omnikin' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return list(__all__)
