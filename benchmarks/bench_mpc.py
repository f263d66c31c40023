"""MPC step time: its distribution (median, p90, p99, max; wall clock and the thread's CPU time),
OSQP iterations, flags and tracking on the Fig. 11 figure-8 (four mecanum, horizon 20,
200 rad/s, 3000 rad/s²), for the default MPCController and alternatives, run interleaved in
rounds on one machine; then the Fig. 11 wheel-limit sweep 150…350 rad/s.  Writes
``benchmarks/results/mpc.json``.

    PYTHONPATH=src python benchmarks/bench_mpc.py [--rounds 5] [--before REV] [--real] [--quick]

``--before REV`` adds the MPC of a git revision (``src/omnikin/control/mpc.py`` at REV, e.g. the
commit before a change) as one more configuration, measured in the same rounds.  ``--real``
adds the moving Sec V targets at a real robot's limits, where every step is hopeless.

The wall time of a step includes the time the process waited for a core; the CPU time does not.
On a shared machine the wall-clock tail (p99, max) is set by the other processes' load; the CPU
tail is the controller's own.  Not a test: it reports numbers (docs/real-robot.md quotes them).
"""

from __future__ import annotations

import argparse
import gc
import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from omnikin.control.mpc import MPCController
from omnikin.files import json_safe, write_json
from omnikin.paper.real_robot import SEC_V_SCENARIOS, RealLimits, limit_sweep
from omnikin.formats.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
SCENARIO = ROOT / "examples/scenarios/fig11_four_mecanum_eight_model.yaml"
SWEEP = (150.0, 200.0, 250.0, 300.0, 350.0)
TRANSIENT = 2.0

#: The configurations measured besides ``--before``: name → controller.
CONFIGS = {
    "default": MPCController(),
    "cold start": MPCController(warm_start=False),
    "time limit 4 ms": MPCController(time_limit=0.004),
    "tolerance 1e-3": MPCController(tolerance=1e-3),
    "tolerance 1e-5": MPCController(tolerance=1e-5),
}


class Timed:
    """``inner`` with each step's wall and thread CPU time, OSQP iterations and whether a garbage
    collection ran during it."""

    def __init__(self, inner):
        self.inner = inner
        self.wrap_heading = bool(getattr(inner, "wrap_heading", True))
        self.wall, self.cpu, self.iters, self.gc = [], [], [], []
        self._collections = 0

    def _count(self, phase, info):
        if phase == "start":
            self._collections += 1

    def start(self, robot, dt):
        return self.inner.start(robot, dt)

    def step(self, s, state):
        before, seen = state.iterations, self._collections
        gc.callbacks.append(self._count)
        try:
            c0, w0 = time.thread_time(), time.perf_counter()
            out = self.inner.step(s, state)
            w1, c1 = time.perf_counter(), time.thread_time()
        finally:
            gc.callbacks.remove(self._count)
        self.wall.append(w1 - w0)
        self.cpu.append(c1 - c0)
        self.iters.append(state.iterations - before)
        self.gc.append(self._collections > seen)
        return out


def module_at(rev: str):
    """``omnikin.control.mpc`` as it was at git revision ``rev`` (a separate module object,
    imported from a temporary copy of the file as ``omnikin.control.mpc_at_<rev>``)."""
    src = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{rev}:src/omnikin/control/mpc.py"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    name = f"omnikin.control.mpc_at_{rev.replace('-', '_').replace('.', '_')}"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "mpc.py"
        path.write_text(src, encoding="utf-8")
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod  # dataclasses look their module up there
        spec.loader.exec_module(mod)
    return mod


