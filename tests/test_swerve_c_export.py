"""``omnikin export c`` on a swerve robot: the generated C99 compiles warning-free (``-Wall -Wextra
-Werror -pedantic``, and under AddressSanitizer + UBSan) and every function — module states
(body, world), WPILib's per-module flip and omnikin's whole-robot flips (with and without cosine
compensation), desaturation, least-squares forward kinematics, the residual, the odometry step
(with and without a gyro), the exponential and P-I laws, module states about a centre of rotation
and the steering rate limit — equals the library on 1000 random inputs
(1e-12 relative in double, 1e-5 in float)."""

from __future__ import annotations

import math
import shutil
import subprocess

import numpy as np
import pytest

import omnikin
from omnikin.cli import main
from omnikin.geometry import wrap_angle
from omnikin.interop.c_export import to_c, write_c
from omnikin.kinematics.swerve import ModuleStates, SwerveModule, SwerveRobot
from omnikin.kinematics.swerve_odometry import swerve_odometry_step
from omnikin.kinematics.swerve_optimise import optimise_modules, steer_towards

#: builds and runs a C compiler
pytestmark = pytest.mark.slow

CC = shutil.which("cc") or shutil.which("gcc")
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (apt-get install gcc)")
WARNINGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
CASES = 1000
EXAMPLES = omnikin.data.example_path("robots")


def _random_swerve(seed: int) -> SwerveRobot:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 8))
    return SwerveRobot(
        [
            SwerveModule(
                float(rng.uniform(-0.6, 0.6)),
                float(rng.uniform(-0.6, 0.6)),
                float(rng.uniform(0.03, 0.1)),
            )
            for _ in range(n)
        ],
        name=f"random-{seed}",
    )


ROBOTS = {
    "swerve_square": omnikin.load_robot(EXAMPLES / "swerve_square.yaml", swerve=True),
    "swerve_three": omnikin.load_robot(EXAMPLES / "swerve_three.yaml", swerve=True),
    "swerve_six_long": omnikin.load_robot(EXAMPLES / "swerve_six_long.yaml", swerve=True),
    "random_3": _random_swerve(3),
    "random_4": _random_swerve(4),
}

DRIVER = r"""
#include <stdio.h>
#include "sw.h"
#define N SW_N_MODULES
static int get(T *x, int k) { int i; double d; for (i = 0; i < k; ++i) { if (scanf("%lf", &d) != 1) return 0; x[i] = (T)d; } return 1; }
static void put(const T *x, int k) { int i; for (i = 0; i < k; ++i) printf(" %.17g", (double)x[i]); }
static void states(T *s, T *a, const T *s0, const T *a0) { int i; for (i = 0; i < N; ++i) { s[i] = s0[i]; a[i] = a0[i]; } }
int main(void) {
    T twist[3], theta, prev[N], speed[N], angle[N], cur[N], limit, pose[3], dphi[N], heading;
    T ref[3], rv[3], gain, s[N], a[N], v[3], x, p2[3], centre[2], dt, integral[3], ki;
    int i, c;
    while (get(twist, 3) && get(&theta, 1) && get(prev, N) && get(speed, N) && get(angle, N)
           && get(cur, N) && get(&limit, 1) && get(pose, 3) && get(dphi, N) && get(&heading, 1)
           && get(ref, 3) && get(rv, 3) && get(&gain, 1) && get(centre, 2) && get(&dt, 1)
           && get(integral, 3) && get(&ki, 1)) {
        sw_module_states(twist, prev, s, a); put(s, N); put(a, N);
        sw_module_states(twist, NULL, s, a); put(s, N); put(a, N);
        sw_module_states_world(twist, theta, prev, s, a); put(s, N); put(a, N);
        for (c = 0; c < 2; ++c) {
            states(s, a, speed, angle); sw_optimise_module(s, a, cur, c); put(s, N); put(a, N);
            states(s, a, speed, angle); sw_optimise_robot(s, a, cur, c); put(s, N); put(a, N);
        }
        for (i = 0; i < N; ++i) s[i] = speed[i];
        x = sw_desaturate(s, limit); put(s, N); put(&x, 1);
        sw_fk_body(speed, angle, v); put(v, 3);
        sw_fk_world(speed, angle, theta, v); put(v, 3);
        x = sw_residual(speed, angle); put(&x, 1);
        for (i = 0; i < 3; ++i) p2[i] = pose[i];
        sw_odometry_step(p2, dphi, angle); put(p2, 3);
        for (i = 0; i < 3; ++i) p2[i] = pose[i];
        sw_odometry_step_gyro(p2, dphi, angle, heading); put(p2, 3);
        sw_exponential(pose, ref, rv, gain, prev, s, a); put(s, N); put(a, N);
        sw_pi(pose, ref, rv, gain, ki, dt, limit, integral, prev, s, a);
        put(s, N); put(a, N); put(integral, 3);
        sw_module_states_about(twist, centre, prev, s, a); put(s, N); put(a, N);
        states(s, a, speed, angle); sw_steer_limit(a, cur, dt); put(a, N);
        printf("\n");
    }
    return 0;
}
"""

