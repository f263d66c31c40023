"""The designer page in a real browser: headless Chromium (the Debian package at
/usr/bin/chromium) driven by Playwright's Python API, against ``omnikin serve`` started as a
subprocess on a free 127.0.0.1 port.

Load, change a wheel angle, see the rank warning for a degenerate layout, see the wheel speeds
change for a twist, upload robot files (a good one, a 10 MB one), download the robot, run a drive.
Screenshots go to ``$OMNIKIN_WEB_ARTEFACTS`` (default: a pytest temporary folder, printed).  The
page-ready time after the server starts and the edit → all-panels latency for a 12-wheel robot are
printed (docs/web.md quotes them); only generous bounds are asserted (a loaded 2-core machine).
"""

from __future__ import annotations

import math
import os
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import omnikin
from omnikin.files import parse_yaml
from omnikin.formats.scenario import scenario_from_mapping
from omnikin.kinematics.swerve import SwerveModule, SwerveRobot

pytestmark = pytest.mark.browser

CHROMIUM = Path("/usr/bin/chromium")
ROOT = Path(__file__).resolve().parents[1]
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

if not CHROMIUM.exists():
    pytest.skip(
        f"no browser: {CHROMIUM} is missing (apt-get install -y chromium)", allow_module_level=True
    )
sync_api = pytest.importorskip(
    "playwright.sync_api", reason="Playwright is missing (pip install playwright)"
)
pytest.importorskip("uvicorn", reason="the web extra (pip install \"omnikin[web]\") is missing")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def ring_yaml(n: int, radius: float = 0.5) -> str:
    lines = [f"name: ring-{n}", "wheels:"]
    for i in range(n):
        phi = 2 * math.pi * i / n
        lines.append(
            f"  - {{x: {radius * math.cos(phi):.6f}, y: {radius * math.sin(phi):.6f}, "
            f"alpha_deg: {math.degrees(phi) + 90:.6f}, beta_deg: 0, radius: 0.05}}"
        )
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def artefacts(tmp_path_factory):
    where = os.environ.get("OMNIKIN_WEB_ARTEFACTS")
    path = Path(where) if where else tmp_path_factory.mktemp("web-artefacts")
    path.mkdir(parents=True, exist_ok=True)
    print(f"\nweb test artefacts (screenshots): {path}")
    return path


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        try:
            yield b
        finally:
            b.close()


@pytest.fixture(scope="module")
def session(browser, artefacts):
    """The server (a fresh ``omnikin serve`` process) and one page on it; the time from starting
    the process to the page's first complete render is ``session["ready_s"]``."""
    port = free_port()
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join(
            [str(ROOT / "src")]
            + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
        ),
    }
    page = browser.new_page(viewport={"width": 1400, "height": 1500}, accept_downloads=True)
    page.goto("about:blank")  # the browser's own start-up is not the server's
    errors = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    # refusals (422, 413) are expected answers, not page errors
    page.on(
        "console",
        lambda m: (
            errors.append(m.text)
            if m.type == "error" and not m.text.startswith("Failed to load resource")
            else None
        ),
    )
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "omnikin", "serve", "--port", str(port)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        url = f"http://127.0.0.1:{port}/"
        deadline = time.monotonic() + 30
        while True:
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=0.2):
                    break
            except OSError:
                assert proc.poll() is None, proc.stderr.read().decode()
                assert time.monotonic() < deadline, "omnikin serve did not start"
                time.sleep(0.01)
        listening = time.perf_counter() - t0
        page.goto(url)
        loaded = time.perf_counter() - t0
        page.wait_for_selector("body[data-ready='1']", timeout=30_000)
        ready = time.perf_counter() - t0
        print(
            f"\npage ready {ready * 1000:.0f} ms after starting `omnikin serve` (interpreter "
            f"start and imports included), {(ready - listening) * 1000:.0f} ms after it "
            f"listens (listening at {listening * 1000:.0f} ms, page loaded at "
            f"{loaded * 1000:.0f} ms)"
        )
        yield {"page": page, "url": url, "ready_s": ready, "errors": errors, "artefacts": artefacts}
    finally:
        page.close()
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def edit(page, selector: str, value: str) -> float:
    """Set an input as a user would and wait until every panel shows the answer; returns the
    latency the page measured from the edit to the end of its rendering [ms]."""
    rev = page.evaluate(
        """([sel, v]) => { const e = document.querySelector(sel); e.value = v;
        e.dispatchEvent(new Event('input', {bubbles: true})); return window.omnikinPage.rev; }""",
        [selector, value],
    )
    page.wait_for_function("rev => Number(document.body.dataset.rev) >= rev", arg=rev)
    return page.evaluate("() => window.omnikinPage.last.ms")


