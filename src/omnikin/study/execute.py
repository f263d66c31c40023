"""Running one chunk of a study: the function a Dask worker (or this process) calls.

:func:`run_chunk` takes plain data (:func:`chunk_task` and the chunk's parameter values), rebuilds
the base scenario once per process, and returns what it computed (status, reasons, metrics);
:func:`chunk_table` joins that with the cases' ids and parameters into the chunk's table.  A case
that fails — a robot that cannot work, an unstable gain, a run that diverges — is a row with
``status = "failed"`` and its reason; it never stops the chunk.

Ideal plant: the cases of one robot go through :func:`omnikin.simulate_batch` together (per-run
gains, initial poses and static targets); a batch that raises is split in halves until the
failing cases are alone.  Physics plant: each case is a closed loop on the MuJoCo model
(:func:`omnikin.physics.closed_loop`), one compiled model per robot and process.  Sensing study on
the ideal plant: each case is :func:`omnikin.simulate` with the case's sensors, estimator, slip
detector and imperfections (:func:`omnikin.study.sensing.case_sensing`), its sensor seed derived
from the study's seed and the case id — on a worker as here, whatever the chunk.
"""

from __future__ import annotations

import dataclasses
import math
import re
import warnings
from collections.abc import Mapping

import numpy as np

from ..errors import OmnikinError
from ..formats.scenario import scenario_from_mapping
from .metrics import design_metrics, run_metrics
from .parameters import case_pose, case_robot, is_geometry, is_grouping
from .sensing import case_sensing, estimation_metrics, sensor_seed
from .spec import case_id

__all__ = [
    "chunk_task",
    "chunk_payload",
    "chunk_table",
    "run_chunk",
    "STRING_COLUMNS",
    "INTEGER_COLUMNS",
    "FIXED_COLUMNS",
    "SEED_COLUMN",
    "table_columns",
]

#: The columns every chunk table starts with; then (with sensors) :data:`SEED_COLUMN`, then the
#: parameters, then the metrics.
FIXED_COLUMNS = ("case", "case_id", "status", "reason", "note")
#: The sensor seed of each case, in the tables of studies whose cases read sensors.
SEED_COLUMN = "sensor_seed"
#: Columns holding text (the rest are numbers).
STRING_COLUMNS = frozenset({"case_id", "status", "reason", "note"})
#: Columns holding whole numbers.
INTEGER_COLUMNS = frozenset({"case", SEED_COLUMN})

_BASE: dict = {}
_MODELS: dict = {}


def table_columns(study) -> tuple[str, ...]:
    """Column names of a study's table, in order."""
    return (
        FIXED_COLUMNS
        + ((SEED_COLUMN,) if study.has_sensors else ())
        + tuple(p.name for p in study.parameters)
        + tuple(study.metrics)
    )


#: The target a worker's base scenario is built with when the study's target was read from a
#: file: the target itself travels with the task instead (the file is read once, where the study
#: was loaded and fingerprinted, never again by a worker).
_PLACEHOLDER_TARGET = {"type": "static", "x": 0.0, "y": 0.0}


def chunk_task(study, *, threads: int | None = None) -> dict:
    """What every chunk of ``study`` needs, as plain picklable data."""
    base, target = study.base_data, None
    raw = base.get("target")
    if isinstance(raw, Mapping) and "file" in raw:  # a recorded path: its samples, not a name
        base = {**base, "target": dict(_PLACEHOLDER_TARGET)}
        target = study.base.target
    return {
        "fingerprint": study.fingerprint,
        "source": study.source,
        "base_data": base,
        "target": target,
        "plant": study.plant,
        "physics": dict(study.physics),
        "parameters": study.parameters,
        "metrics": study.metrics,
        "columns": table_columns(study),
        "threads": threads,
        "sensing": study.sensing,
        "drivetrain": study.base.drivetrain is not None,
        "seed": study.seed if study.has_sensors else None,
    }


