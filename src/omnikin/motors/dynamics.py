"""Rigid-body dynamics of any omni/mecanum layout, driven by wheel torques (docs/drivetrain.md).

Body twist ξ = (v_x, v_y, ω) in the body frame, wheel spins u = G_b·ξ (no slip).  By virtual
work the wheel torques τ act on the body as the generalised force G_bᵀ·τ (the power Σ τ_i·u_i =
τᵀG_b·ξ = (G_bᵀτ)ᵀξ), and the wheels' spin inertia J reflects as G_bᵀ·J·G_b:

    (M_b + G_bᵀ J G_b)·ξ̇ + c(ξ) = G_bᵀ·(τ − τ_rr),

with M_b the body's mass matrix about the body origin (centre of mass at c),

    M_b = [[m, 0, −m c_y], [0, m, m c_x], [−m c_y, m c_x, I_z + m|c|²]],

c(ξ) the Coriolis/centripetal terms of the body frame, with p = m(v + ω × c):
c = (−ω p_y, ω p_x, v_x p_y − v_y p_x), and τ_rr the rolling-resistance torques.

Each wheel passes to the floor the torque w_i = τ_i − τ_rr,i − J_i·u̇_i; its contact force is
(w_i/r_i)·(a_i, b_i) with (a_i, b_i) = r_i·g_i[:2], of size |w_i|/(r_i cos β_i), normal to the
rollers' free direction.  Traction holds while that size is ≤ μ·N_i.

:func:`acceleration_limit` answers the largest translational acceleration along a body
direction at a given speed under every wheel's torque range and traction: a small linear
programme, solved exactly by enumerating its vertices (n ≤ 4 wheels) or by scipy's HiGHS.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..errors import SimulationError
from .drivetrain import Drivetrain

__all__ = [
    "VERTEX_WHEEL_LIMIT",
    "AccelerationLimit",
    "acceleration_limit",
    "body_mass_matrix",
    "contact_forces",
    "coriolis",
    "forward_dynamics",
    "mass_matrix",
]

#: Up to this many wheels the linear programme is solved by vertex enumeration (vectorised);
#: beyond, by scipy's HiGHS, all directions and speeds in one block-diagonal programme.
VERTEX_WHEEL_LIMIT = 4
_TOL = 1e-9


def body_mass_matrix(mass: float, inertia: float, com=(0.0, 0.0)) -> np.ndarray:
    """M_b, 3×3, of a rigid body about the body origin with its centre of mass at ``com``."""
    cx, cy = com
    return np.array(
        [
            [mass, 0.0, -mass * cy],
            [0.0, mass, mass * cx],
            [-mass * cy, mass * cx, inertia + mass * (cx * cx + cy * cy)],
        ]
    )


def mass_matrix(dt: Drivetrain) -> np.ndarray:
    """M = M_b + G_bᵀ·J·G_b [kg, kg·m, kg·m²], 3×3: body plus the wheels' reflected inertia."""
    gb = dt.robot.body_jacobian
    inertia = dt.moment_of_inertia
    assert inertia is not None  # Drivetrain.__post_init__ fills the default
    wheel_inertia = np.asarray(dt.wheel_inertia)  # (n,) after Drivetrain.__post_init__
    return body_mass_matrix(dt.mass, inertia, dt.com_offset) + gb.T @ (wheel_inertia[:, None] * gb)


def coriolis(dt: Drivetrain, twist) -> np.ndarray:
    """c(ξ) of the body-frame equations, shape (..., 3); zero for a pure translation."""
    xi = np.asarray(twist, dtype=float)
    vx, vy, w = xi[..., 0], xi[..., 1], xi[..., 2]
    cx, cy = dt.com_offset
    px = dt.mass * (vx - w * cy)
    py = dt.mass * (vy + w * cx)
    return np.stack([-w * py, w * px, vx * py - vy * px], axis=-1)


def _rolling(dt: Drivetrain, u: np.ndarray) -> np.ndarray:
    return dt.rolling_torque * np.sign(u)


def forward_dynamics(dt: Drivetrain, twist, wheel_torques) -> np.ndarray:
    """ξ̇ = M⁻¹·(G_bᵀ(τ − τ_rr) − c(ξ)) [m/s², rad/s²] for body twist ξ and wheel torques τ
    [N·m] (the wheels rolling without slip), shapes (..., 3) and (..., n)."""
    xi = np.asarray(twist, dtype=float)
    tau = np.asarray(wheel_torques, dtype=float)
    gb = dt.robot.body_jacobian
    u = xi @ gb.T
    rhs = (tau - _rolling(dt, u)) @ gb - coriolis(dt, xi)
    return (
        np.linalg.solve(mass_matrix(dt), rhs[..., None])[..., 0]
        if rhs.ndim > 1
        else np.linalg.solve(mass_matrix(dt), rhs)
    )


