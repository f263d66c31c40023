"""Swerve kinematics against robotpy-wpimath in one run: IK for one command (omnikin
``SwerveRobot.module_states`` vs ``SwerveDrive4Kinematics.toSwerveModuleStates``, both from three
numbers, the ratio printed), and the numbers docs/swerve.md quotes: agreement with WPILib on 1000
random cases, WPILib's translational drift after desaturating a discretised command
(allwpilib #7332) beside omnikin's, and the yaw of the steering transition in near-90° cases
(allwpilib #5313).  No target is asserted; run ``python benchmarks/bench_swerve.py``."""

from __future__ import annotations

import math
import time

import numpy as np
from wpimath.geometry import Translation2d
from wpimath.kinematics import ChassisSpeeds, SwerveDrive4Kinematics

from omnikin.geometry import se2_exp, wrap_angle
from omnikin.kinematics.discretize import discretize
from omnikin.kinematics.swerve import ModuleStates, SwerveRobot
from omnikin.kinematics.swerve_limits import limit_discrete_twist
from omnikin.kinematics.swerve_optimise import optimise_modules, steering_turns
from omnikin.simulation.swerve_plant import transition_yaw

R = 0.0508
ROBOT = SwerveRobot.square(0.29, R, steering_rate_limit=12.0)
KIN = SwerveDrive4Kinematics(*(Translation2d(*p) for p in ROBOT.positions))


def per_call(fn, calls: int = 20000, repeats: int = 7) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


def ik_timing() -> None:
    """Interleaved repeats (a busy machine slows both alike), best repeat of each: the
    ModuleStates path and the control-loop tuple path, each against wpimath from three
    numbers (ChassisSpeeds built in the call, as a robot program does)."""
    ours_fn = lambda: ROBOT.module_states([1.0, 0.5, 2.0])
    tuple_fn = lambda: ROBOT.module_states_tuple(1.0, 0.5, 2.0)
    wpi_fn = lambda: KIN.toSwerveModuleStates(ChassisSpeeds(1.0, 0.5, 2.0))
    ours = tup = wpi = math.inf
    for _ in range(15):
        ours = min(ours, per_call(ours_fn, 5000, 1))
        tup = min(tup, per_call(tuple_fn, 5000, 1))
        wpi = min(wpi, per_call(wpi_fn, 5000, 1))
    print(
        f"IK one command, 4 modules: wpimath toSwerveModuleStates {wpi * 1e6:.2f} us; omnikin "
        f"module_states_tuple {tup * 1e6:.2f} us (ratio omnikin/wpimath {tup / wpi:.2f}), "
        f"module_states -> ModuleStates {ours * 1e6:.2f} us (ratio {ours / wpi:.2f})"
    )


def agreement() -> None:
    rng = np.random.default_rng(1)
    worst = [0.0, 0.0, 0.0]
    for _ in range(1000):
        twist = rng.uniform([-4, -4, -8], [4, 4, 8])
        ref = KIN.toSwerveModuleStates(ChassisSpeeds(*twist))
        s = ROBOT.module_states(twist)
        worst[0] = max(worst[0], float(np.max(np.abs(s.speeds * R - [m.speed for m in ref]))))
        worst[1] = max(
            worst[1], float(np.max(np.abs(wrap_angle(s.angles - [m.angle.radians() for m in ref]))))
        )
        ch = KIN.toChassisSpeeds(ref)
        worst[2] = max(
            worst[2], float(np.max(np.abs(ROBOT.body_twist(s) - [ch.vx, ch.vy, ch.omega])))
        )
    print(
        f"1000 random twists: |speed - WPILib| <= {worst[0]:.1e} m/s, |angle| <= "
        f"{worst[1]:.1e} rad, |FK twist| <= {worst[2]:.1e}"
    )


