"""Interval bounds of a target's expressions between the samples: a pole of x*, y*, θ* or of their
rates anywhere in the run (``x: "tan(t)"``) is found before the first step.

Each expression of :mod:`omnikin.targets.expressions` (the language) is a sympy tree in the time
``t``; here it is bounded over intervals of t by interval arithmetic (sin and cos over their
extrema, tan over its poles, log, sqrt, asin and acos over their domains, ...).  An interval
whose bound is infinite or undefined is bisected, so an over-estimate (``sin(t) - sin(t)``)
shrinks away and a true pole stays.  A node the bounds do not know makes no judgement: the check
passes.  Nothing is evaluated but numpy arithmetic on the bounds.

>>> from omnikin.targets.expressions import parse_expression
>>> round(unbounded_between(parse_expression("1/(t - 2)").value, 0.0, 5.0), 6)
2.0
"""

from __future__ import annotations

import numpy as np

from ..errors import ExpressionError
from .expressions import Expression, smooth_functions

__all__ = [
    "BOUND_START_INTERVALS",
    "BOUND_BISECTIONS",
    "BOUND_MAX_INTERVALS",
    "unbounded_between",
    "check_target_between_samples",
]

#: Intervals the run's time span is first cut into for the interval-bound check.
BOUND_START_INTERVALS = 1024
#: Bisections of an interval whose bound is infinite before a pole is reported there.
BOUND_BISECTIONS = 40
#: Most intervals under bisection at once (bounds the check's memory and time).
BOUND_MAX_INTERVALS = 16_384


class _Unknown(Exception):
    """A node the interval evaluator does not know: no judgement (the check passes)."""


def _iv_mul(a, b):
    with np.errstate(invalid="ignore"):
        c = np.stack([a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]])
    lo, hi = np.min(c, axis=0), np.max(c, axis=0)
    bad = np.isnan(lo) | np.isnan(hi)  # 0 * inf: unbounded
    return np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi)


def _iv_recip(a):
    zero = (a[0] <= 0) & (a[1] >= 0)
    with np.errstate(divide="ignore"):
        lo, hi = 1.0 / a[1], 1.0 / a[0]
    return np.where(zero, -np.inf, lo), np.where(zero, np.inf, hi)


def _iv_monotone(fn, a, increasing=True):
    with np.errstate(all="ignore"):
        x, y = fn(a[0]), fn(a[1])
    return (x, y) if increasing else (y, x)


def _iv_periodic(a, peak, fn):
    """Bounds of sin (peak π/2) or cos (peak 0) on each interval."""
    with np.errstate(all="ignore"):
        lo_v, hi_v = fn(a[0]), fn(a[1])
        k = np.ceil((a[0] - peak) / (2 * np.pi))
        has_max = peak + 2 * np.pi * k <= a[1]
        k = np.ceil((a[0] - peak - np.pi) / (2 * np.pi))
        has_min = peak + np.pi + 2 * np.pi * k <= a[1]
    wide = ~np.isfinite(a[0]) | ~np.isfinite(a[1]) | (a[1] - a[0] >= 2 * np.pi)
    hi = np.where(has_max | wide, 1.0, np.maximum(lo_v, hi_v))
    lo = np.where(has_min | wide, -1.0, np.minimum(lo_v, hi_v))
    return lo, hi


def _iv_domain(a, lo_ok, hi_ok, fn, increasing=True):
    """A monotone function defined on [lo_ok, hi_ok]: any part outside is undefined (nan)."""
    outside = (a[0] < lo_ok) | (a[1] > hi_ok)
    lo, hi = _iv_monotone(
        fn, (np.clip(a[0], lo_ok, hi_ok), np.clip(a[1], lo_ok, hi_ok)), increasing
    )
    return np.where(outside, np.nan, lo), np.where(outside, np.nan, hi)


def _iv_even_pow(a, n):
    with np.errstate(over="ignore"):
        x, y = np.abs(a[0]) ** n, np.abs(a[1]) ** n
    across = (a[0] <= 0) & (a[1] >= 0)
    return np.where(across, 0.0, np.minimum(x, y)), np.maximum(x, y)


