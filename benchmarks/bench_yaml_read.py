"""Big YAML lists (docs/hardening.md, Time and memory): PyYAML's pure-Python safe loader
(``yaml.SafeLoader``, what a plain ``yaml.safe_load`` falls back to without libyaml) against
omnikin's strict reader (``omnikin.files.parse_yaml``, which stops after ``files.MAX_NODES``
values), on a flow list of 100 000 entries and on a 1 MB list of 500 000 (the pure-Python
loader on the 500 000 only with ``--full``: about a minute per run on a loaded machine).
Seconds (best of ``REPEATS``) and peak traced memory of one more run.  Prints a table with the
load.

    PYTHONPATH=src python benchmarks/bench_yaml_read.py [--full]

Not a test: it reports numbers.
"""

from __future__ import annotations

import os
import sys
import time
import tracemalloc

import yaml

from omnikin.errors import ConfigError
from omnikin.files import parse_yaml

REPEATS = 2


def _flow_list(n: int) -> str:
    return "wheels: [" + ",".join(["0"] * n) + "]\n"


def _pure_python(text: str):
    return yaml.load(text, Loader=yaml.SafeLoader)


def _omnikin(text: str):
    try:
        return parse_yaml(text, "big.yaml")
    except ConfigError as exc:
        return exc


def _measure(fn, text: str) -> tuple[float, float]:
    best = min(_timed(fn, text) for _ in range(REPEATS))
    tracemalloc.start()
    fn(text)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return best, peak


def _timed(fn, text: str) -> float:
    t0 = time.perf_counter()
    fn(text)
    return time.perf_counter() - t0


def main() -> int:
    full = "--full" in sys.argv[1:]
    print(f"load average at start {os.getloadavg()[0]:.1f}", flush=True)
    print(f"{'input':<32} {'reader':<30} {'seconds':>8} {'peak MB':>8}", flush=True)
    for n in (100_000, 500_000):
        text = _flow_list(n)
        for label, fn in (
            ("yaml.SafeLoader (pure Python)", _pure_python),
            ("omnikin parse_yaml", _omnikin),
        ):
            if fn is _pure_python and n > 100_000 and not full:
                continue
            sec, peak = _measure(fn, text)
            what = f"flow list of {n} ({len(text) / 1e6:.1f} MB)"
            print(f"{what:<32} {label:<30} {sec:8.2f} {peak / 1e6:8.1f}", flush=True)
    print(f"load average at end {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
