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
  is made of x″, y″, so the points are joined by a C² cubic spline (scipy's ``CubicSpline``,
  not-a-knot ends) and θ is C¹ (its second derivative jumps at the poses).  Such a spline can
  overshoot its points at a sharp corner: :attr:`PosePath.overshoot` says by how much, and
  ``omnikin simulate`` says it when it is more than 1 % of the waypoints' size.

Errors (:class:`~omnikin.SimulationError`) name the pose: fewer than two poses, non-finite values,
a pose repeating the previous one, and — for the tangent heading — a path that stops or turns back
on itself, where the direction of travel and hence the heading would jump.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import SimulationError
from .._checks import show

__all__ = ["PosePath", "pose_path", "HEADINGS", "MAX_POSES"]

#: The heading choices of :func:`pose_path`.
HEADINGS = ("poses", "tangent")
#: The most poses a path may have.
MAX_POSES = 100_000
_TANGENT_SAMPLES = 32  # per segment, to follow the continuous branch of atan2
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
    _spline: object
    _branch_s: np.ndarray | None = None
    _branch_theta: np.ndarray | None = None
    _points: np.ndarray | None = None

    @property
    def length(self) -> float:
        return float(self.knots[-1])

    @property
    def points(self) -> np.ndarray:
        """The poses' (x, y) [m], (M, 2)."""
        return self._points

    @property
    def overshoot(self) -> float:
        """How far [m] the path's (x, y) leaves the bounding box of its poses (sampled 64 times
        per segment)."""
        frac = np.arange(64) / 64
        k = self.knots
        s = np.concatenate([(k[:-1, None] + np.diff(k)[:, None] * frac).ravel(), k[-1:]])
        xy = self._spline(s)[:, :2]
        lo, hi = self._points.min(axis=0), self._points.max(axis=0)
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


def pose_path(poses, *, heading: str | None = None, length_scale: float = 1.0) -> PosePath:
    """The path through ``poses`` ((M, 3) or (M, 2)); ``length_scale`` is L [m] for θ
    (module documentation: shape-preserving C¹ for ``"poses"``, C² for ``"tangent"``).

    ``heading`` is ``"poses"`` (default for (M, 3)) or ``"tangent"`` (default, and the only
    choice, for (M, 2)).

    >>> path = pose_path([[0, 0, 0], [1, 0, 0], [1, 0, 1.5]], length_scale=0.5)
    >>> path.knots.tolist()
    [0.0, 1.0, 1.75]
    """
    from scipy.interpolate import CubicSpline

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
    spline = CubicSpline(knots, p, axis=0)
    # the continuous branch of atan2(y', x') on a dense grid, and a check that it exists
    m = knots.size - 1
    frac = np.arange(_TANGENT_SAMPLES) / _TANGENT_SAMPLES
    dense = np.concatenate(
        [(knots[:-1, None] + np.diff(knots)[:, None] * frac).ravel(), knots[-1:]]
    )
    d1 = spline(dense, 1)
    speed = np.hypot(d1[:, 0], d1[:, 1])
    seg = np.minimum(np.arange(dense.size) // _TANGENT_SAMPLES, m - 1)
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
