"""Numba kernels of the batch engine (:mod:`omnikin.simulation.batch`).

Imported only by :func:`~omnikin.simulation.batch.simulate_batch` (never at ``import omnikin``).
The arithmetic is the reference loop of :func:`~omnikin.simulation.simulate.simulate`, operation
for operation, without ``fastmath`` (no reassociation, no contraction into FMA), except for three
deliberate differences, each within a rounding of the reference:

* sin/cos come from :func:`sincos` (fdlibm's range reduction and kernels, error < 1 ulp, written
  without branches so that LLVM vectorises it); glibc, which numpy calls, is also < 1 ulp but does
  not always return the same double.  Arguments beyond :data:`SINCOS_FAST_LIMIT` use
  ``math.sin``/``math.cos``;
* the dot products of G_b·(R(θ)ᵀv) and G_b†·u are summed left to right (numpy hands them to BLAS,
  whose order depends on the CPU's kernel);
* the IAE sum is compensated (Neumaier) where ``numpy.sum`` sums pairwise.

Layout: robots run in blocks of :data:`BLOCK` lanes.  A block keeps every per-robot quantity as
a row of one flat table ``st[row * BLOCK + lane]``, and each step is two loops over the lanes
(three for the exact integrator) that LLVM turns into SIMD code: the rows' constant offsets let
it prove that they do not overlap, and every option (law, limit, lag, integrator) is a select,
not a branch.  The wheel loops inside have a compile-time trip count: G_b and G_b† arrive as a
tuple of per-wheel tuples (:func:`wheel_table`), padded with zero wheels to 4, 8, 16, … (they add
exact zeros), and a tuple's length is part of its numba type — one compilation per padded wheel
count, cached on disk.  :func:`run_blocks` releases the GIL; the caller runs disjoint block ranges
on threads (``prange`` cannot take the tuple).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .kernel_layout import OUT, OUT_COLUMNS

__all__ = [
    "BLOCK",
    "SINCOS_FAST_LIMIT",
    "OUT_COLUMNS",
    "padded_wheels",
    "wheel_table",
    "sincos",
    "sincos_array",
    "mod_two_pi_array",
    "n_blocks",
    "run_blocks",
]

#: Lanes (robots) per block: the trip count of every SIMD loop.
BLOCK = 64
#: |x| above which :func:`sincos` is not used (its three-step Cody–Waite reduction is exact up
#: to 2^20·π/2 ≈ 1.6e6); such lanes are recomputed with ``math.sin``/``math.cos``.
SINCOS_FAST_LIMIT = 1.0e5

_PI = math.pi
_TWO_PI = 2.0 * math.pi
_FOUR_PI = 4.0 * math.pi
_INF = math.inf

# Constants of fdlibm's e_rem_pio2.c, k_sin.c and k_cos.c, whose algorithm sincos() follows:
#   Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
#   Developed at SunPro, a Sun Microsystems, Inc. business.
#   Permission to use, copy, modify, and distribute this software is freely granted,
#   provided that this notice is preserved.
_INVPIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_2T = 2.02226624879595063154e-21
_PIO2_3 = 2.02226624871116645580e-21
_PIO2_3T = 8.47842766036889956997e-32
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11
_MAGIC = 6755399441055744.0  # 1.5·2^52: (x + M) − M rounds x to the nearest integer

# Rows of the per-block state table.
_X, _Y, _T = 0, 1, 2  # pose x_k
_TX, _TY, _TT = 3, 4, 5  # static target pose x*
_G1, _G2 = 6, 7  # lambda (or k_p) and k_i
_I = 8  # 8..10  error integral of the P-I law
_E = 11  # 11..13 error e_k
_C, _S = 14, 15  # cos, sin of theta_k
_W = 16  # 16..18 plant body twist G_b^+ u
_SC = 19  # wheel-speed limit scale of this step
_BAND = 20  # 20..22 settling band
_SIGN = 23  # 23..25 sign(e(0))
_LAST = 26  # 26..28 last sample outside the band (-1: none)
_OVER = 29  # 29..31 max_k (-sign(e_c(0)) e_c(k))
_SUM, _COMP = 32, 33  # sum_k ||e_k|| and its Neumaier compensation
_PEAK, _BAD = 34, 35  # max |u| so far; first step with a non-finite pose (-1)
_EI = 36  # 36..38 e(0)
_SP, _SH = 39, 40  # sin(phi), sin(phi/2), phi = omega dt (exact integrator)
_XS, _YS, _TS = 41, 42, 43  # pose x_k before the step (for stored samples)
_DIV2, _FAR = 44, 45  # divergence radius^2 (simulate's guard); first step beyond
_NROWS = 46

# Output columns (by name, from kernel_layout; numba freezes these module constants).
_O_EF = OUT["e_final_x"]
_O_E0 = OUT["e0_x"]
_O_LAST = OUT["last_out_x"]
_O_CROSS = OUT["cross_x"]
_O_IAE = OUT["iae_sum"]
_O_PEAK = OUT["peak_wheel_speed"]
_O_BAD = OUT["bad_step"]
_O_FAR = OUT["far_step"]


def padded_wheels(n: int) -> int:
    """The compile-time wheel count used for an n-wheel robot: 4, 8, 16, … ≥ n."""
    nw = 4
    while nw < n:
        nw *= 2
    return nw


def n_blocks(n_runs: int) -> int:
    """Blocks of :data:`BLOCK` lanes needed for ``n_runs`` runs."""
    return -(-n_runs // BLOCK)


def wheel_table(gb, gb_pinv) -> tuple:
    """G_b (n, 3) and G_b† (3, n) as the kernels take them: a tuple of :func:`padded_wheels`
    tuples (g_i0, g_i1, g_i2, p_0i, p_1i, p_2i), zeros for the padding wheels.  A tuple's length
    is part of its numba type, so the wheel loops have a compile-time trip count."""
    n = gb.shape[0]
    rows = [
        tuple(float(v) for v in gb[i]) + tuple(float(v) for v in gb_pinv[:, i]) for i in range(n)
    ]
    rows += [(0.0,) * 6] * (padded_wheels(n) - n)
    return tuple(rows)


@nb.njit(inline="always")
def sincos(x):
    """(sin x, cos x), each within 1 ulp, for |x| ≤ :data:`SINCOS_FAST_LIMIT`; branch-free."""
    fn = (x * _INVPIO2 + _MAGIC) - _MAGIC
    n = np.int64(fn)
    r = x - fn * _PIO2_1
    t = r
    w = fn * _PIO2_2
    r = t - w
    w = fn * _PIO2_2T - ((t - r) - w)
    t = r
    w = fn * _PIO2_3
    r = t - w
    w = fn * _PIO2_3T - ((t - r) - w)
    y0 = r - w
    y1 = (r - y0) - w
    z = y0 * y0
    v = z * y0
    rs = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))
    ks = y0 - ((z * (0.5 * y1 - v * rs) - y1) - v * _S1)
    rc = z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    hz = 0.5 * z
    ww = 1.0 - hz
    kc = ww + (((1.0 - ww) - hz) + (z * rc - y0 * y1))
    odd = (n & 1) != 0
    sign_s = np.float64(1 - 2 * ((n >> 1) & 1))
    sign_c = np.float64(1 - 2 * (((n + 1) >> 1) & 1))
    s = kc if odd else ks
    c = ks if odd else kc
    return sign_s * s, sign_c * c


@nb.njit(inline="always")
def _mod_two_pi(y):
    """numpy.mod(y, 2π) for y ∈ [−4π, 4π), branch-free and to the same double.

    numpy's mod is fmod(y, 2π) (exact), plus 2π (rounded) if that is negative.  On this range
    fmod is y, y − 2π or y + 2π, each exact (Sterbenz), so the only rounding is numpy's own.
    """
    r = y - _TWO_PI if y >= _TWO_PI else y
    r = y + _TWO_PI if y < -_TWO_PI else r
    return r + _TWO_PI if r < 0.0 else r


@nb.njit(cache=True, error_model="numpy")
def mod_two_pi_array(y, out):
    """numpy.mod(y, 2π) of a 1-D array into ``out``, as the kernels compute it."""
    for j in range(y.size):
        out[j] = _mod_two_pi(y[j]) if (y[j] >= -_FOUR_PI and y[j] < _FOUR_PI) else y[j] % _TWO_PI


@nb.njit(cache=True, error_model="numpy")
def sincos_array(x, s, c):
    """sin and cos of a 1-D array into ``s`` and ``c``, as the kernels compute them."""
    for j in range(x.size):
        if abs(x[j]) <= SINCOS_FAST_LIMIT:
            s[j], c[j] = sincos(x[j])
        else:
            s[j] = math.sin(x[j])
            c[j] = math.cos(x[j])


@nb.njit(cache=True, error_model="numpy")
def _errors(st, k, moving, wrap, rx, ry, rt, rel_tol, abs_tol):
    """e_k = x_k − x*(t_k) (Eq.31) with e_θ wrapped, cos and sin of θ_k; at k = 0 the bands."""
    B = BLOCK
    slow_wrap = False
    big = False
    for j in range(B):
        tx = rx if moving else st[_TX * B + j]
        ty = ry if moving else st[_TY * B + j]
        tt = rt if moving else st[_TT * B + j]
        th = st[_T * B + j]
        st[(_E + 0) * B + j] = st[_X * B + j] - tx
        st[(_E + 1) * B + j] = st[_Y * B + j] - ty
        a = th - tt
        if wrap:
            y = _PI - a
            slow_wrap |= not ((y >= -_FOUR_PI) & (y < _FOUR_PI))
            a = _PI - _mod_two_pi(y)
            a = _PI if a <= -_PI else a  # mod may round up to 2π (geometry.wrap_angle)
        st[(_E + 2) * B + j] = a
        s, c = sincos(th)
        st[_S * B + j] = s
        st[_C * B + j] = c
        big |= not (abs(th) <= SINCOS_FAST_LIMIT)
    if slow_wrap:
        for j in range(B):
            tt = rt if moving else st[_TT * B + j]
            y = _PI - (st[_T * B + j] - tt)
            if not (y >= -_FOUR_PI and y < _FOUR_PI):
                a = _PI - (y % _TWO_PI)  # Python's % is numpy's mod
                st[(_E + 2) * B + j] = _PI if a <= -_PI else a
    if big:
        for j in range(B):
            th = st[_T * B + j]
            if not (abs(th) <= SINCOS_FAST_LIMIT):
                st[_S * B + j] = math.sin(th)
                st[_C * B + j] = math.cos(th)
    if k == 0:
        for j in range(B):
            for c in range(3):
                e = st[(_E + c) * B + j]
                st[(_EI + c) * B + j] = e
                st[(_BAND + c) * B + j] = max(rel_tol * abs(e), abs_tol)
                st[(_SIGN + c) * B + j] = 1.0 if e > 0.0 else (-1.0 if e < 0.0 else 0.0)


@nb.njit(cache=True, error_model="numpy")
def _control(st, wheels, kf, rvx, rvy, rvt, is_pi, anti_windup, exact, limit, blend, dt):
    """Online metrics of e_k; command v (Eq.35 / Eq.37); wheels u = G_b R(θ)ᵀ v (Eq.27); the
    wheel-speed limit; the motor lag; the plant twist G_b† u (Eq.28); the Euler step.

    Every option is a select, not a branch, so that the lane loop stays one SIMD loop: "no limit"
    is limit = inf, the exponential law computes the P-I sum and keeps v, and the exact
    integrator discards the Euler step (it integrates in :func:`_se2_step`).
    """
    B = BLOCK
    nw = len(wheels)
    uu = _NROWS * B  # rows of this step's wheel commands u_i (after the limit)
    ua = (_NROWS + nw) * B  # rows of the motors' actual speeds (motor lag)
    has_lag = blend > 0.0
    for j in range(B):
        e0 = st[(_E + 0) * B + j]
        e1 = st[(_E + 1) * B + j]
        e2 = st[(_E + 2) * B + j]
        far = st[_FAR * B + j]
        st[_FAR * B + j] = kf if ((e0 * e0 + e1 * e1 > st[_DIV2 * B + j]) and far < 0.0) else far
        last = st[(_LAST + 0) * B + j]
        st[(_LAST + 0) * B + j] = kf if abs(e0) > st[(_BAND + 0) * B + j] else last
        last = st[(_LAST + 1) * B + j]
        st[(_LAST + 1) * B + j] = kf if abs(e1) > st[(_BAND + 1) * B + j] else last
        last = st[(_LAST + 2) * B + j]
        st[(_LAST + 2) * B + j] = kf if abs(e2) > st[(_BAND + 2) * B + j] else last
        st[(_OVER + 0) * B + j] = max(st[(_OVER + 0) * B + j], -st[(_SIGN + 0) * B + j] * e0)
        st[(_OVER + 1) * B + j] = max(st[(_OVER + 1) * B + j], -st[(_SIGN + 1) * B + j] * e1)
        st[(_OVER + 2) * B + j] = max(st[(_OVER + 2) * B + j], -st[(_SIGN + 2) * B + j] * e2)
        norm = math.sqrt((e0 * e0 + e1 * e1) + e2 * e2)
        acc = st[_SUM * B + j]
        tot = acc + norm
        st[_COMP * B + j] += ((acc - tot) + norm) if abs(acc) >= norm else ((norm - tot) + acc)
        st[_SUM * B + j] = tot
        g = st[_G1 * B + j]
        ki = st[_G2 * B + j]
        i0 = st[(_I + 0) * B + j]
        i1 = st[(_I + 1) * B + j]
        i2 = st[(_I + 2) * B + j]
        v0 = rvx - g * e0
        v1 = rvy - g * e1
        v2 = rvt - g * e2
        p0 = v0 + ki * i0  # P-I: v = (x*' - k_p e) + k_i I
        p1 = v1 + ki * i1
        p2 = v2 + ki * i2
        v0 = p0 if is_pi else v0
        v1 = p1 if is_pi else v1
        v2 = p2 if is_pi else v2
        c = st[_C * B + j]
        s = st[_S * B + j]
        b0 = c * v0 + s * v1
        b1 = -s * v0 + c * v1
        b2 = v2
        peak = 0.0
        for i in range(nw):
            wr = wheels[i]
            u = (b0 * wr[0] + b1 * wr[1]) + b2 * wr[2]
            st[uu + i * B + j] = u
            peak = max(peak, abs(u))
        sc = limit / peak if peak > limit else 1.0
        saturated = sc < 1.0
        st[_SC * B + j] = sc
        st[_PEAK * B + j] = max(st[_PEAK * B + j], peak * sc)
        w0 = 0.0
        w1 = 0.0
        w2 = 0.0
        for i in range(nw):
            u = st[uu + i * B + j] * sc
            st[uu + i * B + j] = u
            prev = st[ua + i * B + j]
            lagged = prev + blend * (u - prev)
            st[ua + i * B + j] = lagged
            u = lagged if has_lag else u
            if i == 0:
                w0 = u * wheels[i][3]
                w1 = u * wheels[i][4]
                w2 = u * wheels[i][5]
            else:
                w0 = w0 + u * wheels[i][3]
                w1 = w1 + u * wheels[i][4]
                w2 = w2 + u * wheels[i][5]
        hold = (not is_pi) or (anti_windup and saturated)
        st[(_I + 0) * B + j] = i0 if hold else i0 - dt * e0
        st[(_I + 1) * B + j] = i1 if hold else i1 - dt * e1
        st[(_I + 2) * B + j] = i2 if hold else i2 - dt * e2
        st[(_W + 0) * B + j] = w0
        st[(_W + 1) * B + j] = w1
        st[(_W + 2) * B + j] = w2
        x = st[_X * B + j]  # Euler: x_{k+1} = x_k + R(theta_k) (dt G_b^+ u_k)
        y = st[_Y * B + j]
        th = st[_T * B + j]
        st[_XS * B + j] = x
        st[_YS * B + j] = y
        st[_TS * B + j] = th
        vx = w0 * dt
        vy = w1 * dt
        xn = x + (c * vx - s * vy)
        yn = y + (s * vx + c * vy)
        tn = th + w2 * dt
        st[_X * B + j] = x if exact else xn
        st[_Y * B + j] = y if exact else yn
        st[_T * B + j] = th if exact else tn
        ok = exact or ((abs(xn) < _INF) & (abs(yn) < _INF) & (abs(tn) < _INF))
        bad = st[_BAD * B + j]
        st[_BAD * B + j] = kf if ((not ok) and bad < 0.0) else bad


@nb.njit(cache=True, error_model="numpy")
def _se2_step(st, kf, dt):
    """Zero-order hold: the SE(2) exponential of the constant body twist over the step, with
    plant._step_one's formulas: A = sin φ/φ, B = 2 sin²(φ/2)/φ (series below |φ| = 1e-4)."""
    B = BLOCK
    big = False
    for j in range(B):
        phi = st[(_W + 2) * B + j] * dt
        phs = 1.0 if abs(phi) < 1e-4 else phi
        s, c = sincos(phs)
        sh, ch = sincos(0.5 * phs)
        st[_SP * B + j] = s
        st[_SH * B + j] = sh
        big |= not (abs(phs) <= SINCOS_FAST_LIMIT)
    if big:
        for j in range(B):
            phi = st[(_W + 2) * B + j] * dt
            phs = 1.0 if abs(phi) < 1e-4 else phi
            if not (abs(phs) <= SINCOS_FAST_LIMIT):
                st[_SP * B + j] = math.sin(phs)
                st[_SH * B + j] = math.sin(0.5 * phs)
    for j in range(B):
        phi = st[(_W + 2) * B + j] * dt
        small = abs(phi) < 1e-4
        phs = 1.0 if small else phi
        p2 = phi * phi
        sh = st[_SH * B + j]
        if small:
            fa = (1.0 - p2 / 6.0) + p2 * p2 / 120.0
            fb = (phi / 2.0 - phi * p2 / 24.0) + phi * p2 * p2 / 720.0
        else:
            fa = st[_SP * B + j] / phs
            fb = 2.0 * (sh * sh) / phs
        vx = st[(_W + 0) * B + j] * dt
        vy = st[(_W + 1) * B + j] * dt
        d0 = fa * vx - fb * vy
        d1 = fb * vx + fa * vy
        c = st[_C * B + j]
        s = st[_S * B + j]
        x = st[_X * B + j] + (c * d0 - s * d1)
        y = st[_Y * B + j] + (s * d0 + c * d1)
        th = st[_T * B + j] + phi
        st[_X * B + j] = x
        st[_Y * B + j] = y
        st[_T * B + j] = th
        ok = (abs(x) < _INF) & (abs(y) < _INF) & (abs(th) < _INF)
        bad = st[_BAD * B + j]
        st[_BAD * B + j] = kf if ((not ok) and bad < 0.0) else bad