def wait_for_upload_error(page, text: str) -> None:
    page.wait_for_function(
        "t => document.getElementById('err-files').textContent.includes(t)", arg=text
    )


def wheel_cell(i: int, col: str) -> str:
    return f"#wheels tbody tr:nth-child({i + 1}) input[data-col={col}]"


def g_table(page) -> np.ndarray:
    rows = page.eval_on_selector_all(
        "#gtable tbody tr",
        "rs => rs.map(r => [...r.cells].slice(1).map(c => Number(c.textContent)))",
    )
    return np.array(rows)


def test_page_is_ready_quickly_and_shows_the_library_numbers(session):
    page = session["page"]
    assert session["ready_s"] < 15.0  # generous; the measured number goes in the docs
    assert page.locator("#status").inner_text().startswith("rank G = 3: omnidirectional")
    robot = omnikin.presets.four_mecanum()
    np.testing.assert_allclose(g_table(page), robot.inverse_jacobian(0.0), atol=5e-5)
    assert page.locator("#wheels tbody tr").count() == 4
    assert page.locator("#feasible polygon.region").count() == 1
    page.screenshot(path=str(session["artefacts"] / "01-loaded.png"), full_page=True)
    assert session["errors"] == []


def test_changing_a_wheel_angle_updates_g(session):
    page = session["page"]
    before = g_table(page)
    edit(page, wheel_cell(0, "alpha_deg"), "30")
    after = g_table(page)
    robot = omnikin.robot_from_mapping(page.evaluate("() => robotData()"))
    assert robot.wheels[0].alpha_deg == pytest.approx(30.0)
    np.testing.assert_allclose(after, robot.inverse_jacobian(0.0), atol=5e-5)
    assert not np.allclose(before[0], after[0])
    edit(page, wheel_cell(0, "alpha_deg"), "0")


def test_dragging_a_wheel_moves_it(session):
    page = session["page"]
    x0, y0 = (float(page.input_value(wheel_cell(0, c))) for c in ("x", "y"))
    box = page.locator("#view g.wheel[data-wheel='0'] polygon").bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(cx, cy)
    page.mouse.down()
    page.mouse.move(cx + 30, cy - 20, steps=5)  # right and up on screen: +x, +y
    page.mouse.up()
    page.wait_for_function("() => !window.omnikinPage.inFlight && !window.omnikinPage.pending")
    x1, y1 = (float(page.input_value(wheel_cell(0, c))) for c in ("x", "y"))
    assert x1 > x0 and y1 > y0
    robot = omnikin.robot_from_mapping(page.evaluate("() => robotData()"))
    np.testing.assert_allclose(g_table(page), robot.inverse_jacobian(0.0), atol=5e-5)
    page.fill(wheel_cell(0, "x"), str(x0))
    edit(page, wheel_cell(0, "y"), str(y0))


def test_degenerate_layout_shows_the_rank_warning(session):
    page = session["page"]
    page.select_option("#preset", "preset:three_omni")
    page.wait_for_function(
        "() => document.querySelectorAll('#wheels tbody tr').length === 3 && "
        "!window.omnikinPage.inFlight && !window.omnikinPage.pending"
    )
    for i in range(3):  # every wheel drives along x: nothing senses y
        edit(page, wheel_cell(i, "alpha_deg"), "0")
    status = page.locator("#status").inner_text()
    assert "rank G = 2 < 3: NOT omnidirectional" in status
    lost = page.locator("#lost")
    assert lost.is_visible() and "cannot translate along the body direction" in lost.inner_text()
    assert "not omnidirectional" in page.locator("#err-robot").inner_text()
    assert page.locator("#wheels tbody tr.bad").count() == 3
    page.screenshot(path=str(session["artefacts"] / "02-degenerate.png"), full_page=True)
    edit(page, wheel_cell(0, "alpha_deg"), "150")
    edit(page, wheel_cell(1, "alpha_deg"), "-90")
    edit(page, wheel_cell(2, "alpha_deg"), "30")
    assert page.locator("#status").inner_text().startswith("rank G = 3")
    assert page.locator("#lost").is_hidden()


