"""A smooth geometric path q(s) = (x, y, θ)(s) through a list of world poses.

The poses are joined in the path parameter s, the cumulative distance between consecutive poses measured in (x, y, L·θ) [m], with
L the robot's characteristic length (so that a turn on the spot has a length).  The heading is
either

* ``"poses"``: θ(s) is taken from the poses' θ as given (not wrapped: 170° then −170° is a turn
  of −340°; unwrap first for the short way).  x, y and θ are joined by a shape-preserving C¹
  cubic (Fritsch–Carlson / PCHIP tangents on the chord-length parameter): between two poses
  each coordinate stays between its values there, so the path does not overshoot its poses.
  Where those tangents would stop the path (every coordinate at a turning point or flat at a
  pose) the pose takes a short Bessel (Catmull–Rom) tangent instead, and the path may leave the
  poses' box there by a few % of a segment (:attr:`PosePath.overshoot` measures it: 0.028 m for
  ``examples/scenarios/waypoints_four_mecanum.yaml``, whose C² spline swung out by 1.0 m).  q″
  jumps at the poses; the time-optimal timing needs only q′ continuous and > 0 (its grid holds
  every pose).  Or
* ``"tangent"``: θ(s) = atan2(y′, x′), the direction of travel (as WPILib does), on its
  continuous branch from the first segment; s is then the chord length in (x, y).  Its turn rate
  is made of x″, y″, so the points are joined by a C² shape-preserving quintic: scipy's C²
  cubic spline (not-a-knot) where that stays between the points, with tangents and second
  derivatives limited elsewhere so that each coordinate of each segment stays between its end
  values (up to 2 % of a segment where the spline is kept, ``_shape_preserving_c2``); θ is C¹ (its second derivative jumps at the poses).  Only
  beside a corner (every coordinate turns at a point) the path leaves the points' box, by at
  most :data:`TANGENT_OVERSHOOT` of its longest segment; :attr:`PosePath.overshoot` says by how
  much, and ``omnikin simulate`` says it when it is more than 1 % of the waypoints' size.

Errors (:class:`~omnikin.SimulationError`) name the pose: fewer than two poses, non-finite values,
a pose repeating the previous one, and — for the tangent heading — a path that stops or turns back
on itself, where the direction of travel and hence the heading would jump.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import SimulationError
from .._checks import show

__all__ = ["PosePath", "pose_path", "HEADINGS", "MAX_POSES", "TANGENT_OVERSHOOT"]

#: The heading choices of :func:`pose_path`.
HEADINGS = ("poses", "tangent")
#: The most poses a path may have.
MAX_POSES = 100_000
#: The tangent-heading path leaves its points' bounding box by at most this fraction of its
#: longest segment (chord length), and only beside a point where every coordinate turns.
TANGENT_OVERSHOOT = 0.04
_TANGENT_SAMPLES = 32
_REFINE_ROUNDS = 40  # halvings of a sample interval where the heading turns fast  # per segment, to follow the continuous branch of atan2
_MIN_SPEED = 1e-6  # |dp/ds| below this (relative to 1: s is arc-length-like) is a stop


def _poses(poses) -> np.ndarray:
    try:
        p = None if isinstance(poses, (str, bytes)) else np.asarray(poses, dtype=float)
    except (TypeError, ValueError):
        p = None
    if p is None or p.ndim != 2 or p.shape[1] not in (2, 3):
        shape = None if p is None else p.shape
        raise SimulationError(
            f"poses has shape {shape}: expected (M, 3) world poses (x, y, θ) "
            f"or (M, 2) points (x, y) [m, m, rad]"
        )
    if p.shape[0] < 2:
        raise SimulationError(f"poses has {p.shape[0]} pose(s): a path needs at least 2")
    if p.shape[0] > MAX_POSES:
        raise SimulationError(f"poses has {p.shape[0]} poses: at most {MAX_POSES} are accepted")
    bad = ~np.all(np.isfinite(p), axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise SimulationError(f"poses[{i}] = {p[i].tolist()}: entries must be finite")
    return p


@dataclass(frozen=True, eq=False)
class PosePath:
    """q(s) = (x, y, θ)(s) for s in [0, length]; build with :func:`pose_path`.

    ``knots`` (M,) are the values of s at the poses.  :meth:`evaluate` gives q, dq/ds and d²q/ds².
    """

    knots: np.ndarray
    heading: str
    _spline: Callable[..., np.ndarray]  # spline(s, nu): the nu-th derivative of q at s
    _branch_s: np.ndarray | None = None
    _branch_theta: np.ndarray | None = None
    _points: np.ndarray | None = None

    @property
    def length(self) -> float:
        return float(self.knots[-1])

    @property
    def points(self) -> np.ndarray:
        """The poses' (x, y) [m], (M, 2)."""
        assert self._points is not None  # set by pose_path
        return self._points

    @property
    def overshoot(self) -> float:
        """How far [m] the path's (x, y) leaves the bounding box of its poses (sampled 64 times
        per segment)."""
        frac = np.arange(64) / 64
        k = self.knots
        s = np.concatenate([(k[:-1, None] + np.diff(k)[:, None] * frac).ravel(), k[-1:]])
        xy = self._spline(s)[:, :2]
        lo, hi = self.points.min(axis=0), self.points.max(axis=0)
        out = np.maximum(lo - xy, 0.0) + np.maximum(xy - hi, 0.0)
        return float(np.max(np.hypot(out[:, 0], out[:, 1])))

    def segment_of(self, s) -> np.ndarray:
        """Index i of the segment [knots[i], knots[i+1]] that holds each s."""
        return np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0, self.knots.size - 2)

    def evaluate(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q′, q″), each of shape (K, 3), at path positions s (K,) [m]."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        sp = self._spline
        if self.heading == "poses":
            return sp(s), sp(s, 1), sp(s, 2)
        p, d1, d2, d3 = sp(s), sp(s, 1), sp(s, 2), sp(s, 3)
        x1, y1, x2, y2, x3, y3 = d1[:, 0], d1[:, 1], d2[:, 0], d2[:, 1], d3[:, 0], d3[:, 1]
        v2 = x1 * x1 + y1 * y1
        cross = x1 * y2 - y1 * x2
        a = np.arctan2(y1, x1)
        # set by pose_path for the tangent heading
        assert self._branch_s is not None and self._branch_theta is not None
        guess = np.interp(s, self._branch_s, self._branch_theta)
        theta = a + 2.0 * math.pi * np.round((guess - a) / (2.0 * math.pi))
        th1 = cross / v2
        th2 = (x1 * y3 - y1 * x3) / v2 - 2.0 * cross * (x1 * x2 + y1 * y2) / (v2 * v2)
        return (
            np.column_stack([p[:, 0], p[:, 1], theta]),
            np.column_stack([x1, y1, th1]),
            np.column_stack([x2, y2, th2]),
        )


