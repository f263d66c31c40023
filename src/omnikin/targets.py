"""Targets for the controllers: a fixed pose, or a moving pose x*(t) of Sec V.B (Eq.48–56).

Every target follows the :class:`Target` protocol: ``evaluate(t)`` takes a float array of times
(K,) [s] and returns the world-frame pose (K, 3) = (x*, y*, θ*) [m, m, rad] and its velocity
(K, 3) = (ẋ*, ẏ*, θ̇*) [m/s, m/s, rad/s].  θ* is continuous in t (no 2π jumps), whatever the
sampling.

A :class:`TrajectoryTarget` takes x*(t) and y*(t) with exact first and second derivatives
(symbolic, :mod:`omnikin.expressions`) and, unless an explicit θ*(t) is given, the tangent
heading of Eq.48, θ* = atan2(ẏ*, ẋ*), with the rate of Eq.50 as it should be printed (ERRATA 8):

    θ̇* = (ẋ*ÿ* − ẏ*ẍ*) / (ẋ*² + ẏ*²).

The continuous branch of the tangent heading
--------------------------------------------
θ*(t) = atan2(ẏ*(t), ẋ*(t)) + 2π·k(t): the atan2 value is exact at every query time; the integer
k(t) is read off an internal grid that starts at t = 0 (where k = 0) and does not depend on the
query times.  The grid has a base step of :data:`HEADING_GRID_STEP`; an interval is accepted
only if the wrapped change of atan2 across it agrees (to 0.1 rad) with the trapezoid integral of
the exact θ̇*, and |θ̇*|·h ≤ 1 rad at its ends; otherwise it is bisected (up to
:data:`HEADING_MAX_BISECTIONS` times).  Along the accepted grid the heading is summed from
t = 0, and at a query time the branch nearest to the linear interpolation of the grid is taken.
The grid grows on demand in blocks of 8 s and is kept (a private, deterministic cache), so
repeated single-time queries, as a simulator makes, are cheap.  Features finer than the grid at
which the tangent turns a full 2π between two grid points while turning slowly at both of them
are below its resolution; such a trajectory needs an explicit θ*.

A trajectory that stops (ẋ* = ẏ* = 0) has no tangent heading there, and θ̇* is unbounded near it.
The heading is then defined only from t = 0 up to the first stop (or an interval the bisection
cannot resolve); a query at or beyond it raises :class:`~omnikin.SimulationError` — so does
x* = t², y* = 0, which stops at t = 0.  Give an explicit ``theta`` for such trajectories.
Non-finite values never leave :meth:`TrajectoryTarget.evaluate`: they raise
:class:`~omnikin.SimulationError` naming the quantity and the time.

The paper's targets
-------------------
:func:`paper_moving_target` gives the three moving targets of Eq.51–52 with their exact
derivatives (ERRATA 9–11 are thereby fixed); :class:`PrintedPaperTarget` and
:func:`printed_paper_derivatives` reproduce the *printed* Eq.53–56 and Eq.50 literally, for the
report that compares the two.

>>> target = paper_moving_target("three_omni")
>>> pose, velocity = target.evaluate([0.0, 1.0])
>>> pose.round(6).tolist()
[[2.0, 0.0, 1.570796], [2.0, 0.0, 7.853982]]
>>> velocity[:, 2].round(6).tolist()
[6.283185, 6.283185]
"""

from __future__ import annotations

import math
import threading
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from types import MappingProxyType
from typing import Protocol, runtime_checkable

import numpy as np

from .errors import ConfigError, ExpressionError, SimulationError
from .expressions import MAX_LITERAL, Expression, parse_expression
from .schema import Field

__all__ = [
    "Target",
    "StaticTarget",
    "TrajectoryTarget",
    "PrintedPaperTarget",
    "paper_moving_target",
    "printed_paper_derivatives",
    "target_from_mapping",
    "PAPER_MOVING_TARGETS",
    "PRINTED_PAPER_DERIVATIVES",
    "PRINTED_DENOMINATOR_FLOOR",
    "HEADING_GRID_STEP",
    "HEADING_MAX_BISECTIONS",
    "MAX_HEADING_TIME",
]

