"""MCAP logs read back with the ``mcap`` reader: channels, schema names and encodings, message
counts, log times = simulation time, decoded poses equal to the simulation's to 1e-12, every
message valid against its JSON Schema and holding Foxglove's field names, the scene, the
metadata, atomic writing, and the errors."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import sys

import numpy as np
import pytest

import omnikin
from omnikin import SimulationError, presets
from omnikin.formats.robot_file import robot_from_mapping
from omnikin.files import parse_yaml
from omnikin.interop import MCAP_TOPICS, write_mcap
from omnikin.interop.mcap_log import SCHEMAS, McapUnavailableError

mcap_reader = pytest.importorskip("mcap.reader")

#: Field names of Foxglove's schemas (docs.foxglove.dev, "Message schemas").
FOXGLOVE_FIELDS = {
    "foxglove.FrameTransform": {
        "timestamp",
        "parent_frame_id",
        "child_frame_id",
        "translation",
        "rotation",
    },
    "foxglove.PosesInFrame": {"timestamp", "frame_id", "poses"},
    "foxglove.SceneUpdate": {"deletions", "entities"},
    "foxglove.SceneEntity": {
        "timestamp",
        "frame_id",
        "id",
        "lifetime",
        "frame_locked",
        "metadata",
        "arrows",
        "cubes",
        "spheres",
        "cylinders",
        "lines",
        "triangles",
        "texts",
        "models",
    },
    "foxglove.ArrowPrimitive": {
        "pose",
        "shaft_length",
        "shaft_diameter",
        "head_length",
        "head_diameter",
        "color",
    },
    "foxglove.CubePrimitive": {"pose", "size", "color"},
    "foxglove.SpherePrimitive": {"pose", "size", "color"},
    "foxglove.LinePrimitive": {
        "type",
        "pose",
        "thickness",
        "scale_invariant",
        "points",
        "color",
        "colors",
        "indices",
    },
    "foxglove.TextPrimitive": {
        "pose",
        "billboard",
        "font_size",
        "scale_invariant",
        "color",
        "text",
    },
}


@pytest.fixture(scope="module")
def run():
    robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
    return omnikin.simulate(
        robot,
        omnikin.PIController(0.8, 0.4),
        omnikin.TrajectoryTarget.from_expressions(x="cos(t)", y="sin(2*t)"),
        (0.2, -0.1, 0.3),
        duration=2.0,
        dt=0.01,
        wheel_speed_limit=40.0,
    )


def _read(path):
    with open(path, "rb") as fh:
        reader = mcap_reader.make_reader(fh)
        summary = reader.get_summary()
        messages = [
            (channel.topic, schema, message)
            for schema, channel, message in reader.iter_messages(log_time_order=True)
        ]
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    return summary, messages, metadata


def _by_topic(messages, topic):
    return [(m.log_time, json.loads(m.data)) for t, _, m in messages if t == topic]


def test_channels_schemas_and_counts(tmp_path, run):
    path = write_mcap(run, tmp_path / "run.mcap")
    summary, messages, _ = _read(path)
    channels = {c.topic: c for c in summary.channels.values()}
    assert set(channels) == set(MCAP_TOPICS)
    for topic, channel in channels.items():
        schema = summary.schemas[channel.schema_id]
        assert (schema.name, schema.encoding, channel.message_encoding) == (
            MCAP_TOPICS[topic],
            "jsonschema",
            "json",
        )
        assert json.loads(schema.data) == SCHEMAS[schema.name]
    k = run.t.size
    counts = {
        c.topic: summary.statistics.channel_message_counts[i] for i, c in summary.channels.items()
    }
    assert counts == {
        "/tf": k,
        "/omnikin/state": k,
        "/omnikin/wheels": k,
        "/omnikin/path": 1,
        "/omnikin/target_path": 1,
        "/omnikin/scene": 1,
    }
    assert summary.statistics.message_start_time == 0
    assert summary.statistics.message_end_time == round(run.t[-1] * 1e9)


def test_timestamps_are_simulation_time(tmp_path, run):
    path = write_mcap(run, tmp_path / "run.mcap")
    _, messages, _ = _read(path)
    for topic in ("/tf", "/omnikin/state", "/omnikin/wheels"):
        got = _by_topic(messages, topic)
        stamps = np.array([ns for ns, _ in got])
        np.testing.assert_array_equal(stamps, np.round(run.t * 1e9).astype(np.int64))
        for ns, msg in got:
            header = msg["transforms"][0]["timestamp"] if topic == "/tf" else msg["timestamp"]
            assert header["sec"] * 1_000_000_000 + header["nsec"] == ns
    for _, _, m in messages:
        assert m.publish_time == m.log_time


def test_decoded_poses_equal_the_simulation(tmp_path, run):
    path = write_mcap(run, tmp_path / "run.mcap")
    _, messages, _ = _read(path)
    tf = _by_topic(messages, "/tf")
    base = [m["transforms"][0] for _, m in tf]
    pose = np.array(
        [
            [
                b["translation"]["x"],
                b["translation"]["y"],
                2 * math.atan2(b["rotation"]["z"], b["rotation"]["w"]),
            ]
            for b in base
        ]
    )
    np.testing.assert_allclose(pose[:, :2], run.pose[:, :2], rtol=0, atol=1e-12)
    dyaw = np.remainder(pose[:, 2] - run.pose[:, 2] + math.pi, 2 * math.pi) - math.pi
    assert np.abs(dyaw).max() < 1e-12
    for _, m in tf:
        assert [t["parent_frame_id"] for t in m["transforms"]] == ["world", "world"]
        assert [t["child_frame_id"] for t in m["transforms"]] == ["base_link", "target"]
        q = m["transforms"][1]["rotation"]
        assert q["x"] == q["y"] == 0.0 and abs(q["z"] ** 2 + q["w"] ** 2 - 1) < 1e-15
    ref = np.array(
        [
            [m["transforms"][1]["translation"]["x"], m["transforms"][1]["translation"]["y"]]
            for _, m in tf
        ]
    )
    np.testing.assert_allclose(ref, run.reference[:, :2], rtol=0, atol=1e-12)
    state = _by_topic(messages, "/omnikin/state")
    np.testing.assert_array_equal([[m["x"], m["y"], m["theta"]] for _, m in state], run.pose)
    np.testing.assert_array_equal([[m["e_x"], m["e_y"], m["e_theta"]] for _, m in state], run.error)
    np.testing.assert_array_equal([m["saturation"] for _, m in state], run.saturation)
    wheels = _by_topic(messages, "/omnikin/wheels")
    np.testing.assert_array_equal([m["velocity"] for _, m in wheels], run.wheel_speeds)
    assert wheels[0][1]["name"] == ["W1", "W2", "W3", "W4"]
    ((_, path_msg),) = _by_topic(messages, "/omnikin/path")
    assert path_msg["frame_id"] == "world" and len(path_msg["poses"]) == run.t.size
    np.testing.assert_array_equal(
        [[p["position"]["x"], p["position"]["y"]] for p in path_msg["poses"]], run.pose[:, :2]
    )
    ((_, target_msg),) = _by_topic(messages, "/omnikin/target_path")
    np.testing.assert_array_equal(
        [p["position"]["x"] for p in target_msg["poses"]], run.reference[:, 0]
    )


def test_scene_draws_the_robot_and_the_target(tmp_path, run):
    path = write_mcap(run, tmp_path / "run.mcap")
    _, messages, _ = _read(path)
    ((ns, scene),) = _by_topic(messages, "/omnikin/scene")
    assert ns == 0
    entities = {e["id"]: e for e in scene["entities"]}
    assert sorted(entities) == ["body", "target", "wheel_1", "wheel_2", "wheel_3", "wheel_4"]
    assert {e["frame_id"] for i, e in entities.items() if i != "target"} == {"base_link"}
    assert entities["target"]["frame_id"] == "target"
    assert all(e["frame_locked"] for e in entities.values())
    for i, w in enumerate(run.robot.wheels):
        cube = entities[f"wheel_{i + 1}"]["cubes"][0]
        assert (cube["pose"]["position"]["x"], cube["pose"]["position"]["y"]) == (w.x, w.y)
        assert cube["size"]["x"] == 2 * w.radius
        # the roller line is the free-sliding direction: perpendicular to the roller row
        a, b = entities[f"wheel_{i + 1}"]["lines"][0]["points"]
        d = np.array([b["x"] - a["x"], b["y"] - a["y"]])
        slide = w.alpha + math.pi / 2 + w.beta
        assert abs(d[0] * math.sin(slide) - d[1] * math.cos(slide)) < 1e-15  # parallel
        assert f"W{i + 1} (mecanum" in entities[f"wheel_{i + 1}"]["texts"][0]["text"]
    assert len(entities["body"]["lines"][0]["points"]) == 4


def test_messages_follow_their_schema_and_foxgloves_field_names(tmp_path, run):
    jsonschema = pytest.importorskip("jsonschema")
    path = write_mcap(run, tmp_path / "run.mcap", every=25)
    _, messages, _ = _read(path)
    for topic, schema, m in messages:
        msg = json.loads(m.data)
        jsonschema.validate(msg, json.loads(schema.data))
        # every field of every message is declared (no stray names Foxglove would not read)
        assert set(msg) == set(SCHEMAS[schema.name]["properties"]), topic
    for _, schema, m in messages:
        msg = json.loads(m.data)
        if schema.name == "foxglove.FrameTransforms":
            for t in msg["transforms"]:
                assert set(t) == FOXGLOVE_FIELDS["foxglove.FrameTransform"]
        elif schema.name == "foxglove.SceneUpdate":
            for e in msg["entities"]:
                assert set(e) == FOXGLOVE_FIELDS["foxglove.SceneEntity"]
                for kind, name in (
                    ("arrows", "Arrow"),
                    ("cubes", "Cube"),
                    ("spheres", "Sphere"),
                    ("lines", "Line"),
                    ("texts", "Text"),
                ):
                    for prim in e[kind]:
                        assert set(prim) == FOXGLOVE_FIELDS[f"foxglove.{name}Primitive"], kind
        elif schema.name in FOXGLOVE_FIELDS:
            assert set(msg) == FOXGLOVE_FIELDS[schema.name]


def test_every_kth_sample_keeps_the_last(tmp_path, run):
    path = write_mcap(run, tmp_path / "run.mcap", every=7)
    summary, messages, _ = _read(path)
    k = run.t.size
    idx = list(range(0, k, 7)) + ([k - 1] if (k - 1) % 7 else [])
    state = _by_topic(messages, "/omnikin/state")
    assert [m["t"] for _, m in state] == [run.t[i] for i in idx]
    ((_, path_msg),) = _by_topic(messages, "/omnikin/path")
    assert len(path_msg["poses"]) == len(idx)


def test_start_time_shifts_every_stamp(tmp_path, run):
    path = write_mcap(run, tmp_path / "run.mcap", start_time=1_700_000_000.5, every=50)
    _, messages, _ = _read(path)
    state = _by_topic(messages, "/omnikin/state")
    assert state[0][0] == 1_700_000_000_500_000_000
    assert state[0][1]["timestamp"] == {"sec": 1_700_000_000, "nsec": 500_000_000}
    assert state[1][0] - state[0][0] == round(50 * 0.01 * 1e9)


def test_metadata_holds_the_robot_and_the_run(tmp_path, run):
    path = write_mcap(run, tmp_path / "run.mcap", compression="lz4")
    _, _, metadata = _read(path)
    meta = metadata["omnikin"]
    assert robot_from_mapping(parse_yaml(meta["robot"])) == run.robot
    assert meta["controller"] == "PIController" and meta["dt"] == "0.01"
    assert meta["samples_logged"] == meta["samples_in_run"] == str(run.t.size)


def test_frame_names_are_used(tmp_path, run):
    path = write_mcap(
        run,
        tmp_path / "run.mcap",
        world_frame="odom",
        base_frame="base",
        target_frame="goal",
        compression="none",
        every=100,
    )
    _, messages, _ = _read(path)
    (_, tf), *_ = _by_topic(messages, "/tf")
    assert [(t["parent_frame_id"], t["child_frame_id"]) for t in tf["transforms"]] == [
        ("odom", "base"),
        ("odom", "goal"),
    ]


def test_a_failed_write_leaves_nothing(tmp_path, run, monkeypatch):
    from omnikin.interop import mcap_log

    original = mcap_log.json.dumps
    calls = [0]

    def failing(*args, **kwargs):
        calls[0] += 1
        if calls[0] > 50:
            raise OSError(28, "No space left on device")
        return original(*args, **kwargs)

    target = tmp_path / "run.mcap"
    target.write_bytes(b"old")
    monkeypatch.setattr(mcap_log.json, "dumps", failing)
    with pytest.raises(OSError, match="No space left"):
        write_mcap(run, target)
    monkeypatch.undo()
    assert target.read_bytes() == b"old" and os.listdir(tmp_path) == ["run.mcap"]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"every": 0}, r"every = 0: must be an integer >= 1"),
        ({"every": 1.5}, r"every = 1.5: must be an integer >= 1"),
        ({"start_time": float("nan")}, r"start_time = nan: must be a finite time >= 0"),
        ({"start_time": -1.0}, r"start_time = -1.0: must be a finite time >= 0"),
        ({"base_frame": ""}, r"base_frame = '': must be a short printable frame name"),
        ({"target_frame": "world"}, r"world_frame, base_frame and target_frame must differ"),
        ({"compression": "gzip"}, r"compression = 'gzip': must be one of zstd, lz4, none"),
    ],
    ids=[
        "every-0",
        "every-float",
        "start-nan",
        "start-negative",
        "frame-empty",
        "frame-same",
        "compression",
    ],
)
def test_bad_settings(tmp_path, run, kwargs, message):
    with pytest.raises(SimulationError, match=message):
        write_mcap(run, tmp_path / "run.mcap", **kwargs)
    assert not list(tmp_path.iterdir())


def test_non_finite_samples_are_refused(tmp_path, run):
    u = run.wheel_speeds.copy()
    u[-1, 2] = np.nan
    with pytest.raises(
        SimulationError,
        match=r"result\.wheel_speeds: must hold 200 finite "
        r"samples",
    ):
        write_mcap(dataclasses.replace(run, wheel_speeds=u), tmp_path / "run.mcap")
    assert not list(tmp_path.iterdir())


def test_not_a_result(tmp_path):
    with pytest.raises(SimulationError, match=r"result = str: must be a SimulationResult"):
        write_mcap("run", tmp_path / "run.mcap")


def test_missing_mcap_package_says_how_to_install(tmp_path, run, monkeypatch):
    monkeypatch.setitem(sys.modules, "mcap.writer", None)
    with pytest.raises(
        McapUnavailableError,
        match=r'writing MCAP needs the mcap package.*'
        r'pip install "omnikin\[ros\]"',
    ):
        write_mcap(run, tmp_path / "run.mcap")
    assert issubclass(McapUnavailableError, omnikin.MissingDependencyError)


def test_import_omnikin_loads_no_interop_dependency():
    import subprocess

    code = (
        "import sys, omnikin; import omnikin.interop; "
        "print(sorted(m for m in ('mcap', 'xacro', 'omnikin.interop.mcap_log', "
        "'omnikin.interop.urdf') if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env={**os.environ}
    ).stdout
    assert out.strip() == "[]"
