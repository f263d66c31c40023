"""Shared test set-up: hypothesis profiles and the import path of ``tests/strategies.py``.

Profiles (choose with the environment variable ``HYPOTHESIS_PROFILE``):

* ``ci`` (default) — few examples, no deadline: the whole suite stays fast.
* ``fuzz`` — many more examples for a long local or nightly run
  (``HYPOTHESIS_PROFILE=fuzz pytest tests``).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from hypothesis import HealthCheck, settings

# pytest runs with --import-mode=importlib, which does not put tests/ on sys.path; the shared
# strategies module is imported by name from the test files.
_TESTS = str(Path(__file__).resolve().parent)
if _TESTS not in sys.path:
    sys.path.insert(0, _TESTS)

settings.register_profile("ci", max_examples=40, deadline=None, print_blob=True)
settings.register_profile("fuzz", max_examples=2000, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
