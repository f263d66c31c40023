"""Running studies in this process: each case equals omnikin.simulate of that case, failing cases
are rows with their reason, chunk files are atomic and resumable, another study's folder is
refused, and the CLI reports bad input in one line (exit 2)."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import omnikin
from omnikin import ConfigError, SimulationError
from omnikin.errors import install_hint
from omnikin.cli import main
from omnikin.study import (
    load_study,
    open_store,
    pareto_front,
    read_table,
    run_study,
    study_from_mapping,
    summarize,
    summary_markdown,
)
from omnikin.study.parameters import case_pose, case_robot
from omnikin.study.store import pyarrow_available

from test_study_spec import base_scenario


def design_study(**extra):
    data = {
        "scenario": base_scenario(),
        "parameters": {
            "wheels[*].beta_deg": {"grid": [0, 30, 45], "signs": [-1, 1, -1, 1]},
            "controller.gain": {"grid": [0.5, 2.0, 250.0]},
            "initial_pose.theta_deg": {"uniform": [-90, 90]},
        },
        "samples": 2,
        "seed": 5,
    }
    data.update(extra)
    return study_from_mapping(data, "design.yaml")


def equal_tables(a, b) -> bool:
    if list(a) != list(b):
        return False
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        if x.dtype.kind == "f":
            if not np.array_equal(x, y, equal_nan=True):
                return False
        elif x.tolist() != y.tolist():
            return False
    return True


@pytest.fixture(scope="module")
def design_run(tmp_path_factory):
    s = design_study()
    return s, run_study(s, tmp_path_factory.mktemp("design") / "out")


def test_every_ok_case_equals_simulate_of_that_case(design_run):
    s, run = design_run
    t = run.table
    assert t["case"].tolist() == list(range(s.n_cases)) == list(range(18))
    assert [str(x) for x in t["case_id"]] == [c.id for c in s.cases]
    ok = t["status"] == "ok"
    assert ok.sum() == 8  # beta 30 and 45 x the two stable gains x 2 draws
    for i in np.flatnonzero(ok):
        p = s.cases[i].params
        robot = case_robot(s.base.robot, p, s.parameters)
        ctrl = dataclasses.replace(s.base.controller, gain=p["controller.gain"])
        res = omnikin.simulate(
            robot,
            ctrl,
            s.base.target,
            case_pose(s.base.initial_pose, p, "initial_pose"),
            s.base.duration,
            s.base.dt,
            wheel_speed_limit=40.0,
        )
        m = res.metrics()
        assert t["settling_time"][i] == m.settling_time
        np.testing.assert_allclose(t["iae"][i], m.iae, rtol=1e-12)
        np.testing.assert_allclose(t["mean_error"][i], m.iae / s.base.duration, rtol=1e-12)
        np.testing.assert_allclose(t["peak_wheel_speed"][i], m.peak_wheel_speed, rtol=1e-12)
        np.testing.assert_allclose(
            t["final_error"][i], math.hypot(*m.final_error[:2]), rtol=1e-9, atol=1e-12
        )
        beta = math.radians(p["wheels[*].beta_deg"])
        np.testing.assert_allclose(
            t["top_speed_slowest"][i], 40 * 0.05 * math.cos(beta), rtol=1e-12
        )
        assert t["reason"][i] == ""


def test_failing_cases_are_recorded_with_their_reason(design_run):
    s, run = design_run
    t = run.table
    beta0 = t["wheels[*].beta_deg"] == 0
    assert np.all(t["status"][beta0] == "failed")
    assert all(
        r.startswith("GeometryError: robot is not omnidirectional") for r in t["reason"][beta0]
    )
    unstable = (t["controller.gain"] == 250.0) & ~beta0
    assert np.all(t["status"][unstable] == "failed")
    assert all("SimulationError:" in r and "diverges" in r for r in t["reason"][unstable])
    assert np.all(np.isnan(t["iae"][t["status"] == "failed"]))
    assert run.n_failed == 10


def test_summary_ranks_ok_cases_and_finds_the_pareto_front(design_run):
    s, run = design_run
    summary = summarize(s, run.table)
    assert summary["n_ok"] == 8 and summary["n_failed"] == 10
    best = [r[s.best] for r in summary["best"]]
    assert best == sorted(best) and len(best) == 5
    reasons = {f["reason"].split(":")[0]: f["cases"] for f in summary["failures"]}
    assert reasons == {"GeometryError": 6, "SimulationError": 4}
    text = summary_markdown(s, summary)
    assert "## Pareto front: settling_time (min) vs overshoot (min)" in text
    json.dumps(summary)


def brute_front(a, b, senses):
    x = np.where(np.array(senses) == "min", 1, -1)
    pts = np.column_stack([a, b]) * x
    keep = []
    for i, p in enumerate(pts):
        if not np.all(np.isfinite(p)):
            continue
        dominated = any(
            np.all(q <= p) and np.any(q < p)
            for j, q in enumerate(pts)
            if j != i and np.all(np.isfinite(q))
        )
        if not dominated:
            keep.append(i)
    return keep


@given(
    st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), min_size=1, max_size=30),
    st.sampled_from([("min", "min"), ("max", "min"), ("max", "max")]),
)
def test_pareto_front_is_the_set_of_non_dominated_points(points, senses):
    a = [p[0] for p in points]
    b = [float(p[1]) if p[1] != 6 else math.nan for p in points]
    assert sorted(pareto_front(a, b, senses).tolist()) == brute_front(a, b, senses)


# ------------------------------------------------------------------------------ the folder
def small_study(**extra):
    data = {
        "scenario": base_scenario(),
        "parameters": {
            "wheels[*].beta_deg": {"grid": [30, 40, 45, 50], "signs": [-1, 1, -1, 1]},
            "controller.gain": {"grid": [0.5, 1.0, 2.0]},
        },
    }
    data.update(extra)
    return study_from_mapping(data, "small.yaml")


def files(folder):
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in (folder / "chunks").iterdir()}


def test_interrupted_study_resumes_without_redoing_a_chunk(tmp_path):
    s = small_study()
    whole = run_study(s, tmp_path / "whole")

    class Stop(Exception):
        pass

    def stop_after_two(done, total):
        if done == 2:
            raise Stop

    with pytest.raises(Stop):
        run_study(s, tmp_path / "part", progress=stop_after_two)
    before = files(tmp_path / "part")
    assert len(before) == 2 and not (tmp_path / "part" / "results.parquet").exists()
    seen = []
    again = run_study(s, tmp_path / "part", progress=lambda d, n: seen.append(d))
    assert again.chunks_skipped == 2 and again.chunks_run == 2 and seen == [2, 3, 4]
    after = files(tmp_path / "part")
    assert {k: after[k] for k in before} == before  # same inode, same mtime
    assert equal_tables(again.table, whole.table)
    assert sorted(os.listdir(tmp_path / "part" / "chunks")) == sorted(
        f"{c.id}.parquet" for c in s.chunks
    )  # no temporary files left


def test_a_folder_of_another_study_is_refused(tmp_path):
    run_study(small_study(), tmp_path / "out")
    other = small_study(scenario=base_scenario(wheel_speed_limit=30))
    with pytest.raises(
        ConfigError,
        match=r"--out .*out: holds results of another study "
        r"\('small' from 'small.yaml', fingerprint [0-9a-f]{12}"
        r"\); this study .* does not mix its results",
    ):
        run_study(other, tmp_path / "out")
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "notes.txt").write_text("x")
    with pytest.raises(ConfigError, match=r"not empty and not a study folder"):
        run_study(small_study(), tmp_path / "junk")
    (tmp_path / "fake").mkdir()
    (tmp_path / "fake" / "manifest.json").write_text("[1, 2]")
    with pytest.raises(ConfigError, match=r"manifest.json is not an omnikin study manifest"):
        run_study(small_study(), tmp_path / "fake")


def test_csv_and_parquet_tables_hold_the_same_numbers(tmp_path):
    s = small_study()
    a = run_study(s, tmp_path / "csv", fmt="csv")
    assert a.results.name == "results.csv"
    assert equal_tables(read_table(a.results, a.store.columns), a.table)
    if pyarrow_available():
        b = run_study(s, tmp_path / "pq", fmt="parquet")
        assert equal_tables(read_table(b.results), a.table)
        with pytest.raises(ConfigError, match=r"chunks are csv files; resume with --format csv"):
            open_store(tmp_path / "csv", s, "parquet")


def test_cost_is_bounded_before_anything_is_written(tmp_path):
    with pytest.raises(
        SimulationError,
        match=r"12 cases x 400 steps x 4 wheels = 1.92e\+04 "
        r"wheel-steps: above the budget of 1e\+03",
    ):
        run_study(small_study(), tmp_path / "out", budget=1e3)
    assert not (tmp_path / "out").exists()


@pytest.mark.physics
def test_physics_plant_cases_equal_closed_loop_runs(tmp_path):
    pytest.importorskip("mujoco")
    from omnikin.physics import closed_loop, load_model

    sc = base_scenario(
        duration=1.0, dt=0.01, target={"type": "static", "x": 0.2, "y": 0.1, "theta_deg": 10}
    )
    s = study_from_mapping(
        {
            "scenario": sc,
            "plant": {"type": "physics", "rollers": 8},
            "parameters": {"controller.gain": {"grid": [1.0, 2.0]}},
            "metrics": ["iae", "final_error"],
        },
        "phys.yaml",
    )
    run = run_study(s, tmp_path / "out")
    assert run.table["status"].tolist() == ["ok", "ok"] and len(s.chunks) == 2
    model = load_model(s.base.robot, rollers=8)
    for i, gain in enumerate([1.0, 2.0]):
        res = closed_loop(
            model,
            dataclasses.replace(s.base.controller, gain=gain),
            s.base.target,
            s.base.initial_pose,
            1.0,
            0.01,
            wheel_speed_limit=40.0,
        )
        assert run.table["iae"][i] == res.metrics().iae


# ------------------------------------------------------------------------------ the CLI
STUDY_YAML = """\
name: cli study
scenario:
  robot: {preset: four_mecanum}
  controller: {type: exponential, gain: 1.0}
  target: {type: static, x: 1.0, y: 0.5, theta_deg: 30}
  initial_pose: {x: 0, y: 0}
  duration: 3
  dt: 0.01
  wheel_speed_limit: 40
