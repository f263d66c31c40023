"""Sensing and slip in studies: the parameters named after the scenario's sensing keys, the case's
sensing settings and sensor seed, and the estimation metrics.

A sensing parameter is the scenario key it varies (``docs/estimation.md``)::

    sensors.encoders.noise  sensors.encoders.counts_per_revolution
    sensors.gyro.noise_density  sensors.gyro.bias  sensors.gyro.bias_drift
    sensors.pose.rate  sensors.pose.latency  sensors.pose.noise.x|y|theta
    estimator.<field of the base scenario's estimator>      (e.g. estimator.slip_std)
    slip_detector.threshold  slip_detector.hold_time  slip_detector.window
    slip.traction_limit  slip.events[i].start|duration|fraction|wheel  (slip.events[*].<field>)
    latency                                                  (command latency, control steps)
    replicate              whole numbers that change only the case id, hence its sensor seed:
                           {grid: [0, 1, 2, 3]} is four noise draws of every other case

A case's sensing is the base scenario's sensing keys with the case's values written in, read by
:func:`omnikin.formats.scenario.sensing_from_mapping` — the scenario file's own rules and messages — and
its sensor ``seed`` is :func:`sensor_seed` of the study's seed and the case id, so a case reads the
same noise whatever chunk or worker runs it.

>>> sensor_seed(0, "0123456789abcdef") == sensor_seed(0, "0123456789abcdef")
True
>>> sensor_seed(0, "0123456789abcdef") != sensor_seed(1, "0123456789abcdef")
True
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import math
import re
from collections.abc import Mapping

import numpy as np

from ..errors import ConfigError
from ..formats.schema import Field

__all__ = [
    "SENSING_FAMILIES",
    "SENSOR_FIELDS",
    "DETECTOR_FIELDS",
    "EVENT_FIELDS",
    "INTEGER_NAMES",
    "locate_sensing",
    "is_sensing",
    "sensor_seed",
    "sensing_mapping",
    "case_sensing",
    "check_sensing_values",
    "estimation_metrics",
]

#: Sensor → the fields a study may vary (the keys of ``sensors.<sensor>`` in a scenario file).
SENSOR_FIELDS = {
    "encoders": ("noise", "counts_per_revolution"),
    "gyro": ("noise_density", "bias", "bias_drift"),
    "pose": ("rate", "latency", "noise.x", "noise.y", "noise.theta"),
}
DETECTOR_FIELDS = ("threshold", "hold_time", "window")
EVENT_FIELDS = ("start", "duration", "fraction", "wheel")
#: Parameters (their field, within their family) that take whole numbers only.
INTEGER_NAMES = {
    ("sensors", "encoders.counts_per_revolution"),
    ("slip", "events.wheel"),
    ("latency", "latency"),
    ("replicate", "replicate"),
}
#: Family → the names it accepts (for messages).
SENSING_FAMILIES = {
    "sensors": "; ".join(f"sensors.{s}." + "|".join(v) for s, v in SENSOR_FIELDS.items()),
    "estimator": "estimator.<field> (the base scenario's estimator settings)",
    "slip_detector": "slip_detector." + "|".join(DETECTOR_FIELDS),
    "slip": "slip.traction_limit, slip.events[i].<field> or slip.events[*].<field>, field one "
    "of " + ", ".join(EVENT_FIELDS),
    "latency": "latency [whole control steps]",
    "replicate": "replicate [whole numbers: one sensor-noise draw each]",
}
#: The scenario's sensing keys (what a case's sensing mapping holds).
_KEYS = ("sensors", "estimator", "slip_detector", "slip", "latency", "seed")
_SENSOR = re.compile(r"^sensors\.([a-z_]+)\.([a-z_]+(?:\.[a-z_]+)?)$")
_EVENT = re.compile(r"^slip\.events\[(\*|0|[1-9][0-9]{0,3})\]\.([a-z_]+)$")
_DOTTED = re.compile(r"^(estimator|slip_detector|slip)\.([a-z_]+)$")


def is_sensing(family: str) -> bool:
    """Whether a parameter family changes the sensing or the plant's imperfections."""
    return family in SENSING_FAMILIES


def _estimator_fields(estimator) -> tuple[str, ...]:
    return tuple(
        x.name
        for x in dataclasses.fields(estimator)
        if (x.type if isinstance(x.type, str) else getattr(x.type, "__name__", "")) == "float"
    )