def contact_forces(dt: Drivetrain, twist, wheel_torques, acceleration) -> np.ndarray:
    """Each wheel's contact force on the body [N] in the body frame, shape (..., n, 2), for the
    body twist ξ, wheel torques τ and body acceleration ξ̇ (w = τ − τ_rr − J·G_b·ξ̇)."""
    gb = dt.robot.body_jacobian
    xi = np.asarray(twist, dtype=float)
    w = (
        np.asarray(wheel_torques, dtype=float)
        - _rolling(dt, xi @ gb.T)
        - dt.wheel_inertia * (np.asarray(acceleration, dtype=float) @ gb.T)
    )
    return w[..., None] * gb[:, :2]


@dataclass(frozen=True)
class AccelerationLimit:
    """The largest acceleration along body directions, and what bounds it.

    ``acceleration`` [m/s²] shape (D,); ``wheel_torques`` [N·m] (D, n) that give it;
    ``traction_bound`` / ``motor_bound`` (D,) booleans: some wheel's traction (|contact force|
    = μN) or motor range (torque at its curve or current limit) is active at the optimum;
    ``bus_voltage`` [V] (D,) after sag; ``battery_current`` [A] (D,).  A motion no wheel
    torques can hold (e.g. far above top speed, where a wheel can only brake) gives NaN.
    """

    acceleration: np.ndarray
    wheel_torques: np.ndarray
    traction_bound: np.ndarray
    motor_bound: np.ndarray
    bus_voltage: np.ndarray
    battery_current: np.ndarray

    @property
    def binding(self) -> list[str]:
        """ "traction", "motor" or "motor+traction" per direction."""
        out = []
        for t, m in zip(self.traction_bound, self.motor_bound):
            out.append(
                "motor+traction" if t and m else "traction" if t else "motor" if m else "none"
            )
        return out


def _directions(directions) -> np.ndarray:
    d = np.asarray(directions, dtype=float)
    if d.ndim <= 1:  # angles [rad]
        d = np.atleast_1d(d)
        d = np.stack([np.cos(d), np.sin(d), np.zeros_like(d)], axis=-1)
    elif d.shape[1] == 2:
        d = np.hstack([d, np.zeros((len(d), 1))])
    if d.shape[1] != 3 or not np.all(np.isfinite(d)):
        raise SimulationError("directions: must be angles [rad], (x, y) or (v_x, v_y, ω) rows")
    norm = np.linalg.norm(d[:, :2], axis=1)
    if np.any(norm == 0) or np.any(d[:, 2] != 0):
        raise SimulationError("directions: translations only (non-zero (x, y), ω = 0)")
    return d / norm[:, None]


