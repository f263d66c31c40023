"""``omnikin plot RESULT.csv --out FILE.png``: re-plot a saved run as the three panels."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import click
import numpy as np

from ..errors import ConfigError
from ..simulation.result import csv_header
from ._common import check_output_dir, use_agg_backend

#: CSV files larger than this are refused (a simulation of 10⁶ samples × 8 wheels is ~300 MB).
MAX_CSV_BYTES = 500_000_000
#: Longest header line read (a robot of 10 000 wheels has a header of about 70 000 characters).
MAX_HEADER_CHARS = 100_000


@dataclass(frozen=True)
class _Loaded:
    t: np.ndarray
    pose: np.ndarray
    reference: np.ndarray
    error: np.ndarray
    wheel_speeds: np.ndarray


def read_result_csv(path) -> _Loaded:
    """Read a CSV written by ``SimulationResult.to_csv``; errors name the file and the problem."""
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > MAX_CSV_BYTES:
            raise ConfigError(f"{p}: file is {size} bytes; the limit is {MAX_CSV_BYTES}")
        with p.open("r", encoding="utf-8") as fh:
            first = fh.readline(MAX_HEADER_CHARS + 1)
            header = first.strip().split(",")
            n = len(header) - 10
            if len(first) > MAX_HEADER_CHARS or n < 3 or header != csv_header(n):
                raise ConfigError(f"{p}: header is not an omnikin result header "
                                  f"(t,x,y,theta,x_ref,...,u_1,...,u_n)")
            with warnings.catch_warnings():     # "input contained no data": said below
                warnings.simplefilter("ignore")
                data = np.loadtxt(fh, delimiter=",", ndmin=2)
    except ConfigError:
        raise
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{p}: not UTF-8 text") from None
    except ValueError as exc:
        raise ConfigError(f"{p}: not numeric CSV: {exc}") from None
    if data.shape[0] < 2 or data.shape[1] != len(header):
        raise ConfigError(f"{p}: expected at least 2 rows of {len(header)} columns, "
                          f"got shape {data.shape}")
    if not np.all(np.isfinite(data)):
        raise ConfigError(f"{p}: contains non-finite values")
    return _Loaded(t=data[:, 0], pose=data[:, 1:4], reference=data[:, 4:7], error=data[:, 7:10],
                   wheel_speeds=data[:, 10:])


@click.command()
@click.argument("result_csv", type=click.Path(dir_okay=False))
@click.option("--out", "out_file", type=click.Path(dir_okay=False), required=True,
              help="PNG file to write.")
@click.option("--title", default=None, help="Figure title.")
def plot(result_csv: str, out_file: str, title: str | None) -> None:
    """Plot RESULT_CSV (from ``omnikin simulate``): posture, wheel speeds and errors."""
    if not out_file.lower().endswith(".png"):
        raise click.BadParameter(f"{out_file!r}: must end in .png", param_hint="--out")
    use_agg_backend()
    from ..files import atomic_path
    from ..plotting import plot_result

    loaded = read_result_csv(result_csv)
    check_output_dir(out_file, file=True)
    axes = plot_result(loaded, title=title or Path(result_csv).stem)
    with atomic_path(out_file) as tmp:
        axes[0].figure.savefig(tmp, dpi=100)
    click.echo(f"wrote {out_file}")
