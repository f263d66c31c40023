"""Study files (YAML) → :class:`Study`: the base scenario, the varied parameters, the cases and
their chunks.

Schema (``docs/studies.md``)::

    name: four-wheel design          # optional
    scenario: ../scenarios/eight.yaml  # a scenario file (relative to this file) or a mapping
    robot: ../robots/four_mecanum.yaml # optional: replaces the scenario's robot (file or mapping)
    plant: ideal                     # ideal (default) | physics | {type: physics, rollers: 12, ...}
    parameters:                      # name: {grid | linspace | uniform | normal}
      wheels[*].beta_deg: {grid: [30, 45, 60], signs: [-1, 1, -1, 1]}
      wheels[*].x: {linspace: [0.15, 0.35, 5], signs: [1, -1, -1, 1]}
      controller.gain: {uniform: [0.5, 2.0]}
      sensors.encoders.noise: {grid: [0, 1.0e-3]}   # sensing keys: omnikin.study.sensing
    samples: 8                       # random draws per grid point (with uniform/normal)
    seed: 1                          # seed of the draws and of each case's sensor noise
    metrics: [top_speed_slowest, mean_error]   # default: every metric that applies
    summary: {best: mean_error, pareto: [top_speed_slowest, mean_error], top: 5}
    chunk_size: 4096                 # optional: cases per chunk

The cases are the grid's Cartesian product (first parameter slowest) times ``samples`` random
draws; every grid point sees the same draws (common random numbers), so designs are compared on
equal terms.  Each case has a stable id, the hash of its canonical parameters.

A base scenario with sensing (``sensors``, ``estimator``, ``slip_detector``, ``slip``,
``latency``) or a sensing parameter (:mod:`omnikin.study.sensing`) makes a *sensing study*: each
case is its own closed loop (:func:`omnikin.simulate`, or the MuJoCo loop), in small chunks, and
its sensor seed is derived from ``seed`` and the case id.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from ..errors import ConfigError, OmnikinError
from ..files import read_regular, read_yaml, recording_reads
from ..formats.scenario import Scenario, robot_from_field, scenario_from_mapping
from ..formats.schema import Field
from .metrics import METRICS, StudyMetric
from .parameters import Parameter, is_grouping, parse_parameter, random_draws
from .sensing import is_sensing, sensor_seed
from .._checks import show

__all__ = [
    "Study",
    "Case",
    "Chunk",
    "load_study",
    "study_from_mapping",
    "canonical_json",
    "case_id",
    "robot_mapping",
    "PLANTS",
    "MAX_CASES",
    "DEFAULT_CHUNK_SIZE",
    "DEFAULT_BUDGET",
    "MAX_SAMPLES",
]

#: Plants a study can run on.
PLANTS = ("ideal", "physics")
#: The most cases a study file may describe (before any ``--max-cases``).
MAX_CASES = 10_000_000
#: The most random draws per grid point.
MAX_SAMPLES = 1_000_000
#: Cases per chunk by engine: big enough for the batch engine, small enough to balance physics;
#: a sensing study takes n_cases // 16 cases per chunk, from 1 to this; a swerve case is a
#: Python loop (chunks small enough to spread and save often), a drivetrain case seconds of
#: work (the motors' dynamics), a chunk of its own.
DEFAULT_CHUNK_SIZE = {"ideal": 4096, "physics": 1, "sensing": 8, "swerve": 16, "drivetrain": 1}
#: Default bound on cases × steps × wheels, by engine (``--budget``): the batch engine runs about
#: 1e8 wheel-steps/s, one closed loop with sensing (a Python loop) 3e4, the MuJoCo loop 1e4, the
#: swerve plant 5e3, the drivetrain's dynamic plant about 4e2 (RK4 substeps in Python,
#: benchmarks/bench_drivetrain.py).
DEFAULT_BUDGET = {"ideal": 1e11, "physics": 5e7, "sensing": 1e8, "swerve": 2e7, "drivetrain": 1e6}

_KEYS = (
    "name",
    "scenario",
    "robot",
    "plant",
    "parameters",
    "samples",
    "seed",
    "metrics",
    "summary",
    "chunk_size",
)


def canonical_json(params: Mapping[str, float]) -> str:
    """The canonical text of a case's parameters: sorted names, values as shortest round-trip
    floats (``1`` and ``1.0`` are one value, and so are ``0.0`` and ``-0.0``).

    >>> canonical_json({"b": 2, "a": -0.0})
    '{"a":0.0,"b":2.0}'
    """
    clean = {}
    for k, v in params.items():
        x = float(v)
        if not math.isfinite(x):
            raise ConfigError(f"parameter {k} = {show(v)}: must be finite")
        clean[str(k)] = x + 0.0
    return json.dumps(clean, sort_keys=True, separators=(",", ":"), allow_nan=False)


def case_id(params: Mapping[str, float]) -> str:
    """Stable id of a case: the first 16 hex digits of SHA-256 of :func:`canonical_json`.

    >>> case_id({"controller.gain": 1.0}) == case_id({"controller.gain": 1})
    True
    """
    text = "omnikin-case/1:" + canonical_json(params)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


@dataclass(frozen=True)
class Case:
    """One run of a study: its position in the study, its stable id and its parameter values."""

    index: int
    id: str
    params: Mapping[str, float]


@dataclass(frozen=True)
class Chunk:
    """Cases run together (one batch of one robot on the ideal plant); named by ``id``."""

    index: int
    id: str
    cases: tuple[int, ...]


def robot_mapping(robot) -> dict:
    """A robot as an inline robot-file mapping (angles in radians, exact floats)."""
    from ..kinematics.swerve import is_swerve

    if is_swerve(robot):  # the robot file's form of its modules
        from ..formats.robot_yaml import robot_to_mapping

        return robot_to_mapping(robot)
    data = {
        "wheels": [
            {"x": w.x, "y": w.y, "alpha_rad": w.alpha, "beta_rad": w.beta, "radius": w.radius}
            for w in robot.wheels
        ]
    }
    if robot.name is not None:
        data["name"] = robot.name
    return data


@dataclass(frozen=True, eq=False)
class Study:
    """A parsed study file.  ``cases`` and ``chunks`` are generated on first use.

    Attributes
    ----------
    name, source : the study's name and the file it came from
    base : the base :class:`~omnikin.Scenario`
    base_data : the base scenario as plain data (robot inline): what workers rebuild it from
    plant : ``"ideal"`` or ``"physics"``; ``physics`` holds the MuJoCo settings
    parameters : the varied parameters, in file order
    samples, seed : random draws per grid point and their seed (1 and None without random ones)
    metrics : the metric columns kept
    best, pareto, top : the summary's ranking metric, Pareto pair and number of best cases
    chunk_size : cases per chunk
    fingerprint : SHA-256 of the study's canonical content and of the content (the bytes) of
        every file it read: scenario, robot and recorded-path files
    inputs : (name, SHA-256) of each file the study read, in the order read (the spec itself
        excluded: its parsed content is in the fingerprint)

    ``seed`` also seeds the sensor noise of a study whose cases have sensors
    (:func:`~omnikin.study.sensing.sensor_seed` of it and the case id).
    """

    name: str
    source: str
    base: Scenario = field(repr=False)
    base_data: Mapping = field(repr=False)
    plant: str
    physics: Mapping
    parameters: tuple[Parameter, ...]
    samples: int
    seed: int | None
    metrics: tuple[str, ...]
    best: str
    pareto: tuple[str, str] | None
    top: int
    chunk_size: int
    fingerprint: str
    inputs: tuple[tuple[str, str], ...] = ()

    @property
    def sensing(self) -> bool:
        """Whether each case runs its own closed loop with sensing or slip (the base scenario
        sets sensing keys, or a parameter varies them)."""
        return _sensing(self.base, self.parameters)

    @property
    def engine(self) -> str:
        """``"ideal"`` (the batch engine), ``"sensing"`` (one :func:`omnikin.simulate` per case),
        ``"physics"`` (one MuJoCo loop per case), ``"swerve"`` (the swerve plant run by run) or
        ``"drivetrain"`` (one :func:`omnikin.simulate` on the motors per case): the key of the
        defaults by engine."""
        if self.plant == "physics":
            return "physics"
        from ..kinematics.swerve import is_swerve

        if is_swerve(self.base.robot):  # the swerve plant, run by run (study/swerve.py)
            return "swerve"
        if self.base.drivetrain is not None:  # the motors, case by case (study/drivetrain.py)
            return "drivetrain"
        return "sensing" if self.sensing else "ideal"

    @property
    def has_sensors(self) -> bool:
        """Whether the cases read sensors (then each has a ``sensor_seed``)."""
        return self.base.sensors is not None

    @functools.cached_property
    def sensor_seeds(self) -> np.ndarray:
        """(n_cases,) int64 sensor seed of every case (:func:`sensor_seed`); empty without
        sensors (read-only)."""
        seeds = []
        if self.has_sensors:
            seed = self.seed
            assert seed is not None  # study_from_mapping sets it whenever the cases have sensors
            seeds = [sensor_seed(seed, i) for i in self.ids]
        out = np.array(seeds, dtype=np.int64)
        out.setflags(write=False)
        return out

    @property
    def n_cases(self) -> int:
        """Number of cases, known without generating them."""
        grid = [len(p.values) for p in self.parameters if not p.is_random]
        return math.prod(grid) * self.samples

    @property
    def settings(self):
        """The :class:`~omnikin.RunSettings` every case runs with (the base scenario's; a
        varied ``wheel_speed_limit`` or ``motor_time_constant`` replaces its field per group)."""
        return self.base.settings

    @property
    def n_steps(self) -> int:
        """Samples per case (duration / dt)."""
        return self.settings.n_steps

    @property
    def cost(self) -> float:
        """cases × steps × wheels, the estimate bounded before a study starts (against the
        budget of its :attr:`engine`)."""
        return float(self.n_cases) * self.n_steps * self.base.robot.n_wheels

    @functools.cached_property
    def values(self) -> np.ndarray:
        """(n_cases, n_parameters) values of every case, columns in :attr:`parameters` order
        (read-only)."""
        grid = [(j, p) for j, p in enumerate(self.parameters) if not p.is_random]
        rand = [(j, p) for j, p in enumerate(self.parameters) if p.is_random]
        n_grid = math.prod(len(p.values) for _, p in grid)
        out = np.empty((n_grid * self.samples, len(self.parameters)))
        if grid:
            mesh = np.meshgrid(*(np.array(p.values) for _, p in grid), indexing="ij")
            for (j, _), m in zip(grid, mesh):
                out[:, j] = np.repeat(m.ravel(), self.samples)
        for j, p in rand:
            assert self.seed is not None  # required with random parameters
            out[:, j] = np.tile(random_draws(p, self.seed, self.samples), n_grid)
        out += 0.0
        out.setflags(write=False)
        return out

    @functools.cached_property
    def ids(self) -> tuple[str, ...]:
        """The stable id of every case (:func:`case_id` of its parameters)."""
        names = [p.name for p in self.parameters]
        order = sorted(range(len(names)), key=lambda j: names[j])
        # the text canonical_json gives: names are plain ASCII without quotes or backslashes
        # (the parameter grammar), values their shortest round-trip repr
        heads = [f'"{names[j]}":' for j in order]
        cols = self.values[:, order].tolist()
        sha = hashlib.sha256
        return tuple(
            sha(
                (
                    "omnikin-case/1:{" + ",".join(h + repr(v) for h, v in zip(heads, row)) + "}"
                ).encode()
            ).hexdigest()[:16]
            for row in cols
        )

    @functools.cached_property
    def cases(self) -> tuple[Case, ...]:
        names = [p.name for p in self.parameters]
        return tuple(
            Case(i, cid, dict(zip(names, row)))
            for i, (cid, row) in enumerate(zip(self.ids, self.values.tolist()))
        )

    def group_key(self, case: Case) -> tuple:
        """Cases with equal keys share one robot and the run settings simulate_batch takes
        once (wheel_speed_limit, motor_time_constant)."""
        return tuple(case.params[p.name] for p in self.parameters if is_grouping(p))

    @functools.cached_property
    def chunks(self) -> tuple[Chunk, ...]:
        # a sensing case is its own run: chunks follow the case order, balanced
        cols = (
            []
            if self.engine in ("sensing", "drivetrain")
            else [j for j, p in enumerate(self.parameters) if is_grouping(p)]
        )
        if cols:
            _, first, inverse = np.unique(
                self.values[:, cols], axis=0, return_index=True, return_inverse=True
            )
            rank = np.empty(first.size, dtype=np.int64)
            rank[np.argsort(first, kind="stable")] = np.arange(first.size)
            order = np.argsort(rank[inverse.ravel()], kind="stable")  # groups by first case
            bounds = np.flatnonzero(np.diff(rank[inverse.ravel()][order])) + 1
            groups = np.split(order, bounds)
        else:
            groups = [np.arange(self.n_cases)]
        chunks = []
        ids = self.ids
        for members in groups:
            for start in range(0, len(members), self.chunk_size):
                part = tuple(int(i) for i in members[start : start + self.chunk_size])
                digest = hashlib.sha256(",".join(ids[i] for i in part).encode())
                chunks.append(
                    Chunk(len(chunks), f"{len(chunks):06d}-{digest.hexdigest()[:10]}", part)
                )
        return tuple(chunks)


def _sensing(scenario: Scenario, parameters) -> bool:
    return any(
        getattr(scenario, k, None) is not None
        for k in ("sensors", "estimator", "slip_detector", "imperfections")
    ) or any(is_sensing(p.family) for p in parameters)


def _resolve_base(m: Mapping, f: Field, base_dir: Path) -> tuple[Scenario, dict, str]:
    """The base scenario, its plain data (robot inline), and its source name."""
    raw = m["scenario"]
    if isinstance(raw, str):
        path = Path((f / "scenario").string(raw))
        path = path if path.is_absolute() else base_dir / path
        try:
            data = read_yaml(path)
        except OmnikinError as exc:
            raise type(exc)(f"{f.source}: scenario: {exc}") from None
        sdir, ssrc = path.parent, str(path)
    elif isinstance(raw, Mapping):
        data, sdir, ssrc = raw, base_dir, f"{f.source}: scenario"
    else:
        raise (f / "scenario").error(raw, "must be a scenario file path or a scenario mapping")
    if not isinstance(data, Mapping):
        raise ConfigError(f"{ssrc}: must be a mapping (key: value)")
    data = dict(data)
    if "robot" in m:
        from ..formats.scenario_drivetrain import drivetrain_section

        robot = robot_from_field(m["robot"], f / "robot", base_dir, swerve=True)
        data["robot"] = robot_mapping(robot)
        section, _ = drivetrain_section(m["robot"], f, base_dir)
        if section is not None:  # the motors travel with the robot (study/drivetrain.py)
            data["robot"]["drivetrain"] = section
    elif "robot" not in data:
        raise f.fail("the scenario names no robot: give robot: (a file or a mapping)")
    scenario = scenario_from_mapping(data, ssrc, sdir, swerve=True)
    section = data["robot"].get("drivetrain") if isinstance(data["robot"], Mapping) else None
    if scenario.drivetrain is not None and section is None:  # from the scenario's robot file
        from ..formats.scenario_drivetrain import drivetrain_section

        section, _ = drivetrain_section(data["robot"], Field(ssrc), sdir)
    data["robot"] = robot_mapping(scenario.robot)
    if section is not None:  # the motors travel with the inline robot (study/drivetrain.py)
        data["robot"]["drivetrain"] = section
    return scenario, data, ssrc


def _plant(raw, f: Field, scenario: Scenario) -> tuple[str, dict]:
    if raw is None:
        return "ideal", {}
    if isinstance(raw, str):
        return (f / "plant").string(raw, choices=PLANTS), {}
    fp = f / "plant"
    from ..physics.model import PhysicsOptions  # no MuJoCo import here

    settings = tuple(x.name for x in fields(PhysicsOptions))
    m = fp.mapping(raw, required=("type",), optional=("type",) + settings)
    kind = (fp / "type").string(m["type"], choices=PLANTS)
    options = {k: v for k, v in m.items() if k != "type"}
    if kind == "ideal" and options:
        raise fp.fail("the ideal plant takes no settings")
    if kind == "physics":
        try:
            PhysicsOptions(**options)
        except (OmnikinError, TypeError) as exc:
            raise fp.fail(str(exc)) from None
    return kind, options


def study_from_mapping(
    data, source: str = "<study>", base_dir: Path | None = None, *, max_cases: int = MAX_CASES
) -> Study:
    """Build a :class:`Study` from parsed YAML; paths are relative to ``base_dir``."""
    f = Field(source)
    m = f.mapping(data, required=("scenario", "parameters"), optional=_KEYS)
    base_dir = Path(".") if base_dir is None else Path(base_dir)
    with recording_reads() as log:  # every file the study reads, for its fingerprint
        scenario, base_data, _ = _resolve_base(m, f, base_dir)
    inputs = tuple((_relative(r.path, base_dir), r.sha256 or _digest(r.path)) for r in log.files)
    name = (
        Path(source).stem if m.get("name") is None else (f / "name").string(m["name"], max_len=200)
    )
    plant, physics = _plant(m.get("plant"), f, scenario)
    if scenario.drivetrain is not None and plant != "ideal":  # study/drivetrain.py
        raise (f / "plant").fail(
            "the robot has a drivetrain: its motors are the plant (remove plant: physics)"
        )
    from ..kinematics.swerve import is_swerve

    if is_swerve(scenario.robot) and plant != "ideal":
        raise (f / "plant").fail(
            "a swerve robot's study runs on the ideal swerve plant (plant: ideal)"
        )
    from ..sensing.pipeline import check_sensing

    try:  # what simulate refuses (sensors without an estimator): refused before any case
        check_sensing(scenario.sensors, scenario.estimator, scenario.slip_detector)
    except OmnikinError as exc:
        raise f.fail(f"scenario: {exc}") from None
    if plant == "physics":
        if scenario.imperfections is not None:
            raise f.fail(
                "plant physics: the scenario's slip/latency (injected imperfections) "
                "are not modelled by the MuJoCo closed loop (its slip is the physics' "
                "own); remove them, or use the ideal plant"
            )
        if scenario.motor_time_constant is not None:
            raise f.fail(
                "plant physics: the scenario's motor_time_constant does not apply (the "
                "MuJoCo actuators have their own dynamics); remove it"
            )
        if scenario.wheel_acceleration_limit is not None:
            raise f.fail(
                "plant physics: the scenario's wheel_acceleration_limit is not modelled "
                "by the MuJoCo closed loop; remove it"
            )
        from ..physics.model import PhysicsOptions

        step = PhysicsOptions(**physics).timestep
        ratio = scenario.dt / step
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio) or round(ratio) < 1:
            raise f.fail(
                f"plant physics: the scenario's dt = {scenario.dt:g} s must be a whole "
                f"multiple of the physics timestep {step:g} s"
            )

    fpar = f / "parameters"
    entries = m["parameters"]
    if not isinstance(entries, Mapping):
        raise fpar.error(entries, "must be a mapping of parameter name to values")
    if not entries:
        raise fpar.fail("lists no parameter to vary")
    static = bool(getattr(scenario.target, "is_static", False))
    params = tuple(
        parse_parameter(
            k,
            v,
            fpar / k,
            robot=scenario.robot,
            controller=scenario.controller,
            static_target=static,
            scenario=scenario,
            base_data=base_data,
            plant=plant,
        )
        for k, v in entries.items()
    )
    wheel_fields: dict[tuple[str, int], str] = {}
    for p in params:
        if p.family == "motor_time_constant" and plant == "physics":
            raise (fpar / p.name).fail(
                "the physics plant has no motor_time_constant (the MuJoCo "
                "actuators have their own dynamics)"
            )
        if p.family != "wheels":
            continue
        for i in range(scenario.robot.n_wheels) if p.index is None else (p.index,):
            other = wheel_fields.get((p.field, i))
            if other is not None:
                raise (fpar / p.name).fail(f"sets wheels[{i}].{p.field}, which {other} sets too")
            wheel_fields[(p.field, i)] = p.name
    events = [p for p in params if p.family == "slip" and p.field.startswith("events.")]
    for p in events:
        for q in events:
            if (
                q is not p
                and q.field == p.field
                and (p.index is None or q.index is None)
                and q.index != p.index
            ):
                raise (fpar / q.name).fail(
                    f"sets {p.field.replace('events', 'slip.events')} of an event {p.name} sets too"
                )
    random = [p for p in params if p.is_random]
    sensors = scenario.sensors is not None
    if random:
        for key in ("samples", "seed"):
            if key not in m:
                raise f.fail(
                    f"missing required key {key!r} (the parameters "
                    f"{', '.join(p.name for p in random)} are random)"
                )
        for key, top in (("samples", MAX_SAMPLES), ("seed", 2**63 - 1)):
            v = m[key]
            if isinstance(v, bool) or not isinstance(v, int):
                raise (f / key).error(v, "must be a whole number")
            if not (1 if key == "samples" else 0) <= v <= top:
                raise (f / key).error(
                    v, f"must be between {1 if key == 'samples' else 0} and {top}"
                )
        samples, seed = int(m["samples"]), int(m["seed"])
    else:
        for key in ("samples",) + (() if sensors else ("seed",)):
            if key in m:
                raise (f / key).fail(
                    "only with random parameters ({uniform: ...} or "
                    "{normal: ...}); every grid point is one case"
                    + ("" if key == "samples" else " (or with sensors: the seed of their noise)")
                )
        samples, seed = 1, None
        if sensors:  # the sensor noise's seed: the study's, else the scenario's
            raw = m.get("seed", base_data.get("seed"))
            raw = 0 if raw is None else raw
            if isinstance(raw, bool) or not isinstance(raw, int) or not 0 <= raw <= 2**63 - 1:
                raise (f / "seed").error(raw, f"must be a whole number between 0 and {2**63 - 1}")
            seed = int(raw)

    detector = scenario.slip_detector is not None or any(
        p.family == "slip_detector" for p in params
    )
    metrics = _metrics(m.get("metrics"), f / "metrics", scenario, plant, detector=detector)
    best, pareto, top = _summary(m.get("summary"), f / "summary", metrics)
    n_grid = math.prod(len(p.values) for p in params if not p.is_random)
    from ..kinematics.swerve import is_swerve as _is_swerve

    chunk = (
        DEFAULT_CHUNK_SIZE["drivetrain"]
        if scenario.drivetrain is not None
        else DEFAULT_CHUNK_SIZE["swerve"]
        if _is_swerve(scenario.robot)
        else min(DEFAULT_CHUNK_SIZE["sensing"], max(1, n_grid * samples // 16))
        if plant == "ideal" and _sensing(scenario, params)
        else DEFAULT_CHUNK_SIZE[plant]
    )
    if "chunk_size" in m:
        v = (f / "chunk_size").number(m["chunk_size"], minimum=1, maximum=1_000_000)
        if not isinstance(m["chunk_size"], int):
            raise (f / "chunk_size").error(m["chunk_size"], "must be a whole number")
        chunk = int(v)

    canon = dict(m)
    canon["scenario"] = base_data
    canon.pop("robot", None)
    # the content of the files read, not their names: an edited recorded path (or robot, or
    # scenario file) is another study, and its folder's results are never mixed with this one's
    fingerprint = hashlib.sha256(
        json.dumps(
            {"omnikin-study": 1, "study": canon, "files": [d for _, d in inputs]},
            sort_keys=True,
            separators=(",", ":"),
            default=str,
        ).encode("utf-8")
    ).hexdigest()
    study = Study(
        name=name,
        source=source,
        base=scenario,
        base_data=base_data,
        plant=plant,
        physics=physics,
        parameters=params,
        samples=samples,
        seed=seed,
        metrics=metrics,
        best=best,
        pareto=pareto,
        top=top,
        chunk_size=chunk,
        fingerprint=fingerprint,
        inputs=inputs,
    )
    n = study.n_cases
    if n > max_cases:
        sizes = " x ".join(
            [f"{len(p.values)} ({p.name})" for p in params if not p.is_random]
            + ([f"{samples} samples"] if random else [])
        )
        raise f.fail(f"{sizes} = {n} cases: more than the {max_cases} accepted")
    return study


def _relative(path, base_dir: Path) -> str:
    """``path`` relative to the study file's folder (the same name wherever the folders are)."""
    try:
        return os.path.relpath(os.path.abspath(path), os.path.abspath(base_dir))
    except ValueError:  # another drive (Windows)
        return str(path)


