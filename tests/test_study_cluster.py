"""Studies on a real Dask LocalCluster (worker processes on 127.0.0.1, closed by the fixture):
results equal the in-process run case for case; a worker killed mid-study still gives the
complete, equal table; a study whose client process is killed resumes without redoing a finished
chunk; a scheduler that does not answer is an error within seconds."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from omnikin import SimulationError
from omnikin.cli import main
from omnikin.study import dask_client, load_study, run_study

from test_study_run import equal_tables, files

ROOT = Path(__file__).resolve().parents[1]

# 48 chunks (4 per robot) of 256 runs x 1000 steps: a few ms to 20 ms each on one core, so a
# killed study process has many chunks left to do
STUDY = """\
name: cluster test
scenario:
  robot: {preset: four_mecanum}
  controller: {type: pi, kp: 1.5, ki: 0.3}
  target: {type: static, x: 1.0, y: 0.5, theta_deg: 60}
  initial_pose: {x: 0, y: 0}
  duration: 10
  dt: 0.01
  wheel_speed_limit: 30
parameters:
  wheels[*].beta_deg: {grid: [0, 30, 45, 60], signs: [-1, 1, -1, 1]}
  wheels[*].x: {grid: [0.2, 0.3, 0.4], signs: [1, -1, -1, 1]}
  initial_pose.x: {uniform: [-1, 1]}
  controller.kp: {uniform: [0.5, 3.0]}
samples: 1024
seed: 11
metrics: [top_speed_slowest, mean_error, settling_time]
chunk_size: 256
"""


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")])
    return env


@pytest.fixture(scope="module")
def study_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("cluster") / "study.yaml"
    path.write_text(STUDY)
    return path


@pytest.fixture(scope="module")
def reference(study_file, tmp_path_factory):
    s = load_study(study_file)
    return run_study(s, tmp_path_factory.mktemp("ref") / "out")


@pytest.fixture(scope="module")
def client():
    with dask_client(workers=2, dashboard=False) as c:
        # workers inherit this process's environment (PYTHONPATH) and load omnikin's kernels
        yield c


def test_cluster_results_equal_the_in_process_run(study_file, reference, client, tmp_path):
    s = load_study(study_file)
    assert len(s.chunks) == 48 and s.n_cases == 12 * 1024
    run = run_study(s, tmp_path / "out", client=client)
    assert run.chunks_run == 48
    assert equal_tables(run.table, reference.table)
    assert (reference.table["status"] == "failed").sum() == 3 * 1024  # beta = 0 robots


def test_a_worker_killed_mid_study_still_gives_the_complete_equal_table(
    study_file, reference, client, tmp_path
):
    s = load_study(study_file)
    killed = []

    def kill_one(done, total):
        if done == 2 and not killed:
            busy = {w: keys for w, keys in client.processing().items() if keys}
            addr = next(iter(busy))
            pid = client.run(os.getpid, workers=[addr])[addr]
            os.kill(pid, signal.SIGKILL)
            killed.append((addr, pid))

    run = run_study(s, tmp_path / "out", client=client, progress=kill_one)
    assert killed, "no worker was killed"
    assert run.chunks_run == 48
    assert equal_tables(run.table, reference.table)
    # the nanny restarts the killed worker: the cluster is whole again for the next test
    deadline = time.monotonic() + 20
    while len(client.scheduler_info()["workers"]) < 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    assert killed[0][1] not in client.run(os.getpid).values()


def test_killed_study_process_resumes_without_redoing_a_chunk(
    study_file, reference, client, tmp_path
):
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "omnikin",
            "study",
            str(study_file),
            "--out",
            str(out),
            "--in-process",
            "--no-plot",
        ],
        env=_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if (out / "chunks").is_dir() and len(_finished(out)) >= 2:
                break
            time.sleep(0.005)
        assert proc.poll() is None, proc.stderr.read().decode()
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait()
    before = _finished(out)
    s = load_study(study_file)
    assert 2 <= len(before) < 48
    assert not (out / "results.parquet").exists()
    run = run_study(s, out, client=client)  # resumed, on the cluster
    assert run.chunks_skipped == len(before) and run.chunks_run == 48 - len(before)
    after = files(out)
    assert {k: after[k] for k in before} == before  # finished chunks untouched
    assert equal_tables(run.table, reference.table)


def _finished(out):
    """The finished chunk files of a study that may still be running: its temporary files (dot
    names) are skipped before they are looked at, since they are renamed at any moment."""
    found = {}
    for p in (out / "chunks").iterdir():
        if not p.name.startswith("."):
            st = p.stat()  # a finished chunk is never renamed or removed
            found[p.name] = (st.st_ino, st.st_mtime_ns)
    return found


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_is_an_error_within_seconds():
    port = _closed_port()
    t0 = time.monotonic()
    with pytest.raises(
        SimulationError,
        match=rf"--scheduler tcp://127.0.0.1:{port}: no Dask "
        rf"scheduler answered within 1 s",
    ):
        with dask_client(f"tcp://127.0.0.1:{port}", timeout=1.0):
            pass
    assert time.monotonic() - t0 < 6


def test_silent_scheduler_address_is_an_error_within_seconds(tmp_path, capsys, study_file):
    with socket.socket() as listener:  # accepts connections, never answers
        listener.bind(("127.0.0.1", 0))
        listener.listen(8)
        port = listener.getsockname()[1]
        t0 = time.monotonic()
        code = main(
            [
                "study",
                str(study_file),
                "--out",
                str(tmp_path / "out"),
                "--scheduler",
                f"tcp://127.0.0.1:{port}",
                "--timeout",
                "1",
            ]
        )
        elapsed = time.monotonic() - t0
    assert code == 2 and elapsed < 8
    err = capsys.readouterr().err
    assert (
        err.startswith(
            f"omnikin: error: --scheduler tcp://127.0.0.1:{port}: no Dask "
            f"scheduler answered within 1 s"
        )
        and err.count("\n") == 1
    )
    assert not (tmp_path / "out").exists()


def test_a_sensing_study_on_the_cluster_equals_the_in_process_run(client, tmp_path):
    from test_study_sensing import sensing_study

    s = sensing_study(chunk_size=3)  # several cases per chunk, chunks on both workers
    ref = run_study(s, tmp_path / "here")
    run = run_study(s, tmp_path / "there", client=client)
    assert run.chunks_run == len(s.chunks) == 3
    assert equal_tables(run.table, ref.table)
    assert (run.table["status"] == "ok").all() and len(set(run.table["sensor_seed"])) == 8