@nb.njit(cache=True, error_model="numpy")
def _run_block(
    st,
    wheels,
    ref_pose,
    ref_vel,
    moving,
    is_pi,
    anti_windup,
    wrap,
    exact,
    limit,
    blend,
    n_steps,
    dt,
    rel_tol,
    abs_tol,
    store_every,
    j0,
    n_lanes,
    store_pose,
    store_err,
    store_u,
    store_sat,
):
    """All ``n_steps`` samples of one block (see :func:`run_blocks` for the arguments)."""
    for k in range(n_steps):
        rx = ry = rt = rvx = rvy = rvt = 0.0
        if moving:
            rx = ref_pose[k, 0]
            ry = ref_pose[k, 1]
            rt = ref_pose[k, 2]
            rvx = ref_vel[k, 0]
            rvy = ref_vel[k, 1]
            rvt = ref_vel[k, 2]
        kf = np.float64(k)
        _errors(st, k, moving, wrap, rx, ry, rt, rel_tol, abs_tol)
        _control(st, wheels, kf, rvx, rvy, rvt, is_pi, anti_windup, exact, limit, blend, dt)
        if exact:
            _se2_step(st, kf, dt)
        if store_every > 0 and k % store_every == 0:
            _store(st, j0, n_lanes, k // store_every, store_pose, store_err, store_u, store_sat)


@nb.njit(cache=True, error_model="numpy")
def _store(st, j0, n_lanes, ks, store_pose, store_err, store_u, store_sat):
    """Copy sample ``ks`` (the pose before the step, e, u, the limit scale) of the real lanes."""
    B = BLOCK
    uu = _NROWS * B
    n = store_u.shape[2]
    for j in range(n_lanes):
        r = j0 + j
        for c in range(3):
            store_pose[r, ks, c] = st[(_XS + c) * B + j]
            store_err[r, ks, c] = st[(_E + c) * B + j]
        for i in range(n):
            store_u[r, ks, i] = st[uu + i * B + j]
        store_sat[r, ks] = st[_SC * B + j]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def run_blocks(
    wheels,
    x0,
    tgt,
    gains,
    div2,
    ref_pose,
    ref_vel,
    moving,
    is_pi,
    anti_windup,
    wrap,
    exact,
    limit,
    blend,
    n_steps,
    dt,
    rel_tol,
    abs_tol,
    store_every,
    out,
    store_pose,
    store_err,
    store_u,
    store_sat,
    first_block,
    end_block,
):
    """Run the closed loops of blocks ``first_block`` … ``end_block − 1`` (runs
    ``BLOCK·first_block`` … of the N = ``x0.shape[0]``) for ``n_steps`` samples each; per-run
    results into ``out``.  Releases the GIL: threads may run disjoint block ranges at once.

    ``wheels`` (from :func:`wheel_table`): per wheel (row i of G_b, column i of G_b†);
    x0, tgt (N, 3); gains (N, 2) = (λ or k_p, k_i); div2 (N,) the squared position error beyond
    which a run has diverged (simulate's guard); ref_pose, ref_vel (K, 3) the shared
    reference, used when ``moving``; ``limit`` = inf: no wheel-speed limit; ``blend`` ≤ 0: ideal
    motors; ``store_every`` 0: store nothing, else the store arrays have
    ceil(K / store_every) samples.  ``out`` is (N, len(OUT_COLUMNS)).
    """
    nw = len(wheels)
    n_runs = x0.shape[0]
    B = BLOCK
    for blk in range(first_block, end_block):
        j0 = blk * B
        n_lanes = min(B, n_runs - j0)
        st = np.zeros((_NROWS + 2 * nw) * B)
        for j in range(B):
            r = j0 + (j if j < n_lanes else 0)  # padding lanes repeat the block's first run
            for c in range(3):
                st[(_X + c) * B + j] = x0[r, c]
                st[(_TX + c) * B + j] = tgt[r, c]
                st[(_LAST + c) * B + j] = -1.0
                st[(_OVER + c) * B + j] = -_INF
            st[_G1 * B + j] = gains[r, 0]
            st[_G2 * B + j] = gains[r, 1]
            st[_BAD * B + j] = -1.0
            st[_FAR * B + j] = -1.0
            st[_DIV2 * B + j] = div2[r]
        _run_block(
            st,
            wheels,
            ref_pose,
            ref_vel,
            moving,
            is_pi,
            anti_windup,
            wrap,
            exact,
            limit,
            blend,
            n_steps,
            dt,
            rel_tol,
            abs_tol,
            store_every,
            j0,
            n_lanes,
            store_pose,
            store_err,
            store_u,
            store_sat,
        )
        for j in range(n_lanes):
            r = j0 + j
            for c in range(3):
                out[r, _O_EF + c] = st[(_E + c) * B + j]
                out[r, _O_E0 + c] = st[(_EI + c) * B + j]
                out[r, _O_LAST + c] = st[(_LAST + c) * B + j]
                out[r, _O_CROSS + c] = st[(_OVER + c) * B + j]
            out[r, _O_IAE] = st[_SUM * B + j] + st[_COMP * B + j]
            out[r, _O_PEAK] = st[_PEAK * B + j]
            out[r, _O_BAD] = st[_BAD * B + j]
            out[r, _O_FAR] = st[_FAR * B + j]
