"""Closed-loop simulation of the paper's controllers on the ideal plant (Sec IV–V)."""

from .batch import BatchResult, simulate_batch
from .metrics import Metrics, compute_metrics
from .result import SimulationResult, csv_header
from .simulate import simulate, time_grid

__all__ = ["simulate", "simulate_batch", "BatchResult", "SimulationResult", "Metrics", "compute_metrics", "csv_header", "time_grid"]
