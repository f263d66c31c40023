"""Calibration of a robot's geometry from logs with ground truth (scipy ``least_squares``).

The model (:mod:`omnikin.calibration.model`) maps the parameters to the forward kinematics
G_b† and the tracker pose; the residuals compare the dead-reckoned motion of the tracked frame
with the ground truth.  Two ways to compare (``method``):

``"segments"``
    Over consecutive stretches of ``segment_length`` metres of path: the motion from the start
    of each stretch to its end, in the frame of its start (a relative pose), odometry against
    truth.  Errors do not accumulate from one stretch to the next, so a mocap glitch or a slip
    costs one residual, not the rest of the run; the residuals are close to independent, which
    makes the standard errors meaningful; it is what an integrated-path fit becomes when the
    path is cut.
``"path"`` (default)
    OptiOdom's choice (and UMBmark's): the pose error from the start of the run, sampled every
    ``segment_length`` metres of path.  It fits what the final error measures; one early error
    moves every later residual, so its residuals are correlated (the standard errors are
    optimistic).  On OptiOdom's runs it carries to held-out runs as well as the segments or
    better (docs/real-data.md has both).

Both are robust (``loss``: scipy's ``soft_l1`` by default, with ``f_scale`` = 0.2 m): a residual
beyond f_scale — a mocap glitch, a marker swap — weighs like its square root, not its square,
while the errors a drifting odometry makes (centimetres to decimetres) stay least squares.  The truth's heading jitters
by degrees from sample to sample, and the frame a residual starts from (for ``"path"``: the
start pose of the run) turns the whole prediction with it; that heading is smoothed over
``smooth`` seconds (a local straight-line fit, :func:`smooth_heading`, exact while the robot
turns at a steady rate).  The heading at the end of a residual is the sample's own: its jitter
is noise that least squares averages out.  Heading residuals are weighted by ``heading_weight`` [m/rad]
(default the RMS wheel distance from the centre: a heading error counts like the arc it moves
a wheel along).

Standard errors come from the Jacobian at the solution, σ²·(JᵀJ)⁻¹ with σ² the residual variance;
identifiability from the singular values of J with its columns normalised (:mod:`.identify`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .._checks import number, show
from ..errors import ConfigError
from ..geometry import wrap_angle
from ..kinematics.replay import replay, tracker_to_body
from ..kinematics.robot import Robot
from ..kinematics.swerve import SwerveRobot
from .identify import Identifiability, identifiability
from .model import (
    DEFAULT_FIT,
    SWERVE_FIT_KINDS,
    ParameterModel,
    SwerveParameterModel,
    parse_fit,
)

__all__ = [
    "calibrate",
    "Calibration",
    "METHODS",
    "LOSSES",
    "smooth_heading",
    "evaluate",
    "swerve_columns",
    "with_offsets",
]

METHODS = ("segments", "path")
LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")


def smooth_heading(t: np.ndarray, theta: np.ndarray, seconds: float) -> np.ndarray:
    """The (unwrapped) heading smoothed by a local straight-line fit over a centred window of
    ``seconds`` (cut at the ends of the log, where the fit is one-sided): exact for a heading
    that changes at a constant rate, so a robot turning steadily is not biased — only where the
    rate changes within the window (a corner).  ``seconds = 0`` returns ``theta``."""
    if seconds <= 0.0 or t.shape[0] < 3:
        return theta
    n = t.shape[0]
    tc = t - t[0]
    zero = np.zeros(1)
    c1 = np.concatenate([zero, np.cumsum(np.ones(n))])
    ct = np.concatenate([zero, np.cumsum(tc)])
    ctt = np.concatenate([zero, np.cumsum(tc * tc)])
    cy = np.concatenate([zero, np.cumsum(theta)])
    cty = np.concatenate([zero, np.cumsum(tc * theta)])
    lo = np.searchsorted(tc, tc - seconds / 2.0, side="left")
    hi = np.searchsorted(tc, tc + seconds / 2.0, side="right")
    s0, s1, s2 = c1[hi] - c1[lo], ct[hi] - ct[lo], ctt[hi] - ctt[lo]
    sy, sty = cy[hi] - cy[lo], cty[hi] - cty[lo]
    det = s0 * s2 - s1 * s1
    ok = (s0 >= 2) & (np.abs(det) > 1e-12 * np.maximum(s0 * s2, 1e-300))
    slope = np.where(ok, (s0 * sty - s1 * sy) / np.where(ok, det, 1.0), 0.0)
    mean_t = s1 / s0
    return sy / s0 + slope * (tc - mean_t)


@dataclass
class _Data:
    """Every log's increments concatenated, with what the residuals need (prepared once)."""

    columns: np.ndarray  # (n, M) angle increments of all intervals of all logs, by wheel
    block: np.ndarray  # (M,) which log each interval belongs to
    before: np.ndarray  # (L,) index of the interval before each log's first (−1: none)
    truth0: np.ndarray  # (L, 3) each log's (smoothed) first truth pose
    ends: np.ndarray  # (2K,) interval index after which each residual's pose is
    # taken (−1 … : the log's first sample), starts then ends
    ends_log: np.ndarray  # (2K,) the log of each
    truth_rel: np.ndarray  # (K, 3) the truth's relative motion of each residual
    weights: np.ndarray  # (K,) weight of each residual (1, or equal weight per log)
    names: list = field(default_factory=list)
    # a swerve robot's weight of the modules' disagreement, per interval (M,); empty: none
    consistency: np.ndarray = field(default_factory=lambda: np.zeros(0))


