"""Performance benchmarks — every ratio measured within one run (``omnikin bench``, ``python benchmarks/run.py``).

    omnikin bench [--quick] [--out DIR]       (``python benchmarks/run.py`` does the same)

* single-command world-frame IK and FK per call, against robotpy-wpimath's
  ``fromFieldRelativeSpeeds`` + ``MecanumDriveKinematics.toWheelSpeeds`` (and ``toChassisSpeeds``
  + ``fromRobotRelativeSpeeds``), same four-mecanum geometry;
* a paper-literal baseline: one Python loop per robot that builds G(θ) from Eq.25 every step and
  applies ``numpy.linalg.pinv`` (Eq.28) — timed on a few robots, extrapolated per robot-step;
* batch throughput of :func:`~omnikin.simulation.batch.simulate_batch`: 10⁴ four-mecanum robots ×
  1200 steps (dt = 0.01 s, model-based law, static targets, Euler), in robot-steps/s;
* ``import omnikin`` time in fresh interpreters (and that numba, matplotlib, mujoco stay out).

Timings are ``timeit`` repeats, interleaved between the things compared (so that a busy machine
slows both), reported as the best repeat (and the median).  Benchmarks report numbers; they are
not tests.  Results go to ``DIR/performance.json`` (atomically) and a table on stdout.
"""

from __future__ import annotations

import math
import os
import platform
import statistics
import subprocess
import sys
import time
import timeit
from pathlib import Path

import numpy as np

from ..files import atomic_write_text, json_text

__all__ = ["run_benchmarks", "format_table", "paper_literal_run"]

#: The batch benchmark of the issue: robots × steps, dt [s], gain λ [1/s].
BATCH_ROBOTS, BATCH_STEPS, BATCH_DT, BATCH_GAIN = 10_000, 1200, 0.01, 0.8
TARGETS = {
    "ik": (1.0, 0.6),
    "fk": (1.0, None),
    "batch": 1e8,
    "import_ms": 150.0,
    # the control-loop entry points (issue 26): IK <= 0.5x, FK <= 0.7x wpimath
    "ik_tuple": 0.5,
    "fk_tuple": 0.7,
}


