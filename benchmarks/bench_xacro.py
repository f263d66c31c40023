"""How long omnikin takes to refuse each xacro bomb, and to expand an ordinary xacro file.

    PYTHONPATH=src python benchmarks/bench_xacro.py

Each bomb is written to a temporary folder and read with ``read_urdf``; the table gives the
file's size, the best of 3 wall times to the refusal, and the bound that refused it.  Target:
every bomb refused in well under a second (issue 25, item 3: the xacro package ran the 1 kB
macro bomb and ``${9**9**9}`` past 60 s).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from omnikin import ConfigError
from omnikin.interop.urdf import read_urdf

NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
HEAD = f'<robot name="b" {NS}><link name="base_link"/>'
DEMO = Path(__file__).resolve().parents[1] / "tests" / "data" / "urdf" / "mecanum_demo.urdf.xacro"
DEMO_JOINTS = [
    "front_left_wheel_joint",
    "rear_left_wheel_joint",
    "rear_right_wheel_joint",
    "front_right_wheel_joint",
]


def _levels(leaf: str, levels: int = 8, calls: int = 10) -> str:
    parts = [f'<xacro:macro name="m0">{leaf}</xacro:macro>']
    for i in range(1, levels + 1):
        parts.append(f'<xacro:macro name="m{i}">' + f"<xacro:m{i - 1}/>" * calls + "</xacro:macro>")
    return "".join(parts) + f"<xacro:m{levels}/>"


BOMBS = {
    "macro bomb 8 levels x 10 calls": _levels('<link name="x"/>'),
    "property bomb 8 x 10 (no elements)": _levels('<xacro:property name="p" value="${1+2*3}"/>'),
    "${9**9**9}": '<link name="w"><collision><geometry><cylinder radius="${9**9**9}" '
    'length="1"/></geometry></collision></link>',
    "string doubling x 39": '<xacro:property name="a0" value="xxxxxxxxxx"/>'
    + "".join(
        f'<xacro:property name="a{i}" value="${{a{i - 1}}}${{a{i - 1}}}"/>' for i in range(1, 40)
    ),
    "block doubling x 29": '<xacro:property name="b0"><link name="x"/></xacro:property>'
    + "".join(
        f'<xacro:property name="b{i}"><xacro:insert_block name="b{i - 1}"/>'
        f'<xacro:insert_block name="b{i - 1}"/></xacro:property>'
        for i in range(1, 30)
    )
    + '<xacro:insert_block name="b29"/>',
    "self-recursive macro": '<xacro:macro name="m"><xacro:m/></xacro:macro><xacro:m/>',
    "9000-char text x 1000 elements": f'<xacro:property name="s" value="{"y" * 9000}"/>'
    + _levels('<link name="${s}"/>', levels=3),
}


def _best(fn, repeat: int = 3) -> tuple[float, str]:
    best, what = float("inf"), ""
    for _ in range(repeat):
        t0 = time.perf_counter()
        try:
            fn()
            what = "expanded"
        except ConfigError as exc:
            what = str(exc).split(": xacro: ", 1)[-1]
        best = min(best, time.perf_counter() - t0)
    return best, what


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        print(f"{'bomb':38s} {'bytes':>7s} {'refused in':>11s}  by")
        for name, body in BOMBS.items():
            path = Path(folder) / "bomb.urdf.xacro"
            path.write_text(HEAD + body + "</robot>")
            seconds, what = _best(lambda p=path: read_urdf(p, ["a", "b", "c"], beta=0.0))
            print(f"{name:38s} {path.stat().st_size:7d} {seconds * 1e3:9.1f} ms  {what}")
    seconds, what = _best(lambda: read_urdf(DEMO, DEMO_JOINTS, mecanum=True), repeat=10)
    print(
        f"{'ordinary: mecanum_demo.urdf.xacro':38s} {DEMO.stat().st_size:7d} "
        f"{seconds * 1e3:9.1f} ms  {what}"
    )


if __name__ == "__main__":
    main()
