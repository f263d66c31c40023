"""What the interop layer costs: MCAP logging of the paper's Fig. 11 run (size per sample and
write time, against the run itself and its CSV), URDF import, and the ros2 / WPILib exports.
Prints one line per measurement; no target is asserted (``omnikin`` has none for these)."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from omnikin import load_scenario, presets
from omnikin.interop import read_urdf, to_ros2_control, to_wpilib_mecanum, write_mcap

ROOT = Path(__file__).resolve().parents[1]
FIG11 = ROOT / "examples" / "scenarios" / "fig11_four_mecanum_eight_model.yaml"
DEMO = ROOT / "tests" / "data" / "urdf" / "mecanum_demo.urdf"
JOINTS = [
    "front_left_wheel_joint",
    "rear_left_wheel_joint",
    "rear_right_wheel_joint",
    "front_right_wheel_joint",
]


def best_of(fn, runs: int = 5) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> int:
    scenario = load_scenario(FIG11)
    run = scenario.run()
    k = run.t.size
    t_run = best_of(scenario.run, 3)
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder)
        for every in (1, 10):
            path = out / f"run{every}.mcap"
            t = best_of(lambda: write_mcap(run, path, every=every), 3)
            size = path.stat().st_size
            logged = len(range(0, k, every)) + (1 if (k - 1) % every else 0)
            print(
                f"write_mcap fig11 ({k} samples, every {every}: {logged} logged): "
                f"{t * 1e3:.0f} ms ({logged / t:.0f} samples/s), {size / 1e3:.0f} kB "
                f"({size / logged:.0f} B/sample); the run itself {t_run * 1e3:.0f} ms"
            )
        t_csv = best_of(lambda: run.to_csv(out / "run.csv"), 3)
        csv = (out / "run.csv").stat().st_size
        print(f"to_csv fig11: {t_csv * 1e3:.0f} ms, {csv / 1e3:.0f} kB")
    t_urdf = best_of(lambda: read_urdf(DEMO, JOINTS, mecanum=True), 20)
    print(f"read_urdf mecanum demo: {t_urdf * 1e3:.2f} ms")
    robot = presets.four_mecanum()
    t_ros2 = best_of(lambda: to_ros2_control(robot), 50)
    t_wpilib = best_of(lambda: to_wpilib_mecanum(robot), 50)
    print(
        f"to_ros2_control four_mecanum: {t_ros2 * 1e6:.0f} us; "
        f"to_wpilib_mecanum: {t_wpilib * 1e6:.0f} us"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