#: Base step of the internal grid that fixes the branch of a tangent heading [s].
HEADING_GRID_STEP = 1.0 / 128.0
#: How many times an internal grid interval may be halved before the heading counts as undefined.
HEADING_MAX_BISECTIONS = 28
#: Largest |t| [s] at which a tangent heading is resolved (the internal grid grows up to it).
MAX_HEADING_TIME = 1.0e4
#: Magnitude [m/s] below which the printed denominator ẋ* + ẏ* of Eq.50 is replaced by ±this value.
PRINTED_DENOMINATOR_FLOOR = 1e-3

_TURN_TOLERANCE = 0.1   # rad: |wrapped Δatan2 − trapezoid ∫θ̇*| on an accepted interval
_MAX_TURN = 1.0         # rad: largest |θ̇*|·h at the ends of an accepted interval
_BLOCK = 1024           # base steps added at a time (8 s)
_MAX_PENDING = 16384    # unresolved intervals bisected at once; more: the heading is undefined
_TWO_PI = 2.0 * math.pi

#: Eq.51–52: x*(t), y*(t) of the three moving targets (t in seconds; the period is 1 s).
PAPER_MOVING_TARGETS = MappingProxyType({
    "three_omni": ("2*cos(2*pi*t)", "2*sin(2*pi*t)"),
    "four_mecanum": ("1.2 + 0.7*sin(2*pi*t)", "0.9 + 0.7*sin(4*pi*t)"),
    "six_omni": ("t", "4*sin(2*pi*t)"),
})

#: Eq.53–56 exactly as printed (several are wrong: ERRATA 9–11).  Keys x_dot, y_dot, x_ddot, y_ddot.
PRINTED_PAPER_DERIVATIVES = MappingProxyType({
    "three_omni": MappingProxyType({
        "x_dot": "-4*pi*sin(2*pi*t)", "y_dot": "4*pi*cos(2*pi*t)",
        "x_ddot": "8*pi*cos(2*pi*t)", "y_ddot": "-8*pi*sin(2*pi*t)"}),
    "four_mecanum": MappingProxyType({
        "x_dot": "1.4*pi*cos(2*pi*t)", "y_dot": "2.8*cos(4*pi*t)",
        "x_ddot": "-2.8*pi*sin(2*pi*t)", "y_ddot": "-4.6*sin(4*pi*t)"}),
    "six_omni": MappingProxyType({
        "x_dot": "1", "y_dot": "8*pi*sin(2*pi*t)",
        "x_ddot": "0", "y_ddot": "-16*pi*sin(2*pi*t)"}),
})


# ------------------------------------------------------------------------------ the protocol
@runtime_checkable
class Target(Protocol):
    """What a controller tracks.  ``is_static`` is True when the velocity is always zero."""

    is_static: bool

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray]:
        """t: float array (K,) [s] → (pose (K,3) = (x*, y*, θ*), velocity (K,3) = (ẋ*, ẏ*, θ̇*)), world frame.
        θ* is continuous (unwrapped: no 2π jumps along t, for any sampling)."""
        ...


