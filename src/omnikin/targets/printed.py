"""The paper's printed Eq.53–56 and Eq.50, reproduced literally (several are wrong; see
``docs/errata.md``), for the report that compares them with the exact derivatives."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from types import MappingProxyType

import numpy as np

from ..errors import SimulationError
from .expressions import parse_expression
from .base import as_times
from .heading import TangentHeading
from .trajectory import PAPER_MOVING_TARGETS, check_paper_name
from .._checks import show

__all__ = [
    "PrintedPaperTarget",
    "printed_paper_derivatives",
    "PRINTED_PAPER_DERIVATIVES",
    "PRINTED_DENOMINATOR_FLOOR",
]

#: Magnitude [m/s] below which the printed denominator ẋ* + ẏ* of Eq.50 is replaced by ±this value.
PRINTED_DENOMINATOR_FLOOR = 1e-3

#: Eq.53–56 exactly as printed (several are wrong: errata 9–11).  Keys x_dot, y_dot, x_ddot, y_ddot.
PRINTED_PAPER_DERIVATIVES = MappingProxyType(
    {
        "three_omni": MappingProxyType(
            {
                "x_dot": "-4*pi*sin(2*pi*t)",
                "y_dot": "4*pi*cos(2*pi*t)",
                "x_ddot": "8*pi*cos(2*pi*t)",
                "y_ddot": "-8*pi*sin(2*pi*t)",
            }
        ),
        "four_mecanum": MappingProxyType(
            {
                "x_dot": "1.4*pi*cos(2*pi*t)",
                "y_dot": "2.8*cos(4*pi*t)",
                "x_ddot": "-2.8*pi*sin(2*pi*t)",
                "y_ddot": "-4.6*sin(4*pi*t)",
            }
        ),
        "six_omni": MappingProxyType(
            {
                "x_dot": "1",
                "y_dot": "8*pi*sin(2*pi*t)",
                "x_ddot": "0",
                "y_ddot": "-16*pi*sin(2*pi*t)",
            }
        ),
    }
)


@cache
def _printed_expressions(name: str):
    x, y = PAPER_MOVING_TARGETS[name]
    printed = PRINTED_PAPER_DERIVATIVES[name]
    return (
        parse_expression(x),
        parse_expression(y),
        {key: parse_expression(text) for key, text in printed.items()},
    )


def printed_paper_derivatives(
    name: str, t, *, floor: float = PRINTED_DENOMINATOR_FLOOR
) -> dict[str, np.ndarray]:
    """The *printed* Eq.53–56 and Eq.50 of the paper for one of its moving targets.

    Returns arrays (K,) ``x_dot, y_dot, x_ddot, y_ddot`` (Eq.53–56 as printed, errors included),
    ``denominator`` = ẋ* + ẏ* (Eq.50 as printed, without squares), ``guarded`` (where
    |denominator| < ``floor``) and ``theta_dot`` = (ẋ*ÿ* − ẏ*ẍ*)/denominator with the denominator
    replaced by ±``floor`` (its sign kept, + at an exact zero) where it is guarded — the printed
    formula has poles where ẋ* = −ẏ*; near them the literal value is huge, never inf or nan.
    Compare with ``paper_moving_target(name).derivatives(t)``.
    """
    name = check_paper_name(name)
    t = as_times(t)
    if not (isinstance(floor, (int, float)) and math.isfinite(floor) and floor > 0):
        raise SimulationError(f"floor = {show(floor)}: must be a finite number > 0")
    _, _, printed = _printed_expressions(name)
    out = {key: printed[key](t) for key in ("x_dot", "y_dot", "x_ddot", "y_ddot")}
    den = out["x_dot"] + out["y_dot"]
    guarded = np.abs(den) < floor
    safe = np.where(guarded, np.where(den < 0, -floor, floor), den)
    out["denominator"] = den
    out["guarded"] = guarded
    out["theta_dot"] = (out["x_dot"] * out["y_ddot"] - out["y_dot"] * out["x_ddot"]) / safe
    return out


@dataclass(frozen=True)
class PrintedPaperTarget:
    """A paper target with the printed (erroneous) Eq.53–56 and Eq.50: a literal reproduction.

    The pose is x*, y* of Eq.51–52 (printed correctly) and θ* = atan2(ẏ*, ẋ*) of Eq.48 evaluated
    with the *printed* ẋ*, ẏ* (made continuous like :class:`TrajectoryTarget`); the velocity is
    the printed (ẋ*, ẏ*) of Eq.53–54 and θ̇* of the printed Eq.50 with its poles guarded as in
    :func:`printed_paper_derivatives`.  So velocity and pose are *not* consistent — that is the
    point of comparing this target with :func:`paper_moving_target`.

    Parameters
    ----------
    name : {"three_omni", "four_mecanum", "six_omni"}
        Which of the paper's targets.

    Examples
    --------
    >>> PrintedPaperTarget("six_omni").is_static
    False
    """

    name: str
    is_static: bool = field(default=False, init=False)
    _heading: TangentHeading | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check_paper_name(self.name)
        printed = _printed_expressions(self.name)[2]
        vx, vy = printed["x_dot"].callables, printed["y_dot"].callables

        def rates(t):  # the printed velocity and its exact time derivative (for the branch)
            return vx[0](t), vy[0](t), vx[1](t), vy[1](t)

        object.__setattr__(
            self, "_heading", TangentHeading(rates, f"{self.name} (printed Eq.53-56)")
        )

    @property
    def expressions(self) -> dict[str, str]:
        """Eq.51–52 positions and the printed Eq.53–56 as texts."""
        x, y = PAPER_MOVING_TARGETS[self.name]
        return {"x": x, "y": y, **PRINTED_PAPER_DERIVATIVES[self.name]}

    def to_mapping(self) -> dict:
        """The scenario-file form, accepted by :func:`target_from_mapping`."""
        return {"type": "paper", "name": self.name, "formulas": "printed"}

    def derivatives(self, t) -> dict[str, np.ndarray]:
        """Same as :func:`printed_paper_derivatives`."""
        return printed_paper_derivatives(self.name, t)

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray]:
        """t: float array (K,) [s] → (pose (K,3), velocity (K,3)) from the printed formulas."""
        t = as_times(t)
        x, y, _ = _printed_expressions(self.name)
        d = printed_paper_derivatives(self.name, t)
        vx, vy = d["x_dot"], d["y_dot"]
        # the branch of atan2 follows the printed velocity; its own rate is only used for that
        heading = self._heading
        assert heading is not None  # set by __post_init__
        theta, _ = heading.evaluate(t, vx, vy, *heading.rates(t)[2:])
        return (np.column_stack([x(t), y(t), theta]), np.column_stack([vx, vy, d["theta_dot"]]))
