"""Shared test set-up: hypothesis profiles, the import path of ``tests/strategies.py``, and a count
of the hypothesis examples run.

Profiles (choose with the environment variable ``HYPOTHESIS_PROFILE``):

* ``ci`` (default) — 400 examples per property, no deadline, derandomised (the same examples on
  every run, so CI is reproducible; explore with ``fuzz``): the kinematics and simulator
  properties run well over 10⁴ examples in total and the whole suite stays within a few minutes.
  (A test with its own ``@settings(max_examples=...)`` keeps its number.)
* ``fuzz`` — 5000 examples per property, for a long local or nightly run
  (``HYPOTHESIS_PROFILE=fuzz pytest tests``).
* ``fuzz-ci`` — 1000 examples per property with a fixed seed: the second, bounded pass of
  ``.ci/run`` over the kinematics, capacity and decoupled-law properties.
* ``quick`` — 40 examples per property, for a fast edit-test loop.

At the end of a run the terminal summary prints ``hypothesis examples run: N`` (every execution of
a property's body: generation, replayed database entries and shrinking), with the share of the
kinematics and simulator properties.
"""

from __future__ import annotations

import functools
import os
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

# pytest runs with --import-mode=importlib, which does not put tests/ on sys.path; the shared
# strategies module is imported by name from the test files.
_TESTS = str(Path(__file__).resolve().parent)
if _TESTS not in sys.path:
    sys.path.insert(0, _TESTS)

settings.register_profile(
    "ci",
    max_examples=400,
    deadline=None,
    print_blob=True,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "fuzz",
    max_examples=5000,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("quick", max_examples=40, deadline=None, print_blob=True)
# CI's second pass (.ci/run): 1000 examples per property from a fixed seed (pytest
# --hypothesis-seed), so it explores beyond ``ci`` and still gives the same verdict every run.
settings.register_profile(
    "fuzz-ci",
    max_examples=1000,
    deadline=None,
    print_blob=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "ci")
settings.load_profile(PROFILE)

#: Test modules whose properties are the kinematics and simulator properties.
KINEMATICS_AND_SIMULATOR = frozenset(
    {
        "test_robot",
        "test_wheel",
        "test_presets",
        "test_geometry",
        "test_conventions",
        "test_odometry",
        "test_control",
        "test_simulation",
        "test_targets",
        "test_metrics",
    }
)

_EXAMPLES: dict[str, int] = {}


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    """Count the executions of a hypothesis test's body (``hypothesis.inner_test`` is the
    documented hook for wrapping it)."""
    fn = getattr(item, "obj", None)
    handle = getattr(fn, "hypothesis", None)
    if handle is None or not getattr(fn, "is_hypothesis_test", False):
        yield
        return
    inner = handle.inner_test
    key = item.nodeid

    @functools.wraps(inner)
    def counted(*args, **kwargs):
        _EXAMPLES[key] = _EXAMPLES.get(key, 0) + 1
        return inner(*args, **kwargs)

    handle.inner_test = counted
    try:
        yield
    finally:
        handle.inner_test = inner


def pytest_terminal_summary(terminalreporter):
    if not _EXAMPLES:
        return
    total = sum(_EXAMPLES.values())
    ours = sum(
        n
        for key, n in _EXAMPLES.items()
        if Path(key.split("::", 1)[0]).stem in KINEMATICS_AND_SIMULATOR
    )
    terminalreporter.write_line(
        f"hypothesis examples run: {total} in {len(_EXAMPLES)} property tests "
        f"(kinematics and simulator: {ours}; profile {PROFILE!r})"
    )
