"""Generated C on this machine: ns per call of inverse kinematics and of an odometry step
(double, -O2, a four-mecanum robot), and the code size of the -Os object for the host and, when
Debian's gcc-avr is installed, for an ATmega328P (float and double; on AVR double is 32-bit).

Targets (issue 26): IK <= 50 ns, odometry step <= 100 ns, a 4-wheel robot's code <= 8 kB of
flash on an AVR-sized build.  Prints lines and writes results/c_export.json.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from omnikin import presets
from omnikin.interop.c_export import to_c, write_c

TIMER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "omnikin.h"
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(void) {
    volatile double sink = 0.0;
    double v[3] = {0.5, -0.2, 0.3}, u[OMNIKIN_N_WHEELS], pose[3] = {0, 0, 0}, dphi[OMNIKIN_N_WHEELS];
    long k, n = 20000000;
    int i;
    double t0, t_ik, t_odo;
    for (i = 0; i < OMNIKIN_N_WHEELS; ++i) dphi[i] = 0.01 * (i + 1);
    t0 = now();
    for (k = 0; k < n; ++k) { v[2] = 1e-9 * k; omnikin_ik_world(v, 1e-9 * k, u); sink += u[0]; }
    t_ik = (now() - t0) / n;
    t0 = now();
    for (k = 0; k < n; ++k) { dphi[0] = 1e-9 * k; omnikin_odometry_step(pose, dphi); }
    t_odo = (now() - t0) / n;
    sink += pose[0];
    printf("%.3f %.3f\n", 1e9 * t_ik, 1e9 * t_odo);
    return sink == 12345.0;
}
"""


def _size(cc: str, args: list[str], source: Path, tmp: Path) -> int:
    obj = tmp / "o.o"
    subprocess.run([cc, *args, "-c", str(source), "-o", str(obj)], check=True)
    out = (
        subprocess.run(
            [shutil.which("size") or "size", str(obj)], check=True, capture_output=True, text=True
        )
        .stdout.splitlines()[1]
        .split()
    )
    return int(out[0]) + int(out[1])  # text + data: what goes to flash


def main() -> int:
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        print("no C compiler: apt-get install gcc")
        return 1
    robot = presets.four_mecanum()
    results = {}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        write_c(to_c(robot), tmp / "dbl")
        write_c(to_c(robot, c_type="float"), tmp / "flt")
        (tmp / "dbl" / "bench.c").write_text(TIMER)
        exe = tmp / "bench"
        subprocess.run(
            [
                cc,
                "-std=c99",
                "-O2",
                "-I",
                str(tmp / "dbl"),
                str(tmp / "dbl" / "bench.c"),
                str(tmp / "dbl" / "omnikin.c"),
                "-o",
                str(exe),
                "-lm",
            ],
            check=True,
        )
        ik, odo = (
            float(x)
            for x in subprocess.run(
                [str(exe)], check=True, capture_output=True, text=True
            ).stdout.split()
        )
        results["ik_world_ns"], results["odometry_step_ns"] = ik, odo
        print(f"C ik_world (double, -O2): {ik:.1f} ns per call (target <= 50)")
        print(f"C odometry_step (double, -O2): {odo:.1f} ns per call (target <= 100)")
        for kind in ("dbl", "flt"):
            n = _size(cc, ["-std=c99", "-Os"], tmp / kind / "omnikin.c", tmp)
            results[f"host_Os_bytes_{kind}"] = n
            print(f"host -Os object ({'double' if kind == 'dbl' else 'float'}): {n} bytes")
        avr = shutil.which("avr-gcc")
        if avr:
            for kind in ("dbl", "flt"):
                n = _size(
                    avr, ["-std=c99", "-Os", "-mmcu=atmega328p"], tmp / kind / "omnikin.c", tmp
                )
                results[f"avr_Os_bytes_{kind}"] = n
                print(
                    f"avr-gcc -Os -mmcu=atmega328p ({'double' if kind == 'dbl' else 'float'}):"
                    f" {n} bytes of flash (target <= 8192, without libm)"
                )
        else:
            print("avr-gcc not installed (apt-get install gcc-avr avr-libc): AVR size not measured")
    out = Path(__file__).resolve().parent / "results"
    out.mkdir(exist_ok=True)
    (out / "c_export.json").write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
