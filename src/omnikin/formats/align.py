"""Streams recorded at different rates, put on one time base: linear interpolation and a fitted
time offset between two clocks (wheel encoders and a motion-capture system, say).

A robot's log rarely has one clock: the encoders are read at 50–200 Hz by the robot, the ground
truth at 100–360 Hz by the tracker, each stamped when it arrived somewhere.  Two steps put them
together:

* :func:`fit_time_offset` — the offset δ [s] to add to one stream's timestamps so that it lines
  up with the other: the lag of largest normalised cross-correlation of two signals that
  measure the same motion (the wheel rates measured and the wheel rates the ground truth
  implies, Eq. 27), searched over ``|δ| <= max_offset`` on a uniform grid (FFT, so the whole
  range costs one ``O(L log L)`` pass), then refined below the grid step by a parabola through
  the peak and its two neighbours;
* :func:`resample` — a stream linearly interpolated onto other timestamps, and :func:`overlap`
  — the timestamps of one stream that the other covers.

Why cross-correlation and not least squares on the signals themselves: it is blind to a scale
error (a wrong wheel radius changes the measured rates by a factor, not their timing), which is
exactly what a log for calibration still has.  For signals of the same scale the two have the
same optimum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import number
from ..errors import ConfigError

__all__ = [
    "TimeOffset",
    "Aligned",
    "fit_time_offset",
    "resample",
    "overlap",
    "align_streams",
    "streams_to_log",
    "wheel_rates_from_truth",
    "MAX_GRID",
]

#: Most points of the uniform grid the offset search uses (a longer log is searched on a coarser
#: grid; the step is reported).
MAX_GRID = 4_000_000


@dataclass(frozen=True)
class TimeOffset:
    """A fitted clock offset.

    Attributes
    ----------
    offset : float
        δ [s]: add it to the second stream's timestamps to put them on the first one's clock.
    correlation : float
        The normalised cross-correlation at δ (1 = the signals agree up to a scale).
    step : float
        The grid step [s] of the search (δ is refined below it).
    max_offset : float
        The half-width [s] of the range searched.
    """

    offset: float
    correlation: float
    step: float
    max_offset: float

    def __str__(self) -> str:
        return (
            f"time offset {self.offset * 1e3:+.2f} ms (correlation {self.correlation:.4f}, "
            f"searched ±{self.max_offset:g} s in steps of {self.step * 1e3:.3g} ms)"
        )


def _times(name: str, t) -> np.ndarray:
    a = np.asarray(t, dtype=float)
    if a.ndim != 1 or a.size < 2:
        raise ConfigError(f"{name}: expected at least 2 timestamps, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ConfigError(f"{name}: timestamps must be finite")
    bad = np.flatnonzero(np.diff(a) <= 0)
    if bad.size:
        raise ConfigError(
            f"{name}: timestamps must increase (sample {bad[0] + 1} is not after sample {bad[0]})"
        )
    return a


def _values(name: str, values, n: int) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if v.ndim not in (1, 2) or v.shape[0] != n:
        raise ConfigError(f"{name}: expected {n} samples (one per timestamp), got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ConfigError(f"{name}: values must be finite")
    return v


def resample(t, values, t_new, *, name: str = "stream") -> np.ndarray:
    """``values`` sampled at ``t`` linearly interpolated onto ``t_new`` (each column).

    Parameters
    ----------
    t : array_like, shape (N,)
        Increasing timestamps [s].
    values : array_like, shape (N,) or (N, k)
        The samples.
    t_new : array_like, shape (M,)
        Where to evaluate; must lie within ``[t[0], t[-1]]`` (no extrapolation).
    name : str
        The stream's name, for messages.

    Returns
    -------
    numpy.ndarray, shape (M,) or (M, k)

    Raises
    ------
    ConfigError
        Timestamps not increasing or not finite, a length mismatch, or ``t_new`` outside the
        stream.

    Examples
    --------
    >>> resample([0.0, 1.0, 2.0], [[0.0, 10.0], [1.0, 20.0], [4.0, 30.0]], [0.5, 1.5])
    array([[ 0.5, 15. ],
           [ 2.5, 25. ]])
    """
    t = _times(f"{name}: t", t)
    v = _values(f"{name}", values, t.size)
    tn = np.asarray(t_new, dtype=float).ravel()
    if tn.size and (not np.all(np.isfinite(tn)) or tn.min() < t[0] or tn.max() > t[-1]):
        raise ConfigError(
            f"{name}: cannot interpolate outside its time span [{t[0]:.6g}, {t[-1]:.6g}] s"
        )
    if v.ndim == 1:
        return np.interp(tn, t, v)
    return (
        np.column_stack([np.interp(tn, t, v[:, j]) for j in range(v.shape[1])])
        if v.shape[1]
        else np.empty((tn.size, 0))
    )


def overlap(t_base, t_other) -> np.ndarray:
    """The indices of ``t_base`` that lie within ``[t_other[0], t_other[-1]]`` (where the other
    stream can be interpolated).

    >>> overlap([0.0, 1.0, 2.0, 3.0], [0.5, 2.0])
    array([1, 2])
    """
    tb = np.asarray(t_base, dtype=float)
    to = np.asarray(t_other, dtype=float)
    return np.flatnonzero((tb >= to[0]) & (tb <= to[-1]))


def _xcorr(x: np.ndarray, y: np.ndarray, lags: np.ndarray, size: int) -> np.ndarray:
    """``c[m] = Σ_k x_k y_{k−m}`` for the given lags (FFT, zero padding to ``size``)."""
    fx = np.fft.rfft(x, size)
    fy = np.fft.rfft(y, size)
    c = np.fft.irfft(fx * np.conj(fy), size)
    return c[lags % size]


def fit_time_offset(
    t_a, a, t_b, b, *, max_offset: float = 0.5, step: float | None = None, min_overlap: float = 0.5
) -> TimeOffset:
    """The offset δ [s] that lines stream ``b`` up with stream ``a``: ``b`` stamped ``t`` was
    measured at ``t + δ`` on ``a``'s clock.

    Both streams are interpolated onto one uniform grid (step ``step``, default the smaller of
    the two median sample periods), the normalised cross-correlation (Pearson, summed over
    columns) is computed for every lag within ``±max_offset`` (FFT), and the best lag is refined
    by a parabola through it and its neighbours (sub-step accuracy for smooth signals).

    Parameters
    ----------
    t_a, t_b : array_like, shapes (N,), (M,)
        Increasing timestamps [s] of the two streams.
    a, b : array_like, shapes (N,) or (N, k), (M,) or (M, k)
        Signals measuring the same motion (same columns), e.g. wheel rates [rad/s].
    max_offset : float
        Half-width [s] of the search range.
    step : float, optional
        Grid step [s].
    min_overlap : float
        Lags whose overlap is below this fraction of the shorter stream are not considered.

    Returns
    -------
    TimeOffset

    Raises
    ------
    ConfigError
        Bad timestamps or shapes, streams that do not overlap, signals without variation, or a
        best offset at the edge of the range (widen ``max_offset``).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 20.0, 0.01)
    >>> fit = fit_time_offset(t, np.sin(1.3 * t) + np.sin(0.4 * t), t,
    ...                       np.sin(1.3 * (t + 0.0437)) + np.sin(0.4 * (t + 0.0437)))
    >>> round(fit.offset, 4)
    0.0437
    """
    ta = _times("stream a: t", t_a)
    tb = _times("stream b: t", t_b)
    va = _values("stream a", a, ta.size)
    vb = _values("stream b", b, tb.size)
    va = va.reshape(ta.size, -1)
    vb = vb.reshape(tb.size, -1)
    if va.shape[1] != vb.shape[1]:
        raise ConfigError(
            f"the two streams have {va.shape[1]} and {vb.shape[1]} columns: "
            f"expected the same signals"
        )
    max_offset = number("max_offset", max_offset, low=0.0, high=3600.0, error=ConfigError)
    min_overlap = number(
        "min_overlap", min_overlap, low=0.0, high=1.0, high_open=False, error=ConfigError
    )
    h = (
        min(float(np.median(np.diff(ta))), float(np.median(np.diff(tb))))
        if step is None
        else number("step", step, low=0.0, error=ConfigError)
    )
    lo = min(ta[0], tb[0]) - max_offset
    hi = max(ta[-1], tb[-1]) + max_offset
    if (hi - lo) / h > MAX_GRID:
        h = (hi - lo) / MAX_GRID
    grid = lo + h * np.arange(int(math.floor((hi - lo) / h)) + 1)
    ia = overlap(grid, ta)
    ib = overlap(grid, tb)
    if ia.size < 3 or ib.size < 3:
        raise ConfigError(
            "the two streams are too short for a time offset fit (fewer than 3 grid points each)"
        )
    size = 1 << int(math.ceil(math.log2(2 * grid.size)))
    big_k = int(math.ceil(max_offset / h))
    lags = np.arange(-big_k, big_k + 1)
    wa = np.zeros(grid.size)
    wb = np.zeros(grid.size)
    wa[ia] = 1.0
    wb[ib] = 1.0
    n = _xcorr(wa, wb, lags, size)
    cov = np.zeros(lags.size)
    var_a = np.zeros(lags.size)
    var_b = np.zeros(lags.size)
    for j in range(va.shape[1]):
        xa = np.zeros(grid.size)
        xb = np.zeros(grid.size)
        xa[ia] = np.interp(grid[ia], ta, va[:, j])
        xb[ib] = np.interp(grid[ib], tb, vb[:, j])
        # remove each stream's mean first (better conditioned sums); the overlap means follow
        xa[ia] -= xa[ia].mean()
        xb[ib] -= xb[ib].mean()
        s_ab = _xcorr(xa, xb, lags, size)
        s_a = _xcorr(xa, wb, lags, size)
        s_b = _xcorr(wa, xb, lags, size)
        s_aa = _xcorr(xa * xa, wb, lags, size)
        s_bb = _xcorr(wa, xb * xb, lags, size)
        with np.errstate(invalid="ignore", divide="ignore"):
            cov += s_ab - s_a * s_b / n
            var_a += s_aa - s_a * s_a / n
            var_b += s_bb - s_b * s_b / n
    enough = n >= max(3.0, min_overlap * min(ia.size, ib.size) - 0.5)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = cov / np.sqrt(var_a * var_b)
    ok = enough & np.isfinite(r) & (var_a > 0) & (var_b > 0)
    if not ok.any():
        raise ConfigError(
            f"no time offset within ±{max_offset:g} s gives the two streams enough "
            f"overlap with motion in both: is there motion in the log?"
        )
    r = np.where(ok, r, -np.inf)
    k = int(np.argmax(r))
    # the correlation is of b shifted right by m steps: b(τ − m h) matches a(τ), so δ = m h
    if k == 0 or k == lags.size - 1 or not (ok[k - 1] and ok[k + 1]):
        raise ConfigError(
            f"the best time offset is at the edge of the range searched "
            f"(±{max_offset:g} s): widen the range"
        )
    r0, rm, rp = r[k], r[k - 1], r[k + 1]
    curvature = rm - 2.0 * r0 + rp
    p = 0.5 * (rm - rp) / curvature if curvature < 0 else 0.0
    p = min(max(p, -0.5), 0.5)
    return TimeOffset(
        offset=float((lags[k] + p) * h),
        correlation=float(min(r0, 1.0)),
        step=float(h),
        max_offset=float(max_offset),
    )


def _rates(t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Central-difference derivative along the first axis (one-sided at the ends)."""
    return np.gradient(values, t, axis=0)


