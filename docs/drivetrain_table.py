"""Print the comparison table of docs/drivetrain.md: ``python docs/drivetrain_table.py``.

The reference is the drive calculators' straight-line model in closed form
(tests/drivetrain_reference.py); omnikin's numbers come from its rigid-body dynamics of the
four-mecanum layout (omnikin.motors).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from drivetrain_reference import straight_line

from omnikin import presets
from omnikin.motors import Battery, DCMotor
from omnikin.motors.drivetrain import Drivetrain
from omnikin.motors.performance import sprint

CONFIGS = [
    ("4 x CIM, 10.71:1, 6 in, 54.4 kg", "cim", 10.71, 0.0762, 54.4, None),
    ("4 x NEO, 8.45:1, 6 in, 54.4 kg, 40 A", "neo", 8.45, 0.0762, 54.4, 40.0),
]


def main() -> None:
    print(
        "| configuration | μ | top speed [m/s] | 5 m, tank traction μmg [s] | "
        "5 m, mecanum μmg/√2 [s] | omnikin 0° [s] | omnikin 0°, 0.015 Ω sag [s] | "
        "omnikin 45°: top [m/s], 5 m [s] |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for label, motor, g, r, m, lim in CONFIGS:
        for mu in (1.0, 1.2):
            kw = dict(gearing=g, radius=r, mass=m, mu=mu, current_limit=lim)
            tank = straight_line(DCMotor.from_name(motor), mecanum=False, **kw)
            mec = straight_line(DCMotor.from_name(motor), mecanum=True, **kw)
            robot = presets.four_mecanum(l1=0.26, l2=0.28, radius=r)
            args = dict(mass=m, gearing=g, mu=mu, current_limit=lim, wheel_inertia=0.0)
            ideal = Drivetrain(robot, DCMotor.from_name(motor), battery=Battery(12.0, 0.0), **args)
            sagging = Drivetrain(robot, DCMotor.from_name(motor), **args)
            ang = [0.0, math.pi / 4]
            sp = sprint(ideal, ang, rtol=1e-10)
            ss = sprint(sagging, [0.0], rtol=1e-8)
            t_ideal = sp.time_to_distance(5.0)
            print(
                f"| {label} | {mu:g} | {tank['top_speed']:.4f} | "
                f"{tank['time_to_distance']:.4f} | {mec['time_to_distance']:.4f} | "
                f"{t_ideal[0]:.4f} | {ss.time_to_distance(5.0)[0]:.4f} | "
                f"{sp.top_speed[1]:.4f}, {t_ideal[1]:.4f} |"
            )


if __name__ == "__main__":
    main()