def test_a_bad_value_is_shown_beside_its_field(session):
    page = session["page"]
    edit(page, wheel_cell(1, "radius"), "-0.05")
    assert page.locator(wheel_cell(1, "radius") + ".bad").count() == 1
    row_error = page.locator("#wheels tbody tr:nth-child(2) .row-err").inner_text()
    assert row_error == "page: wheels[1].radius = -0.05: must be > 0"
    edit(page, wheel_cell(1, "radius"), "NaN")
    assert (
        "wheels[1].radius = a string of 3 characters: must be a number"
        in page.locator("#wheels tbody tr:nth-child(2) .row-err").inner_text()
    )
    edit(page, wheel_cell(1, "radius"), "0.05")
    assert page.locator("#wheels .bad").count() == 0


def test_a_twist_changes_the_wheel_speeds(session):
    page = session["page"]
    edit(page, "#vx", "0")
    edit(page, "#omega", "0")
    edit(page, "#vy", "1")
    shown = [float(t.split()[0]) for t in page.locator(".bar-value").all_inner_texts()]
    robot = omnikin.robot_from_mapping(page.evaluate("() => robotData()"))
    np.testing.assert_allclose(shown, robot.body_wheel_speeds([0.0, 1.0, 0.0]), atol=1e-3)
    edit(page, "#vy", "-2")
    again = [float(t.split()[0]) for t in page.locator(".bar-value").all_inner_texts()]
    np.testing.assert_allclose(again, robot.body_wheel_speeds([0.0, -2.0, 0.0]), atol=1e-3)
    edit(page, "#limit", "20")
    assert page.locator(".bar.over").count() > 0
    assert "exceeds the limit" in page.locator("#bars-note").inner_text()
    page.screenshot(path=str(session["artefacts"] / "03-twist.png"), full_page=True)
    edit(page, "#limit", "60")
    edit(page, "#vy", "0")


def test_the_feasible_plot_sets_the_twist(session):
    page = session["page"]
    edit(page, "#omega", "0")
    box = page.locator("#feasible").bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.click(cx + box["width"] / 5, cy - box["height"] / 8)  # right of, above the origin
    page.wait_for_function("() => !window.omnikinPage.inFlight && !window.omnikinPage.pending")
    vx, vy = float(page.input_value("#vx")), float(page.input_value("#vy"))
    assert vx > 0 and vy > 0
    shown = [float(t.split()[0]) for t in page.locator(".bar-value").all_inner_texts()]
    robot = omnikin.robot_from_mapping(page.evaluate("() => robotData()"))
    np.testing.assert_allclose(shown, robot.body_wheel_speeds([vx, vy, 0.0]), atol=1e-3)
    edit(page, "#vx", "0")
    edit(page, "#vy", "0")


def test_upload_robot_files(session, tmp_path):
    page = session["page"]
    n = page.evaluate("() => Number(document.body.dataset.uploaded || 0)")
    page.set_input_files("#upload", str(ROOT / "examples/robots/mixed_hybrid.yaml"))
    page.wait_for_function("n => Number(document.body.dataset.uploaded || 0) > n", arg=n)
    page.wait_for_function("() => !window.omnikinPage.inFlight && !window.omnikinPage.pending")
    assert page.input_value("#robot-name") == "hybrid-mecanum-omni"
    assert page.locator("#wheels tbody tr").count() == 4
    assert page.input_value(wheel_cell(1, "radius")) == "0.04"
    assert page.locator("#status").inner_text().startswith("rank G = 3")
    # 10 MB: refused with the file limit the server gives (it checks again), the page keeps
    # the design
    page.set_input_files(
        "#upload",
        files=[{"name": "huge.yaml", "mimeType": "text/yaml", "buffer": b"a" * 10_000_000}],
    )
    page.wait_for_function("() => document.getElementById('err-files').textContent.length > 0")
    assert page.locator("#err-files").inner_text() == (
        "upload: file is 10000000 bytes; the limit is 1000000 bytes"
    )
    page.set_input_files(
        "#upload",
        files=[{"name": "bomb.yaml", "mimeType": "text/yaml", "buffer": b"a: &a [1]\nb: *a\n"}],
    )
    wait_for_upload_error(page, "alias")
    thousand = "wheels:\n" + "".join(
        f"  - {{x: {i}, y: 0, alpha_deg: 90, beta_deg: 0, radius: 0.05}}\n" for i in range(1000)
    )
    page.set_input_files(
        "#upload",
        files=[{"name": "many.yaml", "mimeType": "text/yaml", "buffer": thousand.encode()}],
    )
    wait_for_upload_error(page, "1000")
    assert page.locator("#err-files").inner_text() == (
        "upload: wheels: has 1000 entries; at most 64 are accepted"
    )
    assert page.locator("#wheels tbody tr").count() == 4
    assert page.locator("#status").inner_text().startswith("rank G = 3")  # still serving


