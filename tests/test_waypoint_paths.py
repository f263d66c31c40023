"""Issue 27 item 6: a waypoint path with the tangent heading (points without headings) does not
swing out of its waypoints: a C² shape-preserving quintic (omnikin.planning.path) instead of the
C² cubic spline that took waypoints within y ≤ 3 m out to y = 4.99 m."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import omnikin
from omnikin.cli import main
from omnikin.planning.path import _SPLINE_TOLERANCE as SPLINE_TOLERANCE
from omnikin.planning.path import TANGENT_OVERSHOOT, pose_path

# a lawn-mower path over a 4 m × 3 m field: the old spline reached y = 4.99 m and y = −1.99 m
MOWER = [[0, 0], [4, 0], [4, 1.5], [0, 1.5], [0, 3], [4, 3]]


def _dense(path, per_segment=2000):
    k = path.knots
    s = np.concatenate(
        [np.linspace(k[i], k[i + 1], per_segment, endpoint=False) for i in range(k.size - 1)]
        + [k[-1:]]
    )
    return s, path.evaluate(s)


def _outside(points, xy):
    lo, hi = np.min(points, axis=0), np.max(points, axis=0)
    out = np.maximum(lo - xy, 0.0) + np.maximum(xy - hi, 0.0)
    return float(np.max(np.hypot(out[:, 0], out[:, 1])))


def _corners(points):
    """The points that may take a corner tangent (docs/limits.md): those whose coordinates that
    keep their direction on both sides move slowly there (|slope| of the slower side under 0.1
    together: every coordinate turns, or the others are nearly flat).  Elsewhere PCHIP's
    tangent, between the two sides' slopes, is at least 0.1 long."""
    p = np.asarray(points, dtype=float)
    step = np.diff(p, axis=0)
    slope = step / np.linalg.norm(step, axis=1)[:, None]
    out = []
    for k in range(p.shape[0]):
        sides = [slope[i] for i in (k - 1, k) if 0 <= i < slope.shape[0]]
        signs = [np.sign(s) for s in sides]
        keeps = np.all([s != 0 for s in signs], axis=0) & np.all(
            [s == signs[0] for s in signs], axis=0
        )
        room = np.where(keeps, np.min(np.abs(sides), axis=0), 0.0)
        if np.linalg.norm(room) < 0.1 * (1 + 1e-9):
            out.append(k)
    return out


def test_the_mower_path_stays_on_its_field():
    path = pose_path(MOWER, heading="tangent")
    s, (q, d1, d2) = _dense(path)
    pts = np.array(MOWER, dtype=float)
    assert q[:, 1].max() < 3.0 + 0.08 and q[:, 1].min() > -0.08  # the spline: 4.99 / −1.99
    assert q[:, 0].max() < 4.0 + 0.08 and q[:, 0].min() > -0.08
    over = _outside(pts, q[:, :2])
    assert over <= TANGENT_OVERSHOOT * np.diff(path.knots).max()
    assert path.overshoot == pytest.approx(over, rel=0.02)
    # between two rows the path keeps to its lane: on the row y = 1.5 (x from 4 to 0) no
    # point crosses into the next lane by more than the corner allowance
    row = (s > path.knots[2] + 0.1) & (s < path.knots[3] - 0.1)
    assert np.all(np.abs(q[row, 1] - 1.5) < 0.08)
    # the heading is the direction of travel, and the path never stops
    travel = np.arctan2(d1[:, 1], d1[:, 0])
    assert np.allclose(omnikin.wrap_angle(q[:, 2] - travel), 0.0, atol=1e-12)
    assert np.min(np.hypot(d1[:, 0], d1[:, 1])) > 0.05


def test_the_shipped_waypoints_without_headings_stay_in_their_box():
    """examples/scenarios/waypoints_four_mecanum.yaml's points, tangent heading: 0.90 m → 0.03 m."""
    pts = [[0, 0], [1.5, 0.5], [3, 0], [3, 2], [0.5, 2]]
    path = pose_path(pts, heading="tangent")
    assert path.overshoot < 0.03


