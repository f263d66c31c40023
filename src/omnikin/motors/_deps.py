"""scipy for the parts of omnikin.motors that integrate or optimise (an optional dependency)."""

from __future__ import annotations

import importlib

from ..errors import MissingDependencyError


def scipy_module(name: str, what: str):
    """``scipy.<name>``, or a :class:`MissingDependencyError` saying what needs it."""
    try:
        return importlib.import_module(f"scipy.{name}")
    except ImportError:
        raise MissingDependencyError(
            f"{what} needs scipy, which is not installed: pip install "
            f"scipy (or omnikin's planning extra, "
            f"pip install \"omnikin[planning]\")"
        ) from None