#: A pose whose shape-preserving tangent is shorter than this (|q′| in the (x, y, L·θ) metric,
#: where a straight segment has |q′| = 1) would make the path nearly stop there.
_MIN_TANGENT = 0.1


def _monotone_hermite(knots, p, ds, length_scale):
    """The C¹ cubic Hermite path through ``p`` with Fritsch–Carlson (PCHIP) tangents: each
    coordinate stays between its values at the ends of each segment, so the path does not
    overshoot its poses.  Where those tangents would (nearly) stop the path (|q′| < 0.1: every
    coordinate at a turning point or flat there) the pose takes the Bessel tangent's direction
    (Catmull–Rom on the chord-length parameter) with |q′| = 0.1 instead: the path keeps moving
    (the time-optimal timing needs |q′| > 0) and may leave the poses' box near that pose only,
    by a few % of the segment's length."""
    from scipy.interpolate import CubicHermiteSpline, PchipInterpolator

    d = PchipInterpolator(knots, p, axis=0).derivative()(knots)
    slope = np.diff(p, axis=0) / ds[:, None]
    bessel = np.empty_like(p)
    bessel[0], bessel[-1] = slope[0], slope[-1]
    h0, h1 = ds[:-1, None], ds[1:, None]
    bessel[1:-1] = (slope[:-1] * h1 + slope[1:] * h0) / (h0 + h1)
    metric = np.array([1.0, 1.0, length_scale])  # s is measured in (x, y, L·θ)
    short = np.linalg.norm(d * metric, axis=1) < _MIN_TANGENT
    # the Bessel direction, no longer than _MIN_TANGENT: the path moves on, and swings out of
    # the box by a fraction of that (about 0.15·|q′|·segment length at most)
    size = np.linalg.norm(bessel * metric, axis=1)
    shrink = np.minimum(1.0, _MIN_TANGENT / np.maximum(size, 1e-300))[:, None]
    d[short] = (bessel * shrink)[short]
    return CubicHermiteSpline(knots, p, d, axis=0)