def test_a_smooth_path_is_the_c2_spline_where_the_spline_does_not_overshoot():
    """Points on a gentle curve: no coordinate turns, the spline stays in every segment's box,
    and the path is that spline (a quintic with the cubic's q′ and q″ at the points)."""
    from scipy.interpolate import CubicSpline

    x = np.linspace(0.0, 3.0, 9)
    pts = np.column_stack([x, 0.3 * x + 0.05 * x**2])
    path = pose_path(pts, heading="tangent")
    spline = CubicSpline(path.knots, pts, axis=0)
    s = np.linspace(0, path.length, 501)
    np.testing.assert_allclose(path.evaluate(s)[0][:, :2], spline(s), rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    "points",
    [MOWER, [[0, 0], [3, 0], [3, 2], [0.5, 2]], [[0, 0], [0.5, 0.3], [0.6, 0.8], [0.2, 1.1]]],
    ids=["mower", "corner", "tight-turn"],
)
def test_the_path_is_c2_at_its_points(points):
    path = pose_path(points, heading="tangent")
    k = path.knots[1:-1]
    for eps in (1e-7,):
        left, right = path.evaluate(k - eps), path.evaluate(k + eps)
        for order, tol in ((0, 1e-5), (1, 1e-4), (2, 1e-2)):
            np.testing.assert_allclose(left[order][:, :2], right[order][:, :2], atol=tol)


def test_simulate_states_the_corner_allowance_of_a_mower_scenario(tmp_path, capsys):
    points = "\n".join(f"    - {{x: {x}, y: {y}}}" for x, y in MOWER)
    text = (
        "name: mower\nrobot: {preset: four_mecanum}\n"
        "controller: {type: pi, kp: 2.0, ki: 0.5}\n"
        f"target:\n  type: waypoints\n  points:\n{points}\n"
        "initial_pose: {x: 0, y: 0, theta_deg: 0}\nduration: 20\ndt: 0.01\n"
        "wheel_speed_limit: 60\nwheel_acceleration_limit: 300\n"
    )
    path = tmp_path / "mower.yaml"
    path.write_text(text)
    sc = omnikin.load_scenario(path)
    ref = sc.target.evaluate(np.linspace(0.0, sc.target.duration, 4001))[0]
    assert ref[:, 1].max() < 3.08 and ref[:, 1].min() > -0.08
    status = main(["simulate", str(path), "--out", str(tmp_path / "out")])
    out, err = capsys.readouterr()
    assert status == 0, err
    over = sc.target.path.overshoot
    assert f"by up to {over:.3g} m" in out and over < 0.08


_coordinate = st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False)
_points = st.lists(st.tuples(_coordinate, _coordinate), min_size=2, max_size=8)


@given(_points, st.sampled_from([0.01, 1.0, 100.0]), st.booleans())
def test_no_path_leaves_its_points_box_by_more_than_the_stated_bound(points, scale, grid):
    pts = np.array(points) * scale
    if grid:  # corners, flat stretches and hairpins are the hard cases
        pts = np.round(pts / scale) * scale
    try:
        path = pose_path(pts, heading="tangent")
    except omnikin.SimulationError as exc:  # a repeated point, or a path that turns back on
        assume(False)  # itself (the direction of travel reverses: no tangent heading)
        raise AssertionError from exc
    s, (q, d1, _) = _dense(path, 400)
    over = _outside(pts, q[:, :2])
    longest = float(np.diff(path.knots).max())
    assert over <= TANGENT_OVERSHOOT * longest * (1 + 1e-9) + 1e-12 * scale
    if not _corners(pts):  # elsewhere at most the spline's own 2 % of a segment
        assert over <= SPLINE_TOLERANCE * longest * (1 + 1e-9) + 1e-12 * scale
    travel = np.arctan2(d1[:, 1], d1[:, 0])
    assert np.allclose(omnikin.wrap_angle(q[:, 2] - travel), 0.0, atol=1e-9)