def _as_times(t) -> np.ndarray:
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
    """

    pose: tuple[float, float, float]
    is_static: bool = field(default=True, init=False)

    def __post_init__(self) -> None:
        try:
            arr = np.asarray(self.pose, dtype=float)
        except (TypeError, ValueError):
            raise SimulationError(f"StaticTarget.pose = {self.pose!r}: expected three numbers "
                                  "(x [m], y [m], theta [rad])") from None
        if arr.shape != (3,):
            raise SimulationError(f"StaticTarget.pose has shape {arr.shape}: expected (3,) = "
                                  "(x [m], y [m], theta [rad])")
        if not np.isfinite(arr).all():
            raise SimulationError(f"StaticTarget.pose = {tuple(arr.tolist())}: must be finite")
        object.__setattr__(self, "pose", tuple(float(v) for v in arr))

    @classmethod
    def from_degrees(cls, x: float, y: float, theta_deg: float) -> "StaticTarget":
        """A static target with the heading in degrees."""
        if isinstance(theta_deg, (bool, str, bytes)) or not isinstance(theta_deg, (int, float)):
            try:
                theta_deg = float(theta_deg)      # numpy scalars
            except (TypeError, ValueError):
                raise SimulationError(f"theta_deg = {theta_deg!r}: must be a number "
                                      f"(degrees)") from None
        return cls((x, y, math.radians(theta_deg)))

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
        k = _as_times(t).shape[0]
        return np.tile(np.asarray(self.pose), (k, 1)), np.zeros((k, 3))

    def to_mapping(self) -> dict:
        """The scenario-file form, accepted by :func:`target_from_mapping`."""
        return {"type": "static", "x": self.x, "y": self.y, "theta_rad": self.theta}


# ------------------------------------------------------------------------------ the heading
class _Side:
    """The grid on one side of t = 0, as τ = |t| ascending, with the summed heading."""

    __slots__ = ("tau", "theta", "reach", "stop")

    def __init__(self, tau, theta, reach, stop):
        self.tau = tau          # node times |t| [s], ascending, starting at 0
        self.theta = theta      # continuous heading at the nodes [rad]
        self.reach = reach      # base-grid index covered
        self.stop = stop        # τ beyond which the heading is undefined, or None


class _TangentHeading:
    """θ*(t) = atan2(ẏ*, ẋ*) + 2πk(t), the branch fixed on an internal grid from t = 0."""

    def __init__(self, rates, label: str):
        self._rates = rates     # t -> (ẋ, ẏ, ẍ, ÿ); the acceleration is d/dt of the velocity
        self._label = label
        self._lock = threading.Lock()
        self._sides: dict[int, _Side] = {}

    def _values(self, t):
        vx, vy, ax, ay = self._rates(t)
        with np.errstate(all="ignore"):
            speed2 = vx * vx + vy * vy
            phi = np.arctan2(vy, vx)
            omega = (vx * ay - vy * ax) / speed2
        ok = (speed2 > 0) & np.isfinite(phi) & np.isfinite(omega)
        return phi, omega, ok

    def _accept(self, h, pa, pb, wa, wb, oka, okb):
        d = np.pi - np.mod(np.pi - (pb - pa), _TWO_PI)
        with np.errstate(all="ignore"):
            s = 0.5 * h * (wa + wb)
            turn = np.maximum(np.abs(wa), np.abs(wb)) * np.abs(h)
            return oka & okb & (np.abs(d - s) <= _TURN_TOLERANCE) & (turn <= _MAX_TURN)

    def _side(self, sign: int) -> _Side:
        side = self._sides.get(sign)
        if side is None:
            phi, _, ok = self._values(np.zeros(1))
            if ok[0]:
                side = _Side(np.zeros(1), phi.copy(), 0, None)
            else:
                side = _Side(np.zeros(0), np.zeros(0), 0, 0.0)
            self._sides[sign] = side
        return side

    def _extend(self, side: _Side, sign: int, need: float) -> None:
        h = HEADING_GRID_STEP
        while side.stop is None and side.reach * h <= need:
            i0 = side.reach
            i1 = (int(need / h) // _BLOCK + 1) * _BLOCK
            tau = np.arange(i0, i1 + 1, dtype=float) * h
            phi, omega, ok = self._values(sign * tau)
            bad = ~ok
            if bad.any():       # nothing beyond the first undefined node matters
                j = int(np.argmax(bad))
                tau, phi, omega, ok = tau[:j + 1], phi[:j + 1], omega[:j + 1], ok[:j + 1]
            good = self._accept(sign * np.diff(tau), phi[:-1], phi[1:], omega[:-1], omega[1:],
                                ok[:-1], ok[1:])
            extra_tau, extra_phi = [], []
            stop = None
            idx = np.flatnonzero(~good)
            if idx.size:
                ta, tb = tau[idx], tau[idx + 1]
                pa, pb, wa, wb = phi[idx], phi[idx + 1], omega[idx], omega[idx + 1]
                oka, okb = ok[idx], ok[idx + 1]
                for _ in range(HEADING_MAX_BISECTIONS):
                    if ta.size == 0:
                        break
                    tm = 0.5 * (ta + tb)
                    pm, wm, okm = self._values(sign * tm)
                    extra_tau.append(tm)
                    extra_phi.append(pm)
                    left = self._accept(sign * (tm - ta), pa, pm, wa, wm, oka, okm)
                    right = self._accept(sign * (tb - tm), pm, pb, wm, wb, okm, okb)
                    ta = np.concatenate([ta[~left], tm[~right]])
                    tb = np.concatenate([tm[~left], tb[~right]])
                    pa = np.concatenate([pa[~left], pm[~right]])
                    pb = np.concatenate([pm[~left], pb[~right]])
                    wa = np.concatenate([wa[~left], wm[~right]])
                    wb = np.concatenate([wm[~left], wb[~right]])
                    oka = np.concatenate([oka[~left], okm[~right]])
                    okb = np.concatenate([okm[~left], okb[~right]])
                    # An interval that starts at an undefined point is never accepted, nor is the
                    # one that ends there, to its left: the stop lies left of it, so drop it (else
                    # a trajectory that stops doubles the pending intervals at every bisection).
                    if not oka.all():
                        ta, tb, pa, pb, wa, wb, oka, okb = (
                            v[oka] for v in (ta, tb, pa, pb, wa, wb, oka, okb))
                    if ta.size > _MAX_PENDING:      # unresolvable here: the heading stops
                        break
                if ta.size:
                    stop = float(ta.min())
            all_tau = np.concatenate([tau] + extra_tau)
            all_phi = np.concatenate([phi] + extra_phi)
            order = np.argsort(all_tau, kind="stable")
            all_tau, all_phi = all_tau[order], all_phi[order]
            if stop is not None:
                keep = all_tau <= stop
                all_tau, all_phi = all_tau[keep], all_phi[keep]
            if stop is None and bad.any():          # cannot happen: the last interval fails
                stop = float(all_tau[-1])
            # all_tau[0] is the last node already stored (same phi): sum the wrapped steps
            steps = np.pi - np.mod(np.pi - np.diff(all_phi), _TWO_PI)
            theta = side.theta[-1] + np.concatenate([[0.0], np.cumsum(steps)])
            side.tau = np.concatenate([side.tau, all_tau[1:]])
            side.theta = np.concatenate([side.theta, theta[1:]])
            side.reach = i1
            side.stop = stop

    def _undefined(self, t: float) -> SimulationError:
        return SimulationError(
            f"target {self._label}: the tangent heading theta* = atan2(y*', x*') (Eq.48) is "
            f"undefined at t = {t:.6g} s: the trajectory stops there (x*' = y*' = 0), turns "
            f"faster than can be resolved, or its velocity is not finite, and the heading has no "
            f"continuous branch past it; give an explicit theta expression")

    def evaluate(self, t, vx, vy, ax, ay) -> tuple[np.ndarray, np.ndarray]:
        """Continuous θ* and θ̇* (Eq.50, squared denominator) at the times ``t``."""
        with np.errstate(all="ignore"):
            speed2 = vx * vx + vy * vy
            phi = np.arctan2(vy, vx)
            omega = (vx * ay - vy * ax) / speed2
        theta = np.empty_like(phi)
        for sign in (1, -1):
            mask = t >= 0 if sign > 0 else t < 0
            if not mask.any():
                continue
            tau = np.abs(t[mask])
            need = float(tau.max())
            if need > MAX_HEADING_TIME:
                raise SimulationError(
                    f"target {self._label}: t = {sign * need:g} s is beyond the "
                    f"{MAX_HEADING_TIME:g} s up to which a tangent heading is resolved; give an "
                    f"explicit theta expression for longer runs")
            with self._lock:
                side = self._side(sign)
                self._extend(side, sign, need)
                nodes, values, stop = side.tau, side.theta, side.stop
            if stop is not None and (nodes.size == 0 or (tau > stop).any()):
                raise self._undefined(sign * stop)
            if nodes.size == 1:
                ref = np.full(tau.shape, values[0])
            else:
                i = np.clip(np.searchsorted(nodes, tau, side="right") - 1, 0, nodes.size - 2)
                w = (tau - nodes[i]) / (nodes[i + 1] - nodes[i])
                ref = values[i] + w * (values[i + 1] - values[i])
            p = phi[mask]
            theta[mask] = p + _TWO_PI * np.round((ref - p) / _TWO_PI)
        bad = ~((speed2 > 0) & np.isfinite(omega))   # a stop exactly at a query time
        if bad.any():
            raise self._undefined(float(t[np.argmax(bad)]))
        return theta, omega


# ------------------------------------------------------------------------------ moving target
def _require_finite(label: str, t: np.ndarray, values: dict) -> None:
    for name, v in values.items():
        bad = ~np.isfinite(v)
        if bad.any():
            i = int(np.argmax(bad))
            raise SimulationError(f"target {label}: {name} = {v[i]} at t = {t[i]:.6g} s: "
                                  "must be finite (is the expression defined there?)")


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
        θ* = atan2(ẏ*, ẋ*) (Eq.48) with θ̇* = (ẋ*ÿ* − ẏ*ẍ*)/(ẋ*² + ẏ*²) (Eq.50, ERRATA 8),
        made continuous as described in the module docstring.
    name : str or None
        A label for reports and error messages.
    """

    x: Expression
    y: Expression
    theta: Expression | None = None
    name: str | None = None
    is_static: bool = field(default=False, init=False)
    _heading: _TangentHeading | None = field(default=None, init=False, repr=False,
                                             compare=False)

    def __post_init__(self) -> None:
        for key in ("x", "y", "theta"):
            value = getattr(self, key)
            if value is None and key == "theta":
                continue
            if not isinstance(value, Expression):
                raise SimulationError(
                    f"TrajectoryTarget.{key} = {value!r}: expected an omnikin Expression (use "
                    "TrajectoryTarget.from_expressions or .from_functions)")
        if self.name is not None and not isinstance(self.name, str):
            raise SimulationError(f"TrajectoryTarget.name = {self.name!r}: must be a string")
        if self.theta is None:
            object.__setattr__(self, "_heading", _TangentHeading(self._rates, self.label))

    # -------------------------------------------------------------------- constructors
    @classmethod
    def from_expressions(cls, x: str, y: str, theta: str | None = None, *,
                         name: str | None = None) -> "TrajectoryTarget":
        """A target from expressions in the language of :mod:`omnikin.expressions`.

        Raises :class:`~omnikin.ExpressionError` naming the argument and column.

        >>> TrajectoryTarget.from_expressions("t", "0", theta="0.5*t").evaluate([2.0])[1].tolist()
        [[1.0, 0.0, 0.5]]
        """
        def parse(text, key):
            if isinstance(text, (int, float)) and not isinstance(text, bool):
                text = repr(text)
            return parse_expression(text, name=key)

        return cls(parse(x, "x"), parse(y, "y"),
                   None if theta is None else parse(theta, "theta"), name=name)

    @classmethod
    def from_functions(cls, x, y, theta=None, *, name: str | None = None) -> "TrajectoryTarget":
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

        return cls(build(x, "x"), build(y, "y"),
                   None if theta is None else build(theta, "theta"), name=name)

    # -------------------------------------------------------------------- description
    @property
    def label(self) -> str:
        return self.name if self.name else f"x* = {self.x.text!r}, y* = {self.y.text!r}"

    @property
    def expressions(self) -> dict[str, str | None]:
        """The source texts: ``{"x": ..., "y": ..., "theta": ... or None}``."""
        return {"x": self.x.text, "y": self.y.text,
                "theta": None if self.theta is None else self.theta.text}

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
        t = _as_times(t)
        _, velocity = self.evaluate(t)
        _, dx, ddx = self.x.evaluate(t)
        _, dy, ddy = self.y.evaluate(t)
        return {"x_dot": dx, "y_dot": dy, "x_ddot": ddx, "y_ddot": ddy,
                "theta_dot": velocity[:, 2]}

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray]:
        """t: float array (K,) [s] → (pose (K,3) = (x*, y*, θ*), velocity (K,3) = (ẋ*, ẏ*, θ̇*)).

        Raises :class:`~omnikin.SimulationError` where a value is not finite or the tangent
        heading is undefined (see the module docstring).
        """
        t = _as_times(t)
        x, dx, ddx = self.x.evaluate(t)
        y, dy, ddy = self.y.evaluate(t)
        _require_finite(self.label, t, {"x*": x, "y*": y, "x*'": dx, "y*'": dy})
        if self.theta is None:
            _require_finite(self.label, t, {"x*''": ddx, "y*''": ddy})
            theta, omega = self._heading.evaluate(t, dx, dy, ddx, ddy)
        else:
            theta, omega, _ = self.theta.evaluate(t)
            _require_finite(self.label, t, {"theta*": theta, "theta*'": omega})
        return np.column_stack([x, y, theta]), np.column_stack([dx, dy, omega])