#: Tangents of the tangent-heading path are at most this many times the secant slope of each
#: neighbouring segment (coordinate by coordinate): then the quintic's Bernstein coefficients
#: can all lie between each segment's end values (PCHIP's own bound is 3).
_TANGENT_CAP = 2.5
#: A point keeps the C² spline's q′ and q″ where the spline's Bernstein coefficients beside it
#: leave the neighbouring segments' ranges by at most this fraction of the segment's length.
_SPLINE_TOLERANCE = 0.02


def _shape_preserving_c2(knots, p, ds):
    """The C² quintic Hermite path through points ``p`` (M, 2) for the tangent heading.

    Where it does not overshoot, this is the C² cubic spline through the points (scipy's
    not-a-knot ``CubicSpline``: a quintic with its q′ and q″ at the points is that cubic): a
    point keeps the spline's q′ and q″ where the spline's Bernstein coefficients beside it stay
    within 2 % of a segment's length of the segments' ranges (dense points along a smooth
    curve, whose extrema fall between the points, are not bent to put each extremum at a point).
    Elsewhere: tangents q′ are the spline's where they have the sign of PCHIP's (Fritsch–Carlson,
    0 where a coordinate turns), else PCHIP's, capped at 2.5× each neighbouring secant slope;
    second derivatives q″ are the spline's, clipped to the interval that puts each segment's
    inner Bernstein coefficients b₁…b₄ between its end values.  By the convex-hull property
    each coordinate of each segment then stays between its values at the segment's ends: the
    path does not overshoot.  Where every coordinate is at a turning point or flat at a point
    (a corner of the box, a hairpin) the path would have to stop there: the point takes the
    Bessel tangent's direction with |q′| = 0.1 (q″ clipped as far as it can be), and the two
    segments beside it may leave their box by at most 0.4·h·|q′| = 0.04·h (h the segment's
    chord length; from b₁, b₂ and b₃, b₄: :data:`TANGENT_OVERSHOOT`).
    """
    from scipy.interpolate import BPoly, CubicSpline, PchipInterpolator, PPoly

    h = ds[:, None]
    slope = np.diff(p, axis=0) / h  # (m, 2), |slope| = 1 per segment
    spline = CubicSpline(knots, p, axis=0)  # not-a-knot: what the path is where it can be
    d_spline, a_spline = spline(knots, 1), spline(knots, 2)
    d_pchip = PchipInterpolator(knots, p, axis=0).derivative()(knots)
    # the sign a tangent may have: the secants' where they agree, else 0 (a coordinate turns);
    # the spline's tangent where it has that sign, else PCHIP's where it has, else 0
    sign = np.empty_like(p)
    sign[0], sign[-1] = np.sign(slope[0]), np.sign(slope[-1])
    sl, sr = np.sign(slope[:-1]), np.sign(slope[1:])
    sign[1:-1] = np.where(sl == sr, sl, 0.0)
    d = np.where(
        (np.sign(d_spline) == sign) & (sign != 0.0),
        d_spline,
        np.where((np.sign(d_pchip) == sign) & (sign != 0.0), d_pchip, 0.0),
    )
    cap = np.empty_like(p)
    cap[0], cap[-1] = np.abs(slope[0]), np.abs(slope[-1])
    cap[1:-1] = np.minimum(np.abs(slope[:-1]), np.abs(slope[1:]))
    d = np.sign(d) * np.minimum(np.abs(d), _TANGENT_CAP * cap)
    # a spline tangent too short to keep the path moving: PCHIP's (between the neighbouring
    # secant slopes, so at least 0.1 long unless the point is a corner)
    pchip = np.where(sign != 0.0, d_pchip, 0.0)
    pchip = np.sign(pchip) * np.minimum(np.abs(pchip), _TANGENT_CAP * cap)
    weak = np.linalg.norm(d, axis=1) < _MIN_TANGENT
    d[weak] = pchip[weak]
    bessel = np.empty_like(p)
    bessel[0], bessel[-1] = slope[0], slope[-1]
    h0, h1 = ds[:-1, None], ds[1:, None]
    bessel[1:-1] = (slope[:-1] * h1 + slope[1:] * h0) / (h0 + h1)
    short = np.linalg.norm(d, axis=1) < _MIN_TANGENT
    size = np.linalg.norm(bessel, axis=1)
    shrink = np.minimum(1.0, _MIN_TANGENT / np.maximum(size, 1e-300))[:, None]
    d[short] = (bessel * shrink)[short]
    # the one-sided second derivatives of the C¹ cubic with these tangents, averaged: the
    # second derivative where the spline's cannot be kept
    right = (6.0 * slope - 4.0 * d[:-1] - 2.0 * d[1:]) / h  # at the start of each segment
    left = (-6.0 * slope + 2.0 * d[:-1] + 4.0 * d[1:]) / h  # at its end
    a_cubic = np.empty_like(p)
    a_cubic[0], a_cubic[-1] = right[0], left[-1]
    a_cubic[1:-1] = 0.5 * (right[1:] + left[:-1])
    lo_v, hi_v = np.minimum(p[:-1], p[1:]), np.maximum(p[:-1], p[1:])  # each segment's range
    lo, hi = np.full_like(p, -np.inf), np.full_like(p, np.inf)
    # b2 = p_k + 0.4·h·d_k + h²·a_k/20 within the range of segment k (to the knot's right)
    c = 20.0 / h**2
    lo[:-1] = np.maximum(lo[:-1], c * (lo_v - p[:-1] - 0.4 * h * d[:-1]))
    hi[:-1] = np.minimum(hi[:-1], c * (hi_v - p[:-1] - 0.4 * h * d[:-1]))
    # b3 = p_k − 0.4·h·d_k + h²·a_k/20 within the range of segment k − 1 (to its left)
    lo[1:] = np.maximum(lo[1:], c * (lo_v - p[1:] + 0.4 * h * d[1:]))
    hi[1:] = np.minimum(hi[1:], c * (hi_v - p[1:] + 0.4 * h * d[1:]))
    # b2 − b1 and b4 − b3 with the sign of d (b1 − b0 = b5 − b4 = h·d/5): the segment does not
    # turn back right after (before) the point
    sg = np.sign(d)
    bound = 4.0 * np.abs(d)
    lo[:-1] = np.maximum(lo[:-1], np.where(sg[:-1] > 0, -bound[:-1] / h, -np.inf))
    hi[:-1] = np.minimum(hi[:-1], np.where(sg[:-1] < 0, bound[:-1] / h, np.inf))
    hi[1:] = np.minimum(hi[1:], np.where(sg[1:] > 0, bound[1:] / h, np.inf))
    lo[1:] = np.maximum(lo[1:], np.where(sg[1:] < 0, -bound[1:] / h, -np.inf))
    # At a point that keeps PCHIP's tangent, 0 is inside [lo, hi] (|d| ≤ 2.5·|slope| with the
    # slope's sign, or d = 0 at a turn).  At a point with a Bessel tangent the interval may be
    # empty or miss 0: clipped into [min(lo, 0), max(hi, 0)], each coefficient's excess is at
    # most what it is with a = 0 (each bound is linear in a), i.e. ≤ 0.4·h·|d|.
    lo, hi = np.minimum(lo, 0.0), np.maximum(hi, 0.0)
    keep = (a_spline >= lo) & (a_spline <= hi) & (d == d_spline)
    a = np.where(keep, a_spline, np.minimum(np.maximum(a_cubic, lo), hi))

    # A point where the spline's own coefficients stay within 2 % of the segment's length of
    # each neighbouring segment's range keeps the spline (its q′ and q″): dense points along a
    # smooth curve, whose extrema fall between points, are not bent to put them at a point.
    def excess(b, k):  # |b − [lo, hi]| per segment k, over both coordinates, / h
        out = np.maximum(lo_v[k] - b, 0.0) + np.maximum(b - hi_v[k], 0.0)
        return np.linalg.norm(out, axis=-1) / ds[k]

    seg = np.arange(ds.size)
    hs = h[:, 0][:, None]
    start = np.maximum(
        excess(p[:-1] + hs * d_spline[:-1] / 5.0, seg),
        excess(p[:-1] + 0.4 * hs * d_spline[:-1] + hs**2 * a_spline[:-1] / 20.0, seg),
    )
    end = np.maximum(
        excess(p[1:] - hs * d_spline[1:] / 5.0, seg),
        excess(p[1:] - 0.4 * hs * d_spline[1:] + hs**2 * a_spline[1:] / 20.0, seg),
    )
    worst = np.zeros(p.shape[0])
    worst[:-1] = start
    worst[1:] = np.maximum(worst[1:], end)
    keep = worst <= _SPLINE_TOLERANCE
    d[keep], a[keep] = d_spline[keep], a_spline[keep]
    # Bernstein coefficients of each quintic segment
    dl, dr, al, ar = d[:-1], d[1:], a[:-1], a[1:]
    coeffs = np.stack(
        [
            p[:-1],
            p[:-1] + h * dl / 5.0,
            p[:-1] + 0.4 * h * dl + h**2 * al / 20.0,
            p[1:] - 0.4 * h * dr + h**2 * ar / 20.0,
            p[1:] - h * dr / 5.0,
            p[1:],
        ]
    )
    # evaluated in the power basis (scipy's PPoly evaluates derivatives in compiled code)
    return PPoly.from_bernstein_basis(BPoly(coeffs, knots))


