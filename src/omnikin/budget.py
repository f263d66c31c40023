"""Cost estimates and budgets: every run is bounded before it starts.

Each function here estimates what one piece of work will cost — memory, disk, time or compile
size — from its inputs alone, and refuses (before any work) what would exceed the budget, with
the estimate, the limit and how to raise it.  The limits below are for a budget scale of 1; the
environment variable ``OMNIKIN_BUDGET`` (a finite number > 0, e.g. ``OMNIKIN_BUDGET=10``)
multiplies every limit, and each function also takes ``scale=`` for library callers.  See
docs/hardening.md ("Budgets") for the measurements behind each estimate.

>>> simulation_memory(steps=1_000_000, n_wheels=4)      # bytes of the result's arrays
152000000
>>> check_simulation(steps=10_000_000, n_wheels=64)
Traceback (most recent call last):
...
omnikin.errors.SimulationError: the run needs about 6.3 GB of memory (10000000 samples x 79 numbers of 8 bytes); the budget is 4 GB: use a longer dt or a shorter duration, or raise the budget (OMNIKIN_BUDGET=2 or more multiplies every limit)
"""

from __future__ import annotations

import math
import os

from ._checks import decimal_number, printable
from .errors import ConfigError, SimulationError

__all__ = [
    "ENV",
    "MEMORY_BYTES",
    "DISK_BYTES",
    "ANIMATION_BYTES",
    "SWEEP_WHEEL_STEPS",
    "NUMBA_MAX_WHEELS",
    "PLOT_MAX_WHEELS",
    "PLOT_MAX_VALUES",
    "PHYSICS_MAX_BODIES",
    "scale",
    "refuse",
    "simulation_memory",
    "csv_bytes",
    "check_simulation",
    "check_csv_disk",
    "check_sweep",
    "check_animation",
    "check_numba_wheels",
    "check_plot",
    "check_physics",
    "CSV_BYTES_PER_VALUE",
    "ANIMATION_FRAME_OVERHEAD",
]

#: The environment variable whose value multiplies every limit.
ENV = "OMNIKIN_BUDGET"
#: Memory of one run's sample arrays (simulate) or of one CSV read back (plot) [bytes].
MEMORY_BYTES = 4_000_000_000
#: Size of one output file (a result CSV) [bytes].
DISK_BYTES = 4_000_000_000
#: Memory of the frames of one animation (the GIF writer keeps every frame) [bytes].
ANIMATION_BYTES = 1_000_000_000
#: Work of one sweep: gain points × steps × (wheels + 4).  The numba engine does about 8·10⁷ of
#: these per second on one core (measured: 1.3–2·10⁷ run-steps/s at 4 wheels, 2 cores), so
#: the limit is about 10 minutes.
SWEEP_WHEEL_STEPS = 5 * 10**10
#: The most wheels the numba engine compiles for: compile time grows with the wheel count (110 s
#: at 300 wheels) and numba fails at about 1000.  ``backend="auto"`` uses numpy above it.
NUMBA_MAX_WHEELS = 64
#: The most wheel columns ``omnikin plot`` draws (8000 lines and their legend took 77 s).
PLOT_MAX_WHEELS = 64
#: The most values (rows × columns) ``omnikin plot`` draws.
PLOT_MAX_VALUES = 50_000_000
#: The most roller bodies (rollers per wheel × wheels) of one MuJoCo model.
PHYSICS_MAX_BODIES = 2_000
#: Bytes per value of a result CSV (shortest round-trip floats: ≤ 24 characters and a comma).
CSV_BYTES_PER_VALUE = 25
#: Bytes the GIF writer holds per frame pixel (one palette index, plus Pillow's overhead).
ANIMATION_FRAME_OVERHEAD = 1.5


def scale(value=None) -> float:
    """The budget scale: ``value`` if given, else ``$OMNIKIN_BUDGET``, else 1."""
    raw = os.environ.get(ENV) if value is None else value
    if raw is None or raw == "":
        return 1.0
    try:  # text (the environment) in decimal digits only: no 1_000
        s = decimal_number(raw) if isinstance(raw, str) else float(raw)
    except (TypeError, ValueError):
        s = math.nan
    if not (math.isfinite(s) and s > 0):
        raise SimulationError(
            f"{ENV} = {printable(repr(raw))[:40]}: must be a finite number > 0 (a factor on "
            f"every budget)"
        )
    return s


def _size(n: float) -> str:
    for unit, k in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= k:
            return f"{n / k:.2g} {unit}" if n / k < 10 else f"{n / k:.0f} {unit}"
    return f"{n:.0f} bytes"


def refuse(
    what: str,
    estimate: float,
    limit: float,
    hint: str,
    *,
    error: type[Exception] = SimulationError,
    unit: str = "bytes",
) -> None:
    """Raise ``error`` if ``estimate`` exceeds ``limit``: the message gives both, the hint, and
    the scale that would admit the work."""
    if estimate <= limit:
        return
    need = max(2, math.ceil(estimate / limit))
    est, lim = (
        (_size(estimate), _size(limit)) if unit == "bytes" else (f"{estimate:.3g}", f"{limit:.3g}")
    )
    raise error(
        f"{what.format(estimate=est)}; the budget is {lim}: {hint}, or raise the budget "
        f"({ENV}={need} or more multiplies every limit)"
    )