ORDER = (
    "twist theta prev speed angle cur limit pose dphi heading ref rv gain centre dt integral ki"
).split()


def _build(tmp_path, robot, c_type, flags):
    write_c(to_c(robot, c_type=c_type, prefix="sw"), tmp_path / "gen")
    driver = (
        DRIVER.replace("T ", f"{c_type} ")
        .replace("(T)", f"({c_type})")
        .replace("const T", f"const {c_type}")
        .replace("T *", f"{c_type} *")
    )
    (tmp_path / "gen" / "driver.c").write_text(driver)
    exe = tmp_path / "drv"
    subprocess.run(
        [
            CC,
            *WARNINGS,
            *flags,
            "-I",
            str(tmp_path / "gen"),
            str(tmp_path / "gen" / "driver.c"),
            str(tmp_path / "gen" / "sw.c"),
            "-o",
            str(exe),
            "-lm",
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    return exe


def _inputs(robot, seed, c_type, near_share=0.3):
    rng = np.random.default_rng(seed)
    n = robot.n_modules
    twist = rng.uniform(-3, 3, (CASES, 3))
    twist[rng.random(CASES) < 0.1] = 0.0  # at rest: every module keeps its angle
    cur = rng.uniform(-math.pi, math.pi, (CASES, n))
    angle = rng.uniform(-4, 4, (CASES, n))
    near = rng.random(CASES) < near_share  # all modules need about 90°: the #5313 family
    angle[near] = cur[near] + math.pi / 2 + rng.normal(0, 0.05, (int(near.sum()), n))
    speed = rng.uniform(-60, 60, (CASES, n))
    speed[rng.random((CASES, n)) < 0.1] = 0.0  # modules at rest
    cols = {
        "twist": twist,
        "theta": rng.uniform(-7, 7, (CASES, 1)),
        "prev": rng.uniform(-4, 4, (CASES, n)),
        "speed": speed,
        "angle": angle,
        "cur": cur,
        "limit": rng.uniform(1, 60, (CASES, 1)),
        "pose": rng.uniform(-5, 5, (CASES, 3)),
        "dphi": rng.uniform(-2, 2, (CASES, n)) * rng.choice([1e-6, 1e-3, 1.0], (CASES, 1)),
        "heading": rng.uniform(-7, 7, (CASES, 1)),
        "ref": rng.uniform(-5, 5, (CASES, 3)),
        "rv": rng.uniform(-2, 2, (CASES, 3)),
        "gain": rng.uniform(0.1, 5, (CASES, 1)),
        "centre": rng.uniform(-0.5, 0.5, (CASES, 2)),
        "dt": rng.choice([0.005, 0.02, 0.5], (CASES, 1)),
        "integral": rng.uniform(-1, 1, (CASES, 3)),
        "ki": rng.uniform(0.0, 2.0, (CASES, 1)),
    }
    if c_type == "float":  # the C code sees float inputs: give Python the same
        cols = {k: v.astype(np.float32).astype(float) for k, v in cols.items()}
    return cols


def _expected(robot, c):
    rows = []
    radii = robot.radii
    for k in range(CASES):
        tw, th, prev = c["twist"][k], float(c["theta"][k, 0]), c["prev"][k]
        st = ModuleStates(c["speed"][k], c["angle"][k])
        cur, lim = c["cur"][k], float(c["limit"][k, 0])
        pose, dphi = c["pose"][k], c["dphi"][k]
        row = []
        for s in (
            robot.module_states(tw, previous_angles=prev),
            robot.module_states(tw),
            robot.module_states(tw, theta=th, previous_angles=prev),
        ):
            row += [("speed", s.speeds), ("angle", s.angles)]
        for cos in (False, True):
            for method in ("module", "robot"):
                o = optimise_modules(robot, st, cur, method=method, cosine_compensation=cos)
                # speeds relative to the commanded |speed| (cos δ near 90° is ill-conditioned)
                row += [("flipped", (o.speeds, st.speeds)), ("angle", o.angles)]
        peak = float(np.max(np.abs(st.speeds)))
        scale = 1.0 if peak <= lim else lim / peak
        row += [("speed", st.speeds * scale), ("scale", [scale])]
        row += [("twist", robot.body_twist(st)), ("twist", robot.world_velocity(st, th))]
        row += [("residual", [float(np.linalg.norm(robot.residual(st)))])]
        dist = radii * dphi
        row += [("pose", swerve_odometry_step(robot, pose, dist, st.angles)[0])]
        h = float(c["heading"][k, 0])
        row += [("pose", swerve_odometry_step(robot, pose, dist, st.angles, heading=h)[0])]
        e = pose - c["ref"][k]
        e[2] = wrap_angle(e[2])
        v = c["rv"][k] - float(c["gain"][k, 0]) * e
        s = robot.module_states(v, theta=float(pose[2]), previous_angles=prev)
        row += [("speed", s.speeds), ("angle", s.angles)]
        # the P-I law (Eq.38) with anti-windup on the module spins, its kp = gain
        integral, dt = c["integral"][k], float(c["dt"][k, 0])
        v = c["rv"][k] - float(c["gain"][k, 0]) * e + float(c["ki"][k, 0]) * integral
        s = robot.module_states(v, theta=float(pose[2]), previous_angles=prev)
        held = float(np.max(s.speeds)) > lim
        row += [("speed", s.speeds), ("angle", s.angles)]
        row += [("integral", integral if held else integral - dt * e)]
        s = robot.module_states(tw, center=c["centre"][k], previous_angles=prev)
        row += [("speed", s.speeds), ("angle", s.angles)]
        row += [("angle", steer_towards(cur, st.angles, robot.steering_rate_limits * dt))]
        rows.append(row)
    return rows


def _run(exe, c):
    text = "\n".join(
        " ".join(repr(float(x)) for name in ORDER for x in c[name][k]) for k in range(CASES)
    )
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True).stdout
    return np.array([[float(x) for x in line.split()] for line in out.splitlines()])


def _compare(got, rows, rtol):
    assert got.shape[0] == CASES
    worst = {}
    for k in range(CASES):
        pos = 0
        for kind, want in rows[k]:
            ref = None
            if kind == "flipped":
                want, ref = want
            want = np.atleast_1d(np.asarray(want, dtype=float))
            have = got[k, pos : pos + want.size]
            pos += want.size
            if kind == "angle":  # in (−π, π]: compare on the circle, absolute
                err = float(np.max(np.abs(np.angle(np.exp(1j * (have - want))))))
                assert np.all((have > -math.pi) & (have <= math.pi)), (k, have)
            else:
                scale = max(
                    float(np.max(np.abs(want if ref is None else ref))),
                    1.0 if kind == "residual" else 1e-300,
                )
                err = float(np.max(np.abs(have - want))) / scale
            worst[kind] = max(worst.get(kind, 0.0), err)
            assert err <= rtol, (kind, k, have, want, err)
        assert pos == got.shape[1]
    return worst


@needs_cc
@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_double_equals_the_library(tmp_path, name):
    robot = ROBOTS[name]
    exe = _build(tmp_path, robot, "double", ["-O2"])
    c = _inputs(robot, 11, "double")
    _compare(_run(exe, c), _expected(robot, c), 1e-12)


@needs_cc
def test_float_equals_the_library_to_float_precision(tmp_path):
    robot = ROBOTS["swerve_square"]
    exe = _build(tmp_path, robot, "float", ["-O2"])
    # a module within float rounding of the 90° threshold may flip the other way in float:
    # turns within 1e-4 rad of it are moved 2e-4 rad away (in float, as the code sees them);
    # the whole-robot choice's ties are within 1e-5 rad in float (1e-12 in double)
    c = _inputs(robot, 12, "float")
    d = np.abs(wrap_angle(c["angle"] - c["cur"]))
    close = np.abs(d - math.pi / 2) < 1e-4
    c["angle"] = np.where(close, c["angle"] + 2e-4 * np.sign(d - math.pi / 2 + 1e-300), c["angle"])
    c["angle"] = c["angle"].astype(np.float32).astype(float)
    d = np.abs(wrap_angle(c["angle"] - c["cur"]))
    assert np.min(np.abs(d - math.pi / 2)) > 5e-5
    _compare(_run(exe, c), _expected(robot, c), 1e-5)


@needs_cc
def test_clean_under_address_and_undefined_behaviour_sanitizers(tmp_path):
    robot = ROBOTS["swerve_six_long"]
    try:
        exe = _build(
            tmp_path,
            robot,
            "double",
            ["-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all"],
        )
    except subprocess.CalledProcessError as exc:
        if "asan" in exc.stderr.lower() or "cannot find" in exc.stderr.lower():
            pytest.skip(f"the compiler has no sanitizer runtime: {exc.stderr[:200]}")
        raise
    c = _inputs(robot, 13, "double")
    _compare(_run(exe, c), _expected(robot, c), 1e-12)


@needs_cc
def test_the_5313_case_turns_every_module_the_same_way_in_c(tmp_path):
    # three modules need +88°, one +92° from angle 0: WPILib's rule turns that one by −88°
    robot = ROBOTS["swerve_square"]
    exe = _build(tmp_path, robot, "double", ["-O2"])
    c = _inputs(robot, 14, "double")
    c = {k: v[:1].copy() for k, v in c.items()}
    c["speed"][0] = 20.0
    c["angle"][0] = np.radians([88.0, 88.0, 88.0, 92.0])
    c["cur"][0] = 0.0
    out = subprocess.run(
        [str(exe)],
        input=" ".join(repr(float(x)) for name in ORDER for x in c[name][0]),
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    n = 4
    vals = np.array([float(x) for x in out])
    module = vals[6 * n : 8 * n]  # after the three module-state blocks
    robot_ = vals[8 * n : 10 * n]
    np.testing.assert_allclose(np.degrees(module[n:]), [88, 88, 88, -88], atol=1e-12)
    np.testing.assert_array_equal(module[:n], [20, 20, 20, -20])
    np.testing.assert_allclose(np.degrees(robot_[n:]), [88, 88, 88, 92], atol=1e-12)
    np.testing.assert_array_equal(robot_[:n], [20, 20, 20, 20])


@needs_cc
def test_export_c_of_a_swerve_file_compiles_and_main_runs(tmp_path, capsys):
    out = tmp_path / "c"
    robot_file = EXAMPLES / "swerve_three.yaml"
    assert main(["export", "c", str(robot_file), "--out", str(out), "--prefix", "tri"]) == 0
    assert capsys.readouterr().out == (
        f"wrote 3 files to {out}: tri.h, tri.c, main.c (3 swerve modules, double)\n"
    )
    assert sorted(p.name for p in out.iterdir()) == ["main.c", "tri.c", "tri.h"]
    exe = tmp_path / "m"
    subprocess.run(
        [CC, *WARNINGS, "-O2", str(out / "main.c"), str(out / "tri.c"), "-o", str(exe), "-lm"],
        check=True,
    )
    text = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    robot = omnikin.load_robot(robot_file, swerve=True)
    st = optimise_modules(robot, robot.module_states([0.5, 0.3, 0.8]), [0.0] * 3)
    for i, (s, a) in enumerate(zip(st.speeds, st.angles)):
        assert f"module {i + 1}: {s:.6f} rad/s at {a:.6f} rad\n" in text
    assert "back: v_x = 0.500000 m/s, v_y = 0.300000 m/s, omega = 0.800000 rad/s" in text
    pose = np.zeros(3)
    for _ in range(100):
        pose = swerve_odometry_step(robot, pose, robot.radii * st.speeds * 0.01, st.angles)[0]
    assert f"after 1 s: x = {pose[0]:.6f} m, y = {pose[1]:.6f} m, theta = {pose[2]:.6f} rad" in text


def test_the_header_names_the_modules_and_units():
    code = to_c(ROBOTS["swerve_square"], prefix="sw", source_name="swerve_square.yaml")
    h = code.header
    assert "#define SW_N_MODULES 4" in h and "#define SW_N_WHEELS SW_N_MODULES" in h
    assert " *   M1: x = 0.29 m, y = 0.29 m, r = 0.0508 m, steering rate limit 12 rad/s" in h
    for name in (
        "module_states",
        "module_states_world",
        "optimise_module",
        "optimise_robot",
        "desaturate",
        "fk_body",
        "fk_world",
        "residual",
        "odometry_step",
        "odometry_step_gyro",
        "exponential",
        "wrap",
    ):
        assert f" sw_{name}(" in h and f" sw_{name}(" in code.source, name
    assert "malloc" not in code.source and "#include <math.h>" in code.source