def swerve_columns(log) -> np.ndarray:
    """A swerve log's calibration columns, (N − 1, 2n): per interval and module
    (Δφ_i cos a_i, Δφ_i sin a_i), a_i the module angle at the end of the interval (as the
    odometry takes it, :func:`omnikin.kinematics.replay.swerve_dead_reckon`)."""
    d = np.diff(log.angles, axis=0)
    a = np.asarray(log.steering, dtype=float)[1:]
    return np.stack([d * np.cos(a), d * np.sin(a)], axis=-1).reshape(d.shape[0], -1)


def _prepare(
    logs,
    method: str,
    segment_length: float,
    smooth: float,
    balance: bool = False,
    columns=None,
) -> _Data:
    cols, blocks, before, t0 = [], [], [], []
    ea, eb, la, rel = [], [], [], []
    m = 0
    for j, log in enumerate(logs):
        tr = np.array(log.truth, dtype=float)
        heading = smooth_heading(log.t, tr[:, 2], smooth)
        d = np.diff(log.angles, axis=0) if columns is None else columns(log)
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(tr[:, :2], axis=0).T))])
        marks = np.searchsorted(arc, np.arange(segment_length, arc[-1] + 1e-12, segment_length))
        marks = np.unique(np.concatenate([marks[marks < len(arc)], [len(arc) - 1]]))
        marks = marks[marks > 0]
        a = np.zeros_like(marks) if method == "path" else np.concatenate([[0], marks[:-1]])
        # the tracker's heading jitters: the frame a residual starts from takes the smoothed
        # heading (path: only the start pose), the end its own sample
        start = tr[a].copy()
        start[:, 2] = heading[a]
        both = np.vstack([start, tr[marks]])
        k = np.arange(a.shape[0])
        rel.append(_relative(both, k, k + a.shape[0]))
        tr[0, 2] = heading[0]
        # sample s > 0 of this log is the pose after global interval m + s − 1
        ea.append(np.where(a > 0, m + a - 1, -1))
        eb.append(m + marks - 1)
        la.append(np.full(marks.shape, j))
        cols.append(d)
        blocks.append(np.full(d.shape[0], j))
        before.append(m - 1)
        t0.append(tr[0])
        m += d.shape[0]
    lg = np.concatenate(la)
    counts = np.bincount(lg, minlength=len(logs)).astype(float)
    weights = np.sqrt(counts.mean() / counts[lg]) if balance else np.ones(lg.shape[0])
    return _Data(
        np.ascontiguousarray(np.concatenate(cols).T),
        np.concatenate(blocks),
        np.array(before),
        np.array(t0),
        np.concatenate(ea + eb),
        np.concatenate([lg, lg]),
        np.concatenate(rel),
        weights,
        [log.source for log in logs],
    )


