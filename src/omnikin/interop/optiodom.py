"""OptiOdom's data sets (Sousa, Petry, Costa, J. Intell. Robot. Syst. 105:39, 2022) as omnikin logs.

A data set is a folder of run files ``<id>_run-NN.csv`` and one ``<id>_metadata.csv``.

Run file, no header, one row per cycle (omni3: 25 Hz, omni4: 100 Hz)::

    time [s], x_gt [m], y_gt [m], theta_gt [rad], odo_1 ... odo_M [encoder ticks in this cycle]

The ticks are per cycle (row k holds what the encoders counted between rows k−1 and k), so the
cumulative wheel angle of row k is 2π·Σ_{j≤k} ticks_j / (ngear·encRes).

Metadata file: rows ``key,value,...`` with ``type`` (omni3 | omni4), ``ngear``, ``encRes``,
``Li`` (omni3: the wheels' distance L from the centre; omni4: L1, L2), ``Di`` (the wheels'
diameters [m]), ``N`` (runs) and trimming rows not needed here.

The nominal robot (:func:`optiodom_robot`) is the omnikin robot whose least-squares forward
kinematics is exactly upstream's matrix J (``simulateRobot_omni3.m``, ``simulateRobot_omni4.m``;
a test checks it):

* omni3, J = [−√3/3, √3/3, 0; −1/3, −1/3, 2/3; −1/(3L) ×3]: three omni wheels at distance L, at
  −60°, +60° and 180° around the centre, driving along α = −150°, −30°, 90° (every positive spin
  turns the robot clockwise).
* omni4, J = [1/4, −1/4, 1/4, −1/4; −1/4, −1/4, 1/4, 1/4; −1/(2(L1+L2)) ×4]: four mecanum
  wheels in WPILib's order front-left, front-right, rear-left, rear-right at (±L1/2, ±L2/2) —
  upstream's L1, L2 are the wheel base and track, not half of them — with the right-hand motors
  mounted mirrored (α = 180°), rollers in the X pattern (β = −45°, +45°, +45°, −45°).

The ground truth is the pose of the tracked marker body; OptiOdom's files give it already in the
start frame (the first row is (0, 0, 0)) and compare it with the odometry directly, so the
nominal tracked point is the body origin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._checks import printable
from ..errors import ConfigError
from ..files import read_regular

__all__ = [
    "OptiOdomMetadata",
    "read_optiodom_metadata",
    "read_optiodom_run",
    "optiodom_robot",
    "convert_optiodom",
    "MAX_RUN_BYTES",
]

#: Run files larger than this are refused (an OptiOdom run is at most a few MB).
MAX_RUN_BYTES = 500_000_000
_MAX_META_BYTES = 100_000
_WHEELS = {"omni3": 3, "omni4": 4}


@dataclass(frozen=True)
class OptiOdomMetadata:
    """What an OptiOdom ``_metadata.csv`` says about the robot.

    Attributes
    ----------
    kind : {"omni3", "omni4"}
    ngear : float
        Gear ratio between motor and wheel.
    enc_res : float
        Encoder ticks per motor revolution.
    lengths : tuple of float
        omni3: (L,), the wheels' distance from the centre [m]; omni4: (L1, L2) [m].
    diameters : tuple of float
        The wheels' diameters [m], in the run files' wheel order.
    source : str
    """

    kind: str
    ngear: float
    enc_res: float
    lengths: tuple
    diameters: tuple
    source: str = "<metadata>"

    @property
    def n_wheels(self) -> int:
        return _WHEELS[self.kind]

    @property
    def counts_per_revolution(self) -> float:
        """Encoder ticks per wheel revolution: ngear·encRes."""
        return self.ngear * self.enc_res


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.split(",")]


def read_optiodom_metadata(path) -> OptiOdomMetadata:
    """Read an OptiOdom ``<id>_metadata.csv``; raises :class:`ConfigError` naming the file and
    the row."""
    source = printable(path)
    raw = read_regular(path, _MAX_META_BYTES, "metadata file")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{source}: not UTF-8 text (invalid byte at offset {exc.start})"
        ) from None
    rows: dict[str, list[str]] = {}
    for line in text.splitlines():
        cells = _cells(line)
        if cells and cells[0]:
            rows.setdefault(cells[0], [c for c in cells[1:] if c])

    def numbers(key: str, count: int | None = None) -> list[float]:
        if key not in rows:
            raise ConfigError(f"{source}: no row {key!r}: not an OptiOdom metadata file")
        try:
            values = [float(c) for c in rows[key]]
        except ValueError:
            raise ConfigError(f"{source}: row {key}: expected numbers") from None
        if (
            not values
            or (count is not None and len(values) != count)
            or not all(math.isfinite(v) and v > 0 for v in values)
        ):
            want = "a positive number" if count in (None, 1) else f"{count} positive numbers"
            raise ConfigError(f"{source}: row {key}: expected {want}")
        return values

    kind = rows.get("type", [""])[0] if rows.get("type") else ""
    if kind not in _WHEELS:
        raise ConfigError(
            f"{source}: row type: expected omni3 or omni4 (the robots omnikin reads from OptiOdom)"
        )
    n = _WHEELS[kind]
    lengths = numbers("Li", 1 if kind == "omni3" else 2)
    return OptiOdomMetadata(
        kind=kind,
        ngear=numbers("ngear", 1)[0],
        enc_res=numbers("encRes", 1)[0],
        lengths=tuple(lengths),
        diameters=tuple(numbers("Di", n)),
        source=source,
    )


def optiodom_robot(meta: OptiOdomMetadata, name: str | None = None):
    """The nominal omnikin robot of an OptiOdom data set (see the module docstring).

    >>> meta = OptiOdomMetadata("omni3", 12, 1024, (0.195,), (0.102, 0.102, 0.102))
    >>> [round(w.alpha_deg) for w in optiodom_robot(meta).wheels]
    [-150, -30, 90]
    """
    from ..kinematics.robot import Robot
    from ..kinematics.wheel import Wheel

    r = [d / 2.0 for d in meta.diameters]
    if meta.kind == "omni3":
        (length,) = meta.lengths
        h = length * math.sqrt(3.0) / 2.0
        layout = ((length / 2.0, -h, -150.0), (length / 2.0, h, -30.0), (-length, 0.0, 90.0))
        wheels = [
            Wheel.from_degrees(x, y, alpha_deg=a, beta_deg=0.0, radius=ri)
            for (x, y, a), ri in zip(layout, r)
        ]
    else:
        hx, hy = meta.lengths[0] / 2.0, meta.lengths[1] / 2.0
        layout = (
            (hx, hy, 0.0, -45.0),
            (hx, -hy, 180.0, 45.0),  # FL, FR (mirrored motor)
            (-hx, hy, 0.0, 45.0),
            (-hx, -hy, 180.0, -45.0),
        )  # RL, RR (mirrored motor)
        wheels = [
            Wheel.from_degrees(x, y, alpha_deg=a, beta_deg=b, radius=ri)
            for (x, y, a, b), ri in zip(layout, r)
        ]
    return Robot(wheels, name=name or f"optiodom-{meta.kind}")


def read_optiodom_run(path, meta: OptiOdomMetadata):
    """One OptiOdom run file as a :class:`~omnikin.formats.logs.WheelLog` (angles cumulative,
    in the run's wheel order; ground truth as recorded, θ unwrapped)."""
    from ..files import open_regular
    from ..formats.logs import WheelLog, _parse_error
    import io
    import warnings

    source = printable(path)
    n = meta.n_wheels
    cols = ["time", "x_gt", "y_gt", "theta_gt"] + [f"odo_{i + 1}" for i in range(n)]
    with open_regular(path, MAX_RUN_BYTES, "run file") as raw:
        text = io.TextIOWrapper(raw, encoding="utf-8-sig", newline="")
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                data = np.loadtxt(text, delimiter=",", comments=None, dtype=float, ndmin=2)
        except UnicodeDecodeError as exc:
            raise ConfigError(
                f"{source}: not UTF-8 text (invalid byte at offset {exc.start} of a block)"
            ) from None
        except ValueError as exc:
            raise ConfigError(
                _parse_error(source, str(exc), cols).args[0] + " (an OptiOdom "
                "run file has no header)"
            ) from None
        finally:
            text.detach()
    if data.shape[1] != len(cols):
        raise ConfigError(
            f"{source}: {data.shape[1]} columns; an OptiOdom {meta.kind} run has "
            f"{len(cols)} (time, x_gt, y_gt, theta_gt, odo_1 .. odo_{n})"
        )
    bad = ~np.isfinite(data)
    if bad.any():
        row = int(np.argmax(bad.any(axis=1)))
        raise ConfigError(
            f"{source}: row {row + 1}, column {cols[int(np.argmax(bad[row]))]}: not a finite number"
        )
    counts = np.cumsum(data[:, 4:], axis=0)
    angles = counts * (2.0 * math.pi / meta.counts_per_revolution)
    truth = data[:, 1:4].copy()
    truth[:, 2] = np.unwrap(truth[:, 2])
    return WheelLog(t=data[:, 0], angles=angles, truth=truth, source=source)


def convert_optiodom(path, *, metadata=None):
    """The converter behind ``omnikin log convert --from optiodom RUN.csv --metadata META.csv``.

    ``metadata`` defaults to the ``<id>_metadata.csv`` beside the run file
    (``<id>_run-NN.csv``)."""
    if metadata is None:
        p = Path(path)
        stem = p.name.split("_run-")[0] if "_run-" in p.name else None
        guess = p.with_name(f"{stem}_metadata.csv") if stem else None
        if guess is None or not guess.is_file():
            raise ConfigError(
                f"{printable(path)}: give the data set's metadata file "
                f"(--metadata <id>_metadata.csv)"
            )
        metadata = guess
    meta = metadata if isinstance(metadata, OptiOdomMetadata) else read_optiodom_metadata(metadata)
    return read_optiodom_run(path, meta)
