"""One command at a time, as fast as Python allows: u = G(θ)·v (Eq.27) and v = G(θ)†·u (Eq.28).

:meth:`Robot.wheel_speeds <omnikin.Robot.wheel_speeds>` and :meth:`~omnikin.Robot.world_velocity`
are vectorised numpy code; for a single command (a robot controller calling them once per cycle)
numpy's per-call overhead — array creation, broadcasting, a BLAS call for a 4×3 product — is most
of the time.  This module builds, once per robot, two plain-Python functions with the entries of
G_b and G_b† written into the code as float literals (exact: ``repr`` round-trips a float), so a
call is two ``math`` calls, 5n + 4 (resp. 6n + 3) float operations and one small array.

Measured options (four mecanum wheels, CPython 3.11; ``python benchmarks/run.py``): this
generated code ≈ 0.45× robotpy-wpimath's ``fromFieldRelativeSpeeds`` + ``toWheelSpeeds``; a closure
looping over row tuples ≈ 0.65×; numpy ``G_b @ (R(θ)ᵀv)`` ≈ 0.8×; the general path ≈ 4.8×.
About 210 ns of each call is ``numpy.array`` of the result.

The functions return ``None`` for anything that is not one finite command — ``theta`` not a real
scalar, a command that is not a list, a tuple or a 1-D array (a mapping would unpack as its
keys), the wrong number of values, NaN or inf — so that the caller
falls back to the general path (which raises the proper errors)::

    u = self._fast_wheel_speeds(velocity, theta)
    if u is None:
        u = world_to_body(velocity, theta) @ self._gb.T

The arithmetic is the general path's, except that the dot products are summed left to right
where numpy lets BLAS choose the order: the two agree to a few ulps (tests: 1e-12).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

__all__ = [
    "SCALAR_TYPES",
    "ENTRY_TYPES",
    "single_wheel_speeds",
    "single_world_velocity",
    "tuple_wheel_speeds",
    "tuple_world_velocity",
    "FastKinematics",
]

#: Types of ``theta`` the fast path accepts (anything else takes the general path).
SCALAR_TYPES = frozenset({float, int, np.float64, np.float32, np.int64, np.int32})

#: Types of the command's entries the fast path accepts: float32 would make the products float32
#: (NumPy's promotion), booleans and complex numbers are refused by the general path.
ENTRY_TYPES = frozenset({float, int, np.float64, np.int64, np.int32})

_GLOBALS = {
    "_cos": math.cos,
    "_sin": math.sin,
    "_array": np.array,
    "_ndarray": np.ndarray,
    "_SCALARS": SCALAR_TYPES,
    "_ENTRIES": ENTRY_TYPES,
}


def _literal(x) -> str:
    """A float as exact Python source (``repr`` round-trips; parenthesised for negatives)."""
    v = float(x)
    if not math.isfinite(v):
        raise ValueError(f"{v!r}: not a finite matrix entry")
    return f"({v!r})"


def _build(name: str, source: str) -> Callable:
    # The source is assembled here from fixed text and _literal() reprs of finite floats only
    # (no text from files or users reaches it), so compiling it cannot run anything else.
    namespace = dict(_GLOBALS)
    exec(compile(source, f"<omnikin.kinematics.fast.{name}>", "exec"), namespace)
    fn = namespace[name]
    fn.__source__ = source
    return fn


_PROLOGUE = """\
    if type(theta) not in _SCALARS:
        return None
    if type({arg}) is _ndarray:
        if {arg}.ndim != 1:
            return None
        {arg} = {arg}.tolist()
    elif type({arg}) is not list and type({arg}) is not tuple:
        return None     # a dict would unpack as its keys, a set in hash order
    try:
"""
_EPILOGUE = """\
    except (TypeError, ValueError):
        return None
