"""The continuous branch of a tangent heading θ* = atan2(ẏ*, ẋ*) (Eq.48), with the rate of
Eq.50 as it should be printed (see the package documentation for the grid that fixes the
branch)."""

from __future__ import annotations

import math
import threading

import numpy as np
import numpy.typing as npt

from ..errors import SimulationError

__all__ = [
    "TangentHeading",
    "HEADING_GRID_STEP",
    "HEADING_MAX_BISECTIONS",
    "MAX_HEADING_TIME",
    "MAX_HEADING_BISECTION_NODES",
]

#: Base step of the internal grid that fixes the branch of a tangent heading [s].
HEADING_GRID_STEP = 1.0 / 128.0
#: How many times an internal grid interval may be halved before the heading counts as undefined.
HEADING_MAX_BISECTIONS = 28
#: Largest |t| [s] at which a tangent heading is resolved (the internal grid grows up to it).
MAX_HEADING_TIME = 1.0e4

_TURN_TOLERANCE = 0.1  # rad: |wrapped Δatan2 − trapezoid ∫θ̇*| on an accepted interval
_MAX_TURN = 1.0  # rad: largest |θ̇*|·h at the ends of an accepted interval
_BLOCK = 1024  # base steps added at a time (8 s)
_MAX_PENDING = 16384  # unresolved intervals bisected at once; more: the heading is undefined
_CHUNK = 1024  # failing base intervals bisected together
#: Most nodes bisection may add to one heading's grid (bounds its time, ~1 s, and memory,
#: ~80 MB); beyond, the heading counts as unresolved where the work ran out.
#: ``x = t, y = sin(t**2)`` over 200 s needs 2e5.
MAX_HEADING_BISECTION_NODES = 1_000_000
_TWO_PI = 2.0 * math.pi


# ------------------------------------------------------------------------------ the heading
class _Side:
    """The grid on one side of t = 0, as τ = |t| ascending, with the summed heading."""

    __slots__ = ("tau", "theta", "reach", "stop", "why")

    def __init__(self, tau: np.ndarray, theta: np.ndarray, reach: int, stop: float | None):
        self.tau = tau  # node times |t| [s], ascending, starting at 0
        self.theta = theta  # continuous heading at the nodes [rad]
        self.reach = reach  # base-grid index covered
        self.stop = stop  # τ beyond which the heading is undefined, or None
        # at a stop where the trajectory still moves: why it is unresolved
        self.why: str | None = None