def _smoothed(t: np.ndarray, values: np.ndarray, span: float):
    """A centred moving average over about ``span`` seconds (an odd number of samples: zero
    phase, so it cannot shift a correlation peak), the ends that the window overhangs cut."""
    w = int(round(span / float(np.median(np.diff(t)))))
    w += 1 - w % 2
    if w <= 1 or t.size <= 2 * w + 3:
        return t, values
    kernel = np.ones(w) / w
    out = np.column_stack(
        [np.convolve(values[:, j], kernel, mode="same") for j in range(values.shape[1])]
    )
    half = w // 2
    return t[half:-half], out[half:-half]


def wheel_rates_from_truth(robot, t, truth) -> np.ndarray:
    """The wheel spins [rad/s] the ground truth implies, u = G(θ)·(ẋ, ẏ, θ̇) (Eq. 27), with the
    world rates by central differences of ``truth`` (N, 3) [m, m, rad, θ unwrapped] at ``t``."""
    t = _times("truth: t", t)
    pose = _values("truth", truth, t.size)
    return robot.wheel_speeds(_rates(t, pose), pose[:, 2])


@dataclass(frozen=True)
class Aligned:
    """Streams on one time base (the output of :func:`align_streams`).

    ``t`` [s] starts at 0 (``t0`` [s] is its time on the first stream's clock); ``angles``
    (N, n) [rad]; ``truth`` (N, 3) or ``None``; ``gyro_rate`` [rad/s], ``gyro_theta`` [rad]
    (N,) or ``None``; ``offset`` the fitted :class:`TimeOffset` (``None`` when it was given);
    ``offset_applied`` [s] the offset added to the wheel (and gyro) timestamps."""

    t: np.ndarray
    angles: np.ndarray
    truth: np.ndarray | None
    gyro_rate: np.ndarray | None
    gyro_theta: np.ndarray | None
    t0: float
    offset_applied: float
    offset: TimeOffset | None


