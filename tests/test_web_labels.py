"""Issue 24: every form control of the designer page has an accessible name.  The page's own
HTML is parsed here (no browser needed); the controls the script makes (the wheel table) are
checked in a real browser by tests/test_web.py::test_every_input_has_an_accessible_name."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from importlib import resources

CONTROLS = {"input", "select", "textarea"}


class _Controls(HTMLParser):
    """Each control with whether a <label> encloses it, and the ids that labels point at."""

    def __init__(self):
        super().__init__()
        self.open_labels = 0
        self.label_for: set[str] = set()
        self.controls: list[tuple[dict, bool]] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "label":
            self.open_labels += 1
            if a.get("for"):
                self.label_for.add(a["for"])
        elif tag in CONTROLS:
            self.controls.append((a, self.open_labels > 0))

    def handle_endtag(self, tag):
        if tag == "label":
            self.open_labels -= 1


def _unnamed(html: str) -> list[str]:
    p = _Controls()
    p.feed(html)
    return [
        a.get("id", str(a))
        for a, enclosed in p.controls
        if not (
            enclosed
            or a.get("id") in p.label_for
            or (a.get("aria-label") or "").strip()
            or a.get("aria-labelledby")
        )
    ]


def test_every_control_of_the_page_has_a_label():
    html = (resources.files("omnikin.web") / "static" / "index.html").read_text()
    p = _Controls()
    p.feed(html)
    assert len(p.controls) >= 25  # the page's controls were found
    assert _unnamed(html) == []


def test_the_check_finds_an_unlabelled_control():
    html = '<label>a <input id="a"></label><label for="b">b</label><input id="b"><select id="c">'
    assert _unnamed(html) == ["c"]


def test_the_wheel_table_inputs_are_named_by_wheel_and_column():
    """The script names each wheel input as its column header says ("wheel 2 x [m]")."""
    js = (resources.files("omnikin.web") / "static" / "app.js").read_text()
    html = (resources.files("omnikin.web") / "static" / "index.html").read_text()
    names = dict(re.findall(r'(\w+): "([^"]+)"', re.search(r"COL_NAMES = \{([^}]*)\}", js)[1]))
    headers = re.findall(r'<th scope="col">([^<]+)</th>', html)[1:6]
    assert list(names.values()) == headers
    assert 'setAttribute("aria-label", `wheel ${i + 1} ${COL_NAMES[c]}`)' in js