def test_add_and_remove_wheels(session):
    page = session["page"]
    page.click("#add-wheel")  # a new wheel at the origin, driving along y
    page.wait_for_function("() => !window.omnikinPage.inFlight && !window.omnikinPage.pending")
    assert page.locator("#wheels tbody tr").count() == 5
    assert page.locator("#gtable tbody tr").count() == 5
    assert page.locator("#view g.wheel").count() == 5
    page.click("#wheels tbody tr:nth-child(5) .remove")
    page.wait_for_function("() => !window.omnikinPage.inFlight && !window.omnikinPage.pending")
    assert page.locator("#gtable tbody tr").count() == 4


def test_download_the_robot_file(session, tmp_path):
    page = session["page"]
    with page.expect_download() as info:
        page.click("#download-robot")
    path = tmp_path / "robot.yaml"
    info.value.save_as(path)
    shown = page.evaluate("() => robotData()")
    assert omnikin.load_robot(path) == omnikin.robot_from_mapping(shown)
    assert parse_yaml(path.read_text())["name"] == "hybrid-mecanum-omni"


def test_run_a_drive(session):
    page = session["page"]
    page.select_option("#ctl-type", "pi")
    page.select_option("#tgt-type", "trajectory")
    done = page.evaluate("() => Number(document.body.dataset.driveDone || 0)")
    page.click("#run")
    page.wait_for_function(
        "n => Number(document.body.dataset.driveDone || 0) > n", arg=done, timeout=30_000
    )
    metrics = page.locator("#drive-metrics").inner_text()
    assert metrics.startswith("1200 steps, 4 wheels")
    assert page.locator("#drive polyline.path").count() == 1
    page.screenshot(path=str(session["artefacts"] / "04-drive.png"), full_page=True)
    # a cost over the bound is refused beside its field, before running
    page.fill("#dt", "0.0001")
    page.click("#run")
    page.wait_for_function("() => document.getElementById('dt').classList.contains('bad')")
    assert "at most 20000" in page.locator("[data-error-for=dt]").inner_text()
    page.fill("#dt", "0.01")  # editing the field clears its error
    assert page.locator("[data-error-for=dt]").inner_text() == ""
    assert page.locator("#dt.bad").count() == 0


def test_drive_a_recorded_path_uploaded_as_its_contents(session, tmp_path):
    """The page sends the CSV's contents (the server reads no file the page names); the drive's
    reference is the recorded path."""
    page = session["page"]
    t = np.linspace(0.0, 4.0, 41)
    csv = "t,x,y,theta\n" + "".join(f"{a:.3f},{0.5 * a:.6f},{0.1 * a * a:.6f},0\n" for a in t)
    path = tmp_path / "lap.csv"
    path.write_text(csv)
    page.select_option("#ctl-type", "exponential")
    page.select_option("#tgt-type", "recorded")
    page.set_input_files("#tgt-csv", str(path))
    page.wait_for_function("() => window.omnikinPage.recorded !== null")
    page.fill("#duration", "4")
    done = page.evaluate("() => Number(document.body.dataset.driveDone || 0)")
    page.click("#run")
    page.wait_for_function(
        "n => Number(document.body.dataset.driveDone || 0) > n", arg=done, timeout=30_000
    )
    assert page.locator("#drive-metrics").inner_text().startswith("400 steps")
    sent = page.evaluate("() => scenarioData().target")
    assert set(sent) == {"type", "content_base64"} and "lap.csv" not in str(sent)
    page.fill("#duration", "12")
    page.select_option("#tgt-type", "static")