def align_streams(
    wheel_t,
    angles,
    truth_t=None,
    truth=None,
    *,
    robot=None,
    offset: float | str = "fit",
    onto: str = "truth",
    max_offset: float = 0.5,
    smooth: float = 0.04,
    gyro_t=None,
    gyro_rate=None,
    gyro_theta=None,
) -> Aligned:
    """Put the wheel angles, the ground truth and a gyro on one time base.

    Parameters
    ----------
    wheel_t : array_like, shape (N,)
        Increasing timestamps [s] of the wheel angles (robot clock).
    angles : array_like, shape (N, n)
        Cumulative wheel angles [rad], the robot's wheel order.
    truth_t, truth : array_like, shapes (M,), (M, 3), optional
        Timestamps [s] (tracker clock) and poses (x, y, θ) [m, m, rad], θ unwrapped.
    robot : Robot, optional
        Needed for ``offset="fit"``: the measured wheel rates are correlated with the rates the
        ground truth implies (Eq. 27).
    offset : "fit" or float
        δ [s] added to the wheel (and gyro) timestamps, or ``"fit"`` (:func:`fit_time_offset`
        within ``±max_offset``).  Without ground truth it must be a number.
    smooth : float
        For the fit: both rate signals are averaged over a centred window of about ``smooth``
        seconds first (zero phase: it cannot shift the peak), which keeps a tracker's noise,
        amplified by differentiation, out of the correlation (0: no smoothing).
    onto : {"truth", "wheels"}
        The time base: the ground truth's samples (wheel angles interpolated onto them) or the
        wheels' (ground truth interpolated).  Only samples both streams cover are kept.
    gyro_t, gyro_rate, gyro_theta : array_like, optional
        A gyro on the robot clock (shifted with the wheels): rate [rad/s] and/or heading [rad].

    Returns
    -------
    Aligned

    Raises
    ------
    ConfigError
        Bad streams, streams that do not overlap, or a fit that cannot be made.

    Examples
    --------
    >>> import numpy as np
    >>> from omnikin import presets
    >>> robot = presets.three_omni()
    >>> tt = np.arange(0.0, 10.0, 1 / 120)                       # tracker at 120 Hz
    >>> truth = np.column_stack([0.3 * np.sin(tt), 0.2 * np.sin(0.7 * tt), 0.5 * np.sin(0.4 * tt)])
    >>> tw = np.arange(0.0, 10.0, 1 / 100)                       # wheels at 100 Hz, 25 ms late
    >>> from omnikin.formats.align import resample
    >>> u = wheel_rates_from_truth(robot, tt, truth)
    >>> angles = np.vstack([np.zeros(3), np.cumsum(0.5 * (u[1:] + u[:-1]) * np.diff(tt)[:, None], 0)])
    >>> a = align_streams(tw + 0.025, resample(tt, angles, tw), tt, truth, robot=robot)
    >>> round(a.offset_applied, 3), a.t.size == a.truth.shape[0] == a.angles.shape[0]
    (-0.025, True)
    """
    tw = _times("wheels: t", wheel_t)
    ang = _values("wheels: angles", angles, tw.size).reshape(tw.size, -1)
    if onto not in ("truth", "wheels"):
        raise ConfigError(f"onto = {onto!r}: must be 'truth' or 'wheels'")
    has_truth = truth_t is not None and truth is not None
    if has_truth:
        tt = _times("truth: t", truth_t)
        pose = _values("truth", truth, tt.size)
        if pose.ndim != 2 or pose.shape[1] != 3:
            raise ConfigError(f"truth: expected (x, y, theta) per sample, got shape {pose.shape}")
    fit = None
    if isinstance(offset, str):
        if offset != "fit":
            raise ConfigError(f"offset = {offset!r}: must be 'fit' or a number [s]")
        if not has_truth:
            raise ConfigError(
                "offset = 'fit' needs ground truth to fit against: give the offset "
                "(0 when the clocks agree)"
            )
        if robot is None:
            raise ConfigError(
                "offset = 'fit' needs the robot (its kinematics relate wheel rates "
                "to the ground truth's motion)"
            )
        if ang.shape[1] != robot.n_wheels:
            raise ConfigError(
                f"wheels: {ang.shape[1]} wheel angle columns for a robot of {robot.n_wheels} wheels"
            )
        smooth = number("smooth", smooth, low=0.0, high=10.0, low_open=False, error=ConfigError)
        fit = fit_time_offset(
            *_smoothed(tt, wheel_rates_from_truth(robot, tt, pose), smooth),
            *_smoothed(tw, _rates(tw, ang), smooth),
            max_offset=max_offset,
        )
        delta = fit.offset
    else:
        delta = number("offset", offset, low=-3600.0, high=3600.0, error=ConfigError)
    tw = tw + delta
    gyro = {}
    if gyro_t is not None:
        tg = _times("gyro: t", gyro_t) + delta
        for key, values in (("rate", gyro_rate), ("theta", gyro_theta)):
            if values is not None:
                gyro[key] = _values(f"gyro {key}", values, tg.size).reshape(-1)
    if not has_truth:
        base = tw
    elif onto == "truth":
        base = tt[overlap(tt, tw)]
    else:
        base = tw[overlap(tw, tt)]
    if gyro:
        base = base[overlap(base, tg)]
    if base.size < 2:
        raise ConfigError(
            "the streams overlap in fewer than 2 samples after the time offset "
            f"{delta:+.4g} s: nothing to align"
        )
    out_angles = resample(tw, ang, base, name="wheels")
    out_truth = resample(tt, pose, base, name="truth") if has_truth else None
    rate = resample(tg, gyro["rate"], base, name="gyro") if "rate" in gyro else None
    theta = resample(tg, gyro["theta"], base, name="gyro") if "theta" in gyro else None
    t0 = float(base[0])
    return Aligned(
        t=base - t0,
        angles=out_angles,
        truth=out_truth,
        gyro_rate=rate,
        gyro_theta=theta,
        t0=t0,
        offset_applied=float(delta),
        offset=fit,
    )


