"""The result of one simulation: sampled arrays, metrics, CSV export, plotting."""

from __future__ import annotations

import io
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .metrics import DEFAULT_ABS_TOL, DEFAULT_REL_TOL, Metrics, compute_metrics

__all__ = ["SimulationResult", "csv_header", "format_rows", "MAX_CSV_BYTES", "SENSING_COLUMNS"]

#: Columns a run with an estimator adds after u_n: the estimate and the slip flag.
SENSING_COLUMNS = ("x_est", "y_est", "theta_est", "slip")

#: Result CSV files larger than this are refused (10⁶ samples × 8 wheels is about 300 MB).
MAX_CSV_BYTES = 500_000_000
#: Longest header line read (a robot of 10 000 wheels has a header of about 70 000 characters).
MAX_HEADER_CHARS = 100_000


#: Values formatted per chunk when a CSV is written (bounds the memory of :meth:`to_csv`).
CSV_CHUNK_VALUES = 1 << 18


def format_rows(table: np.ndarray) -> str:
    """CSV lines of a 2-D float array: each value as its shortest round-trip text (``repr``;
    ``float(text)`` gives the same bits back), ``,`` between values, one line per row.

    >>> format_rows(np.array([[0.1, 2.0], [1e-300, -0.0]]))
    '0.1,2.0\\n1e-300,-0.0\\n'
    """
    if table.size == 0:
        return ""
    text = repr(np.asarray(table, dtype=float).tolist())  # C-speed shortest repr of each float
    return text[2:-2].replace("], [", "\n").replace(", ", ",") + "\n"