def test_edit_latency_for_a_12_wheel_robot(session, tmp_path, artefacts):
    page = session["page"]
    path = tmp_path / "ring12.yaml"
    path.write_text(ring_yaml(12))
    n = page.evaluate("() => Number(document.body.dataset.uploaded || 0)")
    page.set_input_files("#upload", str(path))
    page.wait_for_function("n => Number(document.body.dataset.uploaded || 0) > n", arg=n)
    page.wait_for_function("() => !window.omnikinPage.inFlight && !window.omnikinPage.pending")
    assert page.locator("#wheels tbody tr").count() == 12
    times = []
    for k in range(20):
        times.append(edit(page, wheel_cell(k % 12, "radius"), f"{0.05 + 0.001 * (k % 3):.3f}"))
    assert page.locator("#gtable tbody tr").count() == 12
    assert page.locator(".bar-row").count() == 12
    median, worst = statistics.median(times), max(times)
    print(
        f"\nedit -> all panels updated, 12 wheels: median {median:.1f} ms, "
        f"max {worst:.1f} ms over {len(times)} edits"
    )
    page.screenshot(path=str(artefacts / "05-twelve-wheels.png"), full_page=True)
    assert median < 1000.0  # generous; the target (150 ms) is in docs/web.md
    assert session["errors"] == []


# ------------------------------------------------------------------ issues 24 and 27 (item 13)
# Every form control of the page, generated ones included, must have an accessible name: a
# <label> around it or pointing at it, an aria-label or aria-labelledby, or (buttons) its text.
UNNAMED = """() => [...document.querySelectorAll('input, select, textarea, button')]
  .filter(e => !(e.labels && e.labels.length) && !(e.getAttribute('aria-label') || '').trim()
               && !e.getAttribute('aria-labelledby')
               && !(e.tagName === 'BUTTON' && e.textContent.trim().length > 1))
  .map(e => e.outerHTML.slice(0, 80))"""


def test_every_input_has_an_accessible_name(session):
    page = session["page"]
    assert page.evaluate(UNNAMED) == []
    # the wheel table's inputs are named by wheel number and column, as a screen reader says them
    for i, (col, name) in enumerate(
        [("x", "x [m]"), ("y", "y [m]"), ("alpha_deg", "α [deg]"), ("beta_deg", "β [deg]")]
    ):
        box = page.get_by_role("textbox", name=f"wheel {i + 1} {name}", exact=True)
        assert box.count() == 1
        assert box.get_attribute("data-field") == f"wheels[{i}].{col}"
    assert page.get_by_role("button", name="remove wheel 3", exact=True).count() == 1
    # added and removed rows are renamed with their numbers
    n = page.locator("#wheels tbody tr").count()
    page.click("#add-wheel")
    new = page.get_by_role("textbox", name=f"wheel {n + 1} r [m]", exact=True)
    assert new.count() == 1 and new.input_value() == "0.05"
    first_y = page.locator(wheel_cell(1, "y")).input_value()
    page.get_by_role("button", name="remove wheel 1", exact=True).click()
    assert page.get_by_role("textbox", name="wheel 1 y [m]", exact=True).input_value() == first_y
    assert page.get_by_role("textbox", name=f"wheel {n} r [m]", exact=True).count() == 1
    assert page.evaluate(UNNAMED) == []
    page.select_option("#preset", "preset:four_mecanum")
    page.wait_for_function("() => !window.omnikinPage.inFlight && !window.omnikinPage.pending")
    assert page.locator("#wheels tbody tr").count() == 4


@pytest.mark.parametrize("width", [1280, 800, 1400, 1920])
def test_no_panel_scrolls_sideways(session, width):
    """The 8-direction table scrolled sideways in a 420-px column (1300–1400 px and 1920 px wide
    windows): it is now two blocks of four directions, and the panels are at least 460 px."""
    page = session["page"]
    page.set_viewport_size({"width": width, "height": 1500})
    try:
        page.wait_for_function("w => window.innerWidth === w", arg=width)
        wide = page.evaluate(
            """() => [...document.querySelectorAll('html, body, main, section, table, #feasible-table')]
              .filter(e => e.scrollWidth > e.clientWidth)
              .map(e => `${e.id || e.className || e.tagName}: ${e.scrollWidth} > ${e.clientWidth}`)"""
        )
        assert wide == []
        assert page.locator("#feasible-table table.dirs td").count() == 16  # 8 × (angle, speed)
        page.screenshot(path=str(session["artefacts"] / f"06-width-{width}.png"), full_page=True)
    finally:
        page.set_viewport_size({"width": 1400, "height": 1500})


