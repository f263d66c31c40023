"""Running a study: bounded before it starts, each chunk saved as it finishes, resumable.

:func:`run_study` runs the chunks whose files are missing — in this process, or on a Dask
``Client`` — writes each chunk's table the moment it arrives, then assembles the final table
(every case, in case order).  Killed at any point, the same call resumes with the chunks not yet
written; the final table equals an uninterrupted run's row for row, because a chunk is always the
same cases computed the same way.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import SimulationError
from .execute import chunk_payload, chunk_table, chunk_task, run_chunk
from .spec import DEFAULT_BUDGET, Study
from .store import StudyStore, open_store, write_table

__all__ = ["StudyRun", "check_cost", "run_study", "DEFAULT_MAX_CASES"]

#: Default most cases per study (``--max-cases``).
DEFAULT_MAX_CASES = 1_000_000


def check_cost(
    study: Study, *, max_cases: int | None = DEFAULT_MAX_CASES, budget: float | None = None
) -> float:
    """Refuse, before any work, a study of more than ``max_cases`` cases or whose estimate
    cases × steps × wheels exceeds ``budget`` (default :data:`DEFAULT_BUDGET` of its plant).
    Returns the estimate."""
    n, steps, wheels = study.n_cases, study.n_steps, study.base.robot.n_wheels
    cost = float(n) * steps * wheels
    if max_cases is not None and n > max_cases:
        raise SimulationError(
            f"{study.source}: {n} cases: more than --max-cases {max_cases} "
            f"(estimate {n} x {steps} steps x {wheels} wheels = {cost:.3g} "
            f"wheel-steps)"
        )
    limit = DEFAULT_BUDGET[study.engine] if budget is None else float(budget)
    if cost > limit:
        what = {
            "ideal": "the ideal plant",
            "physics": "the physics plant",
            "sensing": "a sensing study (one closed loop per case, about 3e4 wheel-steps/s "
            "per core)",
            "swerve": "a swerve study (the swerve plant run by run, about 5e3 wheel-steps/s "
            "per core)",
            "drivetrain": "a drivetrain study (the motors' dynamic plant case by case, about "
            "4e2 wheel-steps/s per core)",
        }[study.engine]
        raise SimulationError(
            f"{study.source}: {n} cases x {steps} steps x {wheels} wheels = "
            f"{cost:.3g} wheel-steps: above the budget of {limit:.3g} for "
            f"{what} (raise it with --budget, or vary fewer values)"
        )
    return cost


@dataclass(frozen=True)
class StudyRun:
    """What :func:`run_study` did.

    Attributes
    ----------
    table : column name → array, one row per case in case order
    chunks_run, chunks_skipped : chunks computed now, and found finished in the folder
    elapsed : seconds spent
    results : path of the final table
    """

    study: Study = field(repr=False)
    store: StudyStore = field(repr=False)
    table: dict = field(repr=False)
    chunks_run: int
    chunks_skipped: int
    elapsed: float
    results: Path

    @property
    def n_failed(self) -> int:
        return int((self.table["status"] != "ok").sum())


def run_study(
    study: Study,
    out,
    *,
    client=None,
    threads: int | None = None,
    fmt: str = "auto",
    progress=None,
    max_cases: int | None = DEFAULT_MAX_CASES,
    budget: float | None = None,
    report=None,
) -> StudyRun:
    """Run ``study`` into the folder ``out`` (see :mod:`omnikin.study.store`).

    Parameters
    ----------
    client : distributed.Client, optional
        Run the chunks on this Dask cluster (one task per chunk; a worker that dies has its
        chunk run again by Dask).  Default: in this process.
    threads : int, optional
        Threads of the batch engine per chunk (default: all cores in-process, 1 on Dask).
    fmt : ``"auto"``, ``"parquet"`` or ``"csv"``
    progress : callable, optional
        ``progress(done, total)`` after each chunk is written (done counts skipped chunks).
    report : callable, optional
        ``report(done, total, failed)`` likewise, with the failed cases of the chunks run now.
    max_cases, budget
        The bounds of :func:`check_cost`, checked before anything is written.

    Raises
    ------
    SimulationError
        The study is too large; a chunk could not be run (e.g. its worker died repeatedly).
    ConfigError
        ``out`` belongs to another study, or is not a study folder.
    """
    check_cost(study, max_cases=max_cases, budget=budget)
    if study.plant == "physics":
        import importlib.util

        if importlib.util.find_spec("mujoco") is None:
            from ..errors import install_hint
            from ..physics.model import PhysicsUnavailableError

            raise PhysicsUnavailableError(f"plant physics needs MuJoCo ({install_hint('physics')})")
    t0 = time.perf_counter()
    store = open_store(out, study, fmt)
    done = store.done()
    todo = [c for c in study.chunks if c.id not in done]
    total = len(study.chunks)
    finished = total - len(todo)
    failed = 0

    def written(chunk, result) -> None:
        nonlocal finished, failed
        store.write_chunk(chunk, chunk_table(study, chunk, result))
        finished += 1
        failed += int(np.count_nonzero(result["failed"]))
        if progress is not None:
            progress(finished, total)
        if report is not None:
            report(finished, total, failed)

    if progress is not None:
        progress(finished, total)
    if report is not None:
        report(finished, total, failed)
    if client is None:
        task = chunk_task(study, threads=threads)
        for chunk in todo:
            written(chunk, run_chunk(task, chunk_payload(study, chunk)))
    else:
        _run_on_dask(client, study, todo, threads, written)
    table = store.assemble()
    write_table(store.results_path, table, store.columns, store.format)
    return StudyRun(
        study=study,
        store=store,
        table=table,
        chunks_run=len(todo),
        chunks_skipped=total - len(todo),
        elapsed=time.perf_counter() - t0,
        results=store.results_path,
    )


def _run_on_dask(client, study, todo, threads, written) -> None:
    from distributed import as_completed

    task = chunk_task(study, threads=1 if threads is None else threads)
    by_key = {}
    futures = []
    for chunk in todo:
        fut = client.submit(
            run_chunk,
            task,
            chunk_payload(study, chunk),
            pure=False,
            key=f"omnikin-study-{study.fingerprint[:12]}-{chunk.id}",
        )
        by_key[fut.key] = chunk
        futures.append(fut)
    try:
        for fut in as_completed(futures, loop=client.loop):
            chunk = by_key[fut.key]
            try:
                result = fut.result()
            except Exception as exc:
                kind = type(exc).__name__
                text = " ".join(str(exc).split())[:300]
                raise SimulationError(
                    f"chunk {chunk.id} could not be run on the cluster "
                    f"({kind}: {text}); the finished chunks are saved: rerun "
                    f"the same command to resume"
                ) from None
            written(chunk, result)
            fut.release()
    finally:
        client.cancel(futures)
