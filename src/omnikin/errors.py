"""The one family of errors and warnings omnikin raises.

Every error the library raises on purpose is an :class:`OmnikinError`; the CLI turns those into a
one-line message and exit status 2.  The subclasses that describe bad values also derive from
:class:`ValueError` so that ``except ValueError`` in user code keeps working.
"""

from __future__ import annotations

__all__ = [
    "OmnikinError",
    "GeometryError",
    "ConfigError",
    "ExpressionError",
    "SimulationError",
    "MissingDependencyError",
    "OmnikinWarning",
    "IllConditionedWarning",
    "RollerPatternWarning",
    "ImplausibleValueWarning",
    "install_hint",
]


class OmnikinError(Exception):
    """Base class of every error omnikin raises deliberately."""


class GeometryError(OmnikinError, ValueError):
    """A wheel or a robot whose geometry cannot work (degenerate, non-finite, out of range).

    ``report`` is the designer page's drawing and rank of a rank-deficient robot, set by
    :func:`omnikin.web.api.analyse` (the page still draws it); ``None`` otherwise.
    """

    report: dict | None = None


class ConfigError(OmnikinError, ValueError):
    """A robot or scenario file (or mapping) that is not what the schema expects."""


class ExpressionError(ConfigError):
    """A trajectory expression outside the whitelisted language."""


class SimulationError(OmnikinError, ValueError):
    """Simulation settings that cannot work (unstable step, non-finite values, bad shapes)."""


class MissingDependencyError(OmnikinError, ImportError):
    """An optional extra is not installed; the message gives the install command, quoted
    (:func:`install_hint`)."""


class OmnikinWarning(UserWarning):
    """Base class of omnikin's warnings."""


class IllConditionedWarning(OmnikinWarning):
    """A robot whose inverse Jacobian is close to singular (see ``Robot.condition_number``)."""


class RollerPatternWarning(OmnikinWarning):
    """Mecanum rollers laid out the way that is almost always a mistake (e.g. an O pattern where
    an X was meant: every roller mirrored makes the robot much better conditioned)."""


class ImplausibleValueWarning(OmnikinWarning):
    """A value read from a file that is implausible in its unit (a 76.2 m wheel radius, an angle
    of 90 rad): most likely typed in another unit.  The message says what it would be."""


def install_hint(extra: str) -> str:
    """The install command for an optional extra, quoted for every shell.

    >>> install_hint("physics")
    'pip install "omnikin[physics]" (from a checkout: pip install -e ".[physics]")'
    """
    return f'pip install "omnikin[{extra}]" (from a checkout: pip install -e ".[{extra}]")'