def test_the_drive_canvas_has_axes_in_metres_and_a_scale_bar(session):
    page = session["page"]
    page.select_option("#ctl-type", "exponential")
    page.select_option("#tgt-type", "static")
    for sel, v in (("#tgt-x", "2"), ("#tgt-y", "1"), ("#duration", "12"), ("#dt", "0.01")):
        page.fill(sel, v)
    done = page.evaluate("() => Number(document.body.dataset.driveDone || 0)")
    page.click("#run")
    page.wait_for_function(
        "n => Number(document.body.dataset.driveDone || 0) > n", arg=done, timeout=30_000
    )
    axes = page.locator("#drive g.axes")
    assert axes.count() == 1
    step = float(axes.get_attribute("data-step"))
    mantissa = step / 10 ** math.floor(math.log10(step))
    assert min(abs(mantissa - m) for m in (1, 2, 5, 10)) < 1e-9
    ticks = {}
    for kind, coord, sign in (("x", "x", 1.0), ("y", "y", -1.0)):
        rows = page.eval_on_selector_all(
            f"#drive text.tick.{kind}",
            "ts => ts.map(t => [t.textContent, Number(t.getAttribute(arg)), t.dataset.value])".replace(
                "arg", repr(coord)
            ),
        )
        values = np.array([float(text) for text, _, _ in rows])
        # each label is the world coordinate [m] of the place it stands at (SVG y is −y)
        np.testing.assert_allclose([sign * pos for _, pos, _ in rows], values, atol=1e-9)
        assert [text for text, _, v in rows] == [v for _, _, v in rows]
        np.testing.assert_allclose(np.diff(values), step, rtol=1e-9)
        ticks[kind] = values
    # the run from (0, 0) to (2, 1) lies inside the labelled range
    assert ticks["x"].min() <= 0.0 and ticks["x"].max() >= 2.0
    assert ticks["y"].min() <= 0.0 and ticks["y"].max() >= 1.0 - step
    end = page.eval_on_selector("#drive polyline.path", "p => p.getAttribute('points')")
    x_end, y_end = (float(v) for v in end.split()[-1].split(","))
    assert abs(x_end - 2.0) < 0.01 and abs(-y_end - 1.0) < 0.01
    # the scale bar is one tick long and says so
    bar = page.locator("#drive g.scalebar")
    assert float(bar.get_attribute("data-length")) == step
    x1, x2 = page.eval_on_selector(
        "#drive g.scalebar line.bar",
        "l => [Number(l.getAttribute('x1')), Number(l.getAttribute('x2'))]",
    )
    assert x2 - x1 == pytest.approx(step, rel=1e-12)
    assert bar.locator("text").text_content() == f"{ticks['x'][1] - ticks['x'][0]:g} m"
    titles = page.eval_on_selector_all("#drive text.axis-title", "ts => ts.map(t => t.textContent)")
    assert titles == ["x [m]", "y [m]"]
    page.locator("#panel-drive").screenshot(path=str(session["artefacts"] / "07-drive-axes.png"))
    assert session["errors"] == []


def test_a_swerve_robot_file_is_shown_with_its_module_states_and_limits(session):
    """Issue 22 item 5: the shipped swerve robots, read-only, for the twist of the sliders."""
    page = session["page"]
    options = page.eval_on_selector_all("#swerve-preset option", "os => os.map(o => o.value)")
    assert options == [
        "",
        "swerve:swerve_six_long",
        "swerve:swerve_square",
        "swerve:swerve_three",
    ]
    n = page.evaluate("() => Number(document.body.dataset.swerve || 0)")
    page.select_option("#swerve-preset", "swerve:swerve_square")
    page.wait_for_function("n => Number(document.body.dataset.swerve || 0) > n", arg=n)
    robot = omnikin.load_robot(
        omnikin.data.example_path("robots") / "swerve_square.yaml", swerve=True
    )
    twist = [float(page.input_value(f"#{k}")) for k in ("vx", "vy", "omega")]
    states = robot.module_states(np.array(twist))
    rows = page.eval_on_selector_all(
        "#swerve-modules tbody tr", "rs => rs.map(r => [...r.cells].map(c => c.textContent))"
    )
    assert [r[0] for r in rows] == ["M1", "M2", "M3", "M4"]
    np.testing.assert_allclose([float(r[5]) for r in rows], states.speeds, atol=5e-4)
    np.testing.assert_allclose([float(r[6]) for r in rows], states.angles_deg, atol=0.05)
    rates = page.eval_on_selector_all(
        "#swerve-modules tbody input[data-col=steering_rate_limit]", "es => es.map(e => e.value)"
    )
    assert rates == ["12"] * 4  # steering rate limits from the file
    # a new twist from the sliders updates the panel
    n = page.evaluate("() => Number(document.body.dataset.swerve || 0)")
    edit(page, "#vy", "1")
    page.wait_for_function("n => Number(document.body.dataset.swerve || 0) > n", arg=n)
    angles = page.eval_on_selector_all(
        "#swerve-modules tbody tr", "rs => rs.map(r => Number(r.cells[6].textContent))"
    )
    expected = robot.module_states(np.array([twist[0], 1.0, twist[2]])).angles_deg
    np.testing.assert_allclose(angles, expected, atol=0.05)
    limit = float(page.input_value("#limit"))
    top = page.locator("#swerve-limits p").inner_text()
    assert f"top spin {limit * 0.0508 / math.hypot(0.29, 0.29):.3f} rad/s" in top
    edit(page, "#vy", "0")
    page.locator("#panel-swerve").screenshot(path=str(session["artefacts"] / "08-swerve.png"))
    assert page.evaluate(UNNAMED) == []
    assert session["errors"] == []


