"""Control laws of the paper (Sec IV) and wheel-speed limits."""

from .laws import ExponentialController, PIController, tracking_error
from .limits import desaturate, saturation_scale

__all__ = ["ExponentialController", "PIController", "tracking_error", "desaturate",
           "saturation_scale"]