class TangentHeading:
    """θ*(t) = atan2(ẏ*, ẋ*) + 2πk(t), the branch fixed on an internal grid from t = 0."""

    def __init__(self, rates, label: str):
        self.rates = rates  # t -> (ẋ, ẏ, ẍ, ÿ); the acceleration is d/dt of the velocity
        self._label = label
        self._lock = threading.Lock()
        self._sides: dict[int, _Side] = {}
        self._bisection_nodes = 0  # nodes added by bisection so far (both sides)

    def _values(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, npt.NDArray[np.bool_]]:
        vx, vy, ax, ay = self.rates(t)
        with np.errstate(all="ignore"):
            speed2 = vx * vx + vy * vy
            phi = np.arctan2(vy, vx)
            omega = (vx * ay - vy * ax) / speed2
        ok = (speed2 > 0) & np.isfinite(phi) & np.isfinite(omega)
        return phi, omega, ok

    def _accept(self, h, pa, pb, wa, wb, oka, okb):
        d = np.pi - np.mod(np.pi - (pb - pa), _TWO_PI)
        with np.errstate(all="ignore"):
            s = 0.5 * h * (wa + wb)
            turn = np.maximum(np.abs(wa), np.abs(wb)) * np.abs(h)
            return oka & okb & (np.abs(d - s) <= _TURN_TOLERANCE) & (turn <= _MAX_TURN)

    def _side(self, sign: int) -> _Side:
        side = self._sides.get(sign)
        if side is None:
            phi, _, ok = self._values(np.zeros(1))
            if ok[0]:
                side = _Side(np.zeros(1), phi.copy(), 0, None)
            else:
                side = _Side(np.zeros(0), np.zeros(0), 0, 0.0)
            self._sides[sign] = side
        return side

    def _extend(self, side: _Side, sign: int, need: float) -> None:
        h = HEADING_GRID_STEP
        while side.stop is None and side.reach * h <= need:
            i0 = side.reach
            i1 = (int(need / h) // _BLOCK + 1) * _BLOCK
            tau = np.arange(i0, i1 + 1, dtype=float) * h
            phi, omega, ok = self._values(sign * tau)
            bad = ~ok
            if bad.any():  # nothing beyond the first undefined node matters
                j = int(np.argmax(bad))
                tau, phi, omega, ok = tau[: j + 1], phi[: j + 1], omega[: j + 1], ok[: j + 1]
            good = self._accept(
                sign * np.diff(tau), phi[:-1], phi[1:], omega[:-1], omega[1:], ok[:-1], ok[1:]
            )
            extra_tau: list[np.ndarray] = []
            extra_phi: list[np.ndarray] = []
            stop: float | None = None
            idx = np.flatnonzero(~good)
            # The failing intervals are bisected a chunk at a time, in time order: the pending
            # intervals of one chunk are bounded by _MAX_PENDING whatever the span of the pass
            # (a trajectory that turns fast at many places, sin(t**2) over 200 s, is resolved;
            # the cap applied to the whole span once refused it at t = 8-11 s).  The work of all
            # chunks is bounded by MAX_HEADING_BISECTION_NODES.
            for start in range(0, idx.size, _CHUNK):
                if self._bisection_nodes > MAX_HEADING_BISECTION_NODES:
                    stop = float(tau[idx[start]])  # cannot afford more: the heading stops
                    side.why = f"more than {MAX_HEADING_BISECTION_NODES:g} refinement points"
                    break
                stop, side.why = self._bisect(
                    sign, tau, phi, omega, ok, idx[start : start + _CHUNK], extra_tau, extra_phi
                )
                if stop is not None:
                    break
            if stop is not None and side.why is None and not bad.any():
                side.why = self._too_fast(sign, stop)
            all_tau = np.concatenate([tau] + extra_tau)
            all_phi = np.concatenate([phi] + extra_phi)
            order = np.argsort(all_tau, kind="stable")
            all_tau, all_phi = all_tau[order], all_phi[order]
            if stop is not None:
                keep = all_tau <= stop
                all_tau, all_phi = all_tau[keep], all_phi[keep]
            if stop is None and bad.any():  # cannot happen: the last interval fails
                stop = float(all_tau[-1])
            # all_tau[0] is the last node already stored (same phi): sum the wrapped steps
            steps = np.pi - np.mod(np.pi - np.diff(all_phi), _TWO_PI)
            theta = side.theta[-1] + np.concatenate([[0.0], np.cumsum(steps)])
            side.tau = np.concatenate([side.tau, all_tau[1:]])
            side.theta = np.concatenate([side.theta, theta[1:]])
            side.reach = i1
            side.stop = stop

    def _bisect(
        self,
        sign: int,
        tau: np.ndarray,
        phi: np.ndarray,
        omega: np.ndarray,
        ok: npt.NDArray[np.bool_],
        idx: npt.NDArray[np.intp],
        extra_tau: list[np.ndarray],
        extra_phi: list[np.ndarray],
    ) -> tuple[float | None, str | None]:
        """Halve the failing base intervals ``idx`` until each piece is accepted (up to
        :data:`HEADING_MAX_BISECTIONS` times); the new nodes go to ``extra_tau``/``extra_phi``.
        Returns (the earliest τ left unresolved, where the heading stops, or None; why, if the
        work bound gave out first, or None)."""
        ta, tb = tau[idx], tau[idx + 1]
        pa, pb, wa, wb = phi[idx], phi[idx + 1], omega[idx], omega[idx + 1]
        oka, okb = ok[idx], ok[idx + 1]
        for _ in range(HEADING_MAX_BISECTIONS):
            if ta.size == 0:
                break
            tm = 0.5 * (ta + tb)
            pm, wm, okm = self._values(sign * tm)
            self._bisection_nodes += tm.size
            extra_tau.append(tm)
            extra_phi.append(pm)
            left = self._accept(sign * (tm - ta), pa, pm, wa, wm, oka, okm)
            right = self._accept(sign * (tb - tm), pm, pb, wm, wb, okm, okb)
            ta = np.concatenate([ta[~left], tm[~right]])
            tb = np.concatenate([tm[~left], tb[~right]])
            pa = np.concatenate([pa[~left], pm[~right]])
            pb = np.concatenate([pm[~left], pb[~right]])
            wa = np.concatenate([wa[~left], wm[~right]])
            wb = np.concatenate([wm[~left], wb[~right]])
            oka = np.concatenate([oka[~left], okm[~right]])
            okb = np.concatenate([okm[~left], okb[~right]])
            # An interval that starts at an undefined point is never accepted, nor is the one
            # that ends there, to its left: the stop lies left of it, so drop it (else a
            # trajectory that stops doubles the pending intervals at every bisection).
            if not oka.all():
                keep = oka
                ta, tb, pa, pb, wa, wb = (v[keep] for v in (ta, tb, pa, pb, wa, wb))
                oka, okb = oka[keep], okb[keep]
            if ta.size > _MAX_PENDING:  # unresolvable here: the heading stops
                return float(ta.min()), f"more than {_MAX_PENDING} places to refine at once"
        return (float(ta.min()) if ta.size else None), None

    def _too_fast(self, sign: int, stop: float) -> str | None:
        """Why the heading is unresolved at ``stop`` when the trajectory still moves there: its
        speed is more than 1e-6 of the speed one grid step away (a real stop has a speed of
        about |acceleration| × 3e-11 s at the finest grid), so it turns faster than the finest
        grid resolves.  None for a real stop."""
        h = HEADING_GRID_STEP
        vx, vy, _, _ = self.rates(sign * np.array([stop, max(stop - h, 0.0), stop + h]))
        with np.errstate(all="ignore"):
            speed = np.hypot(vx, vy)
        if np.isfinite(speed).all() and speed[0] > 1e-6 * max(speed[1], speed[2]):
            width = HEADING_GRID_STEP / 2.0**HEADING_MAX_BISECTIONS
            return f"it turns by more than {_MAX_TURN:g} rad within {width:.2g} s there"
        return None

    def _undefined(self, t: float, why: str | None = None) -> SimulationError:
        if why:
            return SimulationError(
                f"target {self._label}: the tangent heading theta* = atan2(y*', x*') (Eq.48) "
                f"turns too fast to be resolved past t = {t:.6g} s ({why}), although "
                f"the trajectory does not stop there; give an explicit theta expression or a "
                f"shorter run"
            )
        return SimulationError(
            f"target {self._label}: the tangent heading theta* = atan2(y*', x*') (Eq.48) is "
            f"undefined at t = {t:.6g} s: the trajectory stops there (x*' = y*' = 0), turns "
            f"faster than can be resolved, or its velocity is not finite, and the heading has no "
            f"continuous branch past it; give an explicit theta expression"
        )

    def evaluate(self, t, vx, vy, ax, ay) -> tuple[np.ndarray, np.ndarray]:
        """Continuous θ* and θ̇* (Eq.50, squared denominator) at the times ``t``."""
        with np.errstate(all="ignore"):
            speed2 = vx * vx + vy * vy
            phi = np.arctan2(vy, vx)
            omega = (vx * ay - vy * ax) / speed2
        theta = np.empty_like(phi)
        for sign in (1, -1):
            mask = t >= 0 if sign > 0 else t < 0
            if not mask.any():
                continue
            tau = np.abs(t[mask])
            need = float(tau.max())
            if need > MAX_HEADING_TIME:
                raise SimulationError(
                    f"target {self._label}: t = {sign * need:g} s is beyond the "
                    f"{MAX_HEADING_TIME:g} s up to which a tangent heading is resolved; give an "
                    f"explicit theta expression for longer runs"
                )
            with self._lock:
                side = self._side(sign)
                self._extend(side, sign, need)
                nodes, values, stop, why = side.tau, side.theta, side.stop, side.why
            if stop is not None and (nodes.size == 0 or (tau > stop).any()):
                raise self._undefined(sign * stop, why)
            if nodes.size == 1:
                ref = np.full(tau.shape, values[0])
            else:
                i = np.clip(np.searchsorted(nodes, tau, side="right") - 1, 0, nodes.size - 2)
                w = (tau - nodes[i]) / (nodes[i + 1] - nodes[i])
                ref = values[i] + w * (values[i + 1] - values[i])
            p = phi[mask]
            theta[mask] = p + _TWO_PI * np.round((ref - p) / _TWO_PI)
        bad = ~((speed2 > 0) & np.isfinite(omega))  # a stop exactly at a query time
        if bad.any():
            raise self._undefined(float(t[np.argmax(bad)]))
        return theta, omega