def chunk_payload(study, chunk) -> np.ndarray:
    """The parameter values of ``chunk``'s cases, (k, P) in the order of ``study.parameters``:
    all a worker needs besides :func:`chunk_task`."""
    return np.ascontiguousarray(study.values[np.asarray(chunk.cases, dtype=np.int64)])


def chunk_table(study, chunk, result: Mapping) -> dict[str, np.ndarray]:
    """The full table of ``chunk`` (:func:`table_columns`): what the study knows of its cases
    (index, id, parameters) joined with what :func:`run_chunk` computed."""
    idx = np.asarray(chunk.cases, dtype=np.int64)
    n = idx.size
    failed = np.asarray(result["failed"], dtype=bool).reshape(n)
    status = np.where(failed, "failed", "ok").astype(object)
    text = {}
    for key in ("reason", "note"):
        col = np.full(n, "", dtype=object)
        for i, v in result[key].items():
            col[int(i)] = str(v)
        text[key] = col
    ids = np.empty(n, dtype=object)
    ids[:] = [study.ids[i] for i in chunk.cases]
    table = {"case": idx, "case_id": ids, "status": status, **text}
    if study.has_sensors:
        table[SEED_COLUMN] = study.sensor_seeds[idx].copy()
    values = study.values[idx]
    table.update({p.name: values[:, j].copy() for j, p in enumerate(study.parameters)})
    table.update(
        {m: np.asarray(result["metrics"][m], dtype=float).reshape(n) for m in study.metrics}
    )
    return table


def _base_scenario(task):
    key = task["fingerprint"]
    scenario = _BASE.get(key)
    if scenario is None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the study was checked where it was loaded
            scenario = scenario_from_mapping(task["base_data"], task["source"], None, swerve=True)
        if task.get("target") is not None:
            scenario = dataclasses.replace(scenario, target=task["target"])
        _BASE.clear()
        _BASE[key] = scenario
    return scenario


