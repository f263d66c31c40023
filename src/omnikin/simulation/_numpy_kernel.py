"""The batch engine's numpy kernel: the loop of the numba kernels (:mod:`._kernels`), vectorised
over the runs with numpy — same operations, same order; numpy only, so it runs everywhere."""

from __future__ import annotations

import numpy as np

from ..geometry import wrap_angle
from .kernel_layout import KernelArgs, out_columns

__all__ = ["run_numpy"]


def run_numpy(robot, args: KernelArgs, out, store) -> None:
    """The kernels' loop, vectorised over the runs with numpy (same operations, same order)."""
    (
        x0,
        tgt,
        gain_table,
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
    ) = (getattr(args, name) for name in KernelArgs._fields)
    store_pose, store_err, store_u, store_sat = store
    gb = robot.body_jacobian
    gp = robot.body_pseudo_inverse
    n_runs, n = x0.shape[0], gb.shape[0]
    x, y, th = (x0[:, c].copy() for c in range(3))
    g1, g2 = gain_table[:, 0], gain_table[:, 1]
    integral = np.zeros((3, n_runs))
    ua = np.zeros((n, n_runs))
    last = np.full((3, n_runs), -1.0)
    over = np.full((3, n_runs), -np.inf)
    acc = np.zeros(n_runs)
    comp = np.zeros(n_runs)
    peak = np.zeros(n_runs)
    bad = np.full(n_runs, -1.0)
    far = np.full(n_runs, -1.0)
    e_init = band = sign = None
    e = np.empty((3, n_runs))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for k in range(n_steps):
            if moving:
                tx, ty, tt = ref_pose[k]
                rv = ref_vel[k]
            else:
                tx, ty, tt = tgt[:, 0], tgt[:, 1], tgt[:, 2]
                rv = (0.0, 0.0, 0.0)
            e[0] = x - tx
            e[1] = y - ty
            e[2] = th - tt
            if wrap:
                e[2] = wrap_angle(e[2])
            far = np.where((e[0] * e[0] + e[1] * e[1] > div2) & (far < 0), float(k), far)
            if k == 0:
                e_init = e.copy()
                band = np.maximum(rel_tol * np.abs(e_init), abs_tol)
                sign = np.sign(e_init)
            assert sign is not None  # set at k == 0
            last = np.where(np.abs(e) > band, float(k), last)
            over = np.maximum(over, -sign * e)
            norm = np.sqrt((e[0] * e[0] + e[1] * e[1]) + e[2] * e[2])
            tot = acc + norm
            comp += np.where(np.abs(acc) >= norm, (acc - tot) + norm, (norm - tot) + acc)
            acc = tot
            v = [rv[c] - g1 * e[c] for c in range(3)]
            if is_pi:
                v = [v[c] + g2 * integral[c] for c in range(3)]
            c, s = np.cos(th), np.sin(th)
            b0 = c * v[0] + s * v[1]
            b1 = -s * v[0] + c * v[1]
            b2 = v[2]
            u = (b0 * gb[:, 0:1] + b1 * gb[:, 1:2]) + b2 * gb[:, 2:3]  # (n, N)
            pk = np.max(np.abs(u), axis=0)
            sc = np.where(pk > limit, limit / pk, 1.0)
            peak = np.maximum(peak, pk * sc)
            u = u * sc
            if blend > 0.0:
                ua = ua + blend * (u - ua)
                up = ua
            else:
                up = u
            w0, w1, w2 = up[0] * gp[0, 0], up[0] * gp[1, 0], up[0] * gp[2, 0]
            for i in range(1, n):
                w0 = w0 + up[i] * gp[0, i]
                w1 = w1 + up[i] * gp[1, i]
                w2 = w2 + up[i] * gp[2, i]
            if is_pi:
                new = integral - dt * e
                integral = np.where(anti_windup & (sc < 1.0), integral, new)
            if store_every and k % store_every == 0:
                ks = k // store_every
                store_pose[:, ks] = np.column_stack([x, y, th])
                store_err[:, ks] = e.T
                store_u[:, ks] = u.T
                store_sat[:, ks] = sc
            phi = w2 * dt
            vx, vy = w0 * dt, w1 * dt
            if exact:  # plant._step_one: A = sin φ/φ, B = 2 sin²(φ/2)/φ, series near 0
                small = np.abs(phi) < 1e-4
                phs = np.where(small, 1.0, phi)
                p2 = phi * phi
                fa = np.where(small, (1.0 - p2 / 6.0) + p2 * p2 / 120.0, np.sin(phs) / phs)
                sh = np.sin(0.5 * phs)
                fb = np.where(
                    small,
                    (phi / 2.0 - phi * p2 / 24.0) + phi * p2 * p2 / 720.0,
                    2.0 * (sh * sh) / phs,
                )
                vx, vy = fa * vx - fb * vy, fb * vx + fa * vy
            x = x + (c * vx - s * vy)
            y = y + (s * vx + c * vy)
            th = th + phi
            ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(th)
            bad = np.where(~ok & (bad < 0), float(k), bad)
    assert e_init is not None, "n_steps must be at least 1"
    out_columns(out, "e_final")[:] = e.T
    out_columns(out, "e0")[:] = e_init.T
    out_columns(out, "last_out")[:] = last.T
    out_columns(out, "cross")[:] = over.T
    out_columns(out, "iae_sum")[:] = acc + comp
    out_columns(out, "peak_wheel_speed")[:] = peak
    out_columns(out, "bad_step")[:] = bad
    out_columns(out, "far_step")[:] = far
