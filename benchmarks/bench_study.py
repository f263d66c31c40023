"""Benchmark of studies: Dask LocalCluster throughput against the in-process batch engine.

    python benchmarks/bench_study.py [--quick]

* Ideal plant: one study of G robots x R runs (static targets, model-based law, 1000 steps, four
  gains and random initial positions), run
  (a) as plain ``simulate_batch`` calls, one per robot, 2 threads — the in-process batch engine;
  (b) as ``run_study`` in this process (chunks, Parquet files, final table);
  (c) as ``run_study`` on a 2-worker ``LocalCluster`` (one thread each, the same 2 cores), after
      a warm-up study so that worker start-up (reported apart) is not counted.
  The three alternate, best of 3 repeats (the machine is shared).
  Reported: robot-steps/s of each and (c)/(a) (target >= 70 %), and the overheads: pickled bytes
  per chunk (task + cases out, table back), the time to write one chunk file, Dask's time per
  task beyond the compute.
* Physics plant: cases/s of a small physics study on 1 and 2 workers (and in-process).
* Sensing study (ideal plant, EKF with encoders, gyro and a pose sensor, slip detector, one
  injected slip; each case its own closed loop): cases/s in-process and on 1 and 2 workers.

Prints a table and writes ``benchmarks/results/study.json`` (atomically).  Not a test.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pickle
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "study.json"


def ideal_study(groups: int, runs: int, chunk: int):
    from omnikin.study import study_from_mapping

    betas = np.linspace(20, 60, groups).round(6).tolist()
    return study_from_mapping(
        {
            "name": "bench ideal",
            "scenario": {
                "robot": {"preset": "four_mecanum"},
                "controller": {"type": "exponential", "gain": 1.0},
                "target": {"type": "static", "x": 1.0, "y": 0.5, "theta_deg": 60},
                "initial_pose": {"x": 0, "y": 0},
                "duration": 10,
                "dt": 0.01,
                "integrator": "euler",
            },
            "parameters": {
                "wheels[*].beta_deg": {"grid": betas, "signs": [-1, 1, -1, 1]},
                "controller.gain": {"grid": [0.5, 1.0, 2.0, 3.0]},
                "initial_pose.x": {"uniform": [-2, 2]},
                "initial_pose.y": {"uniform": [-2, 2]},
            },
            "samples": runs // 4,
            "seed": 1,
            "chunk_size": chunk,
            "metrics": ["settling_time", "iae", "peak_wheel_speed"],
        },
        "bench.yaml",
    )


def physics_study(cases: int):
    from omnikin.study import study_from_mapping

    return study_from_mapping(
        {
            "name": "bench physics",
            "scenario": {
                "robot": {"preset": "four_mecanum"},
                "controller": {"type": "exponential", "gain": 1.0},
                "target": {"type": "static", "x": 0.3, "y": 0.2, "theta_deg": 20},
                "initial_pose": {"x": 0, "y": 0},
                "duration": 2.0,
                "dt": 0.01,
                "wheel_speed_limit": 30,
            },
            "plant": {"type": "physics", "rollers": 10},
            "parameters": {"controller.gain": {"linspace": [0.5, 0.5 + 0.1 * (cases - 1), cases]}},
            "metrics": ["iae", "final_error"],
        },
        "bench-physics.yaml",
    )


def sensing_study(cases: int, chunk: int | None = None):
    from omnikin.study import study_from_mapping

    noise = np.linspace(0.0, 2e-3, cases // 2).round(9).tolist()
    data = {
        "name": "bench sensing",
        "scenario": {
            "robot": {"preset": "four_mecanum"},
            "controller": {"type": "exponential", "gain": 2.0},
            "target": {"type": "trajectory", "x": "sin(t)", "y": "1 - cos(t)"},
            "initial_pose": {"x": 0, "y": 0},
            "duration": 10.0,
            "dt": 0.01,
            "wheel_speed_limit": 40,
            "sensors": {
                "encoders": {},
                "gyro": {"noise_density": 2e-4, "bias": 2e-3},
                "pose": {"rate": 10, "latency": 0.05},
            },
            "estimator": {"type": "ekf"},
            "slip_detector": {},
            "slip": {"events": [{"wheel": 2, "start": 4.0, "duration": 0.5, "fraction": 0.3}]},
        },
        "parameters": {
            "sensors.encoders.noise": {"grid": noise},
            "slip.events[0].fraction": {"grid": [0.1, 0.4]},
        },
        "seed": 1,
        "metrics": ["mean_error", "estimate_rms_error", "slip_detection_rate"],
    }
    if chunk is not None:
        data["chunk_size"] = chunk
    return study_from_mapping(data, "bench-sensing.yaml")


def engine_only(study) -> float:
    """Seconds of the plain batch engine over the study's robots (2 threads)."""
    import omnikin
    from omnikin.study.parameters import case_pose, case_robot

    sc = study.base
    t0 = time.perf_counter()
    for group in _groups(study):
        cases = [study.cases[i] for i in group]
        robot = case_robot(sc.robot, cases[0].params, study.parameters)
        poses = np.array([case_pose(sc.initial_pose, c.params, "initial_pose") for c in cases])
        omnikin.simulate_batch(
            robot,
            sc.controller,
            targets=sc.target.pose,
            initial_poses=poses,
            duration=sc.duration,
            dt=sc.dt,
            integrator=sc.integrator,
            gains={"gain": np.array([c.params["controller.gain"] for c in cases])},
            threads=2,
        )
    return time.perf_counter() - t0