def run_once(scenario, controller) -> dict:
    timed = Timed(controller)
    res = replace(scenario, controller=timed).run()
    t, e = res.t, res.error
    after = t >= TRANSIENT - 1e-12
    u = res.wheel_speeds
    du = np.abs(np.diff(np.vstack([np.zeros((1, u.shape[1])), u]), axis=0))
    flags = np.bincount(res.controller_flags, minlength=4)
    return {
        "wall": np.array(timed.wall),
        "cpu": np.array(timed.cpu),
        "iterations": np.array(timed.iters),
        "gc": np.array(timed.gc),
        "rms_position_error": float(np.sqrt(np.mean(e[after, 0] ** 2 + e[after, 1] ** 2))),
        "rms_heading_error": float(np.sqrt(np.mean(e[after, 2] ** 2))),
        "flags": {str(k): int(v) for k, v in enumerate(flags[:4])},
        "speed_limit_excess": max(0.0, float(np.abs(u).max()) / scenario.wheel_speed_limit - 1.0),
        "acceleration_limit_excess": max(
            0.0, float(du.max()) / (scenario.wheel_acceleration_limit * res.dt) - 1.0
        ),
    }


def dist(x) -> dict:
    x = np.asarray(x, dtype=float)
    return {
        "median": float(np.median(x)),
        "p90": float(np.percentile(x, 90)),
        "p99": float(np.percentile(x, 99)),
        "max": float(x.max()),
    }


def summary(runs: list) -> dict:
    """Per round and pooled over the rounds."""
    keys = ("median", "p90", "p99", "max")
    per = [{"wall": dist(r["wall"]), "cpu": dist(r["cpu"])} for r in runs]
    out = {"rounds": len(runs)}
    for clock in ("wall", "cpu"):
        out[clock] = {
            "pooled": dist(np.concatenate([r[clock] for r in runs])),
            "spread": {
                k: [min(p[clock][k] for p in per), max(p[clock][k] for p in per)] for k in keys
            },
        }
    last = runs[-1]
    it = last["iterations"]
    out.update(
        {
            "iterations": {
                "median": float(np.median(it)),
                "p99": float(np.percentile(it, 99)),
                "max": int(it.max()),
                "mean": float(it.mean()),
            },
            "steps_with_gc": int(sum(int(r["gc"].sum()) for r in runs)),
            "slowest_wall_steps_had_gc": int(
                sum(int(r["gc"][np.argsort(r["wall"])[-12:]].sum()) for r in runs)
            ),
            **{k: last[k] for k in ("rms_position_error", "rms_heading_error", "flags")},
            "speed_limit_excess": max(r["speed_limit_excess"] for r in runs),
            "acceleration_limit_excess": max(r["acceleration_limit_excess"] for r in runs),
        }
    )
    return out


def real_robot(configs) -> dict:
    """The moving Sec V targets (Fig. 10–12) at a real robot's limits: every step hopeless."""
    limits, out = RealLimits(), {}
    names = ["default", "time limit 4 ms"] + [k for k in configs if k.startswith("before")]
    print("\nSec V moving targets at a real robot's limits (one run each)")
    for stem in SEC_V_SCENARIOS[3:]:
        sc = load_scenario(ROOT / "examples" / "scenarios" / f"{stem}.yaml")
        sc = replace(
            sc,
            wheel_speed_limit=limits.wheel_speed_limit,
            wheel_acceleration_limit=limits.wheel_acceleration_limit(sc.robot),
        )
        out[stem] = {}
        for name in names:
            r = run_once(sc, configs.get(name) or CONFIGS[name])
            s = {
                "wall": dist(r["wall"]),
                "cpu": dist(r["cpu"]),
                "iterations_median": float(np.median(r["iterations"])),
                **{k: r[k] for k in ("rms_position_error", "flags")},
            }
            out[stem][name] = s
            print(
                f"  {stem[:26]:<26} {name:<18} wall p50/p99/max "
                f"{'/'.join(ms(s['wall'][k]) for k in ('median', 'p99', 'max'))} ms, CPU "
                f"{'/'.join(ms(s['cpu'][k]) for k in ('median', 'p99', 'max'))} ms, iterations "
                f"p50 {s['iterations_median']:.0f}, flags "
                f"{'/'.join(str(s['flags'][k]) for k in '0123')}, rms "
                f"{s['rms_position_error']:.3f} m"
            )
    return out