def drift_7332() -> None:
    rng = np.random.default_rng(7332)
    dt = 0.02
    wpi, ours = [], []
    for _ in range(1000):
        twist = rng.uniform([-5, -5, -10], [5, 5, 10])
        top = rng.uniform(1.0, 4.0)
        disc = ChassisSpeeds.discretize(ChassisSpeeds(*twist), dt)
        st = SwerveDrive4Kinematics.desaturateWheelSpeeds(KIN.toSwerveModuleStates(disc), top)
        held = KIN.toChassisSpeeds(st)
        d = twist[:2] / np.linalg.norm(twist[:2])
        p = se2_exp([held.vx, held.vy, held.omega], dt)
        wpi.append(abs(p[0] * d[1] - p[1] * d[0]))
        lim, _ = limit_discrete_twist(ROBOT, twist, dt, top / R)
        q = se2_exp(lim, dt)
        ours.append(abs(q[0] * d[1] - q[1] * d[0]))
    wpi, ours = np.array(wpi), np.array(ours)
    print(
        f"#7332 sideways drift per 20 ms step (1000 random saturated commands): WPILib "
        f"desaturate(discretize) median {np.median(wpi) * 1e3:.3f} mm, max "
        f"{wpi.max() * 1e3:.3f} mm; omnikin limit_discrete_twist max {ours.max():.1e} m"
    )
    # one representative case: 4 m/s forward, 6 rad/s, modules limited to 3 m/s
    twist = np.array([4.0, 0.0, 6.0])
    disc = ChassisSpeeds.discretize(ChassisSpeeds(*twist), dt)
    st = SwerveDrive4Kinematics.desaturateWheelSpeeds(KIN.toSwerveModuleStates(disc), 3.0)
    held = KIN.toChassisSpeeds(st)
    p = se2_exp([held.vx, held.vy, held.omega], dt)
    print(
        f"#7332 case vx = 4 m/s, omega = 6 rad/s, module limit 3 m/s, dt = 20 ms: WPILib "
        f"heads {math.degrees(math.atan2(p[1], p[0])):.3f} deg off the command per step "
        f"({abs(p[1]) * 1e3:.3f} mm sideways); omnikin "
        f"{math.degrees(math.atan2(*se2_exp(limit_discrete_twist(ROBOT, twist, dt, 3.0 / R)[0], dt)[1::-1])):.1e} deg"
    )


def yaw_5313() -> None:
    target = ModuleStates([3.0 / R] * 4, np.radians([88, 88, 88, 92]))
    for label, cur in (("targets 88/88/88/92 from 0", np.zeros(4)),):
        y_o = transition_yaw(ROBOT, target, cur)
        y_w = transition_yaw(ROBOT, target, cur, optimise="module")
        t_o = np.degrees(steering_turns(cur, optimise_modules(ROBOT, target, cur).angles))
        t_w = np.degrees(
            steering_turns(cur, optimise_modules(ROBOT, target, cur, method="module").angles)
        )
        print(
            f"#5313 {label}, 3 m/s, 12 rad/s steering: turns omnikin {np.round(t_o, 1)} "
            f"yaw {math.degrees(y_o):.2f} deg; WPILib {np.round(t_w, 1)} yaw "
            f"{math.degrees(y_w):.2f} deg"
        )
    rng = np.random.default_rng(5313)
    yo, yw = [], []
    for _ in range(100):
        base = rng.uniform(-math.pi, math.pi)
        cur = base + np.radians(rng.uniform(-3, 3, 4))
        vy = rng.uniform(1.0, 4.0) * rng.choice([-1, 1])
        tw = np.array([rng.uniform(-0.05, 0.05) * abs(vy), vy, rng.uniform(-0.1, 0.1) * vy])
        c, s = math.cos(base), math.sin(base)
        body = np.array([c * tw[0] - s * tw[1], s * tw[0] + c * tw[1], tw[2]])
        tg = ROBOT.module_states(body)
        yo.append(abs(transition_yaw(ROBOT, tg, cur, dt=2e-3)))
        yw.append(abs(transition_yaw(ROBOT, tg, cur, dt=2e-3, optimise="module")))
    yo, yw = np.degrees(yo), np.degrees(yw)
    print(
        f"#5313 100 random near-90 deg transitions: |yaw| omnikin median {np.median(yo):.2f}, "
        f"max {yo.max():.2f} deg; WPILib median {np.median(yw):.2f}, max {yw.max():.2f} deg"
    )


def discretize_accuracy() -> None:
    import mpmath

    worst_o = worst_w = 0.0
    for phi in np.geomspace(1e-6, 3.0, 200):
        v = [3.7, -2.1, phi / 0.02]
        with mpmath.workdps(40):
            h = mpmath.mpf(phi) / 2
            a = h * mpmath.cot(h)
            x, y = mpmath.mpf(v[0]), mpmath.mpf(v[1])
            exact = np.array([float(a * x + h * y), float(-h * x + a * y), v[2]])
        c = ChassisSpeeds.discretize(ChassisSpeeds(*v), 0.02)
        worst_o = max(worst_o, float(np.max(np.abs(discretize(v, 0.02) - exact))))
        worst_w = max(worst_w, float(np.max(np.abs(np.array([c.vx, c.vy, c.omega]) - exact))))
    print(
        f"discretize vs 40-digit exact, omega*dt in [1e-6, 3]: omnikin {worst_o:.1e}, "
        f"WPILib {worst_w:.1e} m/s"
    )