def simulation_memory(steps: int, n_wheels: int) -> int:
    """Bytes of one run's sample arrays: t, pose, reference, reference velocity, error (3 each),
    n wheel speeds, saturation and flag per sample, 8 bytes each (measured peak: the same)."""
    return int(steps) * (15 + int(n_wheels)) * 8


def csv_bytes(steps: int, n_wheels: int) -> int:
    """Upper estimate of the size of a result CSV: ``CSV_BYTES_PER_VALUE`` per value."""
    return int(steps) * (10 + int(n_wheels)) * CSV_BYTES_PER_VALUE


def check_simulation(steps: int, n_wheels: int, *, scale_value=None) -> None:
    """Refuse a run whose sample arrays exceed :data:`MEMORY_BYTES` × scale."""
    refuse(
        f"the run needs about {{estimate}} of memory ({int(steps)} samples x "
        f"{15 + int(n_wheels)} numbers of 8 bytes)",
        simulation_memory(steps, n_wheels),
        MEMORY_BYTES * scale(scale_value),
        "use a longer dt or a shorter duration",
    )


def check_csv_disk(steps: int, n_wheels: int, *, scale_value=None) -> None:
    """Refuse a result CSV larger than :data:`DISK_BYTES` × scale (estimated)."""
    refuse(
        f"the CSV would take up to {{estimate}} of disk ({int(steps)} rows x "
        f"{10 + int(n_wheels)} values)",
        csv_bytes(steps, n_wheels),
        DISK_BYTES * scale(scale_value),
        "use a longer dt or a shorter duration",
    )


def check_sweep(points: int, steps: int, n_wheels: int, *, scale_value=None) -> None:
    """Refuse a sweep whose work (points × steps × (wheels + 4)) exceeds
    :data:`SWEEP_WHEEL_STEPS` × scale (about 10 minutes of the numba engine)."""
    work = int(points) * int(steps) * (int(n_wheels) + 4)
    refuse(
        f"the sweep is {int(points)} points x {int(steps)} steps x ({int(n_wheels)} wheels "
        f"+ 4) = {{estimate}} wheel-steps (about {work / 8e7:.3g} s)",
        work,
        SWEEP_WHEEL_STEPS * scale(scale_value),
        "use fewer points or fewer steps",
        unit="wheel-steps",
    )


def check_animation(frames: int, width_px: int, height_px: int, *, scale_value=None) -> None:
    """Refuse an animation whose frames exceed :data:`ANIMATION_BYTES` × scale."""
    need = int(frames) * int(width_px) * int(height_px) * ANIMATION_FRAME_OVERHEAD
    refuse(
        f"the animation needs about {{estimate}} of memory ({int(frames)} frames of "
        f"{int(width_px)} x {int(height_px)} pixels)",
        need,
        ANIMATION_BYTES * scale(scale_value),
        "use fewer frames (--max-frames)",
    )


def check_numba_wheels(n_wheels: int, *, scale_value=None) -> None:
    """Refuse compiling the numba engine for more than :data:`NUMBA_MAX_WHEELS` × scale wheels."""
    refuse(
        f"backend = 'numba': compiling for {int(n_wheels)} wheels takes minutes (110 s at "
        f"300) and fails near 1000",
        n_wheels,
        NUMBA_MAX_WHEELS * scale(scale_value),
        "use backend='numpy' (or 'auto', which does so above the limit)",
        unit="wheels",
    )


def check_plot(rows: int, n_wheels: int, source: str, *, scale_value=None) -> None:
    """Refuse a plot of more than :data:`PLOT_MAX_WHEELS` wheel columns or
    :data:`PLOT_MAX_VALUES` values (× scale)."""
    s = scale(scale_value)
    refuse(
        f"{source}: {int(n_wheels)} wheel columns to plot",
        n_wheels,
        PLOT_MAX_WHEELS * s,
        "plot a robot of fewer wheels",
        error=ConfigError,
        unit="wheels",
    )
    refuse(
        f"{source}: {int(rows)} rows x {10 + int(n_wheels)} columns to plot",
        rows * (10 + n_wheels),
        PLOT_MAX_VALUES * s,
        "plot a run with fewer samples",
        error=ConfigError,
        unit="values",
    )


def check_physics(rollers: int, n_wheels: int, *, scale_value=None) -> None:
    """Refuse a MuJoCo model of more than :data:`PHYSICS_MAX_BODIES` × scale roller bodies."""
    refuse(
        f"--rollers {int(rollers)} x {int(n_wheels)} wheels = {{estimate}} roller bodies",
        int(rollers) * int(n_wheels),
        PHYSICS_MAX_BODIES * scale(scale_value),
        "use fewer rollers per wheel",
        unit="bodies",
    )