def swerve_answer(page, action) -> None:
    """Do ``action()`` and wait until the swerve panel has drawn the server's answer."""
    n = page.evaluate("() => Number(document.body.dataset.swerve || 0)")
    action()
    page.wait_for_function("n => Number(document.body.dataset.swerve || 0) > n", arg=n)


def swerve_cell(i: int, col: str) -> str:
    return f"#swerve-modules tbody tr:nth-child({i}) input[data-col={col}]"


def swerve_set(page, selector: str, value: str) -> None:
    swerve_answer(
        page,
        lambda: page.evaluate(
            """([sel, v]) => { const e = document.querySelector(sel); e.value = v;
            e.dispatchEvent(new Event('input', {bubbles: true})); }""",
            [selector, value],
        ),
    )


def shown_states(page):
    rows = page.eval_on_selector_all(
        "#swerve-modules tbody tr",
        "rs => rs.map(r => [r.querySelector('.spin').textContent, "
        "r.querySelector('.angle').textContent])",
    )
    return np.array([[float(a), float(b)] for a, b in rows])


def test_the_swerve_robot_is_edited_and_downloaded(session, tmp_path):
    """Issue 22 item 5: move, remove and add modules, a bad value named on its field, the robot
    file of what the panel shows, and a swerve robot file uploaded into the panel."""
    page = session["page"]
    swerve_answer(page, lambda: page.select_option("#swerve-preset", "swerve:swerve_square"))
    twist = np.array([float(page.input_value(f"#{k}")) for k in ("vx", "vy", "omega")])
    swerve_answer(page, lambda: edit(page, "#omega", "1.5"))
    twist[2] = 1.5
    # move module 1 forward: its state is the library's for the edited robot
    swerve_set(page, swerve_cell(1, "x"), "0.45")
    pos = [(0.45, 0.29), (0.29, -0.29), (-0.29, 0.29), (-0.29, -0.29)]
    robot = SwerveRobot([SwerveModule(x, y, 0.0508, 12.0) for x, y in pos])
    states = robot.module_states(twist)
    np.testing.assert_allclose(shown_states(page)[:, 0], states.speeds, atol=5e-4)
    np.testing.assert_allclose(shown_states(page)[:, 1], states.angles_deg, atol=0.05)
    assert page.locator("#swerve-view g.wheel").count() == 4
    # a bad radius: one line naming the field, on the field; the panel keeps the table
    swerve_set(page, swerve_cell(2, "radius"), "0")
    assert page.locator("#err-swerve").inner_text() == (
        "page: robot.wheels[1].radius = 0: must be > 0"
    )
    assert "bad" in (page.get_attribute(swerve_cell(2, "radius"), "class") or "")
    swerve_set(page, swerve_cell(2, "radius"), "0.0508")
    assert page.locator("#err-swerve").inner_text() == ""
    # remove module 4, add one behind, without a steering limit
    swerve_answer(page, lambda: page.click("#swerve-modules tbody tr:nth-child(4) .remove"))
    assert page.locator("#swerve-modules tbody tr").count() == 3
    swerve_answer(page, lambda: page.click("#add-module"))
    swerve_set(page, swerve_cell(4, "x"), "-0.5")
    pos = [(0.45, 0.29), (0.29, -0.29), (-0.29, 0.29), (-0.5, 0.0)]
    rows = page.eval_on_selector_all(
        "#swerve-modules tbody tr", "rs => rs.map(r => r.cells[0].textContent)"
    )
    assert rows == ["M1", "M2", "M3", "M4"]
    assert page.evaluate(UNNAMED) == []
    # the robot file of what the panel shows reads back as that robot
    with page.expect_download() as info:
        page.click("#download-swerve")
    path = tmp_path / "swerve.yaml"
    info.value.save_as(path)
    back = omnikin.load_robot(path, swerve=True)
    np.testing.assert_array_equal(back.positions, np.array(pos))
    assert back.steering_rate_limits.tolist() == [12.0, 12.0, 12.0, math.inf]
    assert back.name == "swerve-square"
    spins = np.abs(back.module_states(twist).speeds)
    np.testing.assert_allclose(np.abs(shown_states(page)[:, 0]), spins, atol=5e-4)
    # a swerve robot file uploaded from the header lands in the panel
    n = page.evaluate("() => Number(document.body.dataset.uploaded || 0)")
    swerve_answer(
        page,
        lambda: page.set_input_files(
            "#upload", str(omnikin.data.example_path("robots") / "swerve_three.yaml")
        ),
    )
    page.wait_for_function("n => Number(document.body.dataset.uploaded || 0) > n", arg=n)
    assert page.locator("#swerve-modules tbody tr").count() == 3
    three = omnikin.load_robot(
        omnikin.data.example_path("robots") / "swerve_three.yaml", swerve=True
    )
    np.testing.assert_allclose(
        shown_states(page)[:, 1], three.module_states(twist).angles_deg, atol=0.05
    )
    assert page.locator("#wheels tbody tr").count() == 4  # the wheel table kept its robot
    edit(page, "#omega", "0")
    page.locator("#panel-swerve").screenshot(path=str(session["artefacts"] / "09-swerve-edit.png"))
    assert session["errors"] == []


