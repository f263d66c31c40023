"""The :class:`Target` protocol and the fixed-pose :class:`StaticTarget`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from .._checks import finite_array, number
from ..errors import SimulationError

__all__ = ["Target", "StaticTarget", "as_times"]


# ------------------------------------------------------------------------------ the protocol
@runtime_checkable
class Target(Protocol):
    """What a controller tracks.  ``is_static`` is True when the velocity is always zero.

    Attributes
    ----------
    is_static : bool
        True when the velocity is always zero.

    Examples
    --------
    >>> isinstance(StaticTarget((0.0, 0.0, 0.0)).is_static, bool)
    True
    """

    @property
    def is_static(self) -> bool:
        """True when the velocity is always zero (read-only: frozen targets satisfy it)."""
        ...

    def evaluate(self, t: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """t: float array (K,) [s] → (pose (K,3) = (x*, y*, θ*), velocity (K,3) = (ẋ*, ẏ*, θ̇*)), world frame.
        θ* is continuous (unwrapped: no 2π jumps along t, for any sampling)."""
        ...


def as_times(t) -> np.ndarray:
    """``t`` as a 1-D float array of finite times [s] (a number is one time)."""
    try:
        arr = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise SimulationError(f"t must be an array of times [s], got {type(t).__name__}") from None
    if arr.ndim == 0:
        arr = arr.reshape(1)
    elif arr.ndim != 1:
        raise SimulationError(f"t must be a 1-D array of times [s], got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        i = int(np.argmax(bad))
        raise SimulationError(f"t[{i}] = {arr[i]}: times must be finite")
    return arr


# ------------------------------------------------------------------------------ static target
@dataclass(frozen=True)
class StaticTarget:
    """A fixed pose (x, y, θ) [m, m, rad] in the world frame; its velocity is zero.

    >>> StaticTarget.from_degrees(-5.0, -8.0, 90.0).evaluate([0.0, 1.0])[0].round(4).tolist()
    [[-5.0, -8.0, 1.5708], [-5.0, -8.0, 1.5708]]

    Parameters
    ----------
    pose : (x, y, θ)
        The target pose [m, m, rad].

    Examples
    --------
    >>> pose, vel = StaticTarget((1.0, 2.0, 0.5)).evaluate([0.0, 1.0])
    >>> pose.tolist(), vel.tolist()
    ([[1.0, 2.0, 0.5], [1.0, 2.0, 0.5]], [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    """

    pose: tuple[float, float, float]
    is_static: bool = field(default=True, init=False)

    def __post_init__(self) -> None:
        arr = finite_array(
            "StaticTarget.pose",
            self.pose,
            3,
            "coordinate (x [m], y [m], theta [rad])",
            error=SimulationError,
        )
        if arr.shape != (3,):
            raise SimulationError(
                f"StaticTarget.pose has shape {arr.shape}: expected (3,) = "
                "(x [m], y [m], theta [rad])"
            )
        object.__setattr__(self, "pose", tuple(float(v) for v in arr))

    @classmethod
    def from_degrees(cls, x: float, y: float, theta_deg: float) -> StaticTarget:
        """A static target with the heading in degrees."""
        return cls((x, y, math.radians(number("theta_deg", theta_deg))))

    @property
    def x(self) -> float:
        return self.pose[0]

    @property
    def y(self) -> float:
        return self.pose[1]

    @property
    def theta(self) -> float:
        return self.pose[2]

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray]:
        """The pose repeated for each time (K, 3), and zero velocity (K, 3)."""
        k = as_times(t).shape[0]
        return np.tile(np.asarray(self.pose), (k, 1)), np.zeros((k, 3))

    def to_mapping(self) -> dict:
        """The scenario-file form, accepted by :func:`target_from_mapping`."""
        return {"type": "static", "x": self.x, "y": self.y, "theta_rad": self.theta}
