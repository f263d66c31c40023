"""Streams at different rates on one time base: the fitted clock offset (issue 21, item 1)."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from omnikin import presets
from omnikin.errors import ConfigError
from omnikin.formats.align import align_streams, fit_time_offset, resample, wheel_rates_from_truth

TRACKER_HZ, WHEEL_HZ = 120.0, 100.0


def motion(t):
    """A wandering planar motion (x, y, θ) with several frequencies (no periodic ambiguity)."""
    return np.column_stack(
        [
            0.6 * np.sin(0.5 * t) + 0.2 * np.sin(1.7 * t + 0.3),
            0.4 * np.sin(0.37 * t + 1.0) + 0.1 * np.cos(2.3 * t),
            0.8 * np.sin(0.29 * t) + 0.3 * np.sin(1.1 * t + 0.5),
        ]
    )


def logged(robot, delta, duration=30.0, noise=0.0, seed=0):
    """Tracker poses at 120 Hz; wheel angles at 100 Hz stamped ``delta`` early (the wheel
    sample stamped t was measured at t + delta on the tracker's clock)."""
    rng = np.random.default_rng(seed)
    fine = np.arange(0.0, duration + 1.0, 1e-3)
    pose = motion(fine)
    u = wheel_rates_from_truth(robot, fine, pose)
    angles = np.vstack([np.zeros(robot.n_wheels), np.cumsum(0.5 * (u[1:] + u[:-1]) * 1e-3, axis=0)])
    tt = np.arange(0.5, duration, 1 / TRACKER_HZ)
    tw = np.arange(0.5, duration, 1 / WHEEL_HZ) + 0.0031  # not on the tracker's instants
    truth = resample(fine, pose, tt) + noise * rng.standard_normal((tt.size, 3))
    return tw - delta, resample(fine, angles, tw), tt, truth


@pytest.mark.parametrize(
    "delta", [0.0, 0.0537, -0.0213, 0.1999], ids=["none", "late-53ms", "early-21ms", "200ms"]
)
def test_known_offset_recovered_below_a_sample(delta):
    robot = presets.four_mecanum()
    tw, angles, tt, truth = logged(robot, delta)
    a = align_streams(tw, angles, tt, truth, robot=robot, max_offset=0.3)
    # better than 1 % of the shorter sample period (1/120 s): parabolic refinement
    assert abs(a.offset_applied - delta) < 0.01 / TRACKER_HZ
    assert a.offset.correlation > 0.999
    # aligned angles agree with the truth's implied angles (interpolation error only)
    assert a.t[0] == 0.0 and a.truth.shape == (a.t.size, 3) and a.angles.shape == (a.t.size, 4)
    np.testing.assert_allclose(a.truth, resample(tt, truth, a.t + a.t0), atol=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_noisy_tracker_and_wrong_wheel_scale(seed):
    """Mocap noise (1 mm, 1 mrad) and wheels 5 % too large: the offset is still found, to
    0.2 ms with the default 40 ms smoothing (unsmoothed, the differentiated noise costs ~1 ms)."""
    robot = presets.three_omni()
    tw, angles, tt, truth = logged(robot, 0.042, noise=1e-3, seed=seed)
    a = align_streams(tw, 1.05 * angles, tt, truth, robot=robot, max_offset=0.2)
    assert abs(a.offset_applied - 0.042) < 2e-4
    assert "ms" in str(a.offset)
    raw = align_streams(tw, 1.05 * angles, tt, truth, robot=robot, max_offset=0.2, smooth=0.0)
    assert abs(raw.offset_applied - 0.042) < 0.5 / TRACKER_HZ


@settings(max_examples=12, deadline=None)
@given(st.floats(-0.15, 0.15))
def test_offset_property(delta):
    t = np.arange(0.0, 20.0, 0.01)
    f = lambda s: np.column_stack([np.sin(1.3 * s) + np.sin(0.41 * s), np.cos(0.9 * s)])
    tb = np.arange(0.0037, 20.0, 1 / 75)
    fit = fit_time_offset(t, f(t), tb, f(tb + delta), max_offset=0.25)
    assert abs(fit.offset - delta) < 1e-3


def test_sign_convention():
    """b stamped t measured at t + δ: b(t) = a(t + δ)."""
    t = np.arange(0.0, 20.0, 0.01)
    a = np.sin(t) + np.sin(2.7 * t)
    fit = fit_time_offset(t, a, t, np.sin(t + 0.1) + np.sin(2.7 * (t + 0.1)))
    assert abs(fit.offset - 0.1) < 1e-4


def test_onto_wheels_and_gyro():
    robot = presets.three_omni()
    tw, angles, tt, truth = logged(robot, 0.0)
    gyro = truth[:, 2] + 0.01
    a = align_streams(
        tw,
        angles,
        tt,
        truth,
        robot=robot,
        offset=0.0,
        onto="wheels",
        gyro_t=tt,
        gyro_theta=gyro,
        gyro_rate=np.gradient(truth[:, 2], tt),
    )
    assert a.offset is None and a.offset_applied == 0.0
    np.testing.assert_allclose(a.angles, angles[(tw >= a.t0) & (tw <= a.t0 + a.t[-1])], atol=1e-12)
    np.testing.assert_allclose(a.gyro_theta - a.truth[:, 2], 0.01, atol=1e-12)


def test_edge_of_range_refused():
    robot = presets.three_omni()
    tw, angles, tt, truth = logged(robot, 0.3)
    with pytest.raises(ConfigError, match="edge of the range searched .±0.1 s.: widen"):
        align_streams(tw, angles, tt, truth, robot=robot, max_offset=0.1)


def test_no_motion_refused():
    t = np.arange(0.0, 5.0, 0.01)
    with pytest.raises(ConfigError, match="is there motion in the log"):
        fit_time_offset(t, np.zeros(t.size), t, np.ones(t.size))


@pytest.mark.parametrize(
    "t, values, t_new, match",
    [
        ([0.0, 1.0, 1.0], [1.0, 2.0, 3.0], [0.5], "sample 2 is not after sample 1"),
        ([0.0, 1.0], [1.0, 2.0], [1.5], "outside its time span"),
        ([0.0, 1.0], [1.0, np.nan], [0.5], "values must be finite"),
        ([0.0, 1.0], [1.0, 2.0, 3.0], [0.5], "expected 2 samples"),
    ],
    ids=["repeated-time", "extrapolation", "nan", "length"],
)
def test_bad_streams(t, values, t_new, match):
    with pytest.raises(ConfigError, match=match):
        resample(t, values, t_new)


def test_fit_needs_truth_and_robot():
    t = np.arange(0.0, 1.0, 0.1)
    with pytest.raises(ConfigError, match="needs ground truth"):
        align_streams(t, np.zeros((t.size, 3)))
    with pytest.raises(ConfigError, match="needs the robot"):
        align_streams(t, np.zeros((t.size, 3)), t, np.zeros((t.size, 3)))
    with pytest.raises(ConfigError, match="fewer than 2 samples"):
        align_streams(t, np.zeros((t.size, 3)), t + 5.0, np.zeros((t.size, 3)), offset=0.0)