def ms(x) -> str:
    return f"{x * 1e3:.2f}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=5, help="interleaved rounds (default 5)")
    p.add_argument("--before", metavar="REV", help="also the MPC of this git revision")
    p.add_argument("--quick", action="store_true", help="2 rounds, default only, no sweep")
    p.add_argument(
        "--real",
        action="store_true",
        help="also the moving Sec V targets at a real robot's limits (hopeless)",
    )
    args = p.parse_args()
    t0 = time.perf_counter()
    configs = dict(CONFIGS)
    if args.quick:
        configs = {"default": configs["default"]}
    if args.before:
        configs[f"before ({args.before})"] = module_at(args.before).MPCController()
    rounds = 2 if args.quick else max(1, args.rounds)
    sc = replace(load_scenario(SCENARIO), wheel_speed_limit=200.0, wheel_acceleration_limit=3000.0)
    load_before = os.getloadavg()
    runs = {name: [] for name in configs}
    for _ in range(rounds):
        for name, c in configs.items():
            runs[name].append(run_once(sc, c))
    load_after = os.getloadavg()
    fig11 = {name: summary(r) for name, r in runs.items()}
    print(
        f"MPC N = 20, Fig. 11 figure-8, 200 rad/s, 3000 rad/s², 1200 steps x {rounds} rounds "
        f"(load average {load_before[0]:.2f} before, {load_after[0]:.2f} after, "
        f"{os.cpu_count()} cores)"
    )
    print(
        f"{'config':<22} {'wall p50/p90/p99/max [ms]':>27} {'cpu p50/p90/p99/max [ms]':>26} "
        f"{'p99 spread':>12} {'iter p50/p99/max':>17} {'flags 0/1/2/3':>16} {'rms [m]':>8}"
    )
    for name, s in fig11.items():
        w, c, it, f = s["wall"]["pooled"], s["cpu"]["pooled"], s["iterations"], s["flags"]
        sp = s["wall"]["spread"]["p99"]
        print(
            f"{name:<22} {'/'.join(ms(w[k]) for k in ('median', 'p90', 'p99', 'max')):>27} "
            f"{'/'.join(ms(c[k]) for k in ('median', 'p90', 'p99', 'max')):>26} "
            f"{ms(sp[0]) + '-' + ms(sp[1]):>12} "
            f"{it['median']:>5.0f}/{it['p99']:.0f}/{it['max']:<5d} "
            f"{'/'.join(str(f[k]) for k in '0123'):>16} {s['rms_position_error']:>8.4f}"
        )
    numbers = {"fig11_200": fig11, "rounds": rounds, "load_average": [load_before, load_after]}
    if not args.quick:
        sweep = {}
        for name in ("default",) + tuple(k for k in configs if k.startswith("before")):
            rows = []
            for lim in SWEEP:
                r = run_once(replace(sc, wheel_speed_limit=lim), configs[name])
                rows.append(
                    {
                        "speed_limit": lim,
                        "rms_position_error": r["rms_position_error"],
                        "flags": r["flags"],
                        "iterations_p99": float(np.percentile(r["iterations"], 99)),
                        "cpu": dist(r["cpu"]),
                        "wall": dist(r["wall"]),
                    }
                )
            sweep[name] = rows
        official = limit_sweep(speed_limits=SWEEP)
        numbers["sweep"] = {"mpc": sweep, "limit_sweep": official}
        print(
            "\nsweep (3000 rad/s²): RMS position error after 2 s [m]; MPC flags 1; "
            "MPC iterations p99"
        )
        head = "".join(f"{n[:16]:>18}" for n in sweep)
        print(f"{'limit':>6} {'exponential':>11} {'decoupled':>10}{head}")
        for i, lim in enumerate(SWEEP):
            rows = official["rows"]
            cells = "".join(
                f"{sweep[n][i]['rms_position_error']:>8.4f} "
                f"{sweep[n][i]['flags']['1']:>3} {sweep[n][i]['iterations_p99']:>5.0f}"
                for n in sweep
            )
            print(
                f"{lim:>6.0f} {rows['exponential'][i]['rms_position_error']:>11.4f} "
                f"{rows['decoupled'][i]['rms_position_error']:>10.4f}{cells}"
            )
    if args.real:
        numbers["real"] = real_robot(configs)
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "mpc.json", json_safe(numbers))
    print(f"wrote {RESULTS / 'mpc.json'} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
