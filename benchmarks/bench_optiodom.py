"""omnikin on OptiOdom's real robots (docs/real-data.md): prints every number of that page.

1. Nominal dead reckoning against the paper's "before" (data.xlsx: the largest final position
   and heading error over the runs of a data set), with omnikin's exact SE(2) step and with
   upstream's own step (simulateRobot_*.m rotates the exact arc by θ + Δθ/2).
2. Calibration fitted on a data set, on that data set, against the paper's "after".
3. Held out: every data set's runs split in two (odd / even run numbers); fitted on one half of
   the circles and squares together (the default fit), judged on the other half and on the
   joystick runs; both ways round.  Nominal, plain least squares (radii, scale, tracker; linear
   loss on the integrated path, every metre weighted equally) and omnikin's default.
4. Across path types: fitted on circles only, squares only, both; judged on each.

Usage: python benchmarks/bench_optiodom.py [DATA_DIR]   (default ../shared/data/realdata/
optiodom/data beside the checkout).  Reads data.xlsx when openpyxl is installed.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from omnikin.calibration import calibrate, evaluate
from omnikin.interop.optiodom import optiodom_robot, read_optiodom_metadata, read_optiodom_run

ROOT = Path(__file__).resolve().parents[1]
#: ../shared/data/realdata beside the checkout (a worktree one folder deeper looks one higher)
DEFAULT = next(
    (
        p
        for p in (
            base / "shared" / "data" / "realdata" / "optiodom" / "data"
            for base in (ROOT.parent, ROOT.parent.parent)
        )
        if p.is_dir()
    ),
    ROOT.parent / "shared" / "data" / "realdata" / "optiodom" / "data",
)
PLAIN = {"loss": "linear", "balance": False, "smooth": 0.0}


def load(data: Path):
    sets = {}
    for meta_path in sorted(data.glob("*/*/*/*_metadata.csv")):
        kind, path, ident = meta_path.parts[-4], meta_path.parts[-3], meta_path.parts[-2]
        meta = read_optiodom_metadata(meta_path)
        runs = [read_optiodom_run(p, meta) for p in sorted(meta_path.parent.glob("*_run-*.csv"))]
        sets[ident] = {"kind": kind, "path": path, "meta": meta, "runs": runs}
    return sets


def paper_tables(data: Path) -> dict:
    try:
        import openpyxl
    except ImportError:
        return {}
    wb = openpyxl.load_workbook(data / "data.xlsx", data_only=True, read_only=True)
    out = {}
    for sheet in ("omni3-sousa", "omni4-sousa"):
        ws = wb[sheet]
        for row in ws.iter_rows(values_only=True):
            if row and isinstance(row[0], str) and row[0].startswith("omni"):
                ident = row[0].split("/")[-1]
                if sheet.startswith("omni3"):
                    out[ident] = {"before": (row[7], row[8]), "after": (row[15], row[16])}
                else:
                    out[ident] = {"before": (row[10], row[11]), "after": (row[21], row[22])}
    return out


def upstream_final(robot, log):
    """simulateRobot_*.m's step: the exact arc rotated by θ + Δθ/2 (a loop-free replica)."""
    from omnikin.kinematics.replay import replay

    tw = replay(robot, log).twists
    th = np.concatenate([[log.truth[0, 2]], log.truth[0, 2] + np.cumsum(tw[:, 2])])
    phi = tw[:, 2]
    dt = np.diff(log.t)
    straight = np.abs(phi) / dt < 1e-5
    ps = np.where(straight, 1.0, phi)
    u = np.where(straight, tw[:, 0], (tw[:, 0] * np.sin(phi) + tw[:, 1] * (np.cos(phi) - 1)) / ps)
    v = np.where(straight, tw[:, 1], (tw[:, 0] * (1 - np.cos(phi)) + tw[:, 1] * np.sin(phi)) / ps)
    a = th[:-1] + np.where(straight, 0.0, phi / 2)
    x = log.truth[0, 0] + np.sum(u * np.cos(a) - v * np.sin(a))
    y = log.truth[0, 1] + np.sum(u * np.sin(a) + v * np.cos(a))
    e = log.truth[-1] - [x, y, th[-1]]
    return math.hypot(e[0], e[1]), abs(math.remainder(e[2], 2 * math.pi))


def finals(robot, logs, tracker=(0.0, 0.0, 0.0)):
    m = evaluate(robot, logs, tracker)
    return (
        np.array([x["final_position_error"] for x in m]),
        np.degrees([x["final_heading_error"] for x in m]),
    )


