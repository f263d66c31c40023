"""The reproduction report from its template is byte for byte the report the f-string
``render_report`` of 8bd9477 wrote for the same numbers (fixtures in tests/data/reproduction)."""

from __future__ import annotations

import json
from pathlib import Path
from string import Template

import pytest

from omnikin.paper import reproduction
from omnikin.paper.report import _template, render_report, report_values

DATA = Path(__file__).parent / "data" / "reproduction"


def _numbers(real_robot: bool = True, unsettled: bool = False) -> dict:
    numbers = json.loads((DATA / "numbers.json").read_text(encoding="utf-8"))
    if not real_robot:
        del numbers["real_robot"]
    if unsettled:
        numbers["static"]["fig07"]["pi"]["settling_time"]["0.01"] = None
        numbers["static"]["fig08"]["model_based"]["settling_time_1cm"] = None
    return numbers


@pytest.mark.parametrize(
    ("real_robot", "unsettled", "expected"),
    [
        (True, False, "report_real_robot.md"),
        (False, False, "report.md"),
        (False, True, "report_unsettled.md"),
    ],
    ids=["with-real-robot", "without-real-robot", "never-settled"],
)
def test_report_is_byte_identical_to_the_f_string_report(real_robot, unsettled, expected):
    old = (DATA / expected).read_bytes()
    new = render_report(_numbers(real_robot, unsettled)).encode("utf-8")
    assert new == old


def test_the_never_settled_case_says_so():
    def row(text):
        return next(line for line in text.splitlines() if line.startswith("| fig08 | model-based"))

    settled = row(render_report(_numbers(real_robot=False)))
    unsettled = row(render_report(_numbers(real_robot=False, unsettled=True)))
    assert "not within 12 s" not in settled
    assert unsettled.split(" | ")[5] == "not within 12 s"


def test_reproduction_still_exports_render_report():
    assert reproduction.render_report is render_report
    assert "render_report" in reproduction.__all__


def test_template_placeholders_and_values_match_one_to_one():
    """Every placeholder has a value and every value a placeholder (no dead text either way)."""
    template = _template("report.md")
    names = {
        m.group("named") or m.group("braced")
        for m in Template.pattern.finditer(template.template)
        if m.group("named") or m.group("braced")
    }
    assert names == set(report_values(_numbers()))
    assert not any(m.group("invalid") for m in Template.pattern.finditer(template.template))


def test_a_missing_number_is_a_key_error_not_a_half_report():
    numbers = _numbers()
    del numbers["moving"]["fig11"]["model_based"]["target_heading_rate_peak"]
    with pytest.raises(KeyError, match="target_heading_rate_peak"):
        render_report(numbers)


def test_the_template_is_text_not_code():
    """Nothing from the template is evaluated: a value that looks like a placeholder or code is
    written as it is."""
    numbers = _numbers(real_robot=False)
    numbers["settings"]["wheel_radius"] = "${dt} {__import__('os')}"
    text = render_report(numbers)
    assert "Wheel radius r = ${dt} {__import__('os')} m" in text
