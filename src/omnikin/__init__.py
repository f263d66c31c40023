"""omnikin — kinematics, control and simulation of omnidirectional (omni/mecanum) wheeled robots.

Implements and checks Siradjuddin et al., "A General Inverse Kinematic Formulation and Control
Schemes for Omnidirectional Robots": the generic inverse kinematics G(θ) of any n-wheel layout
(Eq.24–27), least-squares forward kinematics (Eq.28), the model-based and P-I control laws
(Eq.36, Eq.38) and the paper's simulations.

Frames follow REP-103 (x forward, y left, counter-clockwise positive); SI units; wheel speeds are
wheel spin in rad/s.  ``import omnikin`` loads numpy and PyYAML only.
"""

from . import conventions, interop, presets
from .config import load_robot, robot_from_mapping
from .control import ExponentialController, PIController, desaturate
from .control.decoupled import DecoupledController
from .control.mpc import MPCController
from .control.twist_limiter import AxisLimits, LimitedController, TwistLimiter
from .errors import (ConfigError, ExpressionError, GeometryError, IllConditionedWarning,
                     ImplausibleValueWarning, MissingDependencyError, OmnikinError,
                     OmnikinWarning, RollerPatternWarning, SimulationError)
from .geometry import se2_exp, unwrap_angles, wrap_angle
from .kinematics import FeasibleRegion, Robot, Wheel, feasible_region
from .odometry import Odometry
from .scenario import Scenario, load_scenario
from .simulation import BatchResult, Metrics, SimulationResult, simulate, simulate_batch
from .targets import (PrintedPaperTarget, StaticTarget, Target, TrajectoryTarget, WheelDemand,
                      paper_moving_target, wheel_demand)

__version__ = "0.1.0"

#: Loaded on first use (PEP 562), so that ``import omnikin`` does not load the planning modules.
_PLANNING = ("time_optimal_trajectory", "Trajectory", "RecordedTarget")
#: Bridges to URDF / MCAP, loaded on first use (``import omnikin`` stays light).
_INTEROP = ("robot_from_urdf", "write_mcap")


def __getattr__(name: str):
    if name in _PLANNING:
        from . import planning

        return getattr(planning, name)
    if name in _INTEROP:
        return getattr(interop, name)
    raise AttributeError(f"module 'omnikin' has no attribute {name!r}")

__all__ = [
    "Wheel", "Robot", "FeasibleRegion", "feasible_region", "presets", "conventions", "load_robot", "robot_from_mapping",
    "ExponentialController", "PIController", "desaturate",
    "DecoupledController", "MPCController", "LimitedController", "TwistLimiter", "AxisLimits",
    "Target", "StaticTarget", "TrajectoryTarget", "PrintedPaperTarget", "paper_moving_target",
    "WheelDemand", "wheel_demand",
    "simulate", "simulate_batch", "BatchResult", "SimulationResult", "Metrics", "Scenario", "load_scenario", "Odometry",
    "time_optimal_trajectory", "Trajectory", "RecordedTarget",
    "wrap_angle", "unwrap_angles", "se2_exp",
    "OmnikinError", "GeometryError", "ConfigError", "ExpressionError", "SimulationError",
    "OmnikinWarning", "IllConditionedWarning",
    "RollerPatternWarning", "ImplausibleValueWarning", "MissingDependencyError",
    "interop", "robot_from_urdf", "write_mcap",
    "__version__",
]
