"""One wheel: validation, units, and its row g_i(0) of the body Jacobian (Eq.24–25)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given

from omnikin import GeometryError, OmnikinError, Wheel
from omnikin.kinematics.wheel import BETA_LIMIT_MARGIN
from strategies import BETA_MAX, reals

R = 0.05


# ----------------------------------------------------------------------------- construction
def test_from_degrees_equals_radians():
    w = Wheel.from_degrees(0.25, -0.1, alpha_deg=150, beta_deg=-45, radius=R)
    assert w == Wheel(0.25, -0.1, math.radians(150), math.radians(-45), R)
    assert w.alpha_deg == pytest.approx(150.0, abs=1e-12)
    assert w.beta_deg == pytest.approx(-45.0, abs=1e-12)


def test_fields_are_stored_as_floats():
    w = Wheel(1, 0, 0, 0, 1)
    assert all(type(getattr(w, f)) is float for f in ("x", "y", "alpha", "beta", "radius"))


def test_wheel_is_frozen():
    w = Wheel(0.0, 0.0, 0.0, 0.0, R)
    with pytest.raises(dataclasses.FrozenInstanceError):
        w.radius = 0.1


@pytest.mark.parametrize(
    "beta, kind",
    [(0.0, "omni"), (math.pi / 4, "mecanum"), (-math.pi / 4, "mecanum"), (0.1, "mecanum")],
    ids=["omni", "mecanum+45", "mecanum-45", "odd-roller"],
)
def test_kind(beta, kind):
    assert Wheel(0.0, 0.0, 0.0, beta, R).kind == kind


# ------------------------------------------------------------------------------ body row
# Body twist (v_x, v_y, ω) → wheel spin u [rad/s] for single wheels in plain physical situations.
ROW_CASES = {
    # omni wheel on the left side driving forward
    "omni-forward": (Wheel(0.0, 0.2, 0.0, 0.0, R), (1.0, 0.0, 0.0), 1.0 / R),
    "omni-strafe-slides": (Wheel(0.0, 0.2, 0.0, 0.0, R), (0.0, 1.0, 0.0), 0.0),
    # spinning CCW moves a left-side point backwards: the wheel turns backwards
    "omni-spin": (Wheel(0.0, 0.2, 0.0, 0.0, R), (0.0, 0.0, 1.0), -0.2 / R),
    # omni wheel at the front driving sideways (α = 90°): forward slides, spin drives it
    "omni-sideways-forward": (Wheel(0.3, 0.0, math.pi / 2, 0.0, R), (1.0, 0.0, 0.0), 0.0),
    "omni-sideways-strafe": (Wheel(0.3, 0.0, math.pi / 2, 0.0, R), (0.0, 1.0, 0.0), 1.0 / R),
    "omni-sideways-spin": (Wheel(0.3, 0.0, math.pi / 2, 0.0, R), (0.0, 0.0, 1.0), 0.3 / R),
    # mecanum wheel: rollers at 45° make a sideways motion turn the wheel too (Eq.19)
    "mecanum-forward": (Wheel(0.25, 0.1, 0.0, math.pi / 4, R), (1.0, 0.0, 0.0), 1.0 / R),
    "mecanum-strafe": (Wheel(0.25, 0.1, 0.0, math.pi / 4, R), (0.0, 1.0, 0.0), 1.0 / R),
    "mecanum-strafe-other-hand": (
        Wheel(0.25, 0.1, 0.0, -math.pi / 4, R),
        (0.0, 1.0, 0.0),
        -1.0 / R,
    ),
    "mecanum-spin": (Wheel(0.25, 0.1, 0.0, math.pi / 4, R), (0.0, 0.0, 1.0), (0.25 - 0.1) / R),
    "wheel-at-origin-spin": (Wheel(0.0, 0.0, 1.0, 0.3, R), (0.0, 0.0, 1.0), 0.0),
    "backwards-drive": (Wheel(0.0, 0.0, math.pi, 0.0, R), (1.0, 0.0, 0.0), -1.0 / R),
}


@pytest.mark.parametrize("wheel, twist, u", ROW_CASES.values(), ids=ROW_CASES.keys())
def test_body_row_physical_cases(wheel, twist, u):
    assert float(wheel.body_row() @ twist) == pytest.approx(u, rel=1e-12, abs=1e-12)


def _eq24_row(w: Wheel) -> np.ndarray:
    """Eq.24 at θ = 0 as the printed product of matrices (not the expanded Eq.25)."""
    ca, sa = math.cos(w.alpha), math.sin(w.alpha)
    drive = np.array([1.0, math.tan(w.beta)]) / w.radius  # Eq.22
    rot_alpha_t = np.array([[ca, sa], [-sa, ca]])  # Eq.18
    lever = np.array([[1.0, 0.0, -w.y], [0.0, 1.0, w.x]])  # Eq.8/17
    return drive @ rot_alpha_t @ lever


@given(reals(-2, 2), reals(-2, 2), reals(-10, 10), reals(-BETA_MAX, BETA_MAX), reals(0.01, 0.5))
def test_body_row_is_eq24_product(x, y, alpha, beta, radius):
    w = Wheel(x, y, alpha, beta, radius)
    expected = _eq24_row(w)
    np.testing.assert_allclose(w.body_row(), expected, rtol=0, atol=1e-12 * np.abs(expected).max())


@given(
    reals(-1, 1),
    reals(-1, 1),
    reals(-4, 4),
    reals(-BETA_MAX, BETA_MAX),
    reals(0.01, 0.5),
    reals(0.1, 10),
)
def test_body_row_scales_as_one_over_radius(x, y, alpha, beta, radius, k):
    small = Wheel(x, y, alpha, beta, radius).body_row()
    big = Wheel(x, y, alpha, beta, k * radius).body_row()
    np.testing.assert_allclose(big * k, small, rtol=1e-12, atol=1e-12 * np.abs(small).max())


def test_body_row_shape_and_dtype():
    row = Wheel(0.1, 0.2, 0.3, 0.4, R).body_row()
    assert row.shape == (3,) and row.dtype == float


# ----------------------------------------------------------------------------------- errors
HALF_PI = math.pi / 2


@pytest.mark.parametrize("radius", [0.0, -0.05, -1e-300], ids=["zero", "negative", "tiny-neg"])
def test_radius_must_be_positive(radius):
    with pytest.raises(GeometryError, match=r"radius = .*: must be > 0"):
        Wheel(0.0, 0.0, 0.0, 0.0, radius)


@pytest.mark.parametrize(
    "beta",
    [
        HALF_PI,
        -HALF_PI,
        HALF_PI - 0.5 * BETA_LIMIT_MARGIN,
        -(HALF_PI - 0.5 * BETA_LIMIT_MARGIN),
        HALF_PI - BETA_LIMIT_MARGIN,
        2.0,
        -3.0,
    ],
    ids=[
        "plus-90",
        "minus-90",
        "within-margin",
        "within-margin-neg",
        "at-margin",
        "beyond",
        "beyond-neg",
    ],
)
def test_beta_at_or_near_90_deg_is_refused(beta):
    with pytest.raises(GeometryError, match=r"beta = .*must lie strictly between -90 and 90 deg"):
        Wheel(0.0, 0.0, 0.0, beta, R)


def test_beta_from_degrees_90_is_refused():
    with pytest.raises(GeometryError, match=r"\(90 deg\): must lie strictly between"):
        Wheel.from_degrees(0.0, 0.0, alpha_deg=0.0, beta_deg=90.0, radius=R)


def test_beta_just_inside_the_margin_is_accepted():
    w = Wheel(0.0, 0.0, 0.0, HALF_PI - 2 * BETA_LIMIT_MARGIN, R)
    assert w.kind == "mecanum"


@pytest.mark.parametrize("field", ["x", "y", "alpha", "beta", "radius"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
def test_non_finite_values_are_refused(field, bad):
    args = dict(x=0.1, y=0.2, alpha=0.3, beta=0.0, radius=R)
    args[field] = bad
    with pytest.raises(GeometryError, match=rf"^{field} = .*: must be a finite number"):
        Wheel(**args)


@pytest.mark.parametrize(
    "bad",
    [True, False, "0.5", b"1", None, 1 + 2j, [0.1]],
    ids=["true", "false", "str", "bytes", "none", "complex", "list"],
)
def test_non_numbers_are_refused(bad):
    with pytest.raises(GeometryError, match=r"^radius = .*: must be a (finite )?number"):
        Wheel(0.0, 0.0, 0.0, 0.0, bad)


@pytest.mark.parametrize("name", ["alpha_deg", "beta_deg"])
def test_from_degrees_names_the_degree_field(name):
    args = dict(alpha_deg=0.0, beta_deg=0.0)
    args[name] = math.nan
    with pytest.raises(GeometryError, match=rf"^{name} = nan: must be a finite number"):
        Wheel.from_degrees(0.0, 0.0, radius=R, **args)


def test_geometry_error_is_a_value_error_and_an_omnikin_error():
    with pytest.raises(ValueError, match="radius") as info:
        Wheel(0.0, 0.0, 0.0, 0.0, -1.0)
    assert isinstance(info.value, OmnikinError)