def pose_path(poses, *, heading: str | None = None, length_scale: float = 1.0) -> PosePath:
    """The path through ``poses`` ((M, 3) or (M, 2)); ``length_scale`` is L [m] for θ
    (module documentation: shape-preserving C¹ for ``"poses"``, C² for ``"tangent"``).

    ``heading`` is ``"poses"`` (default for (M, 3)) or ``"tangent"`` (default, and the only
    choice, for (M, 2)).

    >>> path = pose_path([[0, 0, 0], [1, 0, 0], [1, 0, 1.5]], length_scale=0.5)
    >>> path.knots.tolist()
    [0.0, 1.0, 1.75]
    """
    p = _poses(poses)
    if heading is None:
        heading = "poses" if p.shape[1] == 3 else "tangent"
    if heading not in HEADINGS:
        raise SimulationError(f"heading = {show(heading)}: must be one of {', '.join(HEADINGS)}")
    if heading == "poses" and p.shape[1] == 2:
        raise SimulationError(
            "heading = 'poses' needs poses of shape (M, 3) (x, y, θ); these are "
            "(M, 2): use heading='tangent'"
        )
    if heading == "poses":
        step = np.diff(p, axis=0) * np.array([1.0, 1.0, length_scale])
        what = "pose"
    else:
        p = p[:, :2]
        step = np.diff(p, axis=0)
        what = "point (x, y)"
    ds = np.linalg.norm(step, axis=1)
    scale = max(float(np.max(np.abs(p[:, :2]))), 1.0)
    rep = ds <= 1e-12 * scale
    if rep.any():
        i = int(np.argmax(rep)) + 1
        raise SimulationError(f"poses[{i}] repeats poses[{i - 1}] (the same {what}): remove it")
    knots = np.concatenate([[0.0], np.cumsum(ds)])
    points = p[:, :2].copy()
    if heading == "poses":
        return PosePath(
            knots, heading, _monotone_hermite(knots, p, ds, length_scale), _points=points
        )
    spline = _shape_preserving_c2(knots, p, ds)
    # the continuous branch of atan2(y', x') on a dense grid, and a check that it exists
    m = knots.size - 1
    frac = np.arange(_TANGENT_SAMPLES) / _TANGENT_SAMPLES
    dense = np.concatenate(
        [(knots[:-1, None] + np.diff(knots)[:, None] * frac).ravel(), knots[-1:]]
    )
    # a corner turns the heading fast near its point: halve the sample intervals over which the
    # direction turns by more than 0.5 rad until none does (or the interval is 1e-9 of the
    # path: a cusp, refused below)
    for _ in range(_REFINE_ROUNDS):
        d1 = spline(dense, 1)
        turn = np.abs(np.diff(np.unwrap(np.arctan2(d1[:, 1], d1[:, 0]))))
        wide = (turn > 0.5) & (np.diff(dense) > 1e-9 * knots[-1])
        if not wide.any():
            break
        dense = np.sort(np.concatenate([dense, 0.5 * (dense[:-1][wide] + dense[1:][wide])]))
    d1 = spline(dense, 1)
    speed = np.hypot(d1[:, 0], d1[:, 1])
    seg = np.clip(np.searchsorted(knots, dense, side="right") - 1, 0, m - 1)
    stop = speed < _MIN_SPEED * max(float(np.median(speed)), 1e-300)
    raw = np.arctan2(d1[:, 1], d1[:, 0])
    turn = np.abs(np.diff(np.unwrap(raw)))
    jump = np.concatenate([turn > 1.0, [False]])  # > 1 rad between close samples: a cusp
    bad = stop | jump
    if bad.any():
        k = int(np.argmax(bad))
        i = int(seg[k])
        near = i if dense[k] - knots[i] <= knots[i + 1] - dense[k] else i + 1
        raise SimulationError(
            f"poses[{near}]: the path stops or turns back on itself near this point, so the "
            f"tangent heading would jump there (infinite turn rate); give a heading per pose "
            f"(poses of shape (M, 3)) or move the points"
        )
    return PosePath(knots, heading, spline, dense, np.unwrap(raw), points)
