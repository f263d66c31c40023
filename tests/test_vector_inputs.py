"""A vector is a list, a tuple or an array: never a mapping (read by its keys), a set (hash
order), text or an iterator (issue 25, item 17; docs/hardening.md, "Vectors from Python").

Every public entry point that takes a vector refuses them with one error naming the argument
and the kind and size of the value — never its contents."""

from __future__ import annotations

import re
from collections import OrderedDict
from types import MappingProxyType

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnikin import (
    ExponentialController,
    GeometryError,
    Odometry,
    SimulationError,
    StaticTarget,
    presets,
    se2_exp,
    simulate,
    simulate_batch,
    wrap_angle,
)
from omnikin._checks import describe, unordered
from omnikin.control.limits import desaturate
from omnikin.control.runtime import DriveLoop
from omnikin.interop import conventions as cv
from omnikin.geometry import body_to_world, integrate_body_twist, world_to_body
from omnikin.kinematics.fast import FastKinematics
from omnikin.kinematics.odometry import odometry_step
from omnikin.sensing import KalmanFilter, Sensors, WheelOdometry

ROBOT = presets.three_omni()
N = ROBOT.n_wheels
SECRET = "sk-live-0123456789abcdef"

#: name → (call taking the vector, its length, the argument name in the message)
ENTRY_POINTS = {
    "wheel_speeds": (lambda v: ROBOT.wheel_speeds(v, 0.0), 3, "velocity"),
    "body_wheel_speeds": (ROBOT.body_wheel_speeds, 3, "twist"),
    "body_twist": (ROBOT.body_twist, N, "wheel_speeds"),
    "world_velocity": (lambda v: ROBOT.world_velocity(v, 0.0), N, "wheel_speeds"),
    "residual": (ROBOT.residual, N, "wheel_speeds"),
    "world_velocity_tuple": (lambda v: ROBOT.world_velocity_tuple(v, 0.0), N, "wheel_speeds"),
    "max_speed": (lambda v: ROBOT.max_speed(v, 60.0), 3, "direction"),
    "shifted": (ROBOT.shifted, 2, "center"),
    "world_to_body": (lambda v: world_to_body(v, 0.0), 3, "velocity"),
    "body_to_world": (lambda v: body_to_world(v, 0.0), 3, "twist"),
    "se2_exp": (lambda v: se2_exp(v, 0.1), 3, "twist"),
    "integrate_pose": (lambda v: integrate_body_twist(v, [1.0, 0.0, 0.0], 0.1), 3, "pose"),
    "integrate_twist": (lambda v: integrate_body_twist([0.0, 0.0, 0.0], v, 0.1), 3, "twist"),
    "wrap_angle": (wrap_angle, 3, "angle"),
    "odometry_start": (lambda v: Odometry.start(ROBOT, v), 3, "pose"),
    "odometry_update": (lambda v: Odometry.start(ROBOT).update(v), N, "wheel_angle_deltas"),
    "odometry_step": (lambda v: odometry_step(ROBOT, v, [0.0] * N), 3, "pose"),
    "desaturate": (lambda v: desaturate(v, 1.0), N, "wheel_speeds"),
    "static_target": (StaticTarget, 3, "StaticTarget.pose"),
    "simulate_initial_pose": (
        lambda v: simulate(
            ROBOT, ExponentialController(0.8), StaticTarget((1.0, 0.0, 0.0)), v, 0.1, 0.01
        ),
        3,
        "initial_pose",
    ),
    "simulate_target": (
        lambda v: simulate(ROBOT, ExponentialController(0.8), v, (0.0, 0.0, 0.0), 0.1, 0.01),
        3,
        "target",
    ),
    "wheel_odometry_start": (
        lambda v: WheelOdometry().start(ROBOT, 0.01, v, Sensors()),
        3,
        "initial_pose",
    ),
    "kalman_start": (lambda v: KalmanFilter().start(ROBOT, 0.01, v, Sensors()), 3, "initial_pose"),
    "to_wpilib_order": (cv.to_wpilib_order, 4, "values"),
    "from_field_relative_speeds": (lambda v: cv.from_field_relative_speeds(v, 0.0), 3, "velocity"),
    "wpilib_position": (
        lambda v: cv.robot_from_wpilib_mecanum(v, (0.2, -0.2), (-0.2, 0.2), (-0.2, -0.2), 0.05),
        2,
        "front_left",
    ),
    "drive_loop_step": (
        lambda v: DriveLoop(
            ROBOT, ExponentialController(0.8), StaticTarget((1.0, 0.0, 0.0)), dt=0.01, duration=1.0
        ).step(0.0, v),
        N,
        "wheel_angles",
    ),
    "batch_initial_poses": (
        lambda v: simulate_batch(
            ROBOT,
            ExponentialController(0.8),
            targets=(1.0, 0.0, 0.0),
            initial_poses=v,
            duration=0.1,
            dt=0.01,
        ),
        3,
        "initial_poses",
    ),
    "batch_targets": (
        lambda v: simulate_batch(
            ROBOT,
            ExponentialController(0.8),
            targets=v,
            initial_poses=(0.0, 0.0, 0.0),
            duration=0.1,
            dt=0.01,
        ),
        3,
        "targets",
    ),
    "batch_gains": (
        lambda v: simulate_batch(
            ROBOT,
            ExponentialController(0.8),
            targets=(1.0, 0.0, 0.0),
            initial_poses=(0.0, 0.0, 0.0),
            duration=0.1,
            dt=0.01,
            gains={"gain": v},
        ),
        3,
        "gains['gain']",
    ),
}


