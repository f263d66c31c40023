"""Time-optimal moves along curved paths under the motors' torque-speed lines and traction
(omnikin.motors.path_time_optimal), checked on a 1 ms grid and against an independent optimum:
a fine-grid forward-backward integration in the phase plane (s, ṡ²) written here from the motor
constants and the rigid-body equations, without omnikin's planner."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("toppra")
pytest.importorskip("scipy")

from omnikin import presets
from omnikin.errors import SimulationError
from omnikin.motors import DCMotor, Drivetrain
from omnikin.motors.path_time_optimal import path_move
from omnikin.planning.path import pose_path

G = 9.80665


def _eight(size: float, turn: float) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, 17)
    p = np.column_stack([size * np.sin(t), 0.5 * size * np.sin(2 * t), turn * np.sin(t)])
    p[-1] = p[0]
    p[-1, 0] += 1e-3  # a figure-8 that ends 1 mm after its start (poses must not repeat)
    return p


WAYPOINTS = np.array([[0, 0, 0], [2.0, 1.0, 0.5], [4.0, 0.0, 1.0], [5.0, -1.5, 0.0]])


def _omni3(limit, mu, h=0.0):
    return Drivetrain(
        presets.three_omni(radius=0.05, l=0.2),
        DCMotor.from_name("gobilda-5203-312"),
        mass=15.0,
        current_limit=limit,
        mu=mu,
        wheel_inertia=2e-4,
        com_height=h,
    )


def _mecanum(limit, mu):
    return Drivetrain(
        presets.four_mecanum(l1=0.26, l2=0.28, radius=0.0762),
        DCMotor.from_name("kraken-x60"),
        mass=55.0,
        gearing=6.75,
        current_limit=limit,
        mu=mu,
    )


def _within_limits(move, dt):
    scale = float(np.max(np.abs(move.torque_high)))
    assert np.all(move.wheel_torques <= move.torque_high + 1e-9 * scale)
    assert np.all(move.wheel_torques >= move.torque_low - 1e-9 * scale)
    assert np.all(move.contact_forces <= move.traction * (1.0 + 1e-9))
    assert np.max(np.diff(move.time)) <= 1e-3 + 1e-12


CASES = [
    ("omni3-eight-no-limit-mu1.5", _omni3, None, 1.5, _eight(3.0, 0.5)),
    ("omni3-eight-5A", _omni3, 5.0, 1.5, _eight(3.0, 0.5)),
    ("omni3-waypoints-mu0.6", _omni3, None, 0.6, WAYPOINTS),
    ("mecanum-eight-60A", _mecanum, 60.0, 1.1, _eight(3.0, 0.5)),
    ("mecanum-waypoints-no-limit", _mecanum, None, 1.1, WAYPOINTS),
]


@pytest.mark.parametrize(
    "make, limit, mu, poses", [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_no_torque_above_its_curve_and_no_force_above_mu_n_on_a_1ms_grid(make, limit, mu, poses):
    dt = make(limit, mu)
    move = path_move(dt, poses)
    _within_limits(move, dt)
    # independently of the plan's own torques: the torque the rigid body needs on the check
    # grid, from the timed trajectory's wheel accelerations (three wheels: unique)
    if dt.robot.n_wheels == 3:
        traj = move.trajectory
        u, du = traj.wheel_state(move.time)
        gb = dt.robot.body_jacobian
        gi = np.linalg.inv(gb)
        xi = u @ gi.T
        xid = du @ gi.T
        m, iz = dt.mass, dt.moment_of_inertia
        w = xi[:, 2]
        wrench = np.column_stack(
            [m * (xid[:, 0] - w * xi[:, 1]), m * (xid[:, 1] + w * xi[:, 0]), iz * xid[:, 2]]
        )
        tau = wrench @ gi + dt.wheel_inertia * du  # G_b^-T W + J u̇
        assert np.allclose(tau, move.wheel_torques, atol=1e-6 * np.max(np.abs(tau)))
    # the linearisation converged: the last two rounds agree
    assert move.durations[-1] <= move.durations[0] + 1e-12
    assert abs(move.durations[-1] - move.durations[-2]) <= 1e-9 * move.duration


def _reference_time(dt, poses, points=20_000):
    """Forward-backward integration of the fastest ṡ(s) for a three-wheel drivetrain, with the
    stator-limited torque-speed line τ ≤ g·(min((V − G u/k_v)/R, I) − I_f sgn u) written here
    and the body equations m(v̇ − ω×v) = F, I ω̇ = M in the body frame."""
    path = pose_path(poses, length_scale=max(dt.robot.characteristic_length, 1e-3))
    s = np.linspace(0.0, path.length, points + 1)
    q, d1, d2 = path.evaluate(s)
    th = q[:, 2]
    c, sn = np.cos(th), np.sin(th)
    # body twist per unit ṡ and its s-derivative, from the world derivatives
    bx, by = c * d1[:, 0] + sn * d1[:, 1], -sn * d1[:, 0] + c * d1[:, 1]
    xi = np.column_stack([bx, by, d1[:, 2]])
    ddx = c * d2[:, 0] + sn * d2[:, 1] + d1[:, 2] * by
    ddy = -sn * d2[:, 0] + c * d2[:, 1] - d1[:, 2] * bx
    dxi = np.column_stack([ddx, ddy, d2[:, 2]])
    gb = dt.robot.body_jacobian
    gi_t = np.linalg.inv(gb).T
    mot = dt.motor
    gain = dt.efficiency * dt.gearing * mot.k_t
    v0 = dt.battery.voltage
    lim = np.inf if dt.current_limit is None else dt.current_limit
    j = dt.wheel_inertia
    m, iz = dt.mass, dt.moment_of_inertia
    aw, bw = xi @ gb.T, dxi @ gb.T
    # τ = A·s̈ + B·ṡ²: body wrench through G_b^-T, plus the wheels' spin inertia
    wa = np.column_stack([m * xi[:, 0], m * xi[:, 1], iz * xi[:, 2]])
    wb = np.column_stack(
        [
            m * (dxi[:, 0] - xi[:, 2] * xi[:, 1]),
            m * (dxi[:, 1] + xi[:, 2] * xi[:, 0]),
            iz * dxi[:, 2],
        ]
    )
    ta = wa @ gi_t.T + j * aw
    tb = wb @ gi_t.T + j * bw
    sg = np.sign(aw)
    # traction μ r cos β·N_i with the centre of mass (at the body origin, height h) accelerating
    # at (v̇_x − ω v_y, v̇_y + ω v_x) = ca·s̈ + cb·ṡ²: N = A⁻¹·m·(g, −h a_x, −h a_y) (three wheels)
    cosb = np.cos([w.beta for w in dt.robot.wheels])
    per_n = dt.mu * dt.robot.radii * cosb  # transmitted torque per newton of normal force
    pos = dt.robot.positions
    a_inv = np.linalg.inv(np.vstack([np.ones(3), pos[:, 0], pos[:, 1]]))
    n0 = a_inv @ np.array([m * G, 0.0, 0.0])
    tr = -m * dt.com_height * a_inv[:, 1:]  # ∂N/∂a_com, (3, 2)
    ca, cb = wa[:, :2] / m, wb[:, :2] / m
    qa, qb = (ca @ tr.T) * per_n, (cb @ tr.T) * per_n  # ∂(μ r c N)/∂s̈, /∂ṡ²
    wa_, wb_ = ta - j * aw, tb - j * bw  # transmitted torque per s̈, per ṡ²
    tmax = n0 * per_n

    def interval(k, x):
        """(lowest, highest) s̈ at grid point(s) k and ṡ² = x."""
        u = aw[k] * np.sqrt(x)[..., None]
        hi = gain * (
            np.minimum((v0 - dt.gearing * u / mot.k_v) / mot.R, lim) - mot.free_current * sg[k]
        )
        lo = gain * (
            np.maximum((-v0 - dt.gearing * u / mot.k_v) / mot.R, -lim) - mot.free_current * sg[k]
        )
        xx = x[..., None]
        # rows c·s̈ ≤ r
        rows = [
            (ta[k], hi - tb[k] * xx),  # τ ≤ high
            (-ta[k], tb[k] * xx - lo),  # τ ≥ low
            (wa_[k] - qa[k], tmax + (qb[k] - wb_[k]) * xx),  # w ≤ μ r c N(a)
            (-wa_[k] - qa[k], tmax + (qb[k] + wb_[k]) * xx),  # −w ≤ μ r c N(a)
        ]
        low, high = -np.inf, np.inf
        for c, r in rows:
            with np.errstate(divide="ignore", invalid="ignore"):
                q = r / c
            high = np.minimum(high, np.min(np.where(c > 0, q, np.inf), axis=-1))
            low = np.maximum(low, np.max(np.where(c < 0, q, -np.inf), axis=-1))
            bad = np.any((c == 0) & (r < 0), axis=-1)
            low, high = np.where(bad, np.inf, low), np.where(bad, -np.inf, high)
        return low, high

    # the maximum-velocity curve by bisection at every grid point
    idx = np.arange(s.size)
    top = (dt.wheel_free_speed[0] * 2.0 / np.max(np.abs(aw), axis=1)) ** 2
    lo_x, hi_x = np.zeros(s.size), top
    for _ in range(60):
        mid = 0.5 * (lo_x + hi_x)
        a_lo, a_hi = interval(idx, mid)
        ok = a_lo <= a_hi
        lo_x, hi_x = np.where(ok, mid, lo_x), np.where(ok, hi_x, mid)
    mvc = lo_x
    ds = np.diff(s)
    back = np.empty(s.size)
    back[-1] = 0.0
    for k in range(s.size - 2, -1, -1):
        low, _ = interval(np.array([k + 1]), np.array([back[k + 1]]))
        back[k] = min(mvc[k], back[k + 1] - 2.0 * ds[k] * low[0])
    fwd = np.empty(s.size)
    fwd[0] = 0.0
    for k in range(s.size - 1):
        _, high = interval(np.array([k]), np.array([fwd[k]]))
        fwd[k + 1] = min(back[k + 1], fwd[k] + 2.0 * ds[k] * high[0])
        assert fwd[k + 1] >= 0.0, "the reference stalls"
    sd = np.sqrt(np.maximum(fwd, 0.0))
    return float(np.sum(2.0 * ds / (sd[:-1] + sd[1:])))


def _reference_time_four(dt, poses, points=2_000):
    """The same forward-backward integration for a four-wheel drivetrain (no current limit, no
    load transfer): the torques that move the body are τ_b with G_bᵀτ_b = W, parametrised here
    by the fourth wheel's, τ_b,4 = λ, and τ_b,1..3 = G₃⁻ᵀ(W − g₄ λ); each (s̈ range) is a
    two-variable linear programme in (s̈, λ), solved by trying every pair of its rows."""
    path = pose_path(poses, length_scale=max(dt.robot.characteristic_length, 1e-3))
    s = np.linspace(0.0, path.length, points + 1)
    q, d1, d2 = path.evaluate(s)
    th = q[:, 2]
    c, sn = np.cos(th), np.sin(th)
    bx, by = c * d1[:, 0] + sn * d1[:, 1], -sn * d1[:, 0] + c * d1[:, 1]
    xi = np.column_stack([bx, by, d1[:, 2]])
    ddx = c * d2[:, 0] + sn * d2[:, 1] + d1[:, 2] * by
    ddy = -sn * d2[:, 0] + c * d2[:, 1] - d1[:, 2] * bx
    dxi = np.column_stack([ddx, ddy, d2[:, 2]])
    gb = dt.robot.body_jacobian
    g3_inv_t = np.linalg.inv(gb[:3]).T  # (3, 3): τ_b,1..3 = g3_inv_t @ (W − g4 λ)
    g4 = gb[3]
    m, iz, j = dt.mass, dt.moment_of_inertia, dt.wheel_inertia
    mot = dt.motor
    gain = dt.efficiency * dt.gearing * mot.k_t
    v0 = dt.battery.voltage
    aw, bw = xi @ gb.T, dxi @ gb.T
    wa = np.column_stack([m * xi[:, 0], m * xi[:, 1], iz * xi[:, 2]])
    wb = np.column_stack(
        [
            m * (dxi[:, 0] - xi[:, 2] * xi[:, 1]),
            m * (dxi[:, 1] + xi[:, 2] * xi[:, 0]),
            iz * dxi[:, 2],
        ]
    )
    # τ_b = Tu·s̈ + Tx·ṡ² + Tl·λ
    tu = np.column_stack([wa @ g3_inv_t.T, np.zeros(s.size)])
    tx = np.column_stack([wb @ g3_inv_t.T, np.zeros(s.size)])
    tl = np.concatenate([-(g3_inv_t @ g4), [1.0]])
    sg = np.sign(aw)
    tmax = dt.traction_torque
    pairs = np.array([(i, k) for i in range(16) for k in range(i + 1, 16)])

    def rows(k, x):
        """c_u, c_l, r of the 16 rows c_u s̈ + c_l λ ≤ r, shapes (K, 16)."""
        xx = x[:, None]
        u = aw[k] * np.sqrt(xx)
        hi = gain * ((v0 - dt.gearing * u / mot.k_v) / mot.R - mot.free_current * sg[k])
        lo = gain * ((-v0 - dt.gearing * u / mot.k_v) / mot.R - mot.free_current * sg[k])
        # motor: τ = τ_b + J u̇ within [lo, hi]; traction: |τ_b| ≤ T
        mu_ = tu[k] + j * aw[k]
        mx = tx[k] * xx + j * bw[k] * xx
        bu, bxx = tu[k], tx[k] * xx
        cl = np.broadcast_to(tl, mu_.shape)
        cu = np.concatenate([mu_, -mu_, bu, -bu], axis=1)
        cll = np.concatenate([cl, -cl, cl, -cl], axis=1)
        r = np.concatenate([hi - mx, mx - lo, tmax - bxx, tmax + bxx], axis=1)
        return cu, cll, r

    def interval(k, x):
        cu, cl, r = rows(np.atleast_1d(k), np.atleast_1d(x))
        a1, a2 = cu[:, pairs[:, 0]], cu[:, pairs[:, 1]]
        b1, b2 = cl[:, pairs[:, 0]], cl[:, pairs[:, 1]]
        r1, r2 = r[:, pairs[:, 0]], r[:, pairs[:, 1]]
        det = a1 * b2 - a2 * b1
        ok = np.abs(det) > 1e-12
        d = np.where(ok, det, 1.0)
        uu = (r1 * b2 - r2 * b1) / d
        ll = (a1 * r2 - a2 * r1) / d
        slack = r[:, None, :] - cu[:, None, :] * uu[..., None] - cl[:, None, :] * ll[..., None]
        feas = ok & np.all(slack >= -1e-9 * (1 + np.abs(r[:, None, :])), axis=2)
        high = np.max(np.where(feas, uu, -np.inf), axis=1)
        low = np.min(np.where(feas, uu, np.inf), axis=1)
        return low, high

    idx = np.arange(s.size)
    top = (dt.wheel_free_speed[0] * 2.0 / np.max(np.abs(aw), axis=1)) ** 2
    lo_x, hi_x = np.zeros(s.size), top
    for _ in range(50):
        mid = 0.5 * (lo_x + hi_x)
        a_lo, a_hi = interval(idx, mid)
        ok = a_lo <= a_hi
        lo_x, hi_x = np.where(ok, mid, lo_x), np.where(ok, hi_x, mid)
    mvc = lo_x
    ds = np.diff(s)
    back = np.empty(s.size)
    back[-1] = 0.0
    for k in range(s.size - 2, -1, -1):
        low, _ = interval(k + 1, back[k + 1])
        back[k] = min(mvc[k], back[k + 1] - 2.0 * ds[k] * low[0])
    fwd = np.empty(s.size)
    fwd[0] = 0.0
    for k in range(s.size - 1):
        _, high = interval(k, fwd[k])
        fwd[k + 1] = min(back[k + 1], fwd[k] + 2.0 * ds[k] * high[0])
        assert fwd[k + 1] >= 0.0, "the reference stalls"
    sd = np.sqrt(np.maximum(fwd, 0.0))
    return float(np.sum(2.0 * ds / (sd[:-1] + sd[1:])))


@pytest.mark.slow
def test_four_mecanum_within_one_percent_of_an_independent_optimum():
    """(+0.07 % at 3000 and 6000 reference points; 2000 here, about 20 s.)"""
    dt = _mecanum(None, 1.1)
    move = path_move(dt, WAYPOINTS)
    assert move.duration == pytest.approx(_reference_time_four(dt, WAYPOINTS), rel=1e-2)


REF = [
    ("eight-no-limit-mu1.5", None, 1.5, 0.0, _eight(3.0, 0.5)),
    ("eight-5A-mu1.5", 5.0, 1.5, 0.0, _eight(3.0, 0.5)),
    ("waypoints-mu0.6", None, 0.6, 0.0, WAYPOINTS),
    ("waypoints-mu0.6-com-height-0.15", None, 0.6, 0.15, WAYPOINTS),
]


@pytest.mark.parametrize("limit, mu, h, poses", [c[1:] for c in REF], ids=[c[0] for c in REF])
def test_within_one_percent_of_an_independent_forward_backward_optimum(limit, mu, h, poses):
    dt = _omni3(limit, mu, h)
    move = path_move(dt, poses)
    ref = _reference_time(dt, poses)
    assert move.duration == pytest.approx(ref, rel=1e-2)


def test_a_straight_path_matches_the_straight_line_bang_bang_move():
    from omnikin.motors.time_optimal import straight_line_move

    dt = _omni3(None, 1.5)
    straight = straight_line_move(dt, 0.0, 2.0, sag=False)
    move = path_move(dt, [[0, 0, 0], [2.0, 0, 0]], grid_points=2000)
    assert move.duration == pytest.approx(straight.duration, rel=2e-3)


def test_a_supply_current_limit_is_refused():
    dt = Drivetrain(
        presets.three_omni(radius=0.05, l=0.2),
        DCMotor.from_name("neo"),
        mass=15.0,
        gearing=10.0,
        current_limit=40.0,
        current_limit_kind="supply",
    )
    with pytest.raises(SimulationError, match="supply current limit is not covered"):
        path_move(dt, WAYPOINTS)


def test_bad_arguments_are_refused():
    dt = _omni3(None, 1.0)
    with pytest.raises(SimulationError, match="margin = 0.7: must be in"):
        path_move(dt, WAYPOINTS, margin=0.7)
    with pytest.raises(SimulationError, match="iterations = 0"):
        path_move(dt, WAYPOINTS, iterations=0)
    with pytest.raises(SimulationError, match="must be an omnikin.motors.Drivetrain"):
        path_move(dt.robot, WAYPOINTS)
