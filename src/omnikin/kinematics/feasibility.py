"""What a robot can really do: the exact set of body twists its wheels allow.

Wheel i spins at u_i = g_i·ξ for the body twist ξ = (v_x, v_y, ω) (g_i the wheel's row of
G_b = G(0), Eq.25 at θ = 0).  With a speed limit L_i > 0 per wheel [rad/s], the feasible twists are

    P = {ξ : |g_i·ξ| ≤ L_i for every wheel i}            (2n half-spaces, Ax ≤ b)

a centrally symmetric convex polytope, bounded because rank G_b = 3.  Everything here is exact
(no sampling of directions):

* the top speed along a direction d is the largest s with s·d ∈ P, s* = min_i L_i / |g_i·d|;
* the vertices of P are the facets of the convex hull of the points ±g_i/L_i (polar duality),
  each recomputed from its active constraints;
* the translational speeds at a yaw rate ω are the polygon P ∩ {ω = const}, clipped exactly;
* the slowest translation direction is the normal of the nearest wheel constraint at ω = 0,
  s = min_i L_i/‖(g_ix, g_iy)‖; the fastest is the farthest vertex of that polygon.

Since G(θ) = G_b·diag(R(θ)ᵀ, 1), the region does not depend on the heading when it is written in
body coordinates: a world velocity (ẋ, ẏ, θ̇) is feasible at heading θ iff its body twist is in P.

>>> from omnikin import presets
>>> robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
>>> region = feasible_region(robot, 60.0)
>>> round(region.max_speed((1.0, 0.0, 0.0)), 12)     # forward: r·L
3.0
>>> round(region.max_rotation_rate, 12)              # spin: r·L / (l1 + l2)
8.571428571429
>>> region.vertices.shape, region.translation_polygon(0.0).shape
((6, 3), (4, 2))
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from .._checks import number, refuse_unordered, show
from ..errors import GeometryError, SimulationError

__all__ = [
    "FeasibleRegion",
    "feasible_region",
    "max_speed",
    "wheel_limits",
    "DirectionalSpeed",
    "SPEED_LIMIT_RANGE",
    "MAX_LIMIT_RATIO",
    "speed_limits",
]

_ACTIVE_TOL = 1e-9  # relative: a constraint with |g·ξ|/L ≥ 1 − this is active at ξ

#: The wheel speed limits [rad/s] the feasible region accepts: from 1e-3 rad/s (a wheel turning
#: once in an hour and a half) to 1e5 rad/s (a million rpm, far above any motor).  Outside it a
#: limit is a typing mistake, not a robot (docs/hardening.md).
SPEED_LIMIT_RANGE = (1e-3, 1e5)
#: Largest ratio of the highest to the lowest per-wheel limit.
MAX_LIMIT_RATIO = 1e6


def wheel_limits(
    limit, n_wheels: int, name: str = "wheel_speed_limit", unit: str = "rad/s"
) -> np.ndarray:
    """``limit`` as one finite value > 0 per wheel, shape (n,): a scalar is shared by all wheels.

    Raises :class:`~omnikin.SimulationError` naming the wheel (``wheel_speed_limit[2] = 0.0: must
    be a finite number > 0 [rad/s]``).

    >>> wheel_limits(60, 3).tolist()
    [60.0, 60.0, 60.0]
    """
    if isinstance(limit, (str, bytes, bool)) or limit is None:
        raise SimulationError(
            f"{name} = {show(limit)}: must be a number > 0 [{unit}] or one per wheel"
        )
    try:
        a = np.asarray(limit, dtype=float)
    except (TypeError, ValueError):
        raise SimulationError(
            f"{name} = {show(limit)}: must be a number > 0 [{unit}] or one per wheel"
        ) from None
    if a.ndim == 0:
        a = np.full(n_wheels, float(a))
        scalar = True
    else:
        scalar = False
    if a.shape != (n_wheels,):
        raise SimulationError(
            f"{name} has shape {a.shape}: expected a scalar or ({n_wheels},), "
            f"one value per wheel [{unit}]"
        )
    bad = ~(np.isfinite(a) & (a > 0))
    if bad.any():
        i = int(np.argmax(bad))
        where = "" if scalar else f"[{i}]"
        raise SimulationError(
            f"{name}{where} = {float(a[i])!r}: must be a finite number > 0 [{unit}]"
        )
    return a


def speed_limits(limit, n_wheels: int, name: str = "wheel_speed_limit") -> np.ndarray:
    """:func:`wheel_limits`, each also within :data:`SPEED_LIMIT_RANGE` [rad/s] and the highest
    at most :data:`MAX_LIMIT_RATIO` times the lowest.

    >>> speed_limits(1e-200, 3)
    Traceback (most recent call last):
    ...
    omnikin.errors.SimulationError: wheel_speed_limit = 1e-200: must be between 0.001 and 100000 rad/s
    """
    a = wheel_limits(limit, n_wheels, name)
    low, high = SPEED_LIMIT_RANGE
    bad = (a < low) | (a > high)
    if bad.any():
        i = int(np.argmax(bad))
        where = "" if np.ndim(limit) == 0 else f"[{i}]"
        raise SimulationError(
            f"{name}{where} = {float(a[i])!r}: must be between {low:g} and {high:g} rad/s"
        )
    if a.max() > MAX_LIMIT_RATIO * a.min():
        raise SimulationError(
            f"{name}: the highest limit ({a.max():g} rad/s) is more than "
            f"{MAX_LIMIT_RATIO:g} times the lowest ({a.min():g} rad/s)"
        )
    return a


def _directions(direction) -> np.ndarray:
    refuse_unordered(
        "direction", direction, "expected a body twist (v_x, v_y, ω) of shape (3,) or (..., 3)"
    )
    try:
        d = None if isinstance(direction, (str, bytes)) else np.asarray(direction, dtype=float)
    except (TypeError, ValueError):
        d = None
    if d is None or d.ndim == 0 or d.shape[-1] != 3:
        raise GeometryError(
            f"direction = {show(direction)}: expected a body twist (v_x, v_y, ω) of "
            f"shape (3,) or (..., 3)"
        )
    if not np.all(np.isfinite(d)):
        raise GeometryError(f"direction = {show(direction)}: entries must be finite")
    zero = ~np.any(d != 0.0, axis=-1)
    if np.any(zero):
        idx = np.unravel_index(int(np.argmax(zero)), zero.shape)
        where = "" if d.ndim == 1 else f"[{', '.join(str(int(i)) for i in idx)}]"
        raise GeometryError(
            f"direction{where} is (0, 0, 0): a direction of travel must be non-zero"
        )
    return d


def max_speed(body_jacobian: np.ndarray, limits: np.ndarray, direction) -> np.ndarray | float:
    """s* = min_i L_i / |g_i·d|: the largest s ≥ 0 with |G_b·(s·d)| ≤ L (``d`` of shape (..., 3))."""
    d = _directions(direction)
    gd = np.abs(d @ body_jacobian.T)  # (..., n)
    with np.errstate(divide="ignore", over="ignore"):
        s = np.min(np.where(gd > 0, limits / np.where(gd > 0, gd, 1.0), np.inf), axis=-1)
    return float(s) if s.ndim == 0 else s


@dataclass(frozen=True)
class DirectionalSpeed:
    """A top translational speed [m/s] and its body-frame direction angle [rad] (ω = 0)."""

    speed: float
    angle: float

    @property
    def angle_deg(self) -> float:
        return math.degrees(self.angle)


@dataclass(frozen=True, eq=False)
class FeasibleRegion:
    """The polytope of body twists (v_x, v_y, ω) a robot can make within its wheel speed limits.

    Build it with :func:`feasible_region` (or ``Robot.max_speed`` for one direction).  Arrays are
    read-only.  Units: m/s, m/s, rad/s for twists; rad/s for wheel limits.

    Attributes
    ----------
    body_jacobian : (n, 3) array — G_b, u = G_b·ξ.
    wheel_speed_limit : (n,) array — L_i [rad/s].
    vertices : (V, 3) array — the corners of the polytope, each where ≥ 3 wheels are at ±L_i.

    Examples
    --------
    >>> from omnikin import presets
    >>> region = feasible_region(presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05), 60.0)
    >>> region.vertices.shape, round(region.max_rotation_rate, 6)
    ((6, 3), 8.571429)
    """

    body_jacobian: np.ndarray
    wheel_speed_limit: np.ndarray
    vertices: np.ndarray

    def _facts(self) -> list[tuple[str, str]]:
        lim = self.wheel_speed_limit
        fast, slow = self.fastest_direction(), self.slowest_direction()
        same = float(np.ptp(lim)) == 0.0
        return [
            (
                "wheels",
                f"{self.n_wheels} wheels, |u_i| ≤ "
                + (f"{lim[0]:.4g} rad/s" if same else f"{lim.min():.4g} … {lim.max():.4g} rad/s"),
            ),
            ("polytope", f"{self.vertices.shape[0]} vertices, {2 * self.n_wheels} half-spaces"),
            ("fastest", f"{fast.speed:.4g} m/s at {fast.angle_deg:.4g}° (body frame)"),
            ("slowest", f"{slow.speed:.4g} m/s at {slow.angle_deg:.4g}°"),
            ("turning in place", f"{self.max_rotation_rate:.4g} rad/s"),
        ]

    def __repr__(self) -> str:
        f = dict(self._facts())
        return (
            f"FeasibleRegion({f['wheels']}; {f['polytope']}; fastest {f['fastest']}, "
            f"slowest {f['slowest']}, {f['turning in place']} turning in place)"
        )

    def _repr_html_(self) -> str:
        from .._display import facts_table

        return facts_table("FeasibleRegion", self._facts())

    # ------------------------------------------------------------------ the polytope
    @property
    def n_wheels(self) -> int:
        return self.body_jacobian.shape[0]

    @property
    def halfspaces(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, b) with A = [G_b; −G_b] of shape (2n, 3) and b = [L; L] (2n,): P = {ξ : Aξ ≤ b}.

        Row i < n is wheel i driving forwards (u_i ≤ L_i), row n + i the same wheel backwards.
        """
        a = np.concatenate([self.body_jacobian, -self.body_jacobian])
        b = np.concatenate([self.wheel_speed_limit, self.wheel_speed_limit])
        return a, b

    def utilisation(self, twist) -> np.ndarray:
        """max_i |g_i·ξ| / L_i for body twists of shape (..., 3): ≤ 1 inside the region."""
        t = np.asarray(twist, dtype=float)
        return np.max(np.abs(t @ self.body_jacobian.T) / self.wheel_speed_limit, axis=-1)

    def contains(self, twist, tol: float = 1e-12) -> np.ndarray | bool:
        """True where every wheel stays within (1 + tol)·L_i for the body twist(s)."""
        u = self.utilisation(twist)
        return bool(u <= 1.0 + tol) if np.ndim(u) == 0 else u <= 1.0 + tol

    def max_speed(self, direction) -> np.ndarray | float:
        """Largest s ≥ 0 with s·direction in the region (exact); ``direction`` is (3,) or (..., 3)."""
        return max_speed(self.body_jacobian, self.wheel_speed_limit, direction)

    @property
    def max_rotation_rate(self) -> float:
        """Top yaw rate turning in place, ξ = (0, 0, ω) [rad/s]: min_i L_i / |g_iω|."""
        return float(self.max_speed((0.0, 0.0, 1.0)))

    @property
    def max_yaw_rate(self) -> float:
        """Top |ω| of any feasible twist [rad/s], the highest vertex.  It exceeds
        :attr:`max_rotation_rate` when turning about a point other than the body origin is
        faster (a robot whose wheels are not balanced about its origin)."""
        return float(np.max(np.abs(self.vertices[:, 2])))

    def faces(self) -> list[np.ndarray]:
        """One (m, 3) array of vertices per facet of the polytope, ordered around the facet."""
        a, b = self.halfspaces
        util = (self.vertices @ a.T) / b  # (V, 2n)
        out = []
        for k in range(a.shape[0]):
            on = util[:, k] >= 1.0 - 1e-7
            if np.count_nonzero(on) < 3:
                continue
            pts = self.vertices[on]
            normal = a[k] / np.linalg.norm(a[k])
            e1 = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(normal, e1)
            c = pts.mean(axis=0)
            ang = np.arctan2((pts - c) @ e2, (pts - c) @ e1)
            out.append(pts[np.argsort(ang)])
        return out

    # ------------------------------------------------------------------ translation (slices)
    def translation_polygon(self, omega: float = 0.0) -> np.ndarray:
        """The translational body speeds (v_x, v_y) allowed while turning at ``omega`` [rad/s].

        Returns the polygon's vertices, shape (P, 2), counter-clockwise; (0, 2) when |ω| is above
        :attr:`max_yaw_rate` (no twist turns that fast).  Exact: each vertex is the
        intersection of the two wheel constraints whose edges meet there.
        """
        w = _finite_scalar("omega", omega)
        g = self.body_jacobian
        c = np.concatenate([g[:, :2], -g[:, :2]])
        d = np.concatenate(
            [self.wheel_speed_limit - g[:, 2] * w, self.wheel_speed_limit + g[:, 2] * w]
        )
        return _clip_polygon(c, d)

    def top_speed(self, direction_angle) -> np.ndarray | float:
        """Top translational speed [m/s] along the body direction angle(s) [rad] at ω = 0."""
        a = np.asarray(direction_angle, dtype=float)
        if not np.all(np.isfinite(a)):
            raise GeometryError(
                f"direction_angle = {show(direction_angle)}: must be finite (radians)"
            )
        d = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=-1)
        return self.max_speed(d)

    def fastest_direction(self) -> DirectionalSpeed:
        """The top translational speed over all directions of travel (ω = 0) and its direction:
        the farthest vertex of :meth:`translation_polygon` (the one nearest to forward on a tie)."""
        poly = self.translation_polygon(0.0)
        r = np.hypot(poly[:, 0], poly[:, 1])
        top = r.max()
        cand = np.nonzero(r >= top * (1.0 - 1e-12))[0]
        ang = np.arctan2(poly[cand, 1], poly[cand, 0])
        k = int(np.lexsort((-ang, np.round(np.abs(ang), 12)))[0])
        return DirectionalSpeed(float(top), float(ang[k]))

    def slowest_direction(self) -> DirectionalSpeed:
        """The direction of travel (ω = 0) with the lowest top speed, and that speed.

        The nearest edge of the polygon: min_i L_i / ‖(g_ix, g_iy)‖, along wheel i's normal
        (of the two opposite directions, the one nearer to forward; sideways-left on a tie).
        """
        g = self.body_jacobian[:, :2]
        norm = np.hypot(g[:, 0], g[:, 1])
        s = self.wheel_speed_limit / norm
        low = s.min()
        cand = np.nonzero(s <= low * (1.0 + 1e-12))[0]
        ang = np.arctan2(g[cand, 1], g[cand, 0])
        ang = np.concatenate([ang, np.where(ang > 0, ang - math.pi, ang + math.pi)])
        k = int(np.lexsort((-ang, np.round(np.abs(ang), 12)))[0])
        return DirectionalSpeed(float(low), float(ang[k]))