"""


def single_wheel_speeds(body_jacobian) -> Callable:
    """``f(velocity, theta)``: u = G_b·R(θ)ᵀ·(ẋ, ẏ, θ̇) [rad/s], shape (n,), for one command.

    ``velocity`` is three numbers (world frame, (ẋ, ẏ, θ̇)) and ``theta`` a real scalar; any
    other input returns ``None``.  ``body_jacobian`` is G_b, shape (n, 3) (Eq.25 at θ = 0).
    """
    gb = np.asarray(body_jacobian, dtype=float)
    if gb.ndim != 2 or gb.shape[1] != 3:
        raise ValueError(f"body_jacobian has shape {gb.shape}: expected (n, 3)")
    rows = ",\n            ".join(
        f"{_literal(a)} * bx + {_literal(b)} * by + {_literal(m)} * w" for a, b, m in gb
    )
    source = (
        "def wheel_speeds(velocity, theta):\n"
        + _PROLOGUE.format(arg="velocity")
        + "        vx, vy, w = velocity\n"
        # x - x == 0 only for finite x: NaN/inf take the general path, which refuses them;
        # so do booleans and complex numbers (their types are not in _SCALARS)
        + "        if not (vx - vx == 0.0 and vy - vy == 0.0 and w - w == 0.0\n"
        + "                and theta - theta == 0.0 and vx.__class__ in _ENTRIES\n"
        + "                and vy.__class__ in _ENTRIES and w.__class__ in _ENTRIES):\n"
        + "            return None\n"
        + "        c = _cos(theta)\n"
        + "        s = _sin(theta)\n"
        + "        bx = c * vx + s * vy\n"  # R(θ)ᵀ (ẋ, ẏ): the body twist (Eq.14)
        + "        by = c * vy - s * vx\n"
        + f"        return _array([\n            {rows}])\n"
        + _EPILOGUE
    )
    return _build("wheel_speeds", source)


def single_world_velocity(body_pseudo_inverse) -> Callable:
    """``f(wheel_speeds, theta)``: (ẋ, ẏ, θ̇) = R(θ)·G_b†·u, shape (3,), for one command.

    ``wheel_speeds`` is n numbers [rad/s] and ``theta`` a real scalar; any other input returns
    ``None``.  ``body_pseudo_inverse`` is G_b†, shape (3, n) (least squares, Eq.28).
    """
    gp = np.asarray(body_pseudo_inverse, dtype=float)
    if gp.ndim != 2 or gp.shape[0] != 3:
        raise ValueError(f"body_pseudo_inverse has shape {gp.shape}: expected (3, n)")
    n = gp.shape[1]
    names = ", ".join(f"u{i}" for i in range(n))
    twist = "".join(
        f"        t{r} = " + " + ".join(f"{_literal(gp[r, i])} * u{i}" for i in range(n)) + "\n"
        for r in range(3)
    )
    source = (
        "def world_velocity(wheel_speeds, theta):\n"
        + _PROLOGUE.format(arg="wheel_speeds")
        + f"        {names}, = wheel_speeds\n"
        + "        if not ("
        + " and ".join(f"u{i} - u{i} == 0.0" for i in range(n))
        + " and theta - theta == 0.0 and "
        + " and ".join(f"u{i}.__class__ in _ENTRIES" for i in range(n))
        + "):\n"
        + "            return None\n"
        + twist
        + "        c = _cos(theta)\n"
        + "        s = _sin(theta)\n"
        + "        return _array([c * t0 - s * t1, s * t0 + c * t1, t2])\n"
        + _EPILOGUE
    )
    return _build("world_velocity", source)


def tuple_wheel_speeds(body_jacobian) -> Callable:
    """``f(vx, vy, omega, theta)``: the wheel speeds u = G(θ)·(ẋ, ẏ, θ̇) [rad/s] as a tuple of
    floats, for one command given as four real numbers — the control-loop entry point
    (:meth:`omnikin.Robot.wheel_speeds_tuple`).  No array is made; the checks (real, finite) are
    the arithmetic's own: anything else returns ``None``.
    """
    gb = np.asarray(body_jacobian, dtype=float)
    rows = ",\n            ".join(
        f"{_literal(a)} * bx + {_literal(b)} * by + {_literal(m)} * w" for a, b, m in gb
    )
    source = (
        "def wheel_speeds_tuple(vx, vy, w, theta):\n"
        "    if not (vx.__class__ in _ENTRIES and vy.__class__ in _ENTRIES\n"
        "            and w.__class__ in _ENTRIES and theta.__class__ in _SCALARS\n"
        "            and vx - vx == 0.0 and vy - vy == 0.0 and w - w == 0.0\n"
        "            and theta - theta == 0.0):\n"
        "        return None\n"
        "    c = _cos(theta)\n"
        "    s = _sin(theta)\n"
        "    bx = c * vx + s * vy\n"
        "    by = c * vy - s * vx\n"
        f"    return (\n            {rows},)\n"
    )
    return _build("wheel_speeds_tuple", source)


def tuple_world_velocity(body_pseudo_inverse) -> Callable:
    """``f(wheel_speeds, theta)``: (ẋ, ẏ, θ̇) = R(θ)·G_b†·u as a tuple of three floats, for n
    real wheel speeds (a list, a tuple or a 1-D array) and a real θ; anything else returns ``None``
    (:meth:`omnikin.Robot.world_velocity_tuple`)."""
    gp = np.asarray(body_pseudo_inverse, dtype=float)
    n = gp.shape[1]
    names = ", ".join(f"u{i}" for i in range(n))
    twist = "".join(
        f"    t{r} = " + " + ".join(f"{_literal(gp[r, i])} * u{i}" for i in range(n)) + "\n"
        for r in range(3)
    )
    source = (
        "def world_velocity_tuple(wheel_speeds, theta):\n"
        # a dict would unpack as its keys, a set in hash order: the general path refuses
        "    k = wheel_speeds.__class__\n"
        "    if k is not list and k is not tuple and k is not _ndarray:\n"
        "        return None\n"
        "    try:\n"
        f"        {names}, = wheel_speeds\n"
        "    except (TypeError, ValueError):\n"
        "        return None\n"
        "    if not ("
        + " and ".join(f"u{i}.__class__ in _ENTRIES" for i in range(n))
        + " and theta.__class__ in _SCALARS and "
        + " and ".join(f"u{i} - u{i} == 0.0" for i in range(n))
        + " and theta - theta == 0.0):\n"
        "        return None\n" + twist + "    c = _cos(theta)\n"
        "    s = _sin(theta)\n"
        "    return (c * t0 - s * t1, s * t0 + c * t1, t2)\n"
    )
    return _build("world_velocity_tuple", source)


class FastKinematics:
    """The two single-command functions of a robot, built once.

    Examples
    --------
    >>> from omnikin import presets
    >>> fast = FastKinematics.from_robot(presets.three_omni())
    >>> fast.wheel_speeds([0.0, 0.0, 1.0], 0.0).round(12)
    array([10., 10., 10.])
    >>> fast.world_velocity([10.0, 10.0, 10.0], 0.0).round(12) + 0.0   # (ẋ, ẏ, θ̇)
    array([0., 0., 1.])
    >>> fast.wheel_speeds([[0.0, 0.0, 1.0]], 0.0) is None    # not one command: general path
    True
    """

    __slots__ = ("wheel_speeds", "world_velocity")

    def __init__(self, body_jacobian, body_pseudo_inverse) -> None:
        self.wheel_speeds = single_wheel_speeds(body_jacobian)
        self.world_velocity = single_world_velocity(body_pseudo_inverse)

    @classmethod
    def from_robot(cls, robot) -> FastKinematics:
        return cls(robot.body_jacobian, robot.body_pseudo_inverse)
