"""Every timing README.md and docs/*.md state comes from a benchmark: a line that says how long
omnikin's own work takes (``takes about 6 s``, ``7.4 µs per step``, ``p99 0.7 ms``) must name a
benchmark script that exists (``python benchmarks/bench_reproduce.py``) in its paragraph (the
consecutive non-blank lines around it; for a table, also the paragraph just above it).

Durations of the simulated world (``dt = 0.01 s``, ``settles in 4.88 s``, ``a 50 ms latency``),
time-outs and the bounds tests enforce (``within 5 s``, ``under 0.1 s``) are not timings of the
code and are not matched: the verbs and words below are those of a measurement of the code.
Not caught: a bare number in a table cell with no such word (``| 0.1 ms |``); such tables carry
their benchmark in the paragraph above them by convention, not by this test.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: a number or a range/list of numbers (24–33, 0.8 / 1.7 / 2.7), then a unit of time
_DURATION = (
    r"~?\s*\d[\d.,]*(?:\s*(?:–|-|to|/)\s*\d[\d.,]*)*\s*"
    r"(?:ns|µs|us|ms|s|sec|seconds?|min|minutes?|h|hours?)(?![\w/])"
)
#: a verb or word saying how long the code takes, before or after the duration
_BEFORE = (
    r"\b(?:takes?|took|taking|ran|runs? in|starts? in|finish(?:es)? in|costs?|in about|about"
    r"|(?:accepted|refused|read|written|parsed|solved|compiled) in)"
)
_AFTER = (
    r"(?:per (?:step|call|chunk|case|message|frame|command|iteration|robot)"
    r"|of CPU|(?:wall|CPU)\b(?!-clock limit)|at the median|here\b|on (?:this|the project's|a loaded|a quiet))"
)
_MEASURE = r"\b(?:median|p50|p90|p99|CPU|wall[- ]clock|wall time|step time)\b"
TIMING = re.compile(
    rf"{_BEFORE}\s+(?:about\s+)?{_DURATION}"
    rf"|{_DURATION}\s+{_AFTER}"
    rf"|{_MEASURE}[^.|;]{{0,40}}?{_DURATION}",
    re.IGNORECASE,
)
BENCHMARK = re.compile(r"benchmarks/([\w.-]+\.py)")


def _blocks(text: str) -> list[list[tuple[int, str]]]:
    """Paragraphs (consecutive non-blank lines) with their 1-based line numbers."""
    blocks, current = [], []
    for number, line in enumerate(text.splitlines(), 1):
        if line.strip():
            current.append((number, line))
        elif current:
            blocks.append(current)
            current = []
    if current:
        blocks.append(current)
    return blocks


def _lines_of(block: list[tuple[int, str]]) -> list[tuple[int, str, list[int]]]:
    """A table's rows one by one; a paragraph as one line (a sentence may wrap anywhere), with
    the offset where each of its lines starts."""
    if block[0][1].lstrip().startswith("|"):
        return [(number, line, [0]) for number, line in block]
    starts, offset = [], 0
    for _, line in block:
        starts.append(offset)
        offset += len(line.strip()) + 1
    return [(block[0][0], " ".join(line.strip() for _, line in block), starts)]


def unreferenced_timings(text: str) -> list[tuple[int, str, str]]:
    """(line number, matched timing, why) for each timing without an existing benchmark; the
    line is the one where the timing starts."""
    found = []
    blocks = _blocks(text)
    for k, block in enumerate(blocks):
        context = [line for _, line in block]
        if block[0][1].lstrip().startswith("|") and k > 0:
            context += [line for _, line in blocks[k - 1]]
        scripts = {m.group(1) for line in context for m in BENCHMARK.finditer(line)}
        missing = sorted(s for s in scripts if not (ROOT / "benchmarks" / s).is_file())
        for first, line, starts in _lines_of(block):
            for m in TIMING.finditer(line):
                number = first + sum(1 for s in starts[1:] if s <= m.start())
                if not scripts:
                    found.append((number, m.group(0), "names no benchmarks/*.py"))
                elif missing:
                    found.append((number, m.group(0), f"benchmarks/{missing[0]} does not exist"))
    return found


@pytest.mark.parametrize(
    "text",
    [
        "`omnikin reproduce` takes about 6 s.",
        "The Fig. 11 run takes about 3 s and 1.6 MB as GIF.",
        "a step creates no array: 7.4–7.7 µs per step here at a load of about 1",
        "MPC's step at the median: 0.3 ms, 0.7 ms at the 99th percentile",
        "a 27-case study ran 23.7 s on the machine",
        "`omnikin check` starts in about 0.3 s (median of fresh processes)",
        "the wall p99 was 4.9–5.6 ms",
        "a heading is accepted in\n0.67 s with 2·10⁵ nodes",
    ],
)
def test_a_timing_without_a_benchmark_is_caught(text):
    assert unreferenced_timings(text), text


@pytest.mark.parametrize(
    "text",
    [
        "`omnikin reproduce` takes about 6 s (`python benchmarks/bench_reproduce.py`).",
        "its wall time —\n9.8 s here, 24–33 s when loaded\n(`python benchmarks/bench_reproduce.py`).",
    ],
    ids=["same-line", "same-paragraph"],
)
def test_a_timing_with_its_benchmark_passes(text):
    assert unreferenced_timings(text) == []


def test_a_table_takes_the_benchmark_from_the_paragraph_above():
    text = "Measured by `python benchmarks/bench_mpc.py`:\n\n| step | p50 |\n|---|---|\n| MPC | median 0.3 ms |\n"
    assert unreferenced_timings(text) == []
    assert unreferenced_timings(text.replace("bench_mpc", "bench_nothing"))


@pytest.mark.parametrize(
    "text",
    [
        "dt = 0.01 s, 0 ≤ t < 12 s for all six experiments",
        "The model-based law settles in 4.88 s (2 % band)",
        "a 10 Hz pose fix (1 cm, 50 ms latency)",
        "no Dask scheduler answered within 5 s",
        "Each run must finish within 1 s, with nothing written.",
        "a much slower machine reaches the 20 s\nwall-clock limit first",
    ],
)
def test_durations_of_the_simulated_world_and_time_outs_are_not_timings(text):
    assert unreferenced_timings(text) == []


def test_a_benchmark_that_does_not_exist_is_caught():
    found = unreferenced_timings("It takes about 6 s (`python benchmarks/bench_gone.py`).")
    assert found and "does not exist" in found[0][2]


@pytest.mark.parametrize("page", PAGES, ids=[p.relative_to(ROOT).as_posix() for p in PAGES])
def test_every_timing_in_the_docs_names_its_benchmark(page):
    found = unreferenced_timings(page.read_text(encoding="utf-8"))
    assert not found, "\n".join(
        f"{page.name}:{number}: {timing!r} {why}" for number, timing, why in found
    )