def _poses(data: _Data, pinv: np.ndarray, tracker: np.ndarray) -> np.ndarray:
    """World poses of the tracked frame at the residuals' start and end samples (2K, 3), each
    log started from its first truth pose through the tracker.

    The same SE(2)-exact steps as :func:`omnikin.kinematics.replay.dead_reckon`, written for
    speed: the world displacement of a step is the chord q·R(θ_k + φ_k/2)·(Δx_b, Δy_b) with
    q = sin(φ/2)/(φ/2), and one cumulative sum over every log at once.
    """
    tx = pinv[0, 0] * data.columns[0]
    ty = pinv[1, 0] * data.columns[0]
    tt = pinv[2, 0] * data.columns[0]
    for i in range(1, data.columns.shape[0]):
        tx += pinv[0, i] * data.columns[i]
        ty += pinv[1, i] * data.columns[i]
        tt += pinv[2, i] * data.columns[i]
    body0 = tracker_to_body(data.truth0, tracker)  # (L, 3)
    c = np.cumsum(tt)
    c_before = np.where(data.before >= 0, c[np.maximum(data.before, 0)], 0.0)
    half = 0.5 * tt
    psi = (body0[:, 2] - c_before)[data.block] + (c - half)  # θ_k + φ_k/2
    q = np.divide(np.sin(half), half, out=np.ones_like(half), where=half != 0.0)
    cs, sn = np.cos(psi), np.sin(psi)
    wx = np.cumsum(q * (cs * tx - sn * ty))
    wy = np.cumsum(q * (sn * tx + cs * ty))
    k, j = data.ends, data.ends_log
    first = k < 0
    kk = np.maximum(k, 0)
    b = np.maximum(data.before[j], 0)
    has_before = data.before[j] >= 0

    def since(arr):
        return np.where(first, 0.0, arr[kk] - np.where(has_before, arr[b], 0.0))

    px = body0[j, 0] + since(wx)
    py = body0[j, 1] + since(wy)
    th = body0[j, 2] + since(c)
    ct, st = np.cos(th), np.sin(th)
    out = np.empty((k.shape[0], 3))
    out[:, 0] = px + ct * tracker[0] - st * tracker[1]
    out[:, 1] = py + st * tracker[0] + ct * tracker[1]
    out[:, 2] = th + tracker[2]
    return out