def _digest(path) -> str:
    """SHA-256 of a file read without its digest (opened, not read whole)."""
    from ..planning.recorded import MAX_CSV_BYTES

    return hashlib.sha256(read_regular(path, max(MAX_CSV_BYTES, 1 << 26))).hexdigest()


def _metrics(raw, f: Field, scenario: Scenario, plant: str, *, detector: bool) -> tuple[str, ...]:
    imp = scenario.imperfections
    have = {
        "limit": scenario.wheel_speed_limit is not None,
        "estimator": scenario.estimator is not None,
        "slip_detector": detector,
        "slip_events": detector and imp is not None and bool(imp.slip_events),
    }
    why = {
        "limit": "needs the scenario's wheel_speed_limit (the top speed is where a wheel "
        "reaches it)",
        "estimator": "needs an estimator (the base scenario's estimator: and sensors:)",
        "slip_detector": "needs a slip detector (slip_detector: in the base scenario, or a "
        "slip_detector.* parameter)",
        "slip_events": "needs a slip detector and injected slip events (slip: {events: "
        "[...]} in the base scenario)",
    }

    def needs(metric: StudyMetric) -> list[str]:
        return (["limit"] if metric.needs_limit else []) + list(metric.needs)

    if raw is None:
        return tuple(k for k, v in METRICS.items() if all(have[x] for x in needs(v)))
    names = f.sequence(raw, min_len=1, max_len=len(METRICS))
    out = []
    for i, n in enumerate(names):
        name = (f / i).string(n, choices=tuple(METRICS))
        if name in out:
            raise (f / i).error(n, "is listed twice")
        for x in needs(METRICS[name]):
            if not have[x]:
                raise (f / i).error(n, why[x])
        out.append(name)
    return tuple(out)


