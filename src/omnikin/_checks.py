"""Argument checks shared by the library's entry points (one error style)."""

from __future__ import annotations

import math

import numpy as np

from .errors import GeometryError, SimulationError
from .schema import _show


def number(name: str, value, *, low: float | None = None, high: float | None = None,
           low_open: bool = True, high_open: bool = True,
           error: type[Exception] = SimulationError) -> float:
    """``value`` as a finite float, optionally within (low, high) — each end open unless
    ``low_open``/``high_open`` is False.  Text and booleans are refused.  Messages:
    ``must be a number``, ``must be a finite number``, ``must be > 0 and <= 1`` …"""
    if isinstance(value, (str, bytes)):
        raise error(f"{name} = {value!r}: must be a number")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise error(f"{name} = {value!r}: must be a number") from None
    if isinstance(value, bool) or not math.isfinite(v):
        raise error(f"{name} = {value!r}: must be a finite number")
    bad_low = low is not None and (v <= low if low_open else v < low)
    bad_high = high is not None and (v >= high if high_open else v > high)
    if bad_low or bad_high:
        lo = "" if low is None else f"{'>' if low_open else '>='} {low:g}"
        hi = "" if high is None else f"{'<' if high_open else '<='} {high:g}"
        raise error(f"{name} = {value!r}: must be {' and '.join(x for x in (lo, hi) if x)}")
    return v


def positive_number(name: str, value, *, allow_zero: bool = False,
                    error: type[Exception] = SimulationError) -> float:
    """``value`` as a float that is finite and > 0 (≥ 0 with ``allow_zero``).

    Text and booleans are refused even where ``float()`` would accept them (``float("0.8")``): a
    gain or a setting is a number.  Messages: ``name = value: must be a number`` or
    ``name = value: must be a finite number > 0``.
    """
    if isinstance(value, (str, bytes)):
        raise error(f"{name} = {value!r}: must be a number")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise error(f"{name} = {value!r}: must be a number") from None
    if isinstance(value, bool) or not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise error(f"{name} = {value!r}: must be a finite number {'>= 0' if allow_zero else '> 0'}")
    return v


def finite_array(name: str, value, size: int | None, what: str, *, axis: int = -1,
                 error: type[Exception] = GeometryError) -> np.ndarray:
    """``value`` as a finite float array whose ``axis`` has length ``size`` (any length ≥ 1 for
    ``None``); ``what`` names one entry along that axis (``"wheel of the robot"``)."""
    try:
        a = None if isinstance(value, (str, bytes)) else np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        a = None
    if a is None:
        raise error(f"{name} = {_show(value)}: must be an array of real numbers")
    if a.ndim == 0 or not -a.ndim <= axis < a.ndim or (size is not None and a.shape[axis] != size):
        n = "n" if size is None else size
        expected = f"(..., {n})" if axis == -1 else f"length {n} along axis {axis}"
        raise error(f"{name} has shape {a.shape}: expected {expected}, one entry per {what}")
    if not np.all(np.isfinite(a)):
        raise error(f"{name} = {_show(value)}: entries must be finite")
    return a


def finite_angles(name: str, value, *, error: type[Exception] = GeometryError) -> np.ndarray:
    """``value`` as a finite float array of angles [rad] (text and booleans refused)."""
    try:
        a = None if isinstance(value, (str, bytes, bool)) else np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        a = None
    if a is None:
        raise error(f"{name} = {_show(value)}: must be an angle in radians")
    if not np.all(np.isfinite(a)):
        raise error(f"{name} = {_show(value)}: must be finite (radians)")
    return a