def _reason(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    text = re.sub(r"^run \d+: ", "", text)
    return f"{type(exc).__name__}: {text}"


def _notes(caught) -> str:
    return "; ".join(dict.fromkeys(" ".join(str(w.message).split()) for w in caught))


class _Rows:
    """The chunk's output columns, filled group by group."""

    def __init__(self, n: int, metrics) -> None:
        self.status = np.full(n, "ok", dtype=object)
        self.reason = np.full(n, "", dtype=object)
        self.note = np.full(n, "", dtype=object)
        self.metrics = {m: np.full(n, math.nan) for m in metrics}

    def fail(self, rows, reason: str, note: str = "") -> None:
        self.status[rows] = "failed"
        self.reason[rows] = reason
        self.note[rows] = note


def run_chunk(task: Mapping, values) -> dict:
    """Run the cases of one chunk (``values`` from :func:`chunk_payload`).

    Returns what was computed, compactly (it travels back from a worker): ``failed`` (k,)
    booleans, ``reason`` and ``note`` as {row: text} for the rows that have one, and ``metrics``
    {name: (k,) floats, NaN for a failed case}.  :func:`chunk_table` makes it the chunk's table.
    """
    scenario = _base_scenario(task)
    params = task["parameters"]
    values = np.asarray(values, dtype=float).reshape(-1, len(params))
    n = values.shape[0]
    col = {p.name: j for j, p in enumerate(params)}
    out = _Rows(n, task["metrics"])
    gcols = [j for j, p in enumerate(params) if is_grouping(p)]
    if gcols and n:
        _, first, inverse = np.unique(
            values[:, gcols], axis=0, return_index=True, return_inverse=True
        )
        inverse = inverse.ravel()
        groups = [np.flatnonzero(inverse == g) for g in np.argsort(first, kind="stable")]
    else:
        groups = [np.arange(n)]
    run_group = (
        _physics_group
        if task["plant"] == "physics"
        else _sensing_group
        if task.get("sensing") or task.get("drivetrain")
        else _ideal_group
    )
    for rows in groups:
        run_group(task, scenario, values, rows, col, out)
    return {
        "failed": out.status == "failed",
        "reason": {int(i): out.reason[i] for i in np.flatnonzero(out.reason != "")},
        "note": {int(i): out.note[i] for i in np.flatnonzero(out.note != "")},
        "metrics": out.metrics,
    }


def _group_robot(task, scenario, values, rows, col):
    """(robot, controller, wheel_speed_limit, motor_time_constant, note) of a group (the
    controller with the group's whole-number fields), or raises."""
    first = {name: float(values[rows[0], j]) for name, j in col.items()}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = case_robot(scenario.robot, first, task["parameters"])
        fixed = {
            p.field: int(first[p.name])
            for p in task["parameters"]
            if p.family == "controller" and p.integer
        }
        controller = (
            dataclasses.replace(scenario.controller, **fixed) if fixed else scenario.controller
        )
    limit = first.get("wheel_speed_limit", scenario.wheel_speed_limit)
    tau = first.get("motor_time_constant", scenario.motor_time_constant)
    return robot, controller, limit, tau, _notes(caught)


def _group_settings(scenario, limit, tau):
    """The scenario's :class:`~omnikin.RunSettings` with a group's limit and motor lag (the same
    value, not checked again, when the study does not vary them)."""
    if (limit, tau) == (scenario.wheel_speed_limit, scenario.motor_time_constant):
        return scenario.settings
    return dataclasses.replace(scenario.settings, wheel_speed_limit=limit, motor_time_constant=tau)


def _poses(base, values, rows, col, family: str) -> np.ndarray:
    """(k, 3) poses: ``base`` with the rows' values of ``family.x|y|theta_deg``."""
    out = np.tile(np.asarray(base, dtype=float), (len(rows), 1))
    for c, key in enumerate(("x", "y", "theta_deg")):
        j = col.get(f"{family}.{key}")
        if j is not None:
            v = values[rows, j]
            out[:, c] = np.radians(v) if key == "theta_deg" else v
    return out


def _gains(task, values, rows, col) -> dict[str, np.ndarray]:
    """The per-run controller values of the rows: the varied number fields (whole-number fields
    are per group)."""
    return {
        p.field: values[rows, col[p.name]]
        for p in task["parameters"]
        if p.family == "controller" and not p.integer
    }


def _ideal_group(task, scenario, values, rows, col, out: _Rows) -> None:
    from ..simulation.batch import simulate_batch

    try:
        robot, controller, limit, tau, note = _group_robot(task, scenario, values, rows, col)
        design = design_metrics(robot, limit, task["metrics"])
    except OmnikinError as exc:
        out.fail(rows, _reason(exc))
        return
    static = getattr(scenario.target, "is_static", False)
    gains = _gains(task, values, rows, col)
    try:
        settings = _group_settings(scenario, limit, tau)
    except OmnikinError as exc:
        out.fail(rows, _reason(exc))
        return
    poses = _poses(scenario.initial_pose, values, rows, col, "initial_pose")
    targets = _poses(scenario.target.pose, values, rows, col, "target") if static else None

    def run(lo: int, hi: int) -> None:
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                res = simulate_batch(
                    robot,
                    controller,
                    targets=targets[lo:hi] if targets is not None else scenario.target,
                    initial_poses=poses[lo:hi],
                    settings=settings,
                    gains={k: v[lo:hi] for k, v in gains.items()} or None,
                    threads=task.get("threads"),
                )
        except OmnikinError as exc:
            if hi - lo == 1:
                out.fail(rows[lo:hi], _reason(exc), note)
                return
            mid = (lo + hi) // 2
            run(lo, mid)
            run(mid, hi)
            return
        part = rows[lo:hi]
        for k, v in run_metrics(
            res.settling_time,
            res.overshoot,
            res.iae,
            res.peak_wheel_speed,
            res.final_error,
            scenario.duration,
            task["metrics"],
        ).items():
            out.metrics[k][part] = v
        for k, v in design.items():
            out.metrics[k][part] = v
        out.note[part] = "; ".join(x for x in (note, _notes(caught)) if x)

    run(0, len(rows))


def _physics_group(task, scenario, values, rows, col, out: _Rows) -> None:
    from ..physics import closed_loop, load_model
    from ..simulation.settings import RunSettings  # MuJoCo: no integrator, lag or rate limit

    def model_of(robot):
        key = (
            task["fingerprint"],
            tuple(values[rows[0], j] for j, p in enumerate(task["parameters"]) if is_geometry(p)),
        )
        model = _MODELS.get(key)
        if model is None:  # one compiled model per robot and process (a few kept)
            model = load_model(robot, **task["physics"])
            if len(_MODELS) >= 4:
                _MODELS.pop(next(iter(_MODELS)))
            _MODELS[key] = model
        return model

    def run(model, robot, controller, target, pose, limit, tau, sensing):
        return closed_loop(
            model,
            controller,
            target,
            pose,
            settings=RunSettings(scenario.duration, scenario.dt, wheel_speed_limit=limit),
            sensors=sensing["sensors"],
            estimator=sensing["estimator"],
            slip_detector=sensing["slip_detector"],
        )

    _per_case(task, scenario, values, rows, col, out, model_of, run)


def _sensing_group(task, scenario, values, rows, col, out: _Rows) -> None:
    """Each case its own :func:`omnikin.simulate`: with sensing, or on the scenario's
    drivetrain (its limits are not varied: study/drivetrain.py)."""
    from ..simulation.simulate import simulate

    def run(_model, robot, controller, target, pose, limit, tau, sensing):
        return simulate(
            robot,
            controller,
            target,
            pose,
            settings=_group_settings(scenario, limit, tau),
            drivetrain=scenario.drivetrain,
            **sensing,
        )

    _per_case(task, scenario, values, rows, col, out, None, run)


_NO_SENSING = {"sensors": None, "estimator": None, "slip_detector": None, "imperfections": None}


def _per_case(task, scenario, values, rows, col, out: _Rows, model_of, run) -> None:
    """Each row its own closed loop ``run(...)`` (the MuJoCo loop or :func:`omnikin.simulate`):
    the case's controller values, poses and sensing; metrics on the true pose."""
    from ..targets import StaticTarget

    try:
        robot, controller0, limit, tau, note = _group_robot(task, scenario, values, rows, col)
        design = design_metrics(robot, limit, task["metrics"])
        model = None if model_of is None else model_of(robot)
    except OmnikinError as exc:
        out.fail(rows, _reason(exc))
        return
    params = task["parameters"]
    names = [p.name for p in params]
    static = any(k.startswith("target.") for k in col)
    sensing = task.get("sensing")
    for r in rows:
        case = dict(zip(names, (float(v) for v in values[r])))
        target = (
            StaticTarget(case_pose(scenario.target.pose, case, "target"))
            if static
            else scenario.target
        )
        gains = {
            p.field: case[p.name] for p in params if p.family == "controller" and not p.integer
        }
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                controller = dataclasses.replace(controller0, **gains) if gains else controller0
                if sensing:
                    seed = (
                        None
                        if task.get("seed") is None
                        else sensor_seed(task["seed"], case_id(case))
                    )
                    kw = case_sensing(
                        task["base_data"],
                        case,
                        params,
                        seed,
                        robot,
                        scenario.dt,
                        source=task["source"],
                    )
                else:
                    kw = _NO_SENSING
                res = run(
                    model,
                    robot,
                    controller,
                    target,
                    case_pose(scenario.initial_pose, case, "initial_pose"),
                    limit,
                    tau,
                    kw,
                )
        except OmnikinError as exc:
            out.fail([r], _reason(exc), note)
            continue
        mt = res.metrics()
        for name, v in run_metrics(
            [mt.settling_time],
            [mt.overshoot],
            [mt.iae],
            [mt.peak_wheel_speed],
            [mt.final_error],
            scenario.duration,
            task["metrics"],
        ).items():
            out.metrics[name][r] = v[0]
        if sensing:
            for name, v in estimation_metrics(
                res, kw["imperfections"], kw["slip_detector"], task["metrics"]
            ).items():
                out.metrics[name][r] = v
        for name, v in design.items():
            out.metrics[name][r] = v
        out.note[r] = "; ".join(x for x in (note, _notes(caught)) if x)