# ------------------------------------------------------------------------------ the paper
def _check_paper_name(name) -> str:
    if not isinstance(name, str) or name not in PAPER_MOVING_TARGETS:
        raise ConfigError(f"unknown paper target {name!r}; expected one of: "
                          f"{', '.join(PAPER_MOVING_TARGETS)}")
    return name


@lru_cache(maxsize=None)
def _paper_target(name: str) -> TrajectoryTarget:
    x, y = PAPER_MOVING_TARGETS[name]
    return TrajectoryTarget.from_expressions(x, y, name=name)


def paper_moving_target(name: str) -> TrajectoryTarget:
    """The moving target of Eq.51–52 for ``"three_omni"``, ``"four_mecanum"`` or ``"six_omni"``.

    Derivatives are exact (so ERRATA 9–11 are fixed by construction) and θ* is the continuous
    tangent heading (Eq.48) with θ̇* of Eq.50 with the squared denominator (ERRATA 8).  Time is
    in seconds as printed, so the targets have a period of 1 s (the three-omni target moves at
    4π ≈ 12.6 m/s, ERRATA 12); the simulation horizon is the caller's choice.
    """
    return _paper_target(_check_paper_name(name))


@lru_cache(maxsize=None)
def _printed_expressions(name: str):
    x, y = PAPER_MOVING_TARGETS[name]
    printed = PRINTED_PAPER_DERIVATIVES[name]
    return (parse_expression(x), parse_expression(y),
            {key: parse_expression(text) for key, text in printed.items()})