def _iv_eval(expr, box, cache):
    """Bounds (lo, hi arrays) of ``expr`` over every interval of ``box`` = (lo, hi) of t."""
    key = expr
    if key in cache:
        return cache[key]
    import sympy as sp

    abs_, sign = smooth_functions()
    if expr.is_Symbol:
        out = box
    elif expr.is_number:
        try:
            v = float(expr)
        except TypeError:
            raise _Unknown() from None
        out = (np.full_like(box[0], v), np.full_like(box[0], v))
    elif expr.is_Add:
        lo, hi = np.zeros_like(box[0]), np.zeros_like(box[0])
        with np.errstate(invalid="ignore"):
            for arg in expr.args:
                a = _iv_eval(arg, box, cache)
                lo, hi = lo + a[0], hi + a[1]
        out = (lo, hi)
    elif expr.is_Mul:
        out = _iv_eval(expr.args[0], box, cache)
        for arg in expr.args[1:]:
            out = _iv_mul(out, _iv_eval(arg, box, cache))
    elif expr.is_Pow:
        base, exponent = expr.args
        a = _iv_eval(base, box, cache)
        if exponent.is_Integer:
            n = int(exponent)
            m = abs(n)
            if m % 2 == 0:
                p = _iv_even_pow(a, m)
            else:
                with np.errstate(over="ignore"):
                    p = (a[0] ** m, a[1] ** m)
            out = _iv_recip(p) if n < 0 else p
        elif exponent.is_number:
            e = float(exponent)
            neg = a[0] < 0
            with np.errstate(all="ignore"):
                x, y = np.maximum(a[0], 0.0) ** e, np.maximum(a[1], 0.0) ** e
            lo, hi = (x, y) if e > 0 else (y, x)
            out = (np.where(neg, np.nan, lo), np.where(neg, np.nan, hi))
        else:  # b**f(t) = exp(f(t) * log(b))
            out = _iv_eval(sp.exp(exponent * sp.log(base)), box, cache)
    elif isinstance(expr, sp.Function) or expr.func in (abs_, sign):
        f = expr.func
        if f is sp.atan2:
            out = (np.full_like(box[0], -np.pi), np.full_like(box[0], np.pi))
        else:
            if len(expr.args) != 1:
                raise _Unknown()
            a = _iv_eval(expr.args[0], box, cache)
            if f is sp.sin:
                out = _iv_periodic(a, np.pi / 2, np.sin)
            elif f is sp.cos:
                out = _iv_periodic(a, 0.0, np.cos)
            elif f is sp.tan:
                k = np.ceil((a[0] - np.pi / 2) / np.pi)
                pole = ~np.isfinite(a[0]) | ~np.isfinite(a[1]) | (np.pi / 2 + np.pi * k <= a[1])
                lo, hi = _iv_monotone(np.tan, a)
                out = (np.where(pole, -np.inf, lo), np.where(pole, np.inf, hi))
            elif f is sp.asin:
                out = _iv_domain(a, -1.0, 1.0, np.arcsin)
            elif f is sp.acos:
                out = _iv_domain(a, -1.0, 1.0, np.arccos, increasing=False)
            elif f in (sp.atan, sp.tanh, sp.sinh, sp.exp):
                out = _iv_monotone(
                    {sp.atan: np.arctan, sp.tanh: np.tanh, sp.sinh: np.sinh, sp.exp: np.exp}[f], a
                )
            elif f is sp.cosh:
                lo, hi = _iv_even_pow(a, 1)
                out = _iv_monotone(np.cosh, (lo, hi))
            elif f is sp.log:
                lo, hi = _iv_domain(a, 0.0, np.inf, np.log)
                out = (np.where(a[0] <= 0, -np.inf, lo), hi)
                out = (np.where(a[1] < 0, np.nan, out[0]), np.where(a[1] < 0, np.nan, out[1]))
            elif f is abs_ or f is sp.Abs:
                out = _iv_even_pow(a, 1)
            elif f is sign or f is sp.sign:
                out = (np.sign(a[0]), np.sign(a[1]))
            else:
                raise _Unknown()
    else:
        raise _Unknown()
    cache[key] = out
    return out


def _unbounded(expr, lo, hi) -> np.ndarray:
    """Per interval: True where the bound of ``expr`` is infinite or undefined."""
    a = _iv_eval(expr, (lo, hi), {})
    return ~(np.isfinite(a[0]) & np.isfinite(a[1]))


def unbounded_between(expr, t0: float, t1: float) -> float | None:
    """A time in [t0, t1] near which ``expr`` (a sympy expression in t) is unbounded or undefined,
    or None if it is bounded on the whole interval — not only at sample times.

    The interval [t0, t1] is cut into :data:`BOUND_START_INTERVALS` pieces and each is bounded
    by interval arithmetic (sin, cos over their extrema, tan over its poles, log and sqrt over
    their domains, ...); a piece whose bound is infinite is bisected up to
    :data:`BOUND_BISECTIONS` times, so an over-estimated bound (``sin(t) - sin(t)``) shrinks
    away and a true pole (``tan(t)`` at π/2) remains.  Expressions with a node it does not know
    pass (None).

    >>> import sympy
    >>> from omnikin.targets.expressions import time_symbol
    >>> t = time_symbol()
    >>> round(unbounded_between(sympy.tan(t), 0.0, 12.0), 6)
    1.570796
    >>> unbounded_between(sympy.sin(t ** 2), 0.0, 12.0) is None
    True
    """
    if not expr.free_symbols:
        return None
    edges = np.linspace(t0, t1, BOUND_START_INTERVALS + 1)
    lo, hi = edges[:-1], edges[1:]
    min_width = (t1 - t0) / BOUND_START_INTERVALS / 2.0**BOUND_BISECTIONS
    try:
        for _ in range(BOUND_BISECTIONS + 1):
            bad = _unbounded(expr, lo, hi)
            if not bad.any():
                return None
            lo, hi = lo[bad], hi[bad]
            if np.max(hi - lo) <= min_width:
                return float((lo[0] + hi[0]) / 2)
            mid = (lo + hi) / 2
            lo, hi = np.concatenate([lo, mid]), np.concatenate([mid, hi])
            order = np.argsort(lo, kind="stable")
            lo, hi = lo[order][:BOUND_MAX_INTERVALS], hi[order][:BOUND_MAX_INTERVALS]
    except _Unknown:
        return None
    return float((lo[0] + hi[0]) / 2)


def check_target_between_samples(target, t0: float, t1: float, error=ExpressionError) -> None:
    """Refuse a trajectory target whose x*, y* or θ* (or their rates) has a pole or is undefined
    anywhere in [t0, t1], between the samples as well as on them (``x: "tan(t)"``).  A target
    without expressions passes."""
    for name in ("x", "y", "theta"):
        e = getattr(target, name, None)
        if not isinstance(e, Expression):
            continue
        for what, expr in (("", e.value), ("'s rate", e.first)):
            at = unbounded_between(expr, float(t0), float(t1))
            if at is not None:
                raise error(
                    f"target {name}* = {e.text[:60]!r}{what} is unbounded or undefined "
                    f"near t = {at:.6g} s (between the samples, within [{t0:g}, "
                    f"{t1:g}] s): a trajectory must be finite over the whole run"
                )