def _summary(raw, f: Field, metrics: tuple[str, ...]) -> tuple[str, tuple[str, str] | None, int]:
    if raw is None:
        raw = {}
    m = f.mapping(raw, optional=("best", "pareto", "top"))
    best = metrics[0] if "best" not in m else (f / "best").string(m["best"], choices=metrics)
    pareto: tuple[str, str] | None = None
    if "pareto" in m:
        pair = (f / "pareto").sequence(m["pareto"], min_len=2, max_len=2)
        first, second = ((f / "pareto" / i).string(v, choices=metrics) for i, v in enumerate(pair))
        pareto = (first, second)
        if pareto[0] == pareto[1]:
            raise (f / "pareto").error(pair, "must name two different metrics")
    elif len(metrics) >= 2:
        pareto = (metrics[0], metrics[1])
    top = 5 if "top" not in m else int((f / "top").number(m["top"], minimum=1, maximum=1000))
    return best, pareto, top


def load_study(path, *, max_cases: int = MAX_CASES) -> Study:
    """Read a study file (safe YAML).  Raises :class:`~omnikin.ConfigError` (or
    :class:`~omnikin.GeometryError` for a base robot that cannot work), naming file and field."""
    data = read_yaml(path)
    p = Path(path)
    return study_from_mapping(data, str(p), p.parent, max_cases=max_cases)