def physics() -> None:
    try:
        import mujoco  # noqa: F401

        from omnikin.physics.swerve_model import load_swerve_model, swerve_open_loop
    except ImportError:
        print("MuJoCo swerve model: mujoco not installed, skipped")
        return
    from omnikin.formats.robot_file import load_robot

    for name in ("swerve_square", "swerve_three", "swerve_six_long"):
        robot = load_robot(f"examples/robots/{name}.yaml", swerve=True)
        rep = swerve_open_loop(load_swerve_model(robot))
        print(
            f"MuJoCo swerve model {name}: open-loop twist error max {100 * rep.max_error:.2f} % "
            f"over 12 twists (0.5 m/s), real-time factor {rep.real_time_factor:.0f}x"
        )


def time_optimal_vs_wpilib() -> None:
    """WPILib's TrajectoryGenerator + SwerveDrive4KinematicsConstraint (module speed r·L m/s,
    path acceleration r·α) on tangent-heading paths; omnikin's swerve planner through WPILib's
    own path points with the same module speed limit L and module drive acceleration α."""
    from wpimath.geometry import Pose2d
    from wpimath.trajectory import TrajectoryConfig, TrajectoryGenerator
    from wpimath.trajectory.constraint import SwerveDrive4KinematicsConstraint

    from omnikin.planning.swerve_time_optimal import (
        module_rates,
        swerve_time_optimal_trajectory,
    )

    lim, acc = 60.0, 150.0  # rad/s, rad/s²: 3.05 m/s, 7.6 m/s² at the rim
    robot = SwerveRobot.square(0.29, R)  # no steering limit: WPILib has none
    paths = {
        "S-curve (3 m)": (
            Pose2d(0, 0, 0),
            [Translation2d(1, 1), Translation2d(2, -1)],
            Pose2d(3, 0, 0),
        ),
        "straight (4 m)": (Pose2d(0, 0, 0), [Translation2d(2, 0)], Pose2d(4, 0, 0)),
        "slalom (5 m)": (
            Pose2d(0, 0, 0.5),
            [Translation2d(1.5, 1.2), Translation2d(3, 0.3), Translation2d(4, 1.5)],
            Pose2d(5, 2.5, 0.8),
        ),
    }
    for name, (start, interior, end) in paths.items():
        for case, wp_acc, om_acc in (("speed only", 1e6, None), ("speed + accel", R * acc, acc)):
            config = TrajectoryConfig(10.0, wp_acc)
            config.addConstraint(SwerveDrive4KinematicsConstraint(KIN, R * lim))
            wp = TrajectoryGenerator.generateTrajectory(start, interior, end, config)
            pts = np.array([[st.pose.X(), st.pose.Y()] for st in wp.states()])
            keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9])
            om = swerve_time_optimal_trajectory(
                robot, pts[keep], wheel_speed_limit=lim, wheel_acceleration_limit=om_acc
            )
            t = np.arange(0.0, om.duration, 1e-3)
            spin, _ = module_rates(om, t)
            u, du = om.wheel_state(t)
            p, dp = u.reshape(t.size, -1, 2), du.reshape(t.size, -1, 2)
            along = np.where(
                spin > 0,
                (p[..., 0] * dp[..., 0] + p[..., 1] * dp[..., 1]) / np.where(spin > 0, spin, 1.0),
                0.0,
            )
            # WPILib replayed through omnikin's kinematics on a 1 ms grid
            tw = np.arange(0.0, wp.totalTime(), 1e-3)
            sw = np.array(
                [
                    robot.module_states([st.velocity, 0.0, st.velocity * st.curvature]).speeds
                    for st in (wp.sample(float(tk)) for tk in tw)
                ]
            )
            acc_w = np.abs(np.diff(sw, axis=0)).max() / 1e-3
            extra = (
                ""
                if om_acc is None
                else f", drive acceleration omnikin {np.abs(along).max() / acc:.3f} alpha, "
                f"WPILib {acc_w / acc:.2f} alpha"
            )
            print(
                f"time-optimal {name}, {case}: WPILib {wp.totalTime():.3f} s, omnikin "
                f"{om.duration:.3f} s (WPILib/omnikin {wp.totalTime() / om.duration:.3f}); "
                f"peak module spin omnikin {spin.max() / lim:.4f} L, WPILib "
                f"{sw.max() / lim:.4f} L{extra}"
            )


def main() -> int:
    time_optimal_vs_wpilib()
    physics()
    ik_timing()
    agreement()
    drift_7332()
    yaw_5313()
    discretize_accuracy()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
