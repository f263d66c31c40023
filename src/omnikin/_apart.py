"""Numbers in a message printed so that numbers that differ look different.

>>> apart([60.00000000001], 60.0), apart([60.0002], 60.0)
(['60'], ['60.0002'])
"""

from __future__ import annotations

__all__ = ["apart"]


def apart(values, target=None, start: int = 6) -> list[str]:
    """``values`` printed with the fewest significant digits (``start`` to 15) at which values that
    differ (from each other and from ``target``) print differently: a refusal never shows
    numbers that look equal."""
    vals = [float(v) for v in values] + ([float(target)] if target is not None else [])
    size = max(max(abs(v) for v in vals), 1e-300)
    for digits in range(start, 16):
        text = [f"{v:.{digits}g}" for v in vals]
        # values that differ by more than rounding noise (1e-12 of the largest) must print apart
        if all(a != b or abs(u - v) <= 1e-12 * size
               for u, a in zip(vals, text) for v, b in zip(vals, text)):
            break
    return text[:len(values)]
