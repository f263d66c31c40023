"""Closed-loop simulation: the one closed loop (``loop``) every plant shares, the ideal plant of
the paper (Sec IV–V), ``simulate``, the batch engine and the result objects."""

from .batch import BatchResult, simulate_batch
from .metrics import Metrics, compute_metrics
from .result import SimulationResult, csv_header
from .settings import RunSettings
from .simulate import simulate, time_grid

__all__ = [
    "simulate",
    "simulate_batch",
    "RunSettings",
    "BatchResult",
    "SimulationResult",
    "Metrics",
    "compute_metrics",
    "csv_header",
    "time_grid",
]