def warm_up() -> None:
    """Load the batch kernels (numba's cache) in a worker."""
    engine_only(ideal_study(1, 64, 64))


def _groups(study):
    groups: dict = {}
    for c in study.cases:
        groups.setdefault(study.group_key(c), []).append(c.index)
    return list(groups.values())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller studies")
    args = ap.parse_args(argv)
    from omnikin.study import dask_client, run_study
    from omnikin.study.execute import chunk_payload, chunk_table, chunk_task, run_chunk
    from omnikin.study.store import write_table

    groups, runs = (4, 8192) if args.quick else (8, 32768)
    chunk = 8192
    study = ideal_study(groups, runs, chunk)
    steps = study.n_steps
    robot_steps = study.n_cases * steps
    out = {
        "python": platform.python_version(),
        "cases": study.n_cases,
        "steps": steps,
        "chunks": len(study.chunks),
        "chunk_size": chunk,
        "load_average_start": list(os.getloadavg()),
    }

    engine_only(ideal_study(1, 64, 64))  # compile / load the kernels
    repeats = 2 if args.quick else 3
    out["repeats"] = repeats
    with tempfile.TemporaryDirectory() as tmp:
        # overheads of one chunk: serialised sizes and the chunk-file write
        task = chunk_task(study, threads=1)
        payload = chunk_payload(study, study.chunks[0])
        result = run_chunk(task, payload)
        cols = chunk_table(study, study.chunks[0], result)
        out["bytes_task"] = len(pickle.dumps(task))
        out["bytes_cases_per_chunk"] = len(pickle.dumps(payload))
        out["bytes_result_per_chunk"] = len(pickle.dumps(result))
        t0 = time.perf_counter()
        t_pickle = 0.0
        for _ in range(5):
            s0 = time.perf_counter()
            pickle.loads(pickle.dumps((task, payload)))
            pickle.loads(pickle.dumps(result))
            t_pickle += time.perf_counter() - s0
        out["serialise_s_per_chunk"] = t_pickle / 5
        from omnikin.study.execute import table_columns

        t0 = time.perf_counter()
        for k in range(5):
            write_table(Path(tmp) / f"w{k}.parquet", cols, table_columns(study), "parquet")
        out["write_s_per_chunk"] = (time.perf_counter() - t0) / 5

        t0 = time.perf_counter()
        with dask_client(workers=2, dashboard=False) as client:
            out["cluster_start_s"] = time.perf_counter() - t0
            t0 = time.perf_counter()
            client.run(warm_up)  # every worker loads the kernels
            run_study(ideal_study(2, 64, 64), Path(tmp) / "warm", client=client)
            out["worker_warmup_s"] = time.perf_counter() - t0
            # the machine is shared: alternate the three, best of the repeats
            t_engine = t_inproc = t_cluster = math.inf
            for r in range(repeats):
                t_engine = min(t_engine, engine_only(study))
                t_inproc = min(t_inproc, run_study(study, Path(tmp) / f"a{r}").elapsed)
                t_cluster = min(
                    t_cluster, run_study(study, Path(tmp) / f"b{r}", client=client).elapsed
                )
        phys = physics_study(4 if args.quick else 8)
        t_phys = dict.fromkeys(("in-process", "1 worker", "2 workers"), math.inf)
        run_study(physics_study(1), Path(tmp) / "pwarm")  # import MuJoCo once
        with (
            dask_client(workers=1, dashboard=False) as one,
            dask_client(workers=2, dashboard=False) as two,
        ):
            run_study(physics_study(1), Path(tmp) / "pw1", client=one)
            run_study(physics_study(2), Path(tmp) / "pw2", client=two)
            for r in range(repeats):
                for key, client in (("in-process", None), ("1 worker", one), ("2 workers", two)):
                    t_phys[key] = min(
                        t_phys[key],
                        run_study(phys, Path(tmp) / f"p{key[0]}{r}", client=client).elapsed,
                    )

        sens = sensing_study(8 if args.quick else 32)
        t_sens = dict.fromkeys(("in-process", "1 worker", "2 workers"), math.inf)
        with (
            dask_client(workers=1, dashboard=False) as one,
            dask_client(workers=2, dashboard=False) as two,
        ):
            run_study(sensing_study(2), Path(tmp) / "sw1", client=one)  # imports, warm caches
            run_study(sensing_study(2), Path(tmp) / "sw2", client=two)
            for r in range(repeats):
                for key, client in (("in-process", None), ("1 worker", one), ("2 workers", two)):
                    t_sens[key] = min(
                        t_sens[key],
                        run_study(sens, Path(tmp) / f"s{key[0]}{r}", client=client).elapsed,
                    )

    rate = {
        "batch engine in-process (2 threads)": robot_steps / t_engine,
        "study in-process": robot_steps / t_inproc,
        "study on LocalCluster (2 workers x 1 thread)": robot_steps / t_cluster,
    }
    out["robot_steps_per_s"] = rate
    out["cluster_vs_engine"] = t_engine / t_cluster
    out["inprocess_study_vs_engine"] = t_engine / t_inproc
    chunks = len(study.chunks)
    out["dask_overhead_s_per_chunk"] = max(0.0, (t_cluster - t_engine) * 2 / chunks)
    out["physics_cases_per_s"] = {k: phys.n_cases / v for k, v in t_phys.items()}
    out["physics_cases"] = phys.n_cases
    out["sensing_cases_per_s"] = {k: sens.n_cases / v for k, v in t_sens.items()}
    out["sensing_cases"], out["sensing_chunks"] = sens.n_cases, len(sens.chunks)
    out["sensing_steps"] = sens.n_steps
    out["load_average_end"] = list(os.getloadavg())

    print(f"ideal plant: {study.n_cases} cases x {steps} steps in {chunks} chunks of {chunk}")
    for k, v in rate.items():
        print(f"  {k:48s} {v:10.3g} robot-steps/s")
    print(
        f"  LocalCluster / batch engine: {out['cluster_vs_engine']:.0%} (target >= 70 %); "
        f"in-process study / engine: {out['inprocess_study_vs_engine']:.0%}"
    )
    print(
        f"  per chunk: task {out['bytes_task']} B, cases {out['bytes_cases_per_chunk']} B, "
        f"result {out['bytes_result_per_chunk']} B; "
        f"pickling {out['serialise_s_per_chunk'] * 1e3:.1f}"
        f" ms, Parquet write {out['write_s_per_chunk'] * 1e3:.1f} ms, all overhead beyond the "
        f"engine {out['dask_overhead_s_per_chunk'] * 1e3:.0f} ms per chunk per worker"
    )
    print(
        f"  cluster start {out['cluster_start_s']:.2f} s, worker warm-up (kernels) "
        f"{out['worker_warmup_s']:.2f} s (not counted)"
    )
    print(f"physics plant: {phys.n_cases} cases of {phys.n_steps} control steps")
    for k, v in out["physics_cases_per_s"].items():
        print(f"  {k:12s} {v:.3g} cases/s")
    print(
        f"sensing study: {sens.n_cases} cases of {sens.n_steps} steps (EKF, slip detector) in "
        f"{len(sens.chunks)} chunks"
    )
    for k, v in out["sensing_cases_per_s"].items():
        print(f"  {k:12s} {v:.3g} cases/s")
    print(
        "load average (1, 5, 15 min) at the start: "
        + ", ".join(f"{x:.2f}" for x in out["load_average_start"])
        + "; at the end: "
        + ", ".join(f"{x:.2f}" for x in out["load_average_end"])
        + " (the machine is shared)"
    )
    from omnikin.files import atomic_write_text

    atomic_write_text(RESULTS, json.dumps(out, indent=2) + "\n")
    print(f"wrote {RESULTS.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