def main() -> int:
    data = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT
    sets = load(data)
    paper = paper_tables(data)
    print(f"OptiOdom data: {data} ({sum(len(s['runs']) for s in sets.values())} runs)")
    print(
        "\n1. nominal dead reckoning, largest final error over a data set's runs "
        "(position m / heading deg)"
    )
    print(
        f"{'data set':<22} {'runs':>4}  {'paper before':>16}  {'omnikin (exact)':>16}  "
        f"{'upstream step':>16}"
    )
    worst = [0.0, 0.0]
    for ident, s in sets.items():
        robot = optiodom_robot(s["meta"])
        pe, he = finals(robot, s["runs"])
        up = np.array([upstream_final(robot, lg) for lg in s["runs"]])
        ref = paper.get(ident, {}).get("before")
        shown = f"{ref[0]:.4f} / {ref[1]:6.3f}" if ref else "(no data.xlsx)"
        print(
            f"{s['kind'] + ' ' + s['path'][:4] + ' ' + ident:<22} {len(s['runs']):>4}  "
            f"{shown:>16}  {pe.max():.4f} / {he.max():6.3f}  "
            f"{up[:, 0].max():.4f} / {math.degrees(up[:, 1].max()):6.3f}"
        )
        if ref:
            worst = [max(worst[0], abs(pe.max() - ref[0])), max(worst[1], abs(he.max() - ref[1]))]
    if paper:
        print(
            f"largest difference to the paper (exact step): {worst[0] * 100:.2f} cm, "
            f"{worst[1]:.3f} deg (target <= 2 cm, 0.5 deg)"
        )

    print(
        "\n2. calibrated on a data set, judged on the same runs (the paper's 'after'), "
        "largest final error"
    )
    print(f"{'data set':<22} {'paper after':>16}  {'omnikin':>16}  {'fit s':>6}")
    for ident, s in sets.items():
        if len(s["runs"]) < 2:
            continue
        robot = optiodom_robot(s["meta"])
        try:
            cal = calibrate(robot, s["runs"])
        except Exception as exc:
            print(f"{ident:<22} (not fitted: {exc})")
            continue
        pe, he = finals(cal.robot, s["runs"], cal.tracker)
        ref = paper.get(ident, {}).get("after")
        shown = f"{ref[0]:.4f} / {ref[1]:6.3f}" if ref else "-"
        print(
            f"{s['kind'] + ' ' + s['path'][:4] + ' ' + ident:<22} {shown:>16}  "
            f"{pe.max():.4f} / {he.max():6.3f}  {cal.seconds:6.2f}"
        )

    print(
        "\n3. held out (fitted on half the circle and square runs, judged on the others; both "
        "halves), final position error mean / max [m], heading mean [deg]"
    )
    table = {}
    for kind in ("omni3", "omni4"):
        by_path = {}
        for s in sets.values():
            if s["kind"] == kind:
                by_path.setdefault(s["path"], []).append(s)
        robot = optiodom_robot(next(s["meta"] for s in sets.values() if s["kind"] == kind))
        for fold in (0, 1):
            train, test = [], {}
            for path, group in by_path.items():
                for s in group:
                    if path == "joystick":
                        test.setdefault(path, []).extend(s["runs"] if fold == 0 else [])
                        continue
                    train += s["runs"][fold::2]
                    test.setdefault(path, []).extend(s["runs"][1 - fold :: 2])
            fits = {"nominal": (robot, (0.0, 0.0, 0.0))}
            for name, kw in (("plain LS", PLAIN), ("omnikin", {})):
                c = calibrate(robot, train, **kw)
                fits[name] = (c.robot, c.tracker)
            for path, logs in test.items():
                for name, (rb, tr) in fits.items():
                    pe, he = finals(rb, logs, tr)
                    cell = table.setdefault((kind, path, name), [[], []])
                    cell[0] += pe.tolist()
                    cell[1] += he.tolist()
    print(
        f"{'robot':<6} {'path':<9} {'runs':>4}  {'nominal':>22}  {'plain LS':>22}  "
        f"{'omnikin':>22}  {'omnikin/nominal':>15}"
    )
    for kind in ("omni3", "omni4"):
        allrows = {n: [[], []] for n in ("nominal", "plain LS", "omnikin")}
        for path in ("circular", "square", "joystick"):
            if (kind, path, "nominal") not in table:
                continue
            cells = [table[(kind, path, n)] for n in ("nominal", "plain LS", "omnikin")]
            for n, c in zip(allrows, cells):
                allrows[n][0] += c[0]
                allrows[n][1] += c[1]
            text = "  ".join(
                f"{np.mean(c[0]):.3f} / {np.max(c[0]):.3f} {np.mean(c[1]):5.1f}°" for c in cells
            )
            print(
                f"{kind:<6} {path:<9} {len(cells[0][0]):>4}  {text}  "
                f"{np.mean(cells[2][0]) / np.mean(cells[0][0]):>15.2f}"
            )
        cells = list(allrows.values())
        text = "  ".join(
            f"{np.mean(c[0]):.3f} / {np.max(c[0]):.3f} {np.mean(c[1]):5.1f}°" for c in cells
        )
        print(
            f"{kind:<6} {'all':<9} {len(cells[0][0]):>4}  {text}  "
            f"{np.mean(cells[2][0]) / np.mean(cells[0][0]):>15.2f}"
        )

    print("\n4. across path types (all runs): fitted on → judged on, final position error mean [m]")
    for kind in ("omni3", "omni4"):
        groups = {
            p: [
                lg
                for s in sets.values()
                if s["kind"] == kind and s["path"] == p
                for lg in s["runs"]
            ]
            for p in ("circular", "square")
        }
        robot = optiodom_robot(next(s["meta"] for s in sets.values() if s["kind"] == kind))
        nominal = {p: finals(robot, g)[0].mean() for p, g in groups.items()}
        print(f"{kind}: nominal circles {nominal['circular']:.3f}, squares {nominal['square']:.3f}")
        for name, train in (
            ("circles", groups["circular"]),
            ("squares", groups["square"]),
            ("both", groups["circular"] + groups["square"]),
        ):
            t0 = time.perf_counter()
            c = calibrate(robot, train)
            judged = {p: finals(c.robot, g, c.tracker)[0].mean() for p, g in groups.items()}
            radii = [v for n, v in zip(c.names, c.values) if n.startswith("radius")]
            scale = dict(zip(c.names, c.values))["scale"]
            print(
                f"  fitted on {name:<8} → circles {judged['circular']:.3f}, squares "
                f"{judged['square']:.3f}; diameters {', '.join(f'{2 * r:.4f}' for r in radii)}"
                f" m, scale {scale:.4f} ({time.perf_counter() - t0:.1f} s)"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
