"""The designer page's speed (docs/web.md, Measured), as ``tests/test_web.py`` drives it: a fresh
``omnikin serve`` process, headless Chromium (Playwright) on its page.

* page ready: from starting the process (interpreter start and imports included) to the page's
  first complete render (``body[data-ready='1']``), and from the moment the server listens;
* an edit of a 12-wheel robot: 20 edits of a wheel's radius, each from the input event to every
  panel drawn (the page's own measurement, ``window.omnikinPage.last.ms``): median and slowest;
* the server's ``analyse`` alone, in this process, for rings of 12 and 64 wheels (best and
  median of 20 calls after one warm-up).

    PYTHONPATH=src python benchmarks/bench_web.py [--runs 3]

Needs /usr/bin/chromium, Playwright and the web extra.  Prints one line per run and the load
average.  Not a test: it reports numbers.
"""

from __future__ import annotations

import argparse
import math
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
ROOT = Path(__file__).resolve().parents[1]
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-sync"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _ring_yaml(n: int, radius: float = 0.5) -> str:
    lines = [f"name: ring-{n}", "wheels:"]
    for i in range(n):
        phi = 2 * math.pi * i / n
        lines.append(
            f"  - {{x: {radius * math.cos(phi):.6f}, y: {radius * math.sin(phi):.6f}, "
            f"alpha_deg: {math.degrees(phi) + 90:.6f}, beta_deg: 0, radius: 0.05}}"
        )
    return "\n".join(lines) + "\n"


def _edit(page, selector: str, value: str) -> float:
    rev = page.evaluate(
        """([sel, v]) => { const e = document.querySelector(sel); e.value = v;
        e.dispatchEvent(new Event('input', {bubbles: true})); return window.omnikinPage.rev; }""",
        [selector, value],
    )
    page.wait_for_function("rev => Number(document.body.dataset.rev) >= rev", arg=rev)
    return page.evaluate("() => window.omnikinPage.last.ms")


def one_run(browser, ring: Path) -> dict:
    port = _free_port()
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    page = browser.new_page(viewport={"width": 1400, "height": 1500})
    page.goto("about:blank")  # the browser's own start-up is not the server's
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "omnikin", "serve", "--port", str(port)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=0.2):
                    break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError("omnikin serve did not start") from None
                time.sleep(0.01)
        listening = time.perf_counter() - t0
        page.goto(f"http://127.0.0.1:{port}/")
        page.wait_for_selector("body[data-ready='1']", timeout=60_000)
        ready = time.perf_counter() - t0
        n = page.evaluate("() => Number(document.body.dataset.uploaded || 0)")
        page.set_input_files("#upload", str(ring))
        page.wait_for_function("n => Number(document.body.dataset.uploaded || 0) > n", arg=n)
        page.wait_for_function("() => !window.omnikinPage.inFlight && !window.omnikinPage.pending")
        times = [
            _edit(
                page,
                f"#wheels tbody tr:nth-child({k % 12 + 1}) input[data-col=radius]",
                f"{0.05 + 0.001 * (k % 3):.3f}",
            )
            for k in range(20)
        ]
    finally:
        page.close()
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return {
        "ready_s": ready,
        "after_listen_s": ready - listening,
        "edit_median_ms": statistics.median(times),
        "edit_max_ms": max(times),
    }


def analyse_times(n: int, calls: int = 20) -> tuple[float, float]:
    """(best, median) seconds of ``omnikin.web.api.analyse`` for a ring of ``n`` wheels."""
    from omnikin.files import parse_yaml
    from omnikin.web.api import analyse

    body = {"robot": parse_yaml(_ring_yaml(n))}
    analyse(body)
    times = []
    for _ in range(calls):
        t0 = time.perf_counter()
        analyse(body)
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    if not CHROMIUM.exists():
        print(f"no browser: {CHROMIUM} is missing")
        return 1
    from playwright.sync_api import sync_playwright

    print(f"load average at start {os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as p:
        ring = Path(tmp) / "ring12.yaml"
        ring.write_text(_ring_yaml(12), encoding="utf-8")
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        try:
            for k in range(args.runs):
                r = one_run(browser, ring)
                print(
                    f"run {k + 1}: page ready {r['ready_s']:.2f} s after starting `omnikin serve` "
                    f"({r['after_listen_s']:.2f} s after it listens); edit -> all panels, "
                    f"12 wheels: median {r['edit_median_ms']:.0f} ms, slowest "
                    f"{r['edit_max_ms']:.0f} ms over 20 edits"
                )
        finally:
            browser.close()
    for n in (12, 64):
        best, median = analyse_times(n)
        print(
            f"analyse, {n} wheels, in-process: best {best * 1e3:.1f} ms, median {median * 1e3:.1f} ms"
        )
    print(f"load average at end {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