def csv_header(n_wheels: int, sensing: bool = False) -> list[str]:
    """``t,x,y,theta,x_ref,y_ref,theta_ref,e_x,e_y,e_theta,u_1,…,u_n`` (SI units, radians),
    then ``x_est,y_est,theta_est,slip`` with ``sensing``."""
    return (
        ["t", "x", "y", "theta", "x_ref", "y_ref", "theta_ref", "e_x", "e_y", "e_theta"]
        + [f"u_{i + 1}" for i in range(n_wheels)]
        + (list(SENSING_COLUMNS) if sensing else [])
    )


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Samples of one closed-loop run at t = 0, dt, … < duration (K samples).

    Attributes
    ----------
    t : (K,) sample times [s]
    pose : (K, 3) robot pose x = (x, y, θ) in the world frame (θ continuous, not wrapped)
    reference : (K, 3) target pose x* (the θ* the controller used)
    reference_velocity : (K, 3) ẋ*
    error : (K, 3) e = x − x* (Eq.31), e_θ wrapped to (−π, π] unless the controller has
        ``wrap_heading=False``
    wheel_speeds : (K, n) wheel command u [rad/s] sent at each sample (after the speed limit)
    saturation : (K,) factor the wheel-speed limit applied (1 = not limited)
    controller_flags : (K,) the controller's per-step flags (0 = a normal step; see
        :class:`omnikin.control.ControlOutput`)
    estimate : (K, 3) or None
        The pose estimate x̂ the controller saw, when the run had an estimator (``pose`` and
        ``error`` stay the true ones).
    estimate_covariance : (K, 3, 3) or None
        The estimator's covariance of x̂ (the Kalman filter; None for odometry).
    slip : (K,) int or None
        The slip detector's flag per step: 0 none, i ≥ 1 wheel i named, −1 slip without a named
        wheel (zeros without a detector).

    A result read back with :meth:`from_csv` holds what the CSV holds: its
    ``reference_velocity``, ``saturation``, ``controller_flags``, ``integrator``, ``robot``,
    ``controller`` and ``target`` are ``None``.

    Examples
    --------
    >>> import omnikin
    >>> res = omnikin.simulate(omnikin.presets.three_omni(), omnikin.ExponentialController(1.0),
    ...                        (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1.0, 0.01)
    >>> res.t.shape, res.pose.shape, res.wheel_speeds.shape
    ((100,), (100, 3), (100, 3))
    """

    t: np.ndarray
    pose: np.ndarray
    reference: np.ndarray
    reference_velocity: np.ndarray | None  # None: read back from a CSV (from_csv)
    error: np.ndarray
    wheel_speeds: np.ndarray
    saturation: np.ndarray | None  # None: read back from a CSV
    dt: float
    integrator: str | None  # None: read back from a CSV
    robot: object = field(repr=False)
    controller: object = field(repr=False)
    target: object = field(repr=False)
    controller_flags: np.ndarray | None = field(default=None, repr=False)
    estimate: np.ndarray | None = field(default=None, repr=False)
    estimate_covariance: np.ndarray | None = field(default=None, repr=False)
    slip: np.ndarray | None = field(default=None, repr=False)

    @property
    def n_wheels(self) -> int:
        return self.wheel_speeds.shape[1]

    def metrics(
        self, rel_tol: float = DEFAULT_REL_TOL, abs_tol: float = DEFAULT_ABS_TOL
    ) -> Metrics:
        """:class:`~omnikin.simulation.metrics.Metrics` of this run (settling band
        max(rel_tol·|e_c(0)|, abs_tol))."""
        return compute_metrics(
            self.t, self.error, self.wheel_speeds, rel_tol=rel_tol, abs_tol=abs_tol
        )

    def table(self) -> np.ndarray:
        """All columns of :func:`csv_header` as one (K, 10 + n) array ((K, 14 + n) with an
        estimate)."""
        cols = [self.t, self.pose, self.reference, self.error, self.wheel_speeds]
        if self.estimate is not None:
            slip = np.zeros(self.t.size) if self.slip is None else self.slip
            cols += [self.estimate, slip]
        return np.column_stack(cols)

    def to_csv_text(self) -> str:
        """The CSV as one string (small results; :meth:`to_csv` streams)."""
        buf = io.StringIO()
        self.write_csv(buf)
        return buf.getvalue()

    def write_csv(self, fh) -> None:
        """Write the CSV to an open text file ``fh``, in chunks of :data:`CSV_CHUNK_VALUES`."""
        n_cols = 10 + self.n_wheels
        sensing = self.estimate is not None
        fh.write(",".join(csv_header(self.n_wheels, sensing)) + "\n")
        n_cols += 4 if sensing else 0
        rows = max(1, CSV_CHUNK_VALUES // n_cols)
        for start in range(0, self.t.size, rows):
            fh.write(format_rows(self._table_rows(start, start + rows)))

    def _table_rows(self, start: int, stop: int) -> np.ndarray:
        sl = slice(start, stop)
        cols = [
            self.t[sl],
            self.pose[sl],
            self.reference[sl],
            self.error[sl],
            self.wheel_speeds[sl],
        ]
        if self.estimate is not None:
            slip = np.zeros(self.t[sl].size) if self.slip is None else self.slip[sl]
            cols += [self.estimate[sl], slip]
        return np.column_stack(cols)

    def to_csv(self, path) -> None:
        """Write the samples as CSV (header of :func:`csv_header`), atomically, streamed in
        chunks of :data:`CSV_CHUNK_VALUES` values (memory stays bounded whatever the run's
        length).  Values are shortest round-trip floats (``repr``), so :meth:`from_csv` reads
        back every bit."""
        from ..files import atomic_path

        with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            self.write_csv(fh)

    @classmethod
    def from_csv(cls, path) -> SimulationResult:
        """Read a CSV written by :meth:`to_csv` (the columns round-trip to the last bit).

        The file must be a regular file (checked on the open file: a FIFO or ``/dev/stdin``
        that is not a file is refused without waiting) of at most :data:`MAX_CSV_BYTES` with
        the header of :func:`csv_header`.  It is read in chunks into one preallocated array,
        so memory is 8 bytes per value plus one chunk, and the array's size is checked against
        the memory budget (:mod:`omnikin.budget`) before it is allocated.  Errors are
        :class:`~omnikin.errors.ConfigError` naming the file.
        """
        from .. import budget
        from .._checks import printable
        from ..files import open_regular

        p = Path(path)
        shown = printable(p)
        try:
            with open_regular(p, MAX_CSV_BYTES) as fh:
                first = fh.readline(MAX_HEADER_CHARS + 1).decode("utf-8")
                header = first.strip().split(",")
                m = 0  # a swerve run's module angles a_1..a_m after the other columns
                while m < len(header) and header[-1 - m].startswith("a_"):
                    m += 1
                core = header[: len(header) - m]
                sensing = tuple(core[-4:]) == SENSING_COLUMNS
                n = len(core) - 10 - (4 if sensing else 0)
                if (
                    len(first) > MAX_HEADER_CHARS
                    or n < 1
                    or core != csv_header(n, sensing)
                    or header[len(core) :] != [f"a_{i + 1}" for i in range(m)]
                    or m not in (0, n)
                ):
                    raise ConfigError(
                        f"{shown}: header is not an omnikin result header "
                        f"(t,x,y,theta,x_ref,...,u_1,...,u_n)"
                    )
                body = fh.tell()
                rows = 0
                while chunk := fh.read(1 << 22):
                    rows += chunk.count(b"\n")
                    last = chunk
                if rows and not last.endswith(b"\n") or not rows and fh.tell() > body:
                    rows += 1
                budget.refuse(
                    f"{shown}: reading it needs about {{estimate}} of memory "
                    f"({rows} rows x {len(header)} columns)",
                    rows * len(header) * 8,
                    budget.MEMORY_BYTES * budget.scale(),
                    "read a smaller file",
                    error=ConfigError,
                )
                data = np.empty((rows, len(header)))
                fh.seek(body)
                filled = 0
                with warnings.catch_warnings():  # "input contained no data": said below
                    warnings.simplefilter("ignore")
                    while lines := fh.readlines(1 << 22):
                        block = np.loadtxt(
                            [x.decode("utf-8") for x in lines], delimiter=",", ndmin=2
                        )
                        if block.size == 0:
                            continue
                        if block.shape[1] != len(header) or filled + len(block) > rows:
                            raise ValueError("ragged")
                        data[filled : filled + len(block)] = block
                        filled += len(block)
                data = data[:filled]
        except ConfigError:
            raise
        except OSError as exc:
            raise ConfigError(f"{shown}: cannot read: {exc.strerror or exc}") from None
        except UnicodeDecodeError:
            raise ConfigError(f"{shown}: not UTF-8 text") from None
        except ValueError:
            raise ConfigError(f"{shown}: not numeric CSV") from None
        if data.shape[0] < 2 or data.shape[1] != len(header):
            raise ConfigError(
                f"{shown}: expected at least 2 rows of {len(header)} columns, "
                f"got shape {data.shape}"
            )
        if not np.all(np.isfinite(data)):
            raise ConfigError(f"{shown}: contains non-finite values")
        t = data[:, 0].copy()
        est = slip = None
        if sensing:
            est, flags = data[:, 10 + n : 13 + n].copy(), data[:, 13 + n]
            if np.any(flags != np.round(flags)) or np.any(flags < -1) or np.any(flags > n):
                raise ConfigError(f"{shown}: column slip must hold whole numbers from -1 to {n}")
            slip = flags.astype(np.int64)
        extra = {}
        if m:  # a swerve run: simulation/swerve_result.py
            from .swerve_result import SwerveSimulationResult

            cls, extra = SwerveSimulationResult, {"module_angles": data[:, -m:].copy()}
        else:  # a run of wheels, also when read through SwerveSimulationResult.from_csv
            cls = SimulationResult
        return cls(
            **extra,
            t=t,
            pose=data[:, 1:4].copy(),
            reference=data[:, 4:7].copy(),
            reference_velocity=None,
            error=data[:, 7:10].copy(),
            wheel_speeds=data[:, 10 : 10 + n].copy(),
            saturation=None,
            dt=float(t[1] - t[0]),
            integrator=None,
            robot=None,
            controller=None,
            target=None,
            estimate=est,
            slip=slip,
        )

    def plot(self, axes=None, **kwargs):
        """Posture, wheel commands and errors on three axes (see :mod:`omnikin.figures.run`)."""
        from ..figures.run import plot_result  # matplotlib only when asked

        return plot_result(self, axes=axes, **kwargs)

    def __repr__(self) -> str:
        """One line (robot, law, target, samples, settling time, final error, peak |u|)."""
        from .reprs import result_repr

        return result_repr(self)

    def _repr_html_(self) -> str:
        from .reprs import result_html

        return result_html(self)