def acceleration_limit(
    dt: Drivetrain,
    directions: npt.ArrayLike,
    speed: npt.ArrayLike = 0.0,
    *,
    sag: bool = True,
    iterations: int = 30,
) -> AccelerationLimit:
    """The largest acceleration a [m/s²] of the body origin along each body ``direction``
    (no rotation, ω̇ = 0), travelling at ``speed`` [m/s] along it, with every wheel's torque
    within its range at the present bus voltage and its contact force within μ·N_i.

    ``directions``: angles [rad] (shape (D,)) or body vectors (D, 2); ``speed`` a scalar or
    (D,).  With ``sag`` the bus voltage is the fixed point V_b = V₀ − R_b·I_battery(τ*).

    Maximises a over (a, τ): G_bᵀτ = a·M·d + G_bᵀτ_rr; τ_low ≤ τ ≤ τ_high; |τ_i − τ_rr,i −
    a·J_i·(G_b d)_i| ≤ μ N_i(a·d) r_i cos β_i, with the load transfer of a centre of mass at
    height ``dt.com_height``, N(a·d) = N_static − a·(K m h)·d (linear in a; the rolling
    resistance keeps the static N).
    """
    d = _directions(directions)
    nd = len(d)
    v = np.broadcast_to(np.asarray(speed, dtype=float), (nd,)).astype(float)
    gb = dt.robot.body_jacobian
    xi = v[:, None] * d
    u = xi @ gb.T  # (D, n)
    v0 = dt.battery.voltage

    def at(vb):
        b = dt.torque_bounds(u, vb[:, None])
        res = _solve(dt, d, u, b.low, b.high)
        return res, np.nan_to_num(dt.battery_current(res[1], u, vb[:, None]))

    vb = np.full(nd, v0)
    (acc, tau, tb, mb), current = at(vb)
    if sag and dt.battery.resistance > 0:
        # the bus voltage solves h(V) = V − V₀ + R_b·I(V) = 0, I(V) rising with V: regula falsi
        # (Illinois) from V₀, where h ≥ 0, and the floor 5 % of V₀
        rb = dt.battery.resistance
        lo_v, hi_v = np.full(nd, 0.05 * v0), vb.copy()
        h_hi = rb * current
        h_lo = lo_v - v0  # h at the floor, taking I ≥ 0 there (only its sign matters)
        vb = np.clip(v0 - rb * current, lo_v, hi_v)
        side = np.zeros(nd)
        for _ in range(iterations):
            (acc, tau, tb, mb), current = at(vb)
            h = vb - v0 + rb * current
            if np.max(np.abs(h)) <= 1e-10 * v0:
                break
            pos = h > 0
            hi_v = np.where(pos, vb, hi_v)
            h_hi = np.where(pos, h, h_hi)
            lo_v = np.where(pos, lo_v, vb)
            h_lo = np.where(pos, h_lo, h)
            # Illinois: halve the stale end's value when the same side moves twice
            h_lo = np.where(pos & (side > 0), 0.5 * h_lo, h_lo)
            h_hi = np.where(~pos & (side < 0), 0.5 * h_hi, h_hi)
            side = np.where(pos, 1.0, -1.0)
            den = h_hi - h_lo
            nxt = np.where(
                den > 0,
                hi_v - h_hi * (hi_v - lo_v) / np.where(den > 0, den, 1.0),
                0.5 * (lo_v + hi_v),
            )
            vb = np.clip(nxt, lo_v, hi_v)
    return AccelerationLimit(acc, tau, tb, mb, vb, current)


def _solve(dt: Drivetrain, d, u, lo, hi):
    """The linear programme of :func:`acceleration_limit`, one per direction."""
    gb = dt.robot.body_jacobian
    n = gb.shape[0]
    mm = mass_matrix(dt)
    rr = _rolling(dt, u)  # (D, n)
    # τ = P·(a·M·d + G_bᵀ τ_rr) + Z·λ, P = G_b (G_bᵀG_b)⁻¹, Z a basis of null(G_bᵀ)
    p = gb @ np.linalg.inv(gb.T @ gb)  # (n, 3)
    z = np.linalg.svd(gb.T)[2][3:].T  # (n, n−3)
    col_a = (d @ mm.T) @ p.T  # (D, n): ∂τ/∂a
    tau0 = (rr @ gb) @ p.T  # (D, n)
    k = dt.wheel_inertia * (d @ gb.T)  # (D, n): J·(G_b d)
    t_max = dt.traction_torque
    nd = len(d)
    # variables x = (a, λ): τ = tau0 + col_a·a + Z λ;  rows A x ≤ b
    basis = np.concatenate([col_a[:, :, None], np.broadcast_to(z, (nd, n, n - 3))], axis=2)
    slip = basis.copy()
    slip[:, :, 0] -= k
    slip_neg = -slip
    if dt.com_height > 0:  # load transfer: μN_i r_i cos β_i falls by a·μ r_i cos β_i (L d)_i
        cb = np.cos([w.beta for w in dt.robot.wheels])
        q = (d[:, :2] @ dt.load_transfer.T) * (dt.mu * dt.robot.radii * cb)  # (D, n)
        slip[:, :, 0] += q
        slip_neg[:, :, 0] += q
    a_rows = np.concatenate([basis, -basis, slip, slip_neg], axis=1)  # (D, 4n, n−2)
    b_rows = np.concatenate(
        [hi - tau0, tau0 - lo, t_max + rr - tau0, t_max - rr + tau0], axis=1
    )  # (D, 4n)
    if n <= VERTEX_WHEEL_LIMIT:
        x = _vertex_lp(a_rows, b_rows)
    else:
        x = _highs_lp(a_rows, b_rows)
    acc = x[:, 0]
    tau = tau0 + np.einsum("dnk,dk->dn", basis, x)
    slack = b_rows - np.einsum("drk,dk->dr", a_rows, x)
    scale = np.maximum(np.abs(b_rows), 1e-12 * (np.max(np.abs(hi)) + np.max(t_max)))
    active = slack <= 1e-7 * scale
    motor = active[:, : 2 * n].any(axis=1)
    traction = active[:, 2 * n :].any(axis=1)
    return acc, tau, traction, motor


#: Vertices tried per batch of the vertex enumeration (bounds its memory to some 100 MB).
_VERTEX_BATCH = 200_000