def test_drive_the_swerve_panel_s_robot(session):
    """A drive of the swerve panel's robot (swerve_three, uploaded above): the modules turn to
    the run's module angles of each frame; the numbers are the library's run."""
    page = session["page"]
    page.select_option("#drive-robot", "swerve")
    page.select_option("#ctl-type", "exponential")
    page.select_option("#tgt-type", "static")
    page.fill("#tgt-x", "1")
    page.fill("#tgt-y", "0.5")
    page.fill("#tgt-theta", "0")
    page.fill("#duration", "6")
    done = page.evaluate("() => Number(document.body.dataset.driveDone || 0)")
    page.click("#run")
    page.wait_for_function(
        "n => Number(document.body.dataset.driveDone || 0) > n", arg=done, timeout=30_000
    )
    assert page.locator("#drive-metrics").inner_text().startswith("600 steps, 3 modules")
    angles = page.eval_on_selector_all(
        "#drive g.moving g.wheel.swerve polygon", "ps => ps.map(p => Number(p.dataset.angle))"
    )
    scenario = page.evaluate("() => scenarioData()")
    sc = scenario_from_mapping(scenario, swerve=True)
    res = sc.run()
    np.testing.assert_allclose(angles, res.module_angles[-1], rtol=0, atol=1e-12)
    page.locator("#panel-drive").screenshot(path=str(session["artefacts"] / "10-swerve-drive.png"))
    # a bad module: the drive's error is named on the swerve panel's field, not the wheel table's
    swerve_set(page, swerve_cell(2, "radius"), "0")
    page.click("#run")
    page.wait_for_function(
        "() => document.getElementById('err-drive').textContent.includes('radius')"
    )
    assert page.locator("#err-drive").inner_text() == (
        "page: robot.wheels[1].radius = 0: must be > 0"
    )
    assert "bad" in (page.get_attribute(swerve_cell(2, "radius"), "class") or "")
    assert page.locator("#wheels tbody tr.bad").count() == 0
    swerve_set(page, swerve_cell(2, "radius"), "0.05")
    page.select_option("#drive-robot", "wheels")
    for sel, v in (("#duration", "12"), ("#tgt-x", "2"), ("#tgt-y", "1"), ("#tgt-theta", "90")):
        page.fill(sel, v)
    assert session["errors"] == []
