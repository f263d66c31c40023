"""Moving targets x*(t) with exact derivatives (:class:`TrajectoryTarget`) and the paper's three
moving targets (Eq.51–52)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from types import MappingProxyType

import numpy as np

from ..errors import ConfigError, SimulationError
from .expressions import Expression, parse_expression
from .base import as_times
from .heading import TangentHeading
from .._checks import show

__all__ = [
    "TrajectoryTarget",
    "paper_moving_target",
    "PAPER_MOVING_TARGETS",
    "require_finite",
    "check_paper_name",
]

#: Eq.51–52: x*(t), y*(t) of the three moving targets (t in seconds; the period is 1 s).
PAPER_MOVING_TARGETS = MappingProxyType(
    {
        "three_omni": ("2*cos(2*pi*t)", "2*sin(2*pi*t)"),
        "four_mecanum": ("1.2 + 0.7*sin(2*pi*t)", "0.9 + 0.7*sin(4*pi*t)"),
        "six_omni": ("t", "4*sin(2*pi*t)"),
    }
)


# ------------------------------------------------------------------------------ moving target
def require_finite(label: str, t: np.ndarray, values: dict) -> None:
    for name, v in values.items():
        bad = ~np.isfinite(v)
        if bad.any():
            i = int(np.argmax(bad))
            raise SimulationError(
                f"target {label}: {name} = {v[i]} at t = {t[i]:.6g} s: "
                "must be finite (is the expression defined there?)"
            )


@dataclass(frozen=True)
class TrajectoryTarget:
    """A moving target x*(t), y*(t) with exact derivatives; θ* tangent (Eq.48) or explicit.

    Build one with :meth:`from_expressions` (text, e.g. from a file), :meth:`from_functions`
    (trusted Python code on sympy) or :func:`paper_moving_target`.

    Attributes
    ----------
    x, y : Expression
        x*(t), y*(t) [m] with their exact first and second derivatives.
    theta : Expression or None
        An explicit θ*(t) [rad] (its exact derivative is θ̇*), or None for the tangent heading
        θ* = atan2(ẏ*, ẋ*) (Eq.48) with θ̇* = (ẋ*ÿ* − ẏ*ẍ*)/(ẋ*² + ẏ*²) (Eq.50, erratum 8),
        made continuous as described in the module docstring.
    name : str or None
        A label for reports and error messages.

    Examples
    --------
    >>> circle = TrajectoryTarget.from_expressions(x="2*cos(t)", y="2*sin(t)")
    >>> pose, vel = circle.evaluate([0.0])
    >>> pose.round(6).tolist(), vel.round(6).tolist()
    ([[2.0, 0.0, 1.570796]], [[0.0, 2.0, 1.0]])
    """

    x: Expression
    y: Expression
    theta: Expression | None = None
    name: str | None = None
    is_static: bool = field(default=False, init=False)
    _heading: TangentHeading | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for key in ("x", "y", "theta"):
            value = getattr(self, key)
            if value is None and key == "theta":
                continue
            if not isinstance(value, Expression):
                raise SimulationError(
                    f"TrajectoryTarget.{key} = {show(value)}: expected an omnikin Expression (use "
                    "TrajectoryTarget.from_expressions or .from_functions)"
                )
        if self.name is not None and not isinstance(self.name, str):
            raise SimulationError(f"TrajectoryTarget.name = {show(self.name)}: must be a string")
        if self.theta is None:
            object.__setattr__(self, "_heading", TangentHeading(self._rates, self.label))

    # -------------------------------------------------------------------- constructors
    @classmethod
    def from_expressions(
        cls, x: str, y: str, theta: str | None = None, *, name: str | None = None
    ) -> TrajectoryTarget:
        """A target from expressions in the language of :mod:`omnikin.targets.expressions`.

        Raises :class:`~omnikin.ExpressionError` naming the argument and column.

        >>> TrajectoryTarget.from_expressions("t", "0", theta="0.5*t").evaluate([2.0])[1].tolist()
        [[1.0, 0.0, 0.5]]
        """

        def parse(text, key):
            if isinstance(text, (int, float)) and not isinstance(text, bool):
                text = repr(text)
            return parse_expression(text, name=key)

        return cls(
            parse(x, "x"),
            parse(y, "y"),
            None if theta is None else parse(theta, "theta"),
            name=name,
        )

    @classmethod
    def from_functions(cls, x, y, theta=None, *, name: str | None = None) -> TrajectoryTarget:
        """A target from trusted code: each of x, y, theta is a callable that takes the sympy
        time symbol and returns a sympy expression (or number), or is such an expression in a
        symbol named ``t``.  Derivatives are exact (``sympy.diff``).

        >>> import sympy
        >>> target = TrajectoryTarget.from_functions(lambda t: 2 * sympy.cos(2 * sympy.pi * t),
        ...                                          lambda t: 2 * sympy.sin(2 * sympy.pi * t))
        >>> target.expressions["x"]
        '2*cos(2*pi*t)'
        """
        from .expressions import time_symbol

        def build(f, key):
            if callable(f):
                f = f(time_symbol())
            return Expression.from_sympy(f, name=key)

        return cls(
            build(x, "x"),
            build(y, "y"),
            None if theta is None else build(theta, "theta"),
            name=name,
        )

    # -------------------------------------------------------------------- description
    @property
    def label(self) -> str:
        return self.name if self.name else f"x* = {self.x.text!r}, y* = {self.y.text!r}"

    @property
    def expressions(self) -> dict[str, str | None]:
        """The source texts: ``{"x": ..., "y": ..., "theta": ... or None}``."""
        return {
            "x": self.x.text,
            "y": self.y.text,
            "theta": None if self.theta is None else self.theta.text,
        }

    @property
    def heading(self) -> str:
        """``"tangent"`` (Eq.48) or ``"explicit"``."""
        return "tangent" if self.theta is None else "explicit"

    def to_mapping(self) -> dict:
        """The scenario-file form, accepted by :func:`target_from_mapping`."""
        out = {"type": "trajectory", "x": self.x.text, "y": self.y.text}
        if self.theta is not None:
            out["theta"] = self.theta.text
        return out

    # -------------------------------------------------------------------- evaluation
    def _rates(self, t):
        fx, fy = self.x.callables, self.y.callables
        return fx[1](t), fy[1](t), fx[2](t), fy[2](t)

    def derivatives(self, t) -> dict[str, np.ndarray]:
        """``x_dot, y_dot, x_ddot, y_ddot, theta_dot`` (each (K,)) — for comparing with
        :func:`printed_paper_derivatives`."""
        t = as_times(t)
        _, velocity = self.evaluate(t)
        _, dx, ddx = self.x.evaluate(t)
        _, dy, ddy = self.y.evaluate(t)
        return {"x_dot": dx, "y_dot": dy, "x_ddot": ddx, "y_ddot": ddy, "theta_dot": velocity[:, 2]}

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray]:
        """t: float array (K,) [s] → (pose (K,3) = (x*, y*, θ*), velocity (K,3) = (ẋ*, ẏ*, θ̇*)).

        Raises :class:`~omnikin.SimulationError` where a value is not finite or the tangent
        heading is undefined (see the module docstring).
        """
        t = as_times(t)
        x, dx, ddx = self.x.evaluate(t)
        y, dy, ddy = self.y.evaluate(t)
        require_finite(self.label, t, {"x*": x, "y*": y, "x*'": dx, "y*'": dy})
        if self.theta is None:
            require_finite(self.label, t, {"x*''": ddx, "y*''": ddy})
            heading = self._heading
            assert heading is not None  # set by __post_init__ when theta is None
            theta, omega = heading.evaluate(t, dx, dy, ddx, ddy)
        else:
            theta, omega, _ = self.theta.evaluate(t)
            require_finite(self.label, t, {"theta*": theta, "theta*'": omega})
        return np.column_stack([x, y, theta]), np.column_stack([dx, dy, omega])


# ------------------------------------------------------------------------------ the paper
def check_paper_name(name) -> str:
    if not isinstance(name, str) or name not in PAPER_MOVING_TARGETS:
        raise ConfigError(
            f"unknown paper target {name!r}; expected one of: {', '.join(PAPER_MOVING_TARGETS)}"
        )
    return name


@cache
def _paper_target(name: str) -> TrajectoryTarget:
    x, y = PAPER_MOVING_TARGETS[name]
    return TrajectoryTarget.from_expressions(x, y, name=name)


def paper_moving_target(name: str) -> TrajectoryTarget:
    """The moving target of Eq.51–52 for ``"three_omni"``, ``"four_mecanum"`` or ``"six_omni"``.

    Derivatives are exact (so errata 9–11 are fixed by construction) and θ* is the continuous
    tangent heading (Eq.48) with θ̇* of Eq.50 with the squared denominator (erratum 8).  Time is
    in seconds as printed, so the targets have a period of 1 s (the three-omni target moves at
    4π ≈ 12.6 m/s, erratum 12); the simulation horizon is the caller's choice.

    Parameters
    ----------
    name : {"three_omni", "four_mecanum", "six_omni"}
        Which of the paper's robots.

    Returns
    -------
    TrajectoryTarget

    Raises
    ------
    ExpressionError
        An unknown name.

    Examples
    --------
    >>> pose, vel = paper_moving_target("three_omni").evaluate([0.0])
    >>> pose.round(6).tolist()
    [[2.0, 0.0, 1.570796]]
    """
    return _paper_target(check_paper_name(name))