def _vertex_lp(a_rows: np.ndarray, b_rows: np.ndarray) -> np.ndarray:
    """max x₀ s.t. A x ≤ b over a bounded polytope, by trying every vertex (in batches)."""
    nd, m, kdim = a_rows.shape
    combos = np.array(list(itertools.combinations(range(m), kdim)))  # (C, k)
    step = max(1, _VERTEX_BATCH // len(combos))
    if nd > step:
        return np.concatenate(
            [
                _vertices(a_rows[i : i + step], b_rows[i : i + step], combos)
                for i in range(0, nd, step)
            ]
        )
    return _vertices(a_rows, b_rows, combos)


def _vertices(a_rows: np.ndarray, b_rows: np.ndarray, combos: np.ndarray) -> np.ndarray:
    nd, _, kdim = a_rows.shape
    mats = a_rows[:, combos, :]  # (D, C, k, k)
    rhs = b_rows[:, combos]  # (D, C, k)
    if kdim == 1:
        det = mats[..., 0, 0]
        norms = np.abs(det)
        ok = np.abs(det) > 1e-300
        pts = rhs / np.where(ok, det, 1.0)[..., None]
    elif kdim == 2:  # Cramer's rule: numpy's batched solve costs a microsecond a matrix
        a11, a12 = mats[..., 0, 0], mats[..., 0, 1]
        a21, a22 = mats[..., 1, 0], mats[..., 1, 1]
        det = a11 * a22 - a12 * a21
        norms = np.hypot(a11, a12) * np.hypot(a21, a22)
        ok = np.abs(det) > 1e-10 * np.maximum(norms, 1e-300)
        inv = 1.0 / np.where(ok, det, 1.0)
        pts = np.stack(
            [
                (a22 * rhs[..., 0] - a12 * rhs[..., 1]) * inv,
                (a11 * rhs[..., 1] - a21 * rhs[..., 0]) * inv,
            ],
            axis=-1,
        )
    else:
        det = np.linalg.det(mats)
        norms = np.prod(np.linalg.norm(mats, axis=3), axis=2)
        ok = np.abs(det) > 1e-10 * np.maximum(norms, 1e-300)
        safe = np.where(ok[..., None, None], mats, np.eye(kdim))
        pts = np.linalg.solve(safe, rhs[..., None])[..., 0]  # (D, C, k)
    viol = np.einsum("drk,dck->dcr", a_rows, pts, optimize=True) - b_rows[:, None, :]
    tol = _TOL * (1.0 + np.abs(b_rows).max(axis=1))[:, None, None]
    feasible = ok & np.all(viol <= tol, axis=2)
    score = np.where(feasible, pts[..., 0], -np.inf)
    best = np.argmax(score, axis=1)
    out = pts[np.arange(nd), best]
    out[~feasible.any(axis=1)] = np.nan  # no wheel torques hold that motion at all
    return out


def _highs_lp(a_rows: np.ndarray, b_rows: np.ndarray) -> np.ndarray:
    """The D independent programmes as one block-diagonal LP for scipy's HiGHS (maximising the
    sum of the a's maximises each: the blocks share no variable)."""
    from ._deps import scipy_module

    what = "the acceleration limit of a robot of more than four wheels"
    linprog = scipy_module("optimize", what).linprog
    block_diag = scipy_module("sparse", what).block_diag

    nd, m, kdim = a_rows.shape
    out = np.full((nd, kdim), np.nan)
    step = max(1, 20_000 // m)
    for i in range(0, nd, step):
        blocks = a_rows[i : i + step]
        c = np.zeros((len(blocks), kdim))
        c[:, 0] = -1.0
        res = linprog(
            c.ravel(),
            A_ub=block_diag(list(blocks), format="csr"),
            b_ub=b_rows[i : i + step].ravel(),
            bounds=(None, None),
            method="highs",
        )
        if res.status == 0:
            out[i : i + step] = res.x.reshape(len(blocks), kdim)
        else:  # some block infeasible: solve them one by one to find which
            for j, blk in enumerate(blocks):
                r1 = linprog(
                    c[0], A_ub=blk, b_ub=b_rows[i + j], bounds=(None, None), method="highs"
                )
                if r1.status == 0:
                    out[i + j] = r1.x
    return out


def rotation_limit(dt: Drivetrain) -> float:
    """Top rotation rate [rad/s] in place: the first wheel at its free speed (no sag)."""
    col = np.abs(dt.robot.body_jacobian[:, 2])
    return float(np.min(dt.wheel_free_speed / col))


__all__.append("rotation_limit")
del math