def locate_sensing(name: str, f: Field, scenario, plant: str):
    """(family, field, index) of a sensing parameter, None if ``name`` is no sensing name, or
    a ConfigError (to raise) saying what is accepted."""
    head = name.split(".", 1)[0].split("[", 1)[0]
    if head not in SENSING_FAMILIES:
        return None
    if head in ("slip", "latency") and plant == "physics":
        return f.fail(
            "plant physics: the MuJoCo closed loop has no injected slip or command "
            "latency (its slip is the physics' own); vary slip.* and latency on the "
            "ideal plant"
        )
    needs_estimator = ("sensors", "estimator", "slip_detector")
    if head in needs_estimator and scenario.estimator is None:
        return f.fail(
            f"{head}.* varies what the estimator sees: the base scenario needs an "
            f"estimator: (and sensors:), see docs/estimation.md"
        )
    if name == "latency":
        return ("latency", "latency", None)
    if name == "replicate":
        if scenario.sensors is None:
            return f.fail(
                "replicate changes only the case's sensor seed: the base scenario has "
                "no sensors (every replicate would be the same run)"
            )
        return ("replicate", "replicate", None)
    m = _SENSOR.match(name)
    if m:
        sensor, field = m.groups()
        if sensor not in SENSOR_FIELDS:
            return f.fail(f"unknown sensor {sensor!r}; expected one of: {', '.join(SENSOR_FIELDS)}")
        if field not in SENSOR_FIELDS[sensor]:
            return f.fail(
                f"unknown field of sensors.{sensor}; expected one of: "
                f"{', '.join(f'sensors.{sensor}.{x}' for x in SENSOR_FIELDS[sensor])}"
            )
        return ("sensors", f"{sensor}.{field}", None)
    m = _EVENT.match(name)
    if m:
        which, field = m.groups()
        if field not in EVENT_FIELDS:
            return f.fail(
                f"unknown slip event field {field!r}; expected one of: {', '.join(EVENT_FIELDS)}"
            )
        imp = scenario.imperfections
        n = 0 if imp is None else len(imp.slip_events)
        if n == 0:
            return f.fail(
                "varies a slip event: the base scenario has none (give slip: "
                "{events: [{wheel, start, duration, fraction}]})"
            )
        if which != "*" and int(which) >= n:
            return f.fail(
                f"the base scenario has {n} slip events (slip.events[0] .. slip.events[{n - 1}])"
            )
        return ("slip", f"events.{field}", None if which == "*" else int(which))
    m = _DOTTED.match(name)
    if m:
        family, field = m.groups()
        if family == "estimator":
            names = _estimator_fields(scenario.estimator)
            if field not in names:
                kind = type(scenario.estimator).__name__
                return f.fail(
                    f"the base scenario's estimator ({kind}) has "
                    + (
                        f"no setting {field!r}; expected one of: "
                        f"{', '.join(f'estimator.{x}' for x in names)}"
                        if names
                        else "no settings to vary"
                    )
                )
            return (family, field, None)
        if family == "slip_detector":
            if field not in DETECTOR_FIELDS:
                return f.fail(
                    f"unknown slip detector field; expected one of: "
                    f"{', '.join(f'slip_detector.{x}' for x in DETECTOR_FIELDS)}"
                )
            return (family, field, None)
        if field == "traction_limit":
            return (family, field, None)
    return f.fail(f"unknown {head} parameter; accepted: {SENSING_FAMILIES[head]}")