def streams_to_log(streams, robot, *, offset, onto: str, max_offset: float, source: str):
    """A converter's streams (wheel, truth and gyro samples with their own clocks, as
    :mod:`omnikin.interop.bags` and :mod:`omnikin.interop.wpilog` read them) aligned into one
    :class:`~omnikin.formats.logs.WheelLog`.

    Parameters
    ----------
    streams : object
        With ``wheel_t``, ``wheel_angles``, ``truth_t``, ``truth``, ``gyro_t``, ``gyro_theta``,
        optionally ``gyro_rate``, and ``notes``.
    robot : Robot
    offset : float or "fit"
        The clock offset of the wheels against the truth [s], or fitted (0 without a truth).
    onto : {"truth", "wheels"}
        Whose timestamps the log keeps.
    max_offset : float
        The fitted offset's search range [s].
    source : str
        The log's ``source`` (for messages).

    Returns
    -------
    tuple
        ``(log, aligned, notes)``: the WheelLog, the :class:`Aligned` streams and the notes
        (the converter's, and the fitted offset).
    """
    from .logs import WheelLog

    s = streams
    if s.truth is None and isinstance(offset, str):
        offset = 0.0
    a = align_streams(
        s.wheel_t,
        s.wheel_angles,
        s.truth_t,
        s.truth,
        robot=robot,
        offset=offset,
        onto=onto,
        max_offset=max_offset,
        gyro_t=s.gyro_t,
        gyro_rate=getattr(s, "gyro_rate", None),
        gyro_theta=s.gyro_theta,
    )
    notes = list(s.notes) + (
        [f"wheels vs ground truth: {a.offset}"] if a.offset is not None else []
    )
    log = WheelLog(
        t=a.t,
        angles=a.angles,
        truth=a.truth,
        gyro_theta=a.gyro_theta,
        gyro_rate=a.gyro_rate,
        source=source,
    )
    return log, a, tuple(notes)