def _unordered_forms(values):
    """The same values as a dict keyed 0..n-1 (the issue's case), an OrderedDict, a read-only
    mapping, a set, a frozenset, a generator, an iterator and text."""
    return {
        "dict": dict(enumerate(values)),
        "ordered-dict": OrderedDict(enumerate(values)),
        "mapping-proxy": MappingProxyType(dict(enumerate(values))),
        "named-dict": {f"k{i}": v for i, v in enumerate(values)},
        "set": set(values),
        "frozenset": frozenset(values),
        "generator": (v for v in values),
        "iterator": iter(list(values)),
        "text": ",".join(map(str, values)),
        "bytes": ",".join(map(str, values)).encode(),
    }


_ERRORS = (GeometryError, SimulationError, TypeError)


def _refused(call, value, arg: str):
    """``call(value)`` raises one error naming ``arg``; a mapping, set or iterator is described
    by its kind (never its contents), text is refused as "not real numbers" as before."""
    with pytest.raises(_ERRORS) as info:
        call(value)
    text = str(info.value)
    assert isinstance(info.value, (GeometryError, SimulationError)), text
    assert text.startswith(f"{arg} "), text
    if not isinstance(value, (str, bytes)):
        assert re.search(
            r"^\S+ = an? (mapping|set|\w+ \(an iterator\)).*\((a mapping|a set|an "
            r"iterator) is not a vector: pass a list, tuple or array\)$",
            text,
        ), text
    assert SECRET not in text and len(text) < 300, text
    return text


def test_the_issue_example_is_refused_not_read_by_its_keys():
    with pytest.raises(
        GeometryError,
        match=r"^velocity = a mapping of 3 keys: must be an array "
        r"of real numbers \(a mapping is not a vector: pass "
        r"a list, tuple or array\)$",
    ):
        ROBOT.wheel_speeds({0: 1, 1: 2, 2: 3}, 0.0)


@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
@pytest.mark.parametrize("form", sorted(_unordered_forms([0.5, 1.0, 2.0])))
def test_every_entry_point_refuses_every_unordered_form(entry, form):
    call, size, arg = ENTRY_POINTS[entry]
    values = [0.5 + i for i in range(size)]
    call(list(values))  # a list of the same values works
    _refused(call, _unordered_forms(values)[form], arg)


@given(
    st.sampled_from(sorted(ENTRY_POINTS)),
    st.lists(st.floats(-10, 10, allow_nan=False), min_size=1, max_size=8),
    st.sampled_from(sorted(_unordered_forms([0.0]))),
)
def test_unordered_values_of_any_size_are_refused_everywhere(entry, values, form):
    call, size, arg = ENTRY_POINTS[entry]
    values = (values * size)[:size]
    _refused(call, _unordered_forms(values)[form], arg)


@given(st.sampled_from(sorted(ENTRY_POINTS)), st.sampled_from(["dict", "set", "named-dict"]))
def test_the_message_never_echoes_what_the_value_holds(entry, form):
    call, size, arg = ENTRY_POINTS[entry]
    values = [float(i) for i in range(size)]
    value = {
        "dict": {SECRET: 1.0, **{i: v for i, v in enumerate(values)}},
        "named-dict": {f"{SECRET}{i}": v for i, v in enumerate(values)},
        "set": {SECRET, *values},
    }[form]
    _refused(call, value, arg)


def test_a_mapping_inside_a_list_is_refused():
    with pytest.raises(GeometryError, match="must be an array of real numbers"):
        ROBOT.wheel_speeds([{0: 1}, 2.0, 3.0], 0.0)


def test_the_fast_path_leaves_unordered_commands_to_the_general_path():
    fast = FastKinematics.from_robot(ROBOT)
    for value in _unordered_forms([1.0, 2.0, 3.0]).values():
        assert fast.wheel_speeds(value, 0.0) is None
        assert fast.world_velocity(value, 0.0) is None
    assert fast.wheel_speeds((1.0, 2.0, 3.0), 0.0) is not None


@given(st.lists(st.floats(-100, 100, allow_nan=False), min_size=3, max_size=3))
def test_lists_tuples_and_arrays_still_agree(values):
    expected = ROBOT.wheel_speeds(np.array(values), 0.3)
    for form in (list(values), tuple(values)):
        np.testing.assert_allclose(ROBOT.wheel_speeds(form, 0.3), expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(
    "value,text",
    [
        ({0: 1, 1: 2, 2: 3}, "a mapping of 3 keys"),
        ({1.0, 2.0}, "a set of 2 entries"),
        (iter([1]), "a list_iterator (an iterator)"),
        ("abc", "a string of 3 characters"),
        (np.zeros((2, 3)), "an array of shape (2, 3)"),
    ],
    ids=["dict", "set", "iterator", "str", "array"],
)
def test_describe_names_the_kind_and_size(value, text):
    assert describe(value) == text
    if isinstance(value, (dict, set)) or hasattr(value, "__next__"):
        assert unordered(value).endswith("is not a vector: pass a list, tuple or array")
    else:
        assert unordered(value) is None