def _relative(poses: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(dx, dy) of pose b in the frame of pose a, and θ_b − θ_a."""
    d = poses[b, :2] - poses[a, :2]
    c, s = np.cos(poses[a, 2]), np.sin(poses[a, 2])
    return np.stack(
        [c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], poses[b, 2] - poses[a, 2]], axis=1
    )


def _residuals(
    model: ParameterModel | SwerveParameterModel,
    data: _Data,
    p: np.ndarray,
    weight: float,
    turn_start: bool = False,
    f_scale: float | None = None,
) -> np.ndarray:
    tracker = np.asarray(model.tracker_of(p), dtype=float)
    est = _poses(data, model.pseudo_inverse(p), tracker)
    k = est.shape[0] // 2
    rel = _relative(est, np.arange(k), np.arange(k, 2 * k))
    if turn_start:
        rel = _turn_starts(rel, data, f_scale)
    r = rel - data.truth_rel
    r[:, 2] = wrap_angle(r[:, 2]) * weight
    out = (r * data.weights[:, None]).ravel()
    if isinstance(model, SwerveParameterModel):  # and what the modules disagree on
        a, m = model.maps(p)
        w = m @ data.columns  # the module displacements of every interval [m], (2n, M)
        left = w - a @ (np.linalg.pinv(a) @ w)
        out = np.concatenate([out, (left * data.consistency).ravel()])
    return out


def _turn_starts(rel: np.ndarray, data: _Data, f_scale: float | None) -> np.ndarray:
    """Each run's predicted path turned about its start by the angle that best lays it on the
    truth (least squares, Procrustes: δ = atan2(Σ e×t, Σ e·t)): the start heading is then fitted
    per run, in closed form, and the tracker's heading jitter at the first sample costs
    nothing."""
    lg = data.ends_log[: rel.shape[0]]
    e, t = rel[:, :2], data.truth_rel[:, :2]
    n = int(lg.max()) + 1
    w = np.ones(lg.shape[0])
    for _ in range(3 if f_scale is not None else 1):
        cross = np.bincount(lg, w * (e[:, 0] * t[:, 1] - e[:, 1] * t[:, 0]), minlength=n)
        dot = np.bincount(lg, w * (e[:, 0] * t[:, 0] + e[:, 1] * t[:, 1]), minlength=n)
        delta = np.arctan2(cross, dot)[lg]
        c, s = np.cos(delta), np.sin(delta)
        if f_scale is not None:  # reweighted as soft_l1 does: a glitch does not turn a run
            d2 = (c * e[:, 0] - s * e[:, 1] - t[:, 0]) ** 2 + (
                s * e[:, 0] + c * e[:, 1] - t[:, 1]
            ) ** 2
            w = 1.0 / np.sqrt(1.0 + d2 / f_scale**2)
    out = np.empty_like(rel)
    out[:, 0] = c * e[:, 0] - s * e[:, 1]
    out[:, 1] = s * e[:, 0] + c * e[:, 1]
    out[:, 2] = rel[:, 2] + delta
    return out


def _jacobian(fun, p: np.ndarray, r: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """Forward-difference Jacobian of the residuals at p."""
    jac = np.empty((r.size, p.size))
    for k in range(p.size):
        q = p.copy()
        q[k] += step
        jac[:, k] = (fun(q) - r) / step
    return jac


@dataclass(frozen=True, eq=False)
class Calibration:
    """The result of :func:`calibrate`.

    Attributes
    ----------
    robot : Robot or SwerveRobot
        The calibrated robot.
    tracker : (x, y, θ)
        The calibrated tracked frame in the body frame [m, m, rad].
    names : list of str
        The fitted parameters.
    values, std_errors, nominal : list of float
        Each parameter in its unit (radii and lengths in m, angles in degrees, the scale as a
        factor), its standard error and its nominal value.
    units : list of str
    identifiability : Identifiability
    cost_nominal, cost : float
        The robust cost at the nominal robot and at the solution.
    residuals : int
        Number of residuals (3 per stretch).
    seconds : float
        Wall time of the fit.
    steering_offsets : tuple of float or None
        A swerve robot's steering encoder offsets δ_i [rad] (0 unless ``steer`` is fitted):
        module i points at a_i + δ_i when its encoder reads a_i.  ``None`` for other robots.
    """

    robot: Robot | SwerveRobot
    tracker: tuple
    names: list
    values: list
    std_errors: list
    nominal: list
    units: list
    identifiability: Identifiability
    cost_nominal: float
    cost: float
    residuals: int
    seconds: float
    method: str
    p: np.ndarray
    steering_offsets: tuple | None = None

    def table(self) -> list[tuple]:
        """(name, nominal, calibrated, standard error, unit) per parameter."""
        return list(zip(self.names, self.nominal, self.values, self.std_errors, self.units))


def _consistency_weights(data: _Data, logs, segment_length: float, balance: bool) -> np.ndarray:
    """Per interval, the weight of a swerve robot's disagreement residual: √(L/ℓ̄_j) for the
    intervals of log j (L the segment length, ℓ̄_j the log's mean distance per interval), times
    the log's balance weight.  An interval's disagreement grows with how far it drives, so its
    squared sum over a log is about ε²·ℓ̄_j·D_j (ε the modules' relative disagreement, D_j the
    path): weighted so, it is ε²·L·D_j, what pose residuals of ε·L every L metres add up to —
    the same whatever the log's sample rate."""
    counts = np.bincount(data.ends_log[: data.truth_rel.shape[0]], minlength=len(logs))
    counts = counts.astype(float)
    out = np.empty(data.block.shape[0])
    for j, log in enumerate(logs):
        tr = np.asarray(log.truth, dtype=float)
        step = float(np.mean(np.hypot(*np.diff(tr[:, :2], axis=0).T)))
        w = math.sqrt(segment_length / max(step, 1e-9))
        if balance:
            w *= math.sqrt(counts.mean() / max(counts[j], 1.0))
        out[data.block == j] = w
    return out


def _check_logs(robot, logs) -> list:
    from ..formats.logs import WheelLog

    logs = list(logs)
    if not logs:
        raise ConfigError("calibrate: no logs given (at least one log with ground truth)")
    for log in logs:
        if not isinstance(log, WheelLog):
            raise ConfigError(f"logs: {show(log)}: must be an omnikin WheelLog (read_log)")
        log.require_wheels(robot.n_wheels)
        log.require_truth(
            "calibration fits the robot to the ground truth (x_true, y_true, theta_true columns)"
        )
        if isinstance(robot, SwerveRobot) and log.steering is None:
            raise ConfigError(
                f"{log.source}: no module angle columns (steer_1 .. steer_{robot.n_wheels}): "
                f"a swerve robot is calibrated from its modules' angles beside its drive wheels'"
            )
    return logs


def calibrate(
    robot,
    logs,
    *,
    fit=DEFAULT_FIT,
    tracker=(0.0, 0.0, 0.0),
    method: str = "path",
    segment_length: float = 1.0,
    loss: str = "soft_l1",
    f_scale: float = 0.2,
    smooth: float = 0.2,
    heading_weight: float | None = None,
    balance: bool = True,
    start_heading: str | None = None,
    check_identifiable: bool = True,
) -> Calibration:
    """Fit ``robot``'s parameters (``fit``) to the ground truth of ``logs``.

    Parameters
    ----------
    robot : Robot or SwerveRobot
        The nominal robot (starting point and reference of the parameters).
    logs : sequence of WheelLog
        Logs with ground truth, in the robot's wheel order (a swerve robot's: with the module
        angles ``steer_<i>``).
    fit : str or sequence of str
        Kinds to fit, of ``radius, scale, tracker, position, alpha, beta`` (default: radius,
        scale, tracker); for a swerve robot of ``radius, scale, tracker, position, steer``
        (:class:`~omnikin.calibration.model.SwerveParameterModel`: ``steer`` is each module's
        steering encoder offset).
    tracker : (x, y, θ)
        The nominal tracked frame in the body frame [m, m, rad].
    method : {"segments", "path"}
        Relative motion over stretches, or the error from the start (module docstring).
    segment_length : float
        Length of a stretch / distance between samples of the path [m].
    loss : {"soft_l1", "huber", "cauchy", "arctan", "linear"}
        scipy's robust loss; ``"linear"`` is plain least squares.
    f_scale : float
        Residual size [m] where the robust loss starts to bend.
    smooth : float
        Window [s] of the moving average on the truth's heading (0: none).
    heading_weight : float, optional
        Metres per radian of heading residual; default the RMS wheel distance.
    balance : bool
        Weigh every log equally (its residuals scaled by 1/√count, the default), not every
        metre of path: the final error of each run is what is judged.
    start_heading : {"fit", "truth"}, optional
        ``"fit"`` (the default for ``"path"``): each run's start heading is fitted, in closed
        form (the predicted path turned about its start to lie best on the truth), so the
        tracker's heading jitter at the first sample does not turn the whole run; ``"truth"``:
        the smoothed truth's.  ``"segments"`` always starts from the truth.
    check_identifiable : bool
        Refuse (:class:`ConfigError`) parameters the logs cannot separate.

    Returns
    -------
    Calibration

    Raises
    ------
    ConfigError
        A log without ground truth or with another wheel count, an unknown kind, parameters
        the logs cannot identify (the message names them and the motion that would separate
        them).
    """
    try:
        from scipy.optimize import least_squares
    except ImportError:  # pragma: no cover - python-control brings scipy
        from ..errors import MissingDependencyError

        raise MissingDependencyError("calibrate needs scipy: pip install scipy") from None

    swerve = isinstance(robot, SwerveRobot)
    if not isinstance(robot, (Robot, SwerveRobot)):
        raise ConfigError(f"robot = {show(robot)}: must be an omnikin.Robot or SwerveRobot")
    logs = _check_logs(robot, logs)
    kinds = parse_fit(fit, SWERVE_FIT_KINDS if swerve else None)
    if method not in METHODS:
        raise ConfigError(f"method = {show(method)}: expected one of {', '.join(METHODS)}")
    if loss not in LOSSES:
        raise ConfigError(f"loss = {show(loss)}: expected one of {', '.join(LOSSES)}")
    segment_length = number("segment_length", segment_length, low=0.0, error=ConfigError)
    f_scale = number("f_scale", f_scale, low=0.0, error=ConfigError)
    smooth = number("smooth", smooth, low=0.0, low_open=False, error=ConfigError)
    if heading_weight is None:
        heading_weight = float(np.sqrt(np.mean(np.sum(robot.positions**2, axis=1))))
    weight = number("heading_weight", heading_weight, low=0.0, low_open=False, error=ConfigError)
    tx, ty, tth = float(tracker[0]), float(tracker[1]), float(tracker[2])
    model: ParameterModel | SwerveParameterModel = (
        SwerveParameterModel(robot, (tx, ty, tth), kinds)
        if isinstance(robot, SwerveRobot)
        else ParameterModel(robot, (tx, ty, tth), kinds)
    )
    started = time.perf_counter()
    data = _prepare(
        logs, method, segment_length, smooth, balance, swerve_columns if swerve else None
    )
    if swerve:
        data.consistency = _consistency_weights(data, logs, segment_length, balance)
    if start_heading is None:
        start_heading = "fit" if method == "path" else "truth"
    if start_heading not in ("fit", "truth"):
        raise ConfigError(f"start_heading = {show(start_heading)}: expected fit or truth")
    turn = start_heading == "fit" and method == "path"
    p0 = np.zeros(model.size)
    robust = None if loss == "linear" else f_scale
    fun = lambda p: _residuals(model, data, p, weight, turn, robust)
    r0 = fun(p0)
    if data.truth_rel.size < p0.size:
        raise ConfigError(
            f"{data.names[0]}: the logs give {data.truth_rel.size} residuals for "
            f"{p0.size} parameters: drive longer paths (or shorten "
            f"segment_length)"
        )
    ident = identifiability(model, _jacobian(fun, p0, r0))
    if check_identifiable and ident.unidentifiable:
        raise ConfigError(f"{_sources(data.names)}: {ident.message()}")
    res = least_squares(
        fun,
        p0,
        loss=loss,
        f_scale=f_scale,
        method="trf",
        x_scale="jac",
        diff_step=1e-7,
        max_nfev=200,
        ftol=1e-10,
        xtol=1e-10,
        gtol=1e-10,
    )
    p = res.x
    jac = np.asarray(res.jac)
    dof = max(res.fun.size - p.size, 1)
    sigma2 = 2.0 * res.cost / dof
    try:
        cov = np.linalg.inv(jac.T @ jac) * sigma2
        std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    except np.linalg.LinAlgError:
        std = np.full(p.size, np.inf)
    phys0 = model.physical(p0)
    phys = model.physical(p)
    ident = identifiability(model, jac)
    cost0 = float(np.sum(_rho(r0, loss, f_scale)) * 0.5)
    return Calibration(
        robot=model.robot_of(p),
        tracker=model.tracker_of(p),
        names=[q[0] for q in phys],
        values=[q[1] for q in phys],
        std_errors=[float(s * q[3]) for s, q in zip(std, phys)],
        nominal=[q[1] for q in phys0],
        units=[q[2] for q in phys],
        identifiability=ident,
        cost_nominal=cost0,
        cost=float(res.cost),
        residuals=int(res.fun.size),
        seconds=time.perf_counter() - started,
        method=method,
        p=p,
        steering_offsets=model.offsets_of(p) if isinstance(model, SwerveParameterModel) else None,
    )


def _sources(names) -> str:
    return names[0] if len(names) == 1 else f"{names[0]} and {len(names) - 1} other log(s)"


def _rho(r: np.ndarray, loss: str, f_scale: float) -> np.ndarray:
    z = (r / f_scale) ** 2
    if loss == "linear":
        rho = z
    elif loss == "soft_l1":
        rho = 2.0 * (np.sqrt(1.0 + z) - 1.0)
    elif loss == "huber":
        rho = np.where(z <= 1.0, z, 2.0 * np.sqrt(z) - 1.0)
    elif loss == "cauchy":
        rho = np.log1p(z)
    else:
        rho = np.arctan(z)
    return rho * f_scale**2


def evaluate(robot, logs, tracker=(0.0, 0.0, 0.0), steering_offsets=None) -> list[dict]:
    """:meth:`~omnikin.kinematics.replay.Replay.metrics` of every log dead-reckoned by
    ``robot`` from its first ground-truth pose (a swerve robot's logs with its steering
    encoder offsets added to their module angles, :func:`with_offsets`)."""
    return [
        replay(robot, with_offsets(log, steering_offsets), tracker=tracker).metrics()
        for log in logs
    ]


def with_offsets(log, steering_offsets):
    """``log`` with each module's steering offset δ_i [rad] added to its ``steer_<i>`` column
    (``None``: the log itself)."""
    if steering_offsets is None or log.steering is None:
        return log
    import dataclasses

    return dataclasses.replace(log, steering=log.steering + np.asarray(steering_offsets))
