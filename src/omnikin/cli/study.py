"""``omnikin study STUDY.yaml --out DIR [--scheduler tcp://HOST:PORT] [--workers N]``: a design
or robustness study, on a Dask cluster (a LocalCluster of this machine's cores by default) or in
this process, resumable: rerun the same command after an interruption."""

from __future__ import annotations

import contextlib
import sys
import time
from pathlib import Path

import click

from ..files import atomic_path, atomic_write_text, write_json
from ..study import (
    DEFAULT_MAX_CASES,
    FORMATS,
    INSTALL_HINT,
    MAX_CASES,
    check_cost,
    dashboard_link,
    dask_available,
    dask_client,
    load_study,
    metric_figure,
    open_store,
    pareto_figure,
    region_figure,
    run_study,
    summarize,
    summary_markdown,
)
from ._common import (
    check_inputs_outside,
    check_output_dir,
    check_output_files,
    echo,
    output_path,
    use_agg_backend,
)
from ._lists import Number, Whole


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


class _Lines:
    """Progress for a stderr that is no terminal (CI logs, nohup): one plain line at most every
    ``every`` seconds, and one when the last chunk is written."""

    def __init__(self, label: str, every: float) -> None:
        self.label, self.every = label, every
        self.t0 = time.monotonic()
        self.first = None
        self.last = -float("inf")

    def __call__(self, done: int, total: int, failed: int) -> None:
        now = time.monotonic()
        if self.first is None:
            self.first = done
        if done < total and now - self.last < self.every:
            return
        self.last = now
        elapsed = now - self.t0
        text = f"{self.label}: {done}/{total} chunks, {failed} failed cases, {elapsed:.0f} s"
        if self.first:
            text += f" ({self.first} already saved)"
        if self.first < done < total:
            text += f", ~{elapsed / (done - self.first) * (total - done):.0f} s left"
        echo(text, err=True)


@contextlib.contextmanager
def _progress(label: str, total: int, every: float):
    if not sys.stderr.isatty():
        yield _Lines(label, every)
        return
    with click.progressbar(length=total, label=label, file=sys.stderr) as bar:
        seen = [None]

        def update(done, _total, _failed):
            if seen[0] is None:
                seen[0] = done
                bar.update(done)
                return
            bar.update(done - seen[0])
            seen[0] = done

        yield update


#: Studies of at most this many wheel-steps (cases × steps × wheels) run in this process unless
#: a cluster is asked for: a LocalCluster takes seconds to start (a 27-case study ran 23.7 s on
#: one and 8.3 s in-process, issue 27), while the batch engine runs ~1e8 wheel-steps/s and a
#: sensing closed loop ~1e6.  Physics studies always parallelise.
SMALL_STUDY = {"ideal": 2e8, "sensing": 2e6, "physics": 0.0}