def _finite_scalar(name: str, value) -> float:
    return number(name, value, error=GeometryError)


def _line_meet(c1, d1, c2, d2):
    det = c1[0] * c2[1] - c1[1] * c2[0]
    if abs(det) <= 1e-12 * np.linalg.norm(c1) * np.linalg.norm(c2):
        return None
    return np.array([(d1 * c2[1] - d2 * c1[1]) / det, (c1[0] * d2 - c2[0] * d1) / det])


def _clip_polygon(c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The polygon {v : c_k·v ≤ d_k} (bounded), counter-clockwise, by Sutherland–Hodgman clipping
    of a box that contains it; each vertex is then recomputed from its two edges' lines."""
    cn = np.linalg.norm(c, axis=1)
    # a box surely containing the polygon: |v| ≤ ‖d⁺‖ / σ_min(c)
    sv = np.linalg.svd(c, compute_uv=False)
    if sv[-1] <= 0:
        raise GeometryError("the translation constraints do not bound the polygon")
    big = 2.0 * (np.linalg.norm(np.maximum(d, 0.0)) / sv[-1]) + 1.0
    lines_c = list(c) + [
        np.array([1.0, 0.0]),
        np.array([0.0, 1.0]),
        np.array([-1.0, 0.0]),
        np.array([0.0, -1.0]),
    ]
    lines_d = list(d) + [big] * 4
    nb = len(c)
    verts = [
        np.array([big, -big]),
        np.array([big, big]),
        np.array([-big, big]),
        np.array([-big, -big]),
    ]
    labels = [nb, nb + 1, nb + 2, nb + 3]  # edge j (verts[j] → verts[j+1]) lies on it
    scale = big
    for k in range(nb):
        ck, dk = c[k], d[k]
        tol = 1e-12 * (abs(dk) + cn[k] * scale)
        f = np.array([ck @ v - dk for v in verts])
        if np.all(f <= tol):
            continue
        if np.all(f > tol) or len(verts) == 0:
            return np.zeros((0, 2))
        nv, nl = [], []
        m = len(verts)
        for j in range(m):
            a, b = verts[j], verts[(j + 1) % m]
            fa, fb = f[j], f[(j + 1) % m]
            ina, inb = fa <= tol, fb <= tol
            if ina:
                nv.append(a)
                nl.append(labels[j])
                if not inb:
                    nv.append(a + (b - a) * (fa / (fa - fb)))
                    nl.append(k)
            elif inb:
                nv.append(a + (b - a) * (fa / (fa - fb)))
                nl.append(labels[j])
        verts, labels = nv, nl
        if len(verts) < 3:
            # a point or a segment (|ω| at its maximum): no area left
            return np.array(verts).reshape(-1, 2)
    # exact corners: intersection of the lines of the two edges meeting at each vertex
    m = len(verts)
    exact = []
    for j in range(m):
        e_in, e_out = labels[j - 1], labels[j]
        p = _line_meet(lines_c[e_in], lines_d[e_in], lines_c[e_out], lines_d[e_out])
        exact.append(verts[j] if p is None else p)
    pts = np.array(exact)
    # drop repeated corners (three or more lines through one point) and straight-through corners
    keep = []
    size = max(float(np.max(np.abs(pts))), 1e-300)
    for j in range(m):
        prev = pts[keep[-1]] if keep else pts[j - 1]
        if keep and np.linalg.norm(pts[j] - prev) <= 1e-12 * size:
            continue
        keep.append(j)
    if len(keep) > 1 and np.linalg.norm(pts[keep[0]] - pts[keep[-1]]) <= 1e-12 * size:
        keep.pop()
    pts = pts[keep]
    out = []
    q = len(pts)
    for j in range(q):
        a, b, cc = pts[j - 1], pts[j], pts[(j + 1) % q]
        cross = (b[0] - a[0]) * (cc[1] - b[1]) - (b[1] - a[1]) * (cc[0] - b[0])
        if abs(cross) > 1e-12 * size * size:
            out.append(b)
    return np.array(out).reshape(-1, 2)


def _polytope_vertices(gb: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Vertices of {ξ : |G_b ξ| ≤ L}: the facets of conv{±g_i/L_i} (polar duality), each vertex
    recomputed by least squares from all the constraints active at it, deduplicated by that set."""
    from scipy.spatial import ConvexHull  # scipy comes with python-control; only loaded here

    # scale-free: the hull is computed on the points with each column scaled to at most 1
    # (a linear map D keeps the hull's faces), and the vertices are mapped back by D, so the
    # result does not depend on the units of the limits or of the robot's size
    a = gb / limits[:, None]
    col = np.max(np.abs(a), axis=0)
    if not np.all(np.isfinite(col) & (col > 0)):
        raise GeometryError(
            "the wheel constraints do not bound every body twist (a zero "
            "column of G_b): no feasible region"
        )
    pts = np.concatenate([a, -a]) / col
    try:
        hull = ConvexHull(pts)
    except Exception as exc:  # qhull: a flat point set (rank G_b < 3 to rounding)
        raise GeometryError(
            f"the wheel constraints do not bound a region of body twists "
            f"(qhull: {type(exc).__name__}): is rank G_b = 3?"
        ) from None
    found = {}
    for simplex in hull.simplices:
        p = pts[simplex]
        try:
            xi = np.linalg.solve(p, np.ones(3))
        except np.linalg.LinAlgError:
            continue
        util = pts @ xi
        active = np.nonzero(util >= 1.0 - _ACTIVE_TOL)[0]
        key = tuple(active.tolist())
        if key in found:
            continue
        sol, *_ = np.linalg.lstsq(pts[active], np.ones(active.size), rcond=None)
        found[key] = sol
    v = np.array(list(found.values())) / col
    order = np.lexsort(
        (np.arctan2(v[:, 1], v[:, 0]), np.round(v[:, 2] / np.max(np.abs(v[:, 2])), 12))
    )
    return v[order]


def feasible_region(robot, wheel_speed_limit) -> FeasibleRegion:
    """The exact region of body twists ``robot`` can make with every |u_i| ≤ ``wheel_speed_limit``.

    Parameters
    ----------
    robot : Robot
        The robot.
    wheel_speed_limit : float or array_like
        L_i [rad/s]: a scalar or one value per wheel.

    Returns
    -------
    FeasibleRegion
        The polytope {ξ : |g_i·ξ| ≤ L_i} of body twists (v_x, v_y, ω), computed scale-free.

    Raises
    ------
    SimulationError
        A limit that is not a finite number within :data:`SPEED_LIMIT_RANGE` (1e-3 to 1e5
        rad/s), or per-wheel limits whose highest is more than :data:`MAX_LIMIT_RATIO` times
        the lowest.

    Examples
    --------

    >>> from omnikin import presets
    >>> region = feasible_region(presets.three_omni(l=0.5, radius=0.05), 60.0)
    >>> round(region.max_speed((0.0, 1.0, 0.0)), 12), round(region.max_rotation_rate, 12)
    (3.0, 6.0)
    >>> s = region.slowest_direction()
    >>> round(s.speed, 12), round(s.angle_deg, 6)
    (3.0, 30.0)
    """
    gb = np.asarray(robot.body_jacobian, dtype=float)
    limits = speed_limits(wheel_speed_limit, gb.shape[0])
    return FeasibleRegion(
        readonly(gb, copy=True),
        readonly(limits, copy=True),
        readonly(_polytope_vertices(gb, limits), copy=True),
    )
