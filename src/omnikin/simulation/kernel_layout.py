"""The batch engine's kernel interface, defined once: the arguments the kernels take
(:class:`KernelArgs`, in order) and the columns of their per-run output (:data:`OUT_COLUMNS`).

Both backends — the numba kernels (:mod:`omnikin.simulation._kernels`) and the numpy loop in
:mod:`omnikin.simulation.batch` — and the code that reads their results use these names; this
module imports no numba, so the numpy backend works without it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["KernelArgs", "OUT_COLUMNS", "OUT", "out_columns"]


class KernelArgs(NamedTuple):
    """The inputs of one batch, in the order the kernels take them."""

    x0: np.ndarray  # (N, 3) initial poses
    tgt: np.ndarray  # (N, 3) static target poses (unused when ``moving``)
    gains: np.ndarray  # (N, 2) g₁ (λ or k_p) and g₂ (k_i) per run
    div2: np.ndarray  # (N,) squared position error at which a run has diverged
    ref_pose: np.ndarray  # (K, 3) shared reference x*(t_k) (used when ``moving``)
    ref_vel: np.ndarray  # (K, 3) shared ẋ*(t_k)
    moving: bool  # the runs follow the shared reference
    is_pi: bool  # the P-I law (else the exponential law)
    anti_windup: bool  # hold the integral while saturated
    wrap: bool  # wrap e_θ to (−π, π]
    exact: bool  # SE(2) exponential integrator (else Euler)
    limit: float  # wheel-speed limit [rad/s]; inf: none
    blend: float  # motor lag blend 1 − e^{−dt/τ}; 0: ideal motors
    n_steps: int  # K
    dt: float
    rel_tol: float  # settling band
    abs_tol: float
    store_every: int  # 0: store no samples


#: Columns of the kernels' per-run output array ``out`` (N, len(OUT_COLUMNS)).
OUT_COLUMNS = (
    "e_final_x",
    "e_final_y",
    "e_final_theta",
    "e0_x",
    "e0_y",
    "e0_theta",
    "last_out_x",
    "last_out_y",
    "last_out_theta",
    "cross_x",
    "cross_y",
    "cross_theta",
    "iae_sum",
    "peak_wheel_speed",
    "bad_step",
    "far_step",
)
#: Column index by name.
OUT = {name: i for i, name in enumerate(OUT_COLUMNS)}


def out_columns(out: np.ndarray, stem: str) -> np.ndarray:
    """The (N, 3) block ``stem_x, stem_y, stem_theta`` of ``out``, or the (N,) column ``stem``."""
    if stem in OUT:
        return out[:, OUT[stem]]
    i = OUT[f"{stem}_x"]
    assert OUT[f"{stem}_theta"] == i + 2
    return out[:, i : i + 3]
