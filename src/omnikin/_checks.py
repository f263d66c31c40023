"""Argument checks shared by the library's entry points (one error style)."""

from __future__ import annotations

import math

from .errors import SimulationError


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