@click.command()
@click.argument("study_file", type=click.Path(dir_okay=False))
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    required=True,
    help="Study folder: manifest, one file per finished chunk, results, summary, "
    "figures.  Rerun with the same folder to resume.",
)
@click.option(
    "--scheduler",
    metavar="ADDR",
    default=None,
    help="Run on the Dask scheduler at ADDR (tcp://HOST:PORT).",
)
@click.option(
    "--workers",
    type=Whole(1, 1024),
    default=None,
    help="Worker processes of the local Dask cluster (default: the cores).",
)
@click.option("--in-process", is_flag=True, help="Run in this process (no Dask).")
@click.option(
    "--dask",
    "force_dask",
    is_flag=True,
    help="Use a local Dask cluster even for a small study (which runs in this process "
    "by default: starting a cluster costs more than it saves).",
)
@click.option(
    "--max-cases",
    type=Whole(1, MAX_CASES),
    default=DEFAULT_MAX_CASES,
    show_default=True,
    help="Refuse studies of more cases.",
)
@click.option(
    "--budget",
    type=Number(low=1.0),
    default=None,
    help="Refuse studies whose cases x steps x wheels exceed this "
    "(default 1e11 ideal, 1e8 sensing, 5e7 physics).",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(FORMATS),
    default="auto",
    show_default=True,
    help="Chunk and results tables: Parquet (pyarrow) or CSV.",
)
@click.option(
    "--timeout",
    type=Number(0.1, 600),
    default=5.0,
    show_default=True,
    help="Seconds to wait for --scheduler to answer.",
)
@click.option("--no-plot", is_flag=True, help="Write no figures (no matplotlib).")
@click.option(
    "--progress-every",
    "every",
    type=Number(0, 3600),
    default=5.0,
    show_default=True,
    help="Seconds between progress lines when stderr is not a terminal (0: a line per chunk).",
)
def study(
    study_file: str,
    out_dir: str,
    scheduler,
    workers,
    in_process: bool,
    force_dask: bool,
    max_cases: int,
    budget,
    fmt: str,
    timeout: float,
    no_plot: bool,
    every: float,
) -> None:
    """Run the study STUDY_FILE into --out: one row per case (parameters, status, metrics),
    a summary (best cases, Pareto front) and a figure of each metric against each parameter.

    Each chunk of cases is saved when it finishes; an interrupted study resumes where it
    stopped when the same command runs again.  A case that fails is recorded with its reason.
    """
    if in_process and (scheduler or workers or force_dask):
        raise click.UsageError(
            "--in-process runs no Dask cluster: drop --scheduler/--workers/--dask"
        )
    if scheduler and workers:
        raise click.UsageError("--workers sizes the local cluster; a --scheduler has its own")
    spec = load_study(study_file, max_cases=max_cases)
    cost = check_cost(spec, max_cases=max_cases, budget=budget)
    check_output_dir(out_dir)
    names = [output_path(out_dir, n) for n in ("summary.json", "summary.md")]
    # every name the study writes, against every file it read (spec, scenario, robot, paths)
    figures = [f"{_slug(m)}_vs_parameters.png" for m in spec.metrics] + [
        "best_design_limits.png",
        "pareto.png",
    ]
    check_output_files(
        names
        + [
            output_path(out_dir, n)
            for n in (
                "manifest.json",
                "results.csv",
                "results.parquet",
                *([] if no_plot else figures),
            )
        ],
        inputs=[study_file],
    )
    check_inputs_outside(Path(out_dir) / "chunks")
    open_store(out_dir, spec, fmt, create=False)  # refuse another study's folder up front
    use_dask = not in_process
    small = cost <= SMALL_STUDY.get(spec.plant if not spec.sensing else "sensing", 0.0)
    if use_dask and not (scheduler or workers or force_dask) and small:
        echo(
            f"small study ({cost:.3g} wheel-steps): running in this process (--dask for "
            f"a local Dask cluster)",
            err=True,
        )
        use_dask = False
    if use_dask and not dask_available():
        if scheduler:
            raise click.ClickException(f"--scheduler needs dask.distributed ({INSTALL_HINT})")
        echo(
            f"omnikin: dask.distributed is not installed: running in this process "
            f"({INSTALL_HINT} to run on a Dask cluster)",
            err=True,
        )
        use_dask = False
    kind = f"{spec.plant} plant" + (", sensing: one closed loop per case" if spec.sensing else "")
    echo(
        f"study {spec.name}: {spec.n_cases} cases in {len(spec.chunks)} chunks, "
        f"{kind}, {spec.n_steps} steps each ({cost:.3g} wheel-steps)"
    )

    def go(client):
        with _progress(f"study {spec.name}", len(spec.chunks), every) as report:
            return run_study(
                spec,
                out_dir,
                client=client,
                fmt=fmt,
                report=report,
                max_cases=max_cases,
                budget=budget,
            )

    try:
        if use_dask:
            with dask_client(scheduler, workers=workers, timeout=timeout) as client:
                n = len(client.scheduler_info().get("workers", {}))
                where = scheduler or "a local cluster on 127.0.0.1"
                echo(f"running on {where} ({n} workers)")
                link = dashboard_link(client)
                if link:  # (without bokeh the scheduler serves none: nothing to say)
                    echo(f"dashboard: {link}")
                result = go(client)
        else:
            result = go(None)
    except KeyboardInterrupt:
        store = open_store(out_dir, spec, fmt, create=False)
        echo(
            f"omnikin: interrupted: {len(store.done())} of {len(spec.chunks)} chunks are "
            f"saved in {out_dir}; run the same command again to resume",
            err=True,
        )
        raise

    summary = summarize(spec, result.table)
    write_json(names[0], summary)
    atomic_write_text(names[1], summary_markdown(spec, summary))
    written = [result.results, *names]
    if not no_plot:
        use_agg_backend()
        for metric in spec.metrics:
            path = output_path(out_dir, f"{_slug(metric)}_vs_parameters.png")
            with atomic_path(path) as tmp:
                metric_figure(spec, result.table, metric).savefig(tmp, dpi=100)
            written.append(path)
        region = region_figure(spec, summary)
        if region is not None:
            path = output_path(out_dir, "best_design_limits.png")
            with atomic_path(path) as tmp:
                region.savefig(tmp, dpi=100)
            written.append(path)
        if "pareto" in summary and summary["pareto"]["cases"]:
            path = output_path(out_dir, "pareto.png")
            with atomic_path(path) as tmp:
                pareto_figure(spec, result.table, summary).savefig(tmp, dpi=100)
            written.append(path)
    echo(
        f"done: {summary['n_cases']} cases ({summary['n_failed']} failed); "
        f"{result.chunks_run} chunks run, {result.chunks_skipped} already saved; "
        f"{result.elapsed:.3g} s"
    )
    if summary["best"]:
        b = summary["best"][0]
        where = ", ".join(f"{p.name} = {b[p.name]:.4g}" for p in spec.parameters)
        echo(f"best by {spec.best}: {b[spec.best]:.4g} at {where} (case {b['case_id']})")
    echo(
        f"wrote {result.results}, {names[1].name}, {names[0].name}"
        + ("" if no_plot else f" and {len(written) - 3} figures")
        + f" in {out_dir}"
    )