def printed_paper_derivatives(name: str, t, *,
                              floor: float = PRINTED_DENOMINATOR_FLOOR) -> dict[str, np.ndarray]:
    """The *printed* Eq.53–56 and Eq.50 of the paper for one of its moving targets.

    Returns arrays (K,) ``x_dot, y_dot, x_ddot, y_ddot`` (Eq.53–56 as printed, errors included),
    ``denominator`` = ẋ* + ẏ* (Eq.50 as printed, without squares), ``guarded`` (where
    |denominator| < ``floor``) and ``theta_dot`` = (ẋ*ÿ* − ẏ*ẍ*)/denominator with the denominator
    replaced by ±``floor`` (its sign kept, + at an exact zero) where it is guarded — the printed
    formula has poles where ẋ* = −ẏ*; near them the literal value is huge, never inf or nan.
    Compare with ``paper_moving_target(name).derivatives(t)``.
    """
    name = _check_paper_name(name)
    t = _as_times(t)
    if not (isinstance(floor, (int, float)) and math.isfinite(floor) and floor > 0):
        raise SimulationError(f"floor = {floor!r}: must be a finite number > 0")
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
    """

    name: str
    is_static: bool = field(default=False, init=False)
    _heading: _TangentHeading | None = field(default=None, init=False, repr=False,
                                             compare=False)

    def __post_init__(self) -> None:
        _check_paper_name(self.name)
        printed = _printed_expressions(self.name)[2]
        vx, vy = printed["x_dot"].callables, printed["y_dot"].callables

        def rates(t):   # the printed velocity and its exact time derivative (for the branch)
            return vx[0](t), vy[0](t), vx[1](t), vy[1](t)

        object.__setattr__(self, "_heading",
                           _TangentHeading(rates, f"{self.name} (printed Eq.53-56)"))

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
        t = _as_times(t)
        x, y, _ = _printed_expressions(self.name)
        d = printed_paper_derivatives(self.name, t)
        vx, vy = d["x_dot"], d["y_dot"]
        # the branch of atan2 follows the printed velocity; its own rate is only used for that
        theta, _ = self._heading.evaluate(t, vx, vy, *self._heading._rates(t)[2:])
        return (np.column_stack([x(t), y(t), theta]),
                np.column_stack([vx, vy, d["theta_dot"]]))


# ------------------------------------------------------------------------------ files
_TYPES = ("static", "trajectory", "paper")


def target_from_mapping(data, field: Field) -> Target:
    """A target from the parsed ``target:`` mapping of a scenario file.

    Accepted forms (lengths in metres, times in seconds; unknown keys are errors)::

        {type: static, x: 1.0, y: 2.0, theta_deg: 90}     # or theta_rad; default 0
        {type: trajectory, x: "2*cos(2*pi*t)", y: "2*sin(2*pi*t)"}   # optional theta: "..."
        {type: paper, name: three_omni}                   # optional formulas: corrected|printed

    Errors name the file and field: ``scenario.yaml: target.x = '__import__(...)': __import__ is
    not an allowed function (column 1); ...``.

    >>> target_from_mapping({"type": "paper", "name": "six_omni"}, Field("s.yaml", "target")).name
    'six_omni'
    """
    if not isinstance(data, Mapping):
        raise field.error(data, "must be a mapping with a 'type' key (static, trajectory, paper)")
    if "type" not in data:
        raise field.fail("missing required key 'type' (static, trajectory or paper)")
    kind = (field / "type").string(data["type"], choices=_TYPES)
    if kind == "static":
        m = field.mapping(data, required=("type", "x", "y"),
                          optional=("theta_deg", "theta_rad"))
        theta = field.angle(m, "theta", required=False, default=0.0)
        return StaticTarget(((field / "x").number(m["x"], limit=1e6),
                             (field / "y").number(m["y"], limit=1e6), theta))
    if kind == "trajectory":
        m = field.mapping(data, required=("type", "x", "y"), optional=("theta",))
        parsed = {}
        for key in ("x", "y", "theta"):
            if key not in m:
                continue
            f = field / key
            value = m[key]
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                f.number(value, limit=MAX_LITERAL)      # inf, nan: "must be a finite number"
                text = repr(value)
            elif isinstance(value, str):
                text = value
            else:
                raise f.error(value, "must be an expression in t (a string) or a number")
            try:
                parsed[key] = parse_expression(text)
            except ExpressionError as exc:
                raise ExpressionError(f.error(value, str(exc)).args[0]) from None
        return TrajectoryTarget(parsed["x"], parsed["y"], parsed.get("theta"))
    m = field.mapping(data, required=("type", "name"), optional=("formulas",))
    name = (field / "name").string(m["name"], choices=tuple(PAPER_MOVING_TARGETS))
    formulas = "corrected" if "formulas" not in m else (field / "formulas").string(
        m["formulas"], choices=("corrected", "printed"))
    return paper_moving_target(name) if formulas == "corrected" else PrintedPaperTarget(name)
