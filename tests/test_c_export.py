"""``omnikin export c``: the generated C99 compiles warning-free (``-Wall -Wextra -Werror
-pedantic``, and under AddressSanitizer + UBSan) and every function equals the Python library on
1000 random inputs — 1e-12 relative in double, 1e-5 in float — for the paper's three robots and
random layouts."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

import omnikin
from omnikin import ExponentialController, PIController, presets
from omnikin.cli import main
from omnikin.control import desaturate
from omnikin.control.limits import saturation_scale
from omnikin.errors import ConfigError
from omnikin.interop.c_export import check_prefix, to_c, write_c
from omnikin.kinematics.odometry import odometry_step

#: builds and runs things outside the interpreter (a wheel and a venv, a C compiler): minutes
pytestmark = pytest.mark.slow

CC = shutil.which("cc") or shutil.which("gcc")
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (apt-get install gcc)")
WARNINGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
CASES = 1000


def _random_robot(seed: int) -> omnikin.Robot:
    rng = np.random.default_rng(seed)
    while True:
        n = int(rng.integers(3, 9))
        wheels = [
            omnikin.Wheel(
                float(rng.uniform(-0.5, 0.5)),
                float(rng.uniform(-0.5, 0.5)),
                float(rng.uniform(-np.pi, np.pi)),
                float(rng.choice([0.0, np.pi / 4, -np.pi / 4])),
                float(rng.uniform(0.02, 0.1)),
            )
            for _ in range(n)
        ]
        try:
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                robot = omnikin.Robot(wheels, name=f"random-{seed}")
        except omnikin.GeometryError:
            continue
        if robot.condition_number < 1e3:
            return robot


ROBOTS = {
    "three_omni": presets.three_omni(),
    "four_mecanum": presets.four_mecanum(),
    "six_omni": presets.six_omni(),
    "random_1": _random_robot(1),
    "random_2": _random_robot(2),
}

DRIVER = r"""
#include <stdio.h>
#include "P.h"
#define N P_UPPER_N_WHEELS
static int get(T *x, int k) { int i; double d; for (i = 0; i < k; ++i) { if (scanf("%lf", &d) != 1) return 0; x[i] = (T)d; } return 1; }
static void put(const T *x, int k) { int i; for (i = 0; i < k; ++i) printf(" %.17g", (double)x[i]); }
int main(void) {
    T twist[3], theta, u[N], limit, pose[3], dphi[N], heading, ref[3], rv[3], gain, kp, ki, dt, integ[3];
    T out[N], v[3], s, p2[3];
    int i;
    while (get(twist, 3) && get(&theta, 1) && get(u, N) && get(&limit, 1) && get(pose, 3)
           && get(dphi, N) && get(&heading, 1) && get(ref, 3) && get(rv, 3) && get(&gain, 1)
           && get(&kp, 1) && get(&ki, 1) && get(&dt, 1) && get(integ, 3)) {
        P_ik_body(twist, out); put(out, N);
        P_ik_world(twist, theta, out); put(out, N);
        P_fk_body(u, v); put(v, 3);
        P_fk_world(u, theta, v); put(v, 3);
        s = P_residual(u); put(&s, 1);
        for (i = 0; i < N; ++i) out[i] = u[i];
        s = P_desaturate(out, limit); put(out, N); put(&s, 1);
        for (i = 0; i < 3; ++i) p2[i] = pose[i];
        P_odometry_step(p2, dphi); put(p2, 3);
        for (i = 0; i < 3; ++i) p2[i] = pose[i];
        P_odometry_step_gyro(p2, dphi, heading); put(p2, 3);
        P_exponential(pose, ref, rv, gain, out); put(out, N);
        P_pi(pose, ref, rv, kp, ki, dt, limit, integ, out); put(out, N); put(integ, 3);
        printf("\n");
    }
    return 0;
}
"""


def _build(tmp_path, robot, c_type, flags, name="drv"):
    code = to_c(robot, c_type=c_type, prefix="rb")
    write_c(code, tmp_path / "gen")
    driver = (
        DRIVER.replace('"P.h"', '"rb.h"')
        .replace("P_UPPER_N_WHEELS", "RB_N_WHEELS")
        .replace("P_", "rb_")
        .replace("T ", f"{c_type} ")
        .replace("(T)", f"({c_type})")
        .replace("const T", f"const {c_type}")
        .replace("T *", f"{c_type} *")
    )
    (tmp_path / "gen" / "driver.c").write_text(driver)
    exe = tmp_path / name
    subprocess.run(
        [
            CC,
            *WARNINGS,
            *flags,
            "-I",
            str(tmp_path / "gen"),
            str(tmp_path / "gen" / "driver.c"),
            str(tmp_path / "gen" / "rb.c"),
            "-o",
            str(exe),
            "-lm",
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    return exe


def _inputs(robot, seed, c_type):
    rng = np.random.default_rng(seed)
    n = robot.n_wheels
    cols = {
        "twist": rng.uniform(-3, 3, (CASES, 3)),
        "theta": rng.uniform(-7, 7, (CASES, 1)),
        "u": rng.uniform(-50, 50, (CASES, n)),
        "limit": rng.uniform(1, 60, (CASES, 1)),
        "pose": rng.uniform(-5, 5, (CASES, 3)),
        "dphi": rng.uniform(-2, 2, (CASES, n)) * rng.choice([1e-6, 1e-3, 1.0], (CASES, 1)),
        "heading": rng.uniform(-7, 7, (CASES, 1)),
        "ref": rng.uniform(-5, 5, (CASES, 3)),
        "rv": rng.uniform(-2, 2, (CASES, 3)),
        "gain": rng.uniform(0.1, 5, (CASES, 1)),
        "kp": rng.uniform(0.1, 5, (CASES, 1)),
        "ki": rng.uniform(0, 2, (CASES, 1)),
        "dt": rng.uniform(1e-3, 0.05, (CASES, 1)),
        "integ": rng.uniform(-1, 1, (CASES, 3)),
    }
    if c_type == "float":  # the C code sees float inputs: give Python the same
        cols = {k: v.astype(np.float32).astype(float) for k, v in cols.items()}
    return cols


def _expected(robot, c):
    rows = []
    for k in range(CASES):
        tw, th, u = c["twist"][k], float(c["theta"][k, 0]), c["u"][k]
        lim, pose, dphi = float(c["limit"][k, 0]), c["pose"][k], c["dphi"][k]
        ref, rv, integ = c["ref"][k], c["rv"][k], c["integ"][k]
        pi = PIController(float(c["kp"][k, 0]), float(c["ki"][k, 0]))
        u_pi = pi.command(robot, pose, ref, rv, integ)
        e = omnikin.control.laws.tracking_error(pose, ref)
        new_integ = pi.update_state(
            integ, e, float(c["dt"][k, 0]), saturated=float(np.max(np.abs(u_pi))) > lim
        )
        rows.append(
            [
                robot.wheel_speeds(tw, 0.0),
                robot.wheel_speeds(tw, th),
                robot.body_twist(u),
                robot.world_velocity(u, th),
                [np.linalg.norm(robot.residual(u))],
                desaturate(u, lim),
                [saturation_scale(u, lim)],
                odometry_step(robot, pose, dphi)[0],
                odometry_step(robot, pose, dphi, heading=float(c["heading"][k, 0]))[0],
                ExponentialController(float(c["gain"][k, 0])).command(robot, pose, ref, rv),
                u_pi,
                new_integ,
            ]
        )
    return rows


def _run(exe, c):
    order = [
        "twist",
        "theta",
        "u",
        "limit",
        "pose",
        "dphi",
        "heading",
        "ref",
        "rv",
        "gain",
        "kp",
        "ki",
        "dt",
        "integ",
    ]
    text = "\n".join(
        " ".join(repr(float(x)) for name in order for x in c[name][k]) for k in range(CASES)
    )
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True).stdout
    return np.array([[float(x) for x in line.split()] for line in out.splitlines()])


def _compare(robot, got, rows, rtol):
    assert got.shape[0] == CASES
    names = [
        "ik_body",
        "ik_world",
        "fk_body",
        "fk_world",
        "residual",
        "desaturate",
        "scale",
        "odometry",
        "odometry_gyro",
        "exponential",
        "pi",
        "pi_integral",
    ]
    for k in range(CASES):
        pos = 0
        for name, want in zip(names, rows[k]):
            want = np.atleast_1d(np.asarray(want, dtype=float))
            have = got[k, pos : pos + want.size]
            pos += want.size
            scale = max(float(np.max(np.abs(want))), 1.0 if name == "residual" else 1e-300)
            if name == "residual":  # rounding of a near-zero norm: relative to |u|
                scale = max(scale, float(np.linalg.norm(rows[k][5])))
            err = float(np.max(np.abs(have - want))) / scale
            assert err <= rtol, (name, k, have, want, err)


@needs_cc
@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_double_equals_the_library(tmp_path, name):
    robot = ROBOTS[name]
    exe = _build(tmp_path, robot, "double", ["-O2"])
    c = _inputs(robot, 7, "double")
    _compare(robot, _run(exe, c), _expected(robot, c), 1e-12)


@needs_cc
@pytest.mark.parametrize("name", ["three_omni", "four_mecanum", "random_1"])
def test_float_equals_the_library_to_float_precision(tmp_path, name):
    robot = ROBOTS[name]
    exe = _build(tmp_path, robot, "float", ["-O2"])
    c = _inputs(robot, 8, "float")
    _compare(robot, _run(exe, c), _expected(robot, c), 1e-5)


@needs_cc
@pytest.mark.parametrize("c_type", ["double", "float"])
def test_clean_under_address_and_undefined_behaviour_sanitizers(tmp_path, c_type):
    robot = ROBOTS["four_mecanum"]
    try:
        exe = _build(
            tmp_path,
            robot,
            c_type,
            ["-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all"],
        )
    except subprocess.CalledProcessError as exc:
        if "asan" in exc.stderr.lower() or "cannot find" in exc.stderr.lower():
            pytest.skip(f"the compiler has no sanitizer runtime: {exc.stderr[:200]}")
        raise
    c = _inputs(robot, 9, c_type)
    _compare(robot, _run(exe, c), _expected(robot, c), 1e-12 if c_type == "double" else 1e-5)


@needs_cc
def test_examples_compile_and_main_runs(tmp_path, capsys):
    out = tmp_path / "c"
    robot_file = omnikin.data.example_path("robots") / "mixed_hybrid.yaml"
    assert main(["export", "c", str(robot_file), "--out", str(out), "--prefix", "hyb"]) == 0
    assert "wrote 6 files" in capsys.readouterr().out
    subprocess.run(
        [
            CC,
            *WARNINGS,
            "-O2",
            str(out / "main.c"),
            str(out / "hyb.c"),
            "-o",
            str(tmp_path / "m"),
            "-lm",
        ],
        check=True,
    )
    text = subprocess.run([str(tmp_path / "m")], check=True, capture_output=True, text=True).stdout
    robot = omnikin.load_robot(robot_file)
    u = robot.wheel_speeds([0.5, 0.0, 0.2], 0.0)
    for i, ui in enumerate(u):
        assert f"u[{i}] = {ui:.6f} rad/s" in text
    # the sketch's C++ compiles against the header (with a stub for Arduino's millis())
    sketch = out / "arduino" / "hyb_drive"
    assert (sketch / "hyb.h").read_text() == (out / "hyb.h").read_text()
    cxx = shutil.which("c++") or shutil.which("g++")
    if cxx:
        stub = tmp_path / "ino.cpp"
        stub.write_text(
            "static unsigned long millis() { return 0; }\n"
            + (sketch / "hyb_drive.ino").read_text()
            + "\nint main() { setup(); loop(); return 0; }\n"
        )
        obj = tmp_path / "hyb.o"
        subprocess.run([CC, *WARNINGS, "-c", str(sketch / "hyb.c"), "-o", str(obj)], check=True)
        subprocess.run(
            [
                cxx,
                "-std=c++11",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-I",
                str(sketch),
                str(stub),
                str(obj),
                "-o",
                str(tmp_path / "ino"),
                "-lm",
            ],
            check=True,
        )


def test_the_header_documents_units_and_wheel_order():
    code = to_c(presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05), source_name="fm.yaml")
    h = code.header
    assert "#define OMNIKIN_N_WHEELS 4" in h
    for line in (
        "W1: x = 0.25 m, y = 0.1 m",
        "W4: x = 0.25 m, y = -0.1 m",
        "[rad/s]",
        "[m, m, rad]",
        "void omnikin_odometry_step(double pose[3], const double dphi[OMNIKIN_N_WHEELS]);",
        "double omnikin_desaturate(double u[OMNIKIN_N_WHEELS], double limit);",
        "double omnikin_residual(const double u[OMNIKIN_N_WHEELS]);",
    ):
        assert line in h
    assert "malloc" not in code.source and "#include <math.h>" in code.source
    assert code.source.count("#include") == 2


def test_a_hostile_robot_name_cannot_end_the_comment():
    robot = omnikin.Robot(presets.three_omni().wheels, name="x */ int evil; /* ??/\n\u2028")
    code = to_c(robot)
    for text in (code.header, code.source):
        assert "int evil" not in text.replace("x * / int evil; / *", "")
        assert "??/" not in text and "\u2028" not in text


@pytest.mark.parametrize("prefix", ["2fast", "int", "a-b", "", "x" * 41, "émile", "main"])
def test_prefix_must_be_a_c_identifier(prefix):
    with pytest.raises(ConfigError, match="must be a C identifier"):
        check_prefix(prefix)


def test_cli_refuses_bad_prefix_and_a_used_folder(tmp_path, capsys):
    robot_file = str(omnikin.data.example_path("robots") / "three_omni.yaml")
    assert main(["export", "c", robot_file, "--out", str(tmp_path / "a"), "--prefix", "1x"]) == 2
    assert "must be a C identifier" in capsys.readouterr().err
    assert not (tmp_path / "a").exists()
    used = tmp_path / "used"
    used.mkdir()
    (used / "mine.txt").write_text("keep")
    assert main(["export", "c", robot_file, "--out", str(used)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "exists and is not an empty folder" in err
    assert sorted(p.name for p in used.iterdir()) == ["mine.txt"]
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["export", "c", robot_file, "--out", str(empty), "--float"]) == 0
    assert "float u[OMNIKIN_N_WHEELS]" in (empty / "omnikin.h").read_text()


def test_cli_refuses_a_robot_that_cannot_move_in_some_direction(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "wheels:\n"
        + "".join(
            f"  - {{x: {x}, y: {y}, alpha_deg: 0, beta_deg: 0, radius: 0.05}}\n"
            for x, y in ((0.2, 0.1), (-0.2, 0.1), (0.0, -0.2))
        )
    )
    assert main(["export", "c", str(bad), "--out", str(tmp_path / "c")]) == 2
    assert "cannot" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()