parameters:
  wheels[*].beta_deg: {grid: [0, 30, 45], signs: [-1, 1, -1, 1]}
  controller.gain: {grid: [1.0, 2.0]}
metrics: [top_speed_slowest, mean_error]
"""


def test_cli_runs_in_process_and_writes_table_summary_and_figures(tmp_path, capsys):
    path = tmp_path / "study.yaml"
    path.write_text(STUDY_YAML)
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out), "--in-process"]) == 0
    cap = capsys.readouterr()
    # stderr is no terminal here: plain progress lines (the first and the last at this speed)
    assert cap.err.splitlines()[0] == "study cli study: 0/3 chunks, 0 failed cases, 0 s"
    assert re.fullmatch(
        r"study cli study: 3/3 chunks, 2 failed cases, \d+ s", cap.err.splitlines()[-1]
    )
    lines = cap.out.splitlines()
    assert lines[0] == (
        "study cli study: 6 cases in 3 chunks, ideal plant, 300 steps each (7.2e+03 wheel-steps)"
    )
    assert "done: 6 cases (2 failed); 3 chunks run, 0 already saved" in cap.out
    assert "best by top_speed_slowest: 1.732 at wheels[*].beta_deg = 30" in cap.out
    names = set(os.listdir(out))
    assert {
        "manifest.json",
        "summary.json",
        "summary.md",
        "chunks",
        "pareto.png",
        "best_design_limits.png",
        "top_speed_slowest_vs_parameters.png",
        "mean_error_vs_parameters.png",
    } <= names
    assert not [n for n in names if n.startswith(".")]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["source_sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    assert manifest["fingerprint"] == load_study(path).fingerprint
    fmt = "parquet" if pyarrow_available() else "csv"
    assert (manifest["n_cases"], manifest["n_chunks"], manifest["format"]) == (6, 3, fmt)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n_failed"] == 2 and summary["pareto"]["metrics"] == [
        "top_speed_slowest",
        "mean_error",
    ]
    # resuming a finished study runs nothing
    assert main(["study", str(path), "--out", str(out), "--in-process", "--no-plot"]) == 0
    assert "0 chunks run, 3 already saved" in capsys.readouterr().out


def test_cli_without_dask_runs_in_process_and_says_how_to_install(tmp_path, capsys, monkeypatch):
    from omnikin.cli import study as study_cli

    monkeypatch.setattr(study_cli, "dask_available", lambda: False)
    path = tmp_path / "study.yaml"
    path.write_text(STUDY_YAML)
    assert main(["study", str(path), "--out", str(tmp_path / "o"), "--no-plot", "--dask"]) == 0
    err = capsys.readouterr().err
    assert err.splitlines()[0] == (
        f'omnikin: dask.distributed is not installed: running in '
        f'this process ({install_hint("cluster")} to run on a Dask '
        f'cluster)'
    )
    assert (
        main(
            [
                "study",
                str(path),
                "--out",
                str(tmp_path / "p"),
                "--scheduler",
                "tcp://127.0.0.1:8786",
            ]
        )
        == 2
    )
    assert capsys.readouterr().err == (
        f'omnikin: error: --scheduler needs dask.distributed ({install_hint("cluster")})\n'
    )


CLI_BAD = [
    ("unknown", "  slip.ratio: {grid: [0.1]}\n", r"unknown slip parameter; accepted: "),
    ("budget", None, r"above the budget of 10 for the ideal plant \(raise it with --budget"),
    ("max-cases", None, r"6 cases: more than the 5 accepted"),
]


@pytest.mark.parametrize("name, extra, match", CLI_BAD, ids=[c[0] for c in CLI_BAD])
def test_cli_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, name, extra, match):
    path = tmp_path / "study.yaml"
    path.write_text(
        STUDY_YAML
        if extra is None
        else STUDY_YAML.replace("parameters:\n", "parameters:\n" + extra)
    )
    args = ["study", str(path), "--out", str(tmp_path / "out"), "--in-process"]
    args += {"budget": ["--budget", "10"], "max-cases": ["--max-cases", "5"]}.get(name, [])
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("omnikin: error: ")
    assert re.search(match, err), err
    assert not (tmp_path / "out").exists()


def test_cli_refuses_a_folder_of_another_study_before_running(tmp_path, capsys):
    path = tmp_path / "study.yaml"
    path.write_text(STUDY_YAML)
    assert (
        main(["study", str(path), "--out", str(tmp_path / "out"), "--in-process", "--no-plot"]) == 0
    )
    before = files(tmp_path / "out")
    path.write_text(STUDY_YAML.replace("gain: 1.0}", "gain: 1.5}"))
    capsys.readouterr()
    assert main(["study", str(path), "--out", str(tmp_path / "out"), "--in-process"]) == 2
    assert "holds results of another study" in capsys.readouterr().err
    assert files(tmp_path / "out") == before


def test_the_scenarios_wheel_acceleration_limit_applies_to_every_case(tmp_path):
    s = study_from_mapping(
        {
            "scenario": base_scenario(wheel_acceleration_limit=30.0),
            "parameters": {"controller.gain": {"grid": [1.0, 3.0]}},
        },
        "acc.yaml",
    )
    run = run_study(s, tmp_path / "out")
    for i, gain in enumerate([1.0, 3.0]):
        sc = s.base.with_controller(dataclasses.replace(s.base.controller, gain=gain))
        m = sc.run().metrics()
        np.testing.assert_allclose(run.table["iae"][i], m.iae, rtol=1e-12)
        np.testing.assert_allclose(run.table["peak_wheel_speed"][i], m.peak_wheel_speed, rtol=1e-12)
    free = run_study(
        study_from_mapping(
            {"scenario": base_scenario(), "parameters": {"controller.gain": {"grid": [1.0, 3.0]}}},
            "free.yaml",
        ),
        tmp_path / "free",
    )
    assert np.all(free.table["peak_wheel_speed"] > run.table["peak_wheel_speed"])  # it bites


def test_cli_interrupted_says_how_many_chunks_are_saved(tmp_path, capsys, monkeypatch):
    from omnikin.cli import study as study_cli

    real = study_cli.run_study

    def interrupted(spec, out, **kw):
        def stop(done, total):
            if done == 1:
                raise KeyboardInterrupt

        return real(spec, out, **{**kw, "progress": stop})

    monkeypatch.setattr(study_cli, "run_study", interrupted)
    path = tmp_path / "study.yaml"
    path.write_text(STUDY_YAML)
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out), "--in-process"]) == 130
    err = capsys.readouterr().err
    err = err.split("\n", 1)[1]  # after the first progress line (stderr is no terminal)
    assert err.startswith(
        f"omnikin: interrupted: 1 of 3 chunks are saved in {out}; run the "
        f"same command again to resume\n"
    )
    assert err.endswith("omnikin: aborted\n")
    monkeypatch.setattr(study_cli, "run_study", real)
    assert main(["study", str(path), "--out", str(out), "--in-process", "--no-plot"]) == 0
    assert "2 chunks run, 1 already saved" in capsys.readouterr().out


def test_region_figure_draws_the_best_designs_exact_feasible_polygon(design_run):
    from omnikin import feasible_region
    from omnikin.study import best_design_region, region_figure

    s, run = design_run
    summary = summarize(s, run.table)
    robot, region = best_design_region(s, summary)
    best = summary["best"][0]
    assert robot == case_robot(
        s.base.robot, {p.name: best[p.name] for p in s.parameters}, s.parameters
    )
    poly = feasible_region(robot, 40.0).translation_polygon(0.0)
    np.testing.assert_allclose(region.translation_polygon(0.0), poly, rtol=0, atol=0)
    fig = region_figure(s, summary)
    line = fig.axes[0].lines[0].get_xydata()
    np.testing.assert_array_equal(line[:-1], poly)
    slowest = region.slowest_direction().speed
    assert slowest == pytest.approx(best["top_speed_slowest"], rel=1e-12)


def test_a_small_study_runs_in_process_by_default_and_says_so(tmp_path, capsys, monkeypatch):
    from omnikin.cli import study as study_cli

    def no_cluster(*args, **kwargs):
        raise AssertionError("a small study must not start a Dask cluster")

    monkeypatch.setattr(study_cli, "dask_client", no_cluster)
    path = tmp_path / "study.yaml"
    path.write_text(STUDY_YAML)
    assert main(["study", str(path), "--out", str(tmp_path / "o"), "--no-plot"]) == 0
    captured = capsys.readouterr()
    assert re.search(
        r"^small study \([0-9.e+]+ wheel-steps\): running in this process "
        r"\(--dask for a local Dask cluster\)$",
        captured.err,
        re.M,
    )
    assert "bokeh" not in captured.out + captured.err
    assert main(["study", str(path), "--out", str(tmp_path / "p"), "--in-process", "--dask"]) == 2
    assert "drop --scheduler/--workers/--dask" in capsys.readouterr().err
