"""The target registry (:mod:`omnikin.targets.registry`): a user's target type, registered once,
works in scenario files (dict and YAML), ``compare`` and studies; bad registrations and unknown
names are refused with messages that list the known names."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import yaml

import omnikin
from omnikin import ConfigError, SimulationError
from omnikin.formats.scenario import load_scenario, scenario_from_mapping, target_from_mapping
from omnikin.formats.schema import Field
from omnikin.targets.registry import TARGETS, register_target, target_factory, target_names


@dataclasses.dataclass(frozen=True)
class Circle:
    """x* = c + r·(cos ωt, sin ωt), heading fixed at θ* = 0 (exact velocity)."""

    radius: float
    omega: float = 0.5
    heading_deg: float = 0.0

    def __post_init__(self):
        if not self.radius > 0:
            raise ValueError(f"radius = {self.radius!r}: must be > 0")

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        w, r = self.omega, self.radius
        th = np.full_like(t, math.radians(self.heading_deg))
        pose = np.column_stack([r * np.cos(w * t), r * np.sin(w * t), th])
        vel = np.column_stack([-r * w * np.sin(w * t), r * w * np.cos(w * t), 0.0 * t])
        return pose, vel


def hold(x: float, y: float, label: str = "here"):
    """A function factory: a static pose (keys x, y; ``label`` is text)."""
    assert isinstance(label, str)
    return omnikin.StaticTarget((x, y, 0.0))


@pytest.fixture
def registered():
    register_target("circle", Circle)
    register_target("hold", hold)
    yield
    for name in ("circle", "hold", "box"):
        TARGETS.pop(name, None)


def _scenario(target, **extra):
    return {
        "robot": {"preset": "four_mecanum"},
        "controller": {"type": "exponential", "gain": 2.0},
        "target": target,
        "initial_pose": {"x": 1.0, "y": 0.0, "theta_deg": 0},
        "duration": 4,
        "dt": 0.01,
        **extra,
    }


def test_a_registered_target_class_runs_from_a_scenario_dict(registered):
    sc = scenario_from_mapping(_scenario({"type": "circle", "radius": 1.0, "omega": 0.25}))
    assert sc.target == Circle(1.0, 0.25)
    res = sc.run()
    ref = omnikin.simulate(
        sc.robot, sc.controller, Circle(1.0, 0.25), (1.0, 0.0, 0.0), settings=sc.settings
    )
    np.testing.assert_array_equal(res.pose, ref.pose)
    # the closed loop tracks it: from the circle's start the error stays small (λ = 2 /s)
    assert np.max(np.linalg.norm(res.error[:, :2], axis=1)) < 0.15


def test_a_registered_target_runs_from_a_yaml_file(registered, tmp_path):
    path = tmp_path / "circle.yaml"
    path.write_text(yaml.safe_dump(_scenario({"type": "circle", "radius": 2, "heading_deg": 90})))
    sc = load_scenario(path)
    assert sc.target == Circle(2.0, 0.5, 90.0) and isinstance(sc.target.radius, float)
    pose, _ = sc.target.evaluate([0.0])
    np.testing.assert_allclose(pose[0], (2.0, 0.0, math.pi / 2), rtol=0, atol=1e-15)
    assert sc.run().t.size == 400


def test_a_function_factory_gets_its_keys_by_annotation(registered):
    t = target_from_mapping({"type": "hold", "x": 1, "y": -2}, Field("s.yaml", "target"))
    assert t.pose == (1.0, -2.0, 0.0)
    with pytest.raises(ConfigError, match=r"s\.yaml: target\.label = 3: must be a string"):
        target_from_mapping({"type": "hold", "x": 1, "y": 2, "label": 3}, Field("s.yaml", "target"))


def test_compare_and_a_study_take_a_registered_target(registered, tmp_path):
    from omnikin.paper.comparison import compare
    from omnikin.study import run_study, study_from_mapping

    sc = scenario_from_mapping(_scenario({"type": "circle", "radius": 1.0}))
    cmp = compare(sc, ["exponential", "pi"])
    assert set(cmp.results) == {"exponential", "pi"}
    assert cmp.results["exponential"].target == Circle(1.0)
    study = study_from_mapping(
        {
            "scenario": _scenario({"type": "circle", "radius": 1.0}),
            "parameters": {"controller.gain": {"grid": [1.0, 3.0]}},
        }
    )
    run = run_study(study, tmp_path / "out")
    assert run.n_failed == 0 and study.n_cases == 2


def test_an_unknown_type_lists_the_known_ones(registered):
    with pytest.raises(
        ConfigError,
        match=r"target\.type = 'sqare': must be one of: static, trajectory, paper, waypoints, "
        r"recorded, (.*, )?circle, hold",
    ):
        scenario_from_mapping(_scenario({"type": "sqare"}), "s.yaml")
    with pytest.raises(SimulationError, match=r"target type 'sqare': expected one of static, "):
        target_factory("sqare")


@pytest.mark.parametrize(
    "data, match",
    [
        ({"type": "circle"}, r"s\.yaml: target: missing required key 'radius'"),
        (
            {"type": "circle", "radius": 1, "speed": 2},
            r"target\.speed: unknown key; expected one of: heading_deg, omega, radius, type",
        ),
        ({"type": "circle", "radius": -1.0}, r"s\.yaml: target: type 'circle': radius = -1\.0"),
        (
            {"type": "circle", "radius": "big"},
            r"s\.yaml: target\.radius = a string of 3 characters: must be a number",
        ),
    ],
    ids=["missing-key", "unknown-key", "factory-refuses", "wrong-type"],
)
def test_a_registered_types_keys_are_checked(registered, data, match):
    with pytest.raises(ConfigError, match=match):
        target_from_mapping(data, Field("s.yaml", "target"))


def test_a_factory_that_makes_no_target_is_refused(registered):
    register_target("box", lambda size=1.0: (size, size))
    with pytest.raises(ConfigError, match=r"type 'box': the registered factory returned a tuple"):
        target_from_mapping({"type": "box"}, Field("s.yaml", "target"))


@pytest.mark.parametrize(
    "name, factory, kwargs, match",
    [
        ("static", Circle, {}, r"target type 'static' is already registered"),
        ("waypoints", Circle, {}, r"target type 'waypoints' is already registered"),
        ("paper", Circle, {"replace": True}, r"target type 'paper' is built in"),
        ("Circle", Circle, {}, r"target type 'Circle': must be a lower-case identifier"),
        ("ring", 3.0, {}, r"target type 'ring': factory = 3\.0: must be a class or function"),
    ],
    ids=["taken", "taken-planned", "builtin-replace", "bad-name", "not-callable"],
)
def test_bad_registrations_are_refused(name, factory, kwargs, match):
    with pytest.raises(SimulationError, match=match):
        register_target(name, factory, **kwargs)
    assert "ring" not in TARGETS and TARGETS["static"] is omnikin.StaticTarget


def test_a_users_name_is_taken_once_and_replaced_on_request(registered):
    with pytest.raises(SimulationError, match=r"target type 'circle' is already registered"):
        register_target("circle", hold)
    register_target("circle", hold, replace=True)
    assert target_factory("circle") is hold
    assert target_names()[:5] == ("static", "trajectory", "paper", "waypoints", "recorded")
    assert omnikin.register_target is register_target
