"""The controller interface, the control laws of the paper (Sec IV), their gain design, and
wheel-speed limits."""

from .controller import (
    ControlOutput,
    Controller,
    ControlStep,
    KernelLaw,
    controller_name,
    wraps_heading,
)
from .design import exponential_for_settling_time, lqr_exponential, lqr_pi, pi_for_damping
from .laws import ExponentialController, PIController, tracking_error
from .limits import desaturate, rate_limited, saturation_scale

__all__ = [
    "Controller",
    "ControlStep",
    "ControlOutput",
    "KernelLaw",
    "controller_name",
    "wraps_heading",
    "ExponentialController",
    "PIController",
    "tracking_error",
    "desaturate",
    "saturation_scale",
    "rate_limited",
    "exponential_for_settling_time",
    "pi_for_damping",
    "lqr_exponential",
    "lqr_pi",
]