def sensor_seed(seed: int, case_id: str) -> int:
    """The sensor seed of a case: 53 bits of SHA-256 of the study's seed and the case id (an
    integer a float holds exactly, so it survives every table format)."""
    digest = hashlib.sha256(f"omnikin-sensor-seed/1:{int(seed)}:{case_id}".encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 11


def _mapping(value) -> dict:
    return dict(value) if isinstance(value, Mapping) else {}


def sensing_mapping(
    base_data: Mapping, params: Mapping[str, float], parameters, seed: int | None
) -> dict:
    """The sensing keys of the base scenario with the case's values written in (and the sensor
    ``seed`` when there are sensors): a mapping for :func:`omnikin.formats.scenario.sensing_from_mapping`.
    """
    m = {k: copy.deepcopy(base_data[k]) for k in _KEYS if k in base_data}
    for p in parameters:
        if not is_sensing(p.family) or p.family == "replicate" or p.name not in params:
            continue
        v = float(params[p.name])
        value = int(v) if (p.family, p.field) in INTEGER_NAMES else v
        if p.family == "latency":
            m["latency"] = value
        elif p.family == "sensors":
            sensor, key = p.field.split(".", 1)
            sensors = m["sensors"] = _mapping(m.get("sensors"))
            part = sensors[sensor] = _mapping(sensors.get(sensor))
            if key.startswith("noise."):
                from ..sensing import PoseSensor

                noise = _mapping(part.get("noise")) or dict(
                    zip(("x", "y", "theta"), PoseSensor().noise)
                )
                noise[key.split(".", 1)[1]] = value
                part["noise"] = noise
            else:
                part[key] = value
        elif p.family in ("estimator", "slip_detector"):
            section = m[p.family] = _mapping(m.get(p.family))
            section[p.field] = value
        else:  # slip
            slip = m["slip"] = _mapping(m.get("slip"))
            if p.field == "traction_limit":
                slip["traction_limit"] = value
            else:
                events = slip["events"] = [_mapping(e) for e in slip.get("events") or ()]
                key = p.field.split(".", 1)[1]
                for i in range(len(events)) if p.index is None else (p.index,):
                    events[i][key] = value
    if "sensors" in m and seed is not None:
        m["seed"] = int(seed)
    return m


def case_sensing(
    base_data: Mapping,
    params: Mapping[str, float],
    parameters,
    seed,
    robot,
    dt: float,
    source: str = "case",
) -> dict:
    """``sensors``, ``estimator``, ``slip_detector``, ``imperfections`` of one case (keyword
    arguments of :func:`omnikin.simulate`); a setting that cannot work is a ConfigError naming
    the scenario key."""
    from ..formats.scenario import sensing_from_mapping

    m = sensing_mapping(base_data, params, parameters, seed)
    out = sensing_from_mapping(m, Field(source), robot, dt)
    out.setdefault("imperfections", None)
    return out


def check_sensing_values(p, f: Field, base_data: Mapping, robot, dt: float) -> None:
    """Refuse, before the study starts, a value of a sensing parameter that its scenario key
    refuses (each value with the other settings at the base's): every grid value (the first and
    last 1000 of a longer grid) and a uniform distribution's ends."""
    if (p.family, p.field) in INTEGER_NAMES:
        if p.is_random:
            raise f.fail("takes whole numbers: give a grid (or linspace) of them")
        for i, v in enumerate(p.values):
            if v != math.floor(v):
                raise (f / "grid" / i).error(v, "must be a whole number")
    values = p.values if not p.is_random else (p.args if p.kind == "uniform" else ())
    if len(values) > 2000:
        values = values[:1000] + values[-1000:]
    for v in dict.fromkeys(values):
        try:
            case_sensing(base_data, {p.name: v}, (p,), 0, robot, dt, source="value")
        except ConfigError as exc:
            text = str(exc).removeprefix("value: ")
            raise f.fail(f"the value {v:g} is refused: {text}") from None


def estimation_metrics(result, imperfections, detector, names) -> dict[str, float]:
    """The estimation metrics among ``names`` of one run with an estimator: the estimate's
    position error (final, RMS) and heading error (final), and — with a slip detector — the
    injected slip events it flagged and its false alarms (a flagged episode starting outside every
    event and the window + hold time after it)."""
    out = {}
    est, pose, t = result.estimate, result.pose, result.t
    if est is not None:
        d = np.hypot(est[:, 0] - pose[:, 0], est[:, 1] - pose[:, 1])
        dh = est[-1, 2] - pose[-1, 2]
        table = {
            "estimate_final_error": float(d[-1]),
            "estimate_rms_error": float(np.sqrt(np.mean(d * d))),
            "estimate_final_heading_error": abs(math.remainder(float(dh), 2.0 * math.pi)),
        }
        out.update({k: v for k, v in table.items() if k in names})
    if result.slip is None or detector is None:
        return out
    flagged = np.asarray(result.slip) != 0
    onsets = np.flatnonzero(flagged & ~np.concatenate(([False], flagged[:-1])))
    margin = detector.window + detector.hold_time
    events = () if imperfections is None else imperfections.slip_events
    spans = [(e.start, e.start + e.duration + margin) for e in events]
    if "slip_detection_rate" in names:
        hit = [bool(np.any(flagged[(t >= a) & (t <= b)])) for a, b in spans]
        out["slip_detection_rate"] = float(np.mean(hit)) if hit else math.nan
    if "slip_false_alarms" in names:
        out["slip_false_alarms"] = float(
            sum(not any(a <= t[k] <= b for a, b in spans) for k in onsets)
        )
    return out