# ---------------------------------------------------------------------------------- timing
def _interleaved(fns: dict, *, seconds: float, repeat: int) -> dict[str, list[float]]:
    """Seconds per call of each callable: ``repeat`` timeit runs of about ``seconds`` each,
    alternating between the callables."""
    numbers = {}
    for k, fn in fns.items():
        once = timeit.timeit(fn, number=200) / 200
        numbers[k] = max(200, int(seconds / max(once, 1e-9)))
    out = {k: [] for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            out[k].append(timeit.timeit(fn, number=numbers[k]) / numbers[k])
    return out


def _summary(samples: list[float]) -> dict:
    return {"best": min(samples), "median": statistics.median(samples), "repeats": len(samples)}


# ------------------------------------------------------------------------ paper-literal loop
def _eq25_row(w, theta: float) -> list[float]:
    """g_i(θ) of Eq.25, term by term as printed (with r_i)."""
    t = math.tan(w.beta)
    s, c = math.sin(w.alpha + theta), math.cos(w.alpha + theta)
    sa, ca = math.sin(w.alpha), math.cos(w.alpha)
    return [
        (-s * t + c) / w.radius,
        (s + c * t) / w.radius,
        (w.x * (sa + ca * t) + w.y * (sa * t - ca)) / w.radius,
    ]


def paper_literal_run(robot, x0, target, gain: float, dt: float, steps: int) -> np.ndarray:
    """The paper's simulation written literally: per step G(θ) from Eq.25–26, u from Eq.36,
    then x ← x + dt·pinv(G(θ))·u (Eq.28, forward Euler).  Returns the final pose."""
    x = np.array(x0, dtype=float)
    xs = np.asarray(target, dtype=float)
    for _ in range(steps):
        g = np.array([_eq25_row(w, x[2]) for w in robot.wheels])
        u = g @ (gain * (xs - x))
        x = x + dt * (np.linalg.pinv(g) @ u)
    return x


# ------------------------------------------------------------------------------ benchmarks
def _mecanum_wpimath(robot):
    """wpimath kinematics of the same four wheels (FL, FR, RL, RR), or None if unavailable."""
    try:
        from wpimath.geometry import Rotation2d, Translation2d
        from wpimath.kinematics import (
            ChassisSpeeds,
            MecanumDriveKinematics,
            MecanumDriveWheelSpeeds,
        )
    except ImportError:
        return None
    fl, rl, rr, fr = robot.wheels  # the preset's order: FL, RL, RR, FR
    kin = MecanumDriveKinematics(*(Translation2d(w.x, w.y) for w in (fl, fr, rl, rr)))
    return kin, ChassisSpeeds, Rotation2d, MecanumDriveWheelSpeeds


def bench_single(quick: bool = False) -> dict:
    """Per-call IK and FK of one command: omnikin's paths against wpimath's."""
    from ..kinematics import presets
    from ..geometry import body_to_world, world_to_body

    robot = presets.four_mecanum()
    gb, gp = robot.body_jacobian, robot.body_pseudo_inverse
    vx, vy, w, th = 0.3, -0.2, 0.5, 0.7
    vel = [vx, vy, w]
    u = robot.wheel_speeds(vel, th)
    ik = {
        "omnikin Robot.wheel_speeds": lambda: robot.wheel_speeds(vel, th),
        "omnikin Robot.wheel_speeds_tuple": lambda: robot.wheel_speeds_tuple(vx, vy, w, th),
        "omnikin general numpy path": lambda: world_to_body(vel, th) @ gb.T,
        "paper-literal G(θ) from Eq.25 + numpy": lambda: (
            np.array([_eq25_row(wh, th) for wh in robot.wheels]) @ np.array(vel)
        ),
    }
    ut = tuple(u.tolist())
    fk = {
        "omnikin Robot.world_velocity": lambda: robot.world_velocity(u, th),
        "omnikin Robot.world_velocity_tuple": lambda: robot.world_velocity_tuple(ut, th),
        "omnikin general numpy path": lambda: body_to_world(u @ gp.T, th),
        "paper-literal pinv(G(θ)) @ u": lambda: (
            np.linalg.pinv(np.array([_eq25_row(wh, th) for wh in robot.wheels])) @ u
        ),
    }
    wp = _mecanum_wpimath(robot)
    if wp is not None:
        kin, chassis, rot, wheel_speeds = wp
        ws = wheel_speeds(*(float(x) * robot.wheels[0].radius for x in u[[0, 3, 1, 2]]))
        ik["wpimath"] = lambda: kin.toWheelSpeeds(
            chassis.fromFieldRelativeSpeeds(vx, vy, w, rot(th))
        )
        fk["wpimath"] = lambda: chassis.fromRobotRelativeSpeeds(kin.toChassisSpeeds(ws), rot(th))
        # the two agree (wpimath: m/s surface speeds, FL FR RL RR; omnikin: rad/s, FL RL RR FR)
        got = ik["wpimath"]()
        wp_u = np.array([got.frontLeft, got.rearLeft, got.rearRight, got.frontRight])
        assert np.allclose(wp_u / robot.wheels[0].radius, u, rtol=1e-9, atol=1e-9)
    seconds, repeat = (0.02, 5) if quick else (0.1, 9)
    return {
        "ik": {k: _summary(v) for k, v in _interleaved(ik, seconds=seconds, repeat=repeat).items()},
        "fk": {k: _summary(v) for k, v in _interleaved(fk, seconds=seconds, repeat=repeat).items()},
        "wpimath": wp is not None,
    }


def bench_paper_literal(quick: bool = False) -> dict:
    """Robot-steps/s of the paper-literal loop (a few four-mecanum robots, best of repeats)."""
    from ..kinematics import presets
    from ..control import ExponentialController
    from ..simulation.batch import simulate_batch

    robot = presets.four_mecanum()
    rng = np.random.default_rng(1)
    n, steps = (2, 200) if quick else (5, BATCH_STEPS)
    x0 = rng.uniform(-2, 2, (n, 3))
    tg = rng.uniform(-2, 2, (n, 3))
    best = math.inf
    for _ in range(2 if quick else 3):
        t0 = time.perf_counter()
        finals = [
            paper_literal_run(robot, x0[i], tg[i], BATCH_GAIN, BATCH_DT, steps) for i in range(n)
        ]
        best = min(best, time.perf_counter() - t0)
    # the literal loop is the same simulation: Euler, no heading wrap (Eq.31 as printed)
    ref = simulate_batch(
        robot,
        ExponentialController(BATCH_GAIN, wrap_heading=False),
        targets=tg,
        initial_poses=x0,
        duration=(steps + 1) * BATCH_DT,
        dt=BATCH_DT,
        integrator="euler",
        backend="numpy",
        store_every=steps,
    )  # samples 0 and `steps`: the final pose
    assert ref.pose is not None  # store_every: the poses are kept
    agree = float(np.max(np.abs(ref.pose[:, 1] - np.array(finals))))
    return {
        "robots": n,
        "steps": steps,
        "seconds": best,
        "robot_steps_per_s": n * steps / best,
        "max_abs_difference_from_simulate_batch": agree,
        "extrapolated_seconds_for_batch": BATCH_ROBOTS * BATCH_STEPS * best / (n * steps),
    }


def bench_batch(quick: bool = False) -> dict:
    """Robot-steps/s of simulate_batch on the issue's workload, per backend and thread count."""
    from ..kinematics import presets
    from ..control import ExponentialController, PIController
    from ..simulation.batch import cpu_count, numba_available, simulate_batch

    robot = presets.four_mecanum()
    n = 2_000 if quick else BATCH_ROBOTS
    rng = np.random.default_rng(2)
    x0 = rng.uniform(-2, 2, (n, 3))
    tg = rng.uniform(-2, 2, (n, 3))
    duration = BATCH_STEPS * BATCH_DT
    model = ExponentialController(BATCH_GAIN)
    cases = []
    cpus = cpu_count()
    if numba_available():
        t0 = time.perf_counter()
        simulate_batch(
            robot,
            model,
            targets=tg[:8],
            initial_poses=x0[:8],
            duration=2 * BATCH_DT,
            dt=BATCH_DT,
            integrator="euler",
            backend="numba",
        )
        warm = time.perf_counter() - t0
        cases += [
            ("numba", cpus, "euler", model, None),
            ("numba", 1, "euler", model, None),
            ("numba", cpus, "exact", model, None),
            ("numba", cpus, "exact", PIController(0.8, 0.4), 20.0),
        ]
    else:
        warm = None
    cases.append(("numpy", 1, "euler", model, None))
    rows = []
    for backend, threads, integrator, ctrl, limit in cases:
        reps = 1 if backend == "numpy" or quick else 5
        best = math.inf
        for _ in range(reps):
            t0 = time.perf_counter()
            simulate_batch(
                robot,
                ctrl,
                targets=tg,
                initial_poses=x0,
                duration=duration,
                dt=BATCH_DT,
                integrator=integrator,
                wheel_speed_limit=limit,
                backend=backend,
                threads=threads,
            )
            best = min(best, time.perf_counter() - t0)
        rows.append(
            {
                "backend": backend,
                "threads": threads,
                "integrator": integrator,
                "law": ctrl.name,
                "wheel_speed_limit": limit,
                "robots": n,
                "steps": BATCH_STEPS,
                "seconds": best,
                "robot_steps_per_s": n * BATCH_STEPS / best,
                "ns_per_robot_step_per_thread": best * threads / (n * BATCH_STEPS) * 1e9,
            }
        )
    return {"cases": rows, "cpus": cpus, "first_call_seconds": warm}


def bench_import(repeats: int = 9) -> dict:
    """``import omnikin`` in fresh interpreters: seconds, and heavy modules it pulled in.

    Timed twice: with bytecode caching (``__pycache__`` files, as an installed package has them;
    here written under a temporary ``-X pycache_prefix`` after one warm-up run), and as this
    environment runs Python (with ``PYTHONDONTWRITEBYTECODE`` set every import compiles).
    """
    import tempfile

    code = (
        "import sys, time; t = time.perf_counter(); import omnikin; "
        "t = time.perf_counter() - t; "
        "print(t, ','.join(m for m in ('numba', 'matplotlib', 'mujoco', 'scipy', 'sympy') "
        "if m in sys.modules))"
    )
    heavy = set()

    def once(args, env):
        out = subprocess.run(
            [sys.executable, *args, "-c", code], capture_output=True, text=True, check=True, env=env
        ).stdout.split()
        heavy.update(out[1].split(",") if len(out) > 1 else [])
        return float(out[0])

    with tempfile.TemporaryDirectory() as prefix:
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        args = ["-X", f"pycache_prefix={prefix}"]
        once(args, env)  # writes the bytecode cache
        cached = [once(args, env) for _ in range(repeats)]
    as_run = [once([], dict(os.environ)) for _ in range(repeats)]
    return {
        **_summary(cached),
        "without_bytecode_cache": _summary(as_run),
        "dont_write_bytecode_in_environment": bool(os.environ.get("PYTHONDONTWRITEBYTECODE")),
        "heavy_modules_imported": sorted(heavy),
    }


# ---------------------------------------------------------------------------------- report
def _versions() -> dict[str, str | None]:
    from importlib import metadata

    out: dict[str, str | None] = {"python": platform.python_version()}
    for name, dist in (("numpy", "numpy"), ("numba", "numba"), ("wpimath", "robotpy-wpimath")):
        try:
            out[name] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def run_benchmarks(quick: bool = False) -> dict:
    """All benchmarks; a JSON-ready dict (``rows`` is the table)."""
    from ..simulation.batch import cpu_count

    single = bench_single(quick)
    literal = bench_paper_literal(quick)
    batch = bench_batch(quick)
    imp = bench_import(5 if quick else 9)
    rows = []

    def per_call(group, label, target):
        res = single[group]
        ref = res.get("wpimath")
        for name, s in res.items():
            if name == "wpimath":
                continue
            ratio = None if ref is None else s["best"] / ref["best"]
            goal = target if name.startswith("omnikin Robot.") else None
            if name.endswith("_tuple"):
                goal = TARGETS[f"{group}_tuple"]
            rows.append(
                {
                    "benchmark": f"{label}: {name}",
                    "value": s["best"] * 1e9,
                    "median": s["median"] * 1e9,
                    "unit": "ns/call",
                    "reference": "wpimath",
                    "reference_value": None if ref is None else ref["best"] * 1e9,
                    "ratio": ratio,
                    "target": goal,
                    "ok": None if ratio is None or goal is None else ratio <= goal,
                }
            )
        if ref is not None:
            rows.append(
                {
                    "benchmark": f"{label}: wpimath (reference)",
                    "value": ref["best"] * 1e9,
                    "median": ref["median"] * 1e9,
                    "unit": "ns/call",
                    "reference": None,
                    "ratio": None,
                    "target": None,
                    "ok": None,
                }
            )

    per_call("ik", "world-frame IK", TARGETS["ik"][0])
    per_call("fk", "world-frame FK", TARGETS["fk"][0])
    lit = literal["robot_steps_per_s"]
    rows.append(
        {
            "benchmark": "paper-literal loop (Eq.25 G(θ) + pinv, per robot)",
            "value": lit,
            "unit": "robot-steps/s",
            "reference": None,
            "ratio": None,
            "target": None,
            "ok": None,
        }
    )
    for case in batch["cases"]:
        rate = case["robot_steps_per_s"]
        main_case = (
            case["backend"] == "numba"
            and case["integrator"] == "euler"
            and case["threads"] == batch["cpus"]
        )
        rows.append(
            {
                "benchmark": (
                    f"batch {case['robots']} x {case['steps']}: {case['backend']}, "
                    f"{case['threads']} thread{'s' if case['threads'] > 1 else ''}, "
                    f"{case['integrator']}, {case['law']}"
                    + (
                        f", limit {case['wheel_speed_limit']:g}"
                        if case["wheel_speed_limit"]
                        else ""
                    )
                ),
                "value": rate,
                "unit": "robot-steps/s",
                "reference": "paper-literal loop",
                "reference_value": lit,
                "ratio": rate / lit,
                "target": TARGETS["batch"] if main_case else None,
                "ok": (rate >= TARGETS["batch"]) if main_case else None,
            }
        )
    rows.append(
        {
            "benchmark": "import omnikin (median; bytecode cached)",
            "value": imp["median"] * 1e3,
            "best": imp["best"] * 1e3,
            "unit": "ms",
            "reference": None,
            "ratio": None,
            "target": TARGETS["import_ms"],
            "ok": imp["median"] * 1e3 <= TARGETS["import_ms"] and not imp["heavy_modules_imported"],
        }
    )
    raw = imp["without_bytecode_cache"]
    rows.append(
        {
            "benchmark": "import omnikin (median; compiling every module, no .pyc)",
            "value": raw["median"] * 1e3,
            "best": raw["best"] * 1e3,
            "unit": "ms",
            "reference": None,
            "ratio": None,
            "target": None,
            "ok": None,
        }
    )
    return {
        "quick": quick,
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(),
            "cpus_usable": cpu_count(),
            "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        },
        "versions": _versions(),
        "rows": rows,
        "single_command": single,
        "paper_literal": literal,
        "batch": batch,
        "import": imp,
    }


def _fmt(v, unit) -> str:
    if v is None:
        return "-"
    if unit == "robot-steps/s":
        return f"{v:.3g}"
    return f"{v:.0f}" if v >= 100 else f"{v:.3g}"


def format_table(report: dict) -> str:
    """The rows as a fixed-width text table."""
    head = f"{'benchmark':<66} {'value':>10} {'unit':<14} {'ratio':>9} {'target':>9}  ok"
    lines = [head, "-" * len(head)]
    for r in report["rows"]:
        ratio = "-" if r["ratio"] is None else (f"{r['ratio']:.3g}x")
        if r["target"] is None:
            target = "-"
        elif r["unit"] == "ns/call":
            target = f"<={r['target']:g}x"
        elif r["unit"] == "ms":
            target = f"<={r['target']:g}"
        else:
            target = f">={r['target']:.0e}"
        ok = {None: "", True: "yes", False: "NO"}[r["ok"]]
        lines.append(
            f"{r['benchmark'][:66]:<66} {_fmt(r['value'], r['unit']):>10} "
            f"{r['unit']:<14} {ratio:>9} {target:>9}  {ok}"
        )
    m, v = report["machine"], report["versions"]
    lines.append(
        f"{m['cpus_usable']} CPUs usable, load average {m['load_average']}; python "
        f"{v['python']}, numpy {v['numpy']}, numba {v['numba']}, wpimath {v['wpimath']}"
    )
    if not report["single_command"]["wpimath"]:
        lines.append("robotpy-wpimath is not installed: no per-call ratios")
    return "\n".join(lines)


def write_report(report: dict, out_dir) -> Path:
    path = Path(out_dir) / "performance.json"
    atomic_write_text(path, json_text(report))
    return path
