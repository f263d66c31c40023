"""Controllers under wheel limits: MPC solve time per step (horizon 20, four mecanum, Fig. 11
figure-8 at 200 rad/s and 3000 rad/s²), the Fig. 11 wheel-limit sweep (RMS position error after
2 s of the paper's law, the decoupled law and MPC), limit excess in every run, and the six Sec V
scenarios on a real robot's limits.  Writes ``benchmarks/results/controllers.json``.

    PYTHONPATH=src python benchmarks/bench_controllers.py [--quick] [--figures docs/figures]

``--figures DIR`` also draws the three figures of docs/real-robot.md there (Fig. 11 at 200 rad/s,
the sweep, Fig. 8 on a real robot's limits).

Not a test: it reports numbers (docs/real-robot.md quotes them).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path


from omnikin.paper.comparison import compare
from omnikin.files import json_safe, write_json
from omnikin.paper.real_robot import (
    DEFAULT_SWEEP,
    limit_sweep,
    real_robot_section,
    run_real_robot,
    time_optimal_lap,
)
from omnikin.formats.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def fig11_at_200():
    sc = replace(
        load_scenario(ROOT / "examples/scenarios/fig11_four_mecanum_eight_model.yaml"),
        wheel_speed_limit=200.0,
        wheel_acceleration_limit=3000.0,
    )
    return compare(sc, ["exponential", "decoupled", "mpc"])


def mpc_timing(table=None) -> dict:
    table = fig11_at_200() if table is None else table
    return {r.controller: r.to_dict() for r in table.rows}


#: The other moving targets of Sec V over ranges of limits (paper's law against the decoupled law).
OTHER_SWEEPS = {
    "fig10_three_omni_circle_model": (100, 140, 160, 180, 200, 220, 260, 300),
    "fig12_six_omni_sinusoid_model": (300, 400, 500, 600, 800, 1000, 1600),
}


def other_sweeps() -> dict:
    out = {}
    for stem, limits in OTHER_SWEEPS.items():
        for accel in (3000.0, 20000.0):
            sw = limit_sweep(
                ROOT / "examples" / "scenarios" / f"{stem}.yaml",
                speed_limits=limits,
                acceleration_limit=accel,
                controllers=("exponential", "decoupled"),
            )
            ratios = [
                d["rms_position_error"] / m["rms_position_error"]
                for m, d in zip(sw["rows"]["exponential"], sw["rows"]["decoupled"])
            ]
            out[f"{stem}@{accel:g}"] = {**sw, "ratios": ratios}
            print(
                f"  {stem} at {accel:g} rad/s², limits {limits[0]}–{limits[-1]} rad/s: "
                f"decoupled/model RMS position worst {max(ratios):.2f}, mean "
                f"{sum(ratios) / len(ratios):.2f}"
            )
    return out


def draw_figures(folder: Path, fig11, sweep) -> None:
    """The figures of docs/real-robot.md, from the runs of this benchmark (and one more)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from omnikin.paper.comparison import plot_comparison
    from omnikin.paper.real_robot import RealLimits, plot_sweep

    folder.mkdir(parents=True, exist_ok=True)
    fig = plot_comparison(fig11)
    fig.savefig(folder / "real-robot-fig11-200.png", dpi=70)
    plt.close(fig)
    ax = plot_sweep(sweep)
    ax.figure.tight_layout()
    ax.figure.savefig(folder / "real-robot-sweep.png", dpi=100)
    plt.close(ax.figure)
    lim = RealLimits()
    sc = load_scenario(ROOT / "examples/scenarios/fig08_four_mecanum_static_model.yaml")
    sc = replace(
        sc,
        wheel_speed_limit=lim.wheel_speed_limit,
        wheel_acceleration_limit=lim.wheel_acceleration_limit(sc.robot),
    )
    fig = plot_comparison(compare(sc, ["exponential", "pi", "decoupled", "mpc"]))
    fig.savefig(folder / "real-robot-fig08.png", dpi=70)
    plt.close(fig)
    print(f"wrote the figures into {folder}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="sweep 150, 250, 350 only; no Sec V runs")
    p.add_argument("--figures", type=Path, default=None, help="draw the docs' figures here")
    args = p.parse_args()
    t0 = time.perf_counter()
    fig11 = fig11_at_200()
    timing = mpc_timing(fig11)
    m = timing["mpc"]
    print(
        f"MPC horizon 20, Fig.11 at 200 rad/s: step p50 {m['step_time_median'] * 1e3:.3f} ms, "
        f"p99 {m['step_time_p99'] * 1e3:.3f} ms, flagged {m['flagged_steps']} of 1200"
    )
    for c in ("exponential", "decoupled", "mpc"):
        r = timing[c]
        print(
            f"  {c:<10} rms pos {r['rms_position_error']:.4f} m  (ratio to model "
            f"{r['rms_position_error'] / timing['exponential']['rms_position_error']:.3f}); "
            f"rms heading {r['rms_heading_error']:.3f} rad; limit active "
            f"{r['limit_active_time']:.2f} s"
        )
    sweep = limit_sweep(speed_limits=(150, 250, 350) if args.quick else DEFAULT_SWEEP)
    numbers = {"sweep": sweep}
    ratios = [
        d["rms_position_error"] / m["rms_position_error"]
        for m, d in zip(sweep["rows"]["exponential"], sweep["rows"]["decoupled"])
    ]
    print(
        f"Fig. 11 sweep: decoupled/model RMS position worst {max(ratios):.2f}, mean "
        f"{sum(ratios) / len(ratios):.2f}"
    )
    if not args.quick:
        numbers["other_sweeps"] = other_sweeps()
        numbers["real"] = run_real_robot()
        numbers["time_optimal"] = time_optimal_lap()
    worst_speed = max(r["speed_limit_excess"] for rows in sweep["rows"].values() for r in rows)
    worst_acc = max(r["acceleration_limit_excess"] for rows in sweep["rows"].values() for r in rows)
    for rows in numbers.get("time_optimal", {}).get("rows", {}).values():
        worst_speed = max([worst_speed] + [r["speed_limit_excess"] for r in rows])
        worst_acc = max([worst_acc] + [r["acceleration_limit_excess"] for r in rows])
    for sw in numbers.get("other_sweeps", {}).values():
        for rows in sw["rows"].values():
            worst_speed = max([worst_speed] + [r["speed_limit_excess"] for r in rows])
            worst_acc = max([worst_acc] + [r["acceleration_limit_excess"] for r in rows])
    for stem, v in numbers.get("real", {}).items():
        if stem != "limits":
            worst_speed = max([worst_speed] + [r["speed_limit_excess"] for r in v["rows"]])
            worst_acc = max([worst_acc] + [r["acceleration_limit_excess"] for r in v["rows"]])
    print(real_robot_section(numbers))
    print(
        f"largest relative excess over all runs: speed {worst_speed:.3g}, "
        f"acceleration {worst_acc:.3g}  ({time.perf_counter() - t0:.0f} s)"
    )
    if args.figures is not None:
        draw_figures(args.figures, fig11, sweep)
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "controllers.json", json_safe({"fig11_200": timing, **numbers}))
    print(f"wrote {RESULTS / 'controllers.json'}")


if __name__ == "__main__":
    main()
