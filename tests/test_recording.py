"""The rosbag2 (MCAP) recording of an analysed pitch and its replay: real files read back by
real readers (mcap with CRC checks and mcap-ros2-support's decoder, rosbags), a failing write,
and a replay over real DDS, embedded (a node in a fresh Context) and as the `replay` command."""
import collections
import dataclasses
import os
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader

from conftest import RosGraph
from pitch_analysis.core.analysis import analyse, in_process_elbow
from pitch_analysis.core.recording import (GRF_PREFIX, iter_messages, read_topics, read_trajectory, type_hash,
                                           write_recording)
from pitch_model.core.trajectory import Trajectory
from pitch_analysis.node.replay import ReplayResult, publisher_qos, replay
from pitch_interfaces.msg import PitchTrajectory, UclLoad, UclSample
from pitch_model.core.muscles import MuscleSet
from pitch_samples import synthetic_analysis

START_NS = 1_700_000_000_123_456_789          # ns since the epoch
N_SAMPLES = 46
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
ALL_SAMPLES = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
              "uint32", "int64", "uint64", "string"}


@pytest.fixture(scope="module")
def muscles(pitcher):
    return MuscleSet.build(pitcher)


@pytest.fixture(scope="module")
def pitch(pitcher, muscles):
    """(trajectory, analysis) of the synthetic pitch: 0.45 s, 46 samples."""
    return synthetic_analysis(pitcher, muscles, n=N_SAMPLES)


@pytest.fixture(scope="module")
def bag(pitch, tmp_path_factory):
    trajectory, analysis = pitch
    return write_recording(tmp_path_factory.mktemp("run") / "recording", trajectory, analysis, START_NS)


def stamps(trajectory) -> list[int]:
    return [START_NS + int(round(t * 1e9)) for t in trajectory.time]


def ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def decoded_messages(path) -> dict:
    """topic -> [(mcap message, decoded message)], with CRCs validated."""
    out = collections.defaultdict(list)
    with open(path, "rb") as stream:
        reader = make_reader(stream, validate_crcs=True, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages():
            out[channel.topic].append((message, decoded))
    return out


def summary_of(path):
    with open(path, "rb") as stream:
        reader = make_reader(stream, validate_crcs=True)
        return reader.get_header(), reader.get_summary(), list(reader.iter_metadata())


def assert_same_fields(a, b):
    """Every field of two dataclasses equal; arrays bit for bit."""
    for field in dataclasses.fields(a):
        x, y = getattr(a, field.name), getattr(b, field.name)
        if isinstance(x, np.ndarray):
            assert x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes(), field.name
        else:
            assert x == y or (isinstance(x, float) and np.isnan(x) and np.isnan(y)), field.name


def mcap_file(bag):
    (file,) = bag.glob("*.mcap")
    return file


# --- (a) the mcap reader -----------------------------------------------------------------------

def test_layout_is_a_rosbag2_directory(bag):
    assert sorted(p.name for p in bag.iterdir()) == ["metadata.yaml", "recording_0.mcap"]
    assert not list(bag.parent.glob(".*partial*"))


def test_mcap_reader_decodes_every_topic_with_the_pitch_values(bag, pitch):
    trajectory, analysis = pitch
    messages = decoded_messages(mcap_file(bag))
    expected_topics = {"/pitch/trajectory", "/pitch/joint_states", "/pitch/ball", "/pitch/ucl_sample",
                       "/pitch/ucl_load", *(GRF_PREFIX + c for c in trajectory.contact_names)}
    assert set(messages) == expected_topics
    counts = {topic: len(m) for topic, m in messages.items()}
    assert counts == {topic: 1 if topic in ("/pitch/trajectory", "/pitch/ucl_load") else N_SAMPLES
                      for topic in expected_topics}

    times = stamps(trajectory)
    for topic, entries in messages.items():
        for k, (message, decoded) in enumerate(entries):
            expected = {"/pitch/trajectory": times[0], "/pitch/ucl_load": times[-1]}.get(topic, times[k])
            assert message.log_time == message.publish_time == ns(decoded.header.stamp) == expected, topic

    joints = [d for _, d in messages["/pitch/joint_states"]]
    assert all(list(j.name) == list(trajectory.coordinate_names) for j in joints)
    for name, values in (("position", trajectory.q), ("velocity", trajectory.v), ("effort", trajectory.effort)):
        assert np.array_equal([getattr(j, name) for j in joints], values), name

    balls = [d for _, d in messages["/pitch/ball"]]
    assert {(b.header.frame_id, b.child_frame_id) for b in balls} == {("world", "ball")}
    p, v = (b.pose.pose.position for b in balls), (b.twist.twist.linear for b in balls)
    assert np.array_equal([[q.x, q.y, q.z] for q in p], trajectory.ball_position)
    assert np.array_equal([[q.x, q.y, q.z] for q in v], trajectory.ball_velocity)

    for c, contact in enumerate(trajectory.contact_names):
        wrenches = [d for _, d in messages[GRF_PREFIX + contact]]
        assert {w.header.frame_id for w in wrenches} == {"world"}
        forces = [[w.wrench.force.x, w.wrench.force.y, w.wrench.force.z] for w in wrenches]
        assert np.array_equal(forces, trajectory.contact_forces[:, c]), contact

    samples = [d for _, d in messages["/pitch/ucl_sample"]]
    for name in ("throw_progress", "shoulder_rotation_torque", "joint_compression", "articulation_moment",
                 "ucl_moment", "ucl_load"):
        assert np.array_equal([getattr(s, name) for s in samples], getattr(analysis, name)), name
    assert {(s.run_id, s.converged) for s in samples} == {(analysis.run_id, analysis.converged)}

    (_, load), = messages["/pitch/ucl_load"]
    assert load.valid and load.converged == analysis.converged and load.run_id == analysis.run_id
    assert np.array_equal(load.ucl_load, analysis.ucl_load) and np.array_equal(load.time, analysis.time)
    assert load.peak_ucl_load == analysis.peak_ucl_load
    assert load.peak_joint_compression == analysis.peak_joint_compression
    assert list(load.muscle_names) == list(analysis.muscle_names)
    assert np.array_equal(load.peak_activation, analysis.peak_activation)
    assert load.output_directory == str(bag.parent.resolve())


def test_trajectory_message_carries_the_trajectory_exactly(bag, pitch):
    trajectory, _ = pitch
    (_, msg), = decoded_messages(mcap_file(bag))["/pitch/trajectory"]
    points = msg.joints.points
    assert [p.time_from_start.sec * 10**9 + p.time_from_start.nanosec for p in points] == \
        [int(round(t * 1e9)) for t in trajectory.time]
    for name, values in (("positions", trajectory.q), ("velocities", trajectory.v),
                         ("accelerations", trajectory.a), ("effort", trajectory.effort)):
        assert np.array_equal([getattr(p, name) for p in points], values), name
    for name in ("actuator_controls", "excitations", "activations", "muscle_forces", "contact_forces",
                 "ball_position", "ball_velocity"):
        assert np.array_equal(getattr(msg, name), getattr(trajectory, name).ravel()), name
    read = read_trajectory(bag)
    assert np.max(np.abs(read.time - trajectory.time)) <= 0.5e-9          # s: the Duration's ns
    assert_same_fields(read, dataclasses.replace(trajectory, time=read.time))


def test_reanalysing_the_recorded_message_is_bit_for_bit(bag, pitcher, muscles, tmp_path):
    """A trajectory as a message delivers it (ns times) records and reads back unchanged, so
    its re-analysis reproduces every result exactly."""
    peak = dict(zip(pitcher.names, pitcher.peak_torques))

    def analysed(trajectory):
        return analyse(trajectory, in_process_elbow(pitcher, muscles), peak, pitcher.pitcher.reserve_coordinates)

    first = read_trajectory(bag)
    again = read_trajectory(write_recording(tmp_path / "again", first, analysed(first), START_NS))
    assert_same_fields(again, first)
    assert_same_fields(analysed(again), analysed(first))


def nested_types(section: str, package: str) -> set[str]:
    """The non-primitive field types of one .msg section, package-qualified."""
    found = set()
    for line in section.splitlines():
        line = line.split("#")[0].strip()
        if line and not line.startswith("MSG:"):
            name = re.sub(r"\[.*?\]", "", line.split()[0])
            if name not in PRIMITIVES:
                found.add(name if "/" in name else f"{package}/{name}")
    return found


def test_schemas_are_ros2msg_with_every_nested_type(bag):
    header, summary, _ = summary_of(mcap_file(bag))
    assert header.profile == "ros2"
    assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
    assert len({s.name for s in summary.schemas.values()}) == len(summary.schemas)  # one schema per type
    for schema in summary.schemas.values():
        assert schema.encoding == "ros2msg"
        text = schema.data.decode()
        sections = text.split("=" * 80 + "\n")
        assert all(s.startswith("MSG: ") for s in sections[1:])
        names = [schema.name, *(s.splitlines()[0][len("MSG: "):] for s in sections[1:])]
        defined = {name.replace("/msg/", "/") for name in names}
        assert len(defined) == len(names)                   # each nested type once
        used = set().union(*(nested_types(s, name.split("/")[0]) for s, name in zip(sections, names)))
        assert used <= defined, (schema.name, used - defined)
    texts = {s.name: s.data.decode() for s in summary.schemas.values()}
    for name in ("std_msgs/Header", "builtin_interfaces/Time", "trajectory_msgs/JointTrajectory",
                 "trajectory_msgs/JointTrajectoryPoint", "builtin_interfaces/Duration"):
        assert f"\nMSG: {name}\n" in texts["pitch_interfaces/msg/PitchTrajectory"], name
    for name in ("geometry_msgs/PoseWithCovariance", "geometry_msgs/Point", "geometry_msgs/Quaternion",
                 "geometry_msgs/TwistWithCovariance", "geometry_msgs/Vector3"):
        assert f"\nMSG: {name}\n" in texts["nav_msgs/msg/Odometry"], name


def test_channel_metadata_has_the_offered_qos_and_type_hash(bag):
    _, summary, _ = summary_of(mcap_file(bag))
    for channel in summary.channels.values():
        (profile,) = yaml.safe_load(channel.metadata["offered_qos_profiles"])
        latched = channel.topic in ("/pitch/trajectory", "/pitch/ucl_load")
        assert profile["durability"] == ("transient_local" if latched else "volatile"), channel.topic
        assert profile["reliability"] == "reliable" and profile["history"] == "keep_last"
        assert channel.metadata["topic_type_hash"] == type_hash(summary.schemas[channel.schema_id].name)
        assert re.fullmatch(r"RIHS01_[0-9a-f]{64}", channel.metadata["topic_type_hash"])


# --- (b) rosbags, an independent reader ------------------------------------------------------

def test_rosbags_reads_the_bag_directory_and_the_bare_file(bag, pitch):
    """AnyReader registers the types from the recorded definitions and checks each RIHS01 hash
    of metadata.yaml against them."""
    trajectory, analysis = pitch
    _, summary, _ = summary_of(mcap_file(bag))
    for path in (bag, mcap_file(bag)):
        with AnyReader([path]) as reader:
            assert {c.topic: c.msgcount for c in reader.connections} == \
                {c.topic: summary.statistics.channel_message_counts[c.id] for c in summary.channels.values()}
            values = collections.defaultdict(list)
            for connection, timestamp, raw in reader.messages():
                values[connection.topic].append((timestamp, reader.deserialize(raw, connection.msgtype)))
        assert [t for t, _ in values["/pitch/ucl_sample"]] == stamps(trajectory)
        assert np.array_equal([m.ucl_load for _, m in values["/pitch/ucl_sample"]], analysis.ucl_load)
        assert np.array_equal([m.position for _, m in values["/pitch/joint_states"]], trajectory.q)
        (_, msg), = values["/pitch/trajectory"]
        assert np.array_equal([p.accelerations for p in msg.joints.points], trajectory.a)
        assert np.array_equal(msg.contact_forces, trajectory.contact_forces.ravel())
        (_, load), = values["/pitch/ucl_load"]
        assert load.peak_ucl_load == analysis.peak_ucl_load


# --- (c) metadata.yaml -------------------------------------------------------------------------

def test_metadata_yaml_matches_the_file(bag, pitch):
    trajectory, _ = pitch
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    _, summary, records = summary_of(mcap_file(bag))
    stats = summary.statistics
    assert (info["version"], info["storage_identifier"], info["ros_distro"]) == (9, "mcap", "jazzy")
    assert info["relative_file_paths"] == ["recording_0.mcap"]
    assert info["message_count"] == stats.message_count == 6 * N_SAMPLES + 2
    assert info["starting_time"]["nanoseconds_since_epoch"] == stats.message_start_time == stamps(trajectory)[0]
    assert info["duration"]["nanoseconds"] == stats.message_end_time - stats.message_start_time == 450_000_000
    (file,) = info["files"]
    assert file == {"path": "recording_0.mcap", "starting_time": info["starting_time"],
                    "duration": info["duration"], "message_count": stats.message_count}
    assert (info["compression_format"], info["compression_mode"], info["custom_data"]) == ("", "", None)
    channels = {c.topic: c for c in summary.channels.values()}
    for entry in info["topics_with_message_count"]:
        topic = entry["topic_metadata"]
        channel = channels[topic["name"]]
        assert entry["message_count"] == stats.channel_message_counts[channel.id]
        assert topic["type"] == summary.schemas[channel.schema_id].name
        assert topic["serialization_format"] == "cdr"
        assert topic["offered_qos_profiles"] == yaml.safe_load(channel.metadata["offered_qos_profiles"])
        assert topic["type_description_hash"] == channel.metadata["topic_type_hash"]
    assert len(info["topics_with_message_count"]) == len(channels)
    (record,) = [r for r in records if r.name == "rosbag2"]
    assert yaml.safe_load(record.metadata["serialized_metadata"]) == info


# --- (d) a failing write -----------------------------------------------------------------------

@pytest.mark.parametrize("error", [OSError, KeyboardInterrupt])
def test_write_failing_midway_leaves_no_file_under_the_final_name(pitch, tmp_path, error):
    """The last sample's ucl_load raises while it is serialized (a full disk, Ctrl-C)."""
    trajectory, analysis = pitch
    seen_partial = []

    class Failing:
        def __float__(self):
            seen_partial.extend(p.name for p in tmp_path.glob(".recording.partial/*"))
            raise error("no space left on device")

    ucl_load = np.array([*analysis.ucl_load[:-1], Failing()], dtype=object)
    with pytest.raises(error):
        write_recording(tmp_path / "recording", trajectory, dataclasses.replace(analysis, ucl_load=ucl_load), START_NS)
    # it failed with the file open, under a partial name inside the partial bag directory
    assert len(seen_partial) == 1 and seen_partial[0].startswith(".recording_0.mcap.") and seen_partial[0].endswith(".partial")
    assert list(tmp_path.iterdir()) == []


def test_existing_bag_directory_is_never_overwritten(bag, pitch):
    trajectory, analysis = pitch
    before = {p.name: p.stat().st_mtime_ns for p in bag.iterdir()}
    with pytest.raises(FileExistsError):
        write_recording(bag, trajectory, analysis, START_NS)
    assert {p.name: p.stat().st_mtime_ns for p in bag.iterdir()} == before


# --- (e) replay --------------------------------------------------------------------------------

def wait_for(condition, timeout=10.0):
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        time.sleep(0.01)
    return condition()


def test_iter_messages_yields_raw_records_in_time_order(bag):
    records = list(iter_messages(bag))
    assert len(records) == 6 * N_SAMPLES + 2
    assert [r.log_time_ns for r in records] == sorted(r.log_time_ns for r in records)
    assert records[0].topic == "/pitch/trajectory" and records[-1].topic == "/pitch/ucl_load"
    assert all(r.cdr[:4] == b"\x00\x01\x00\x00" for r in records)     # CDR little-endian header
    assert {t.name for t in read_topics(bag)} == {r.topic for r in records}


def test_replay_offers_the_recorded_qos_and_rosbag2s_history_for_live_recordings():
    recorded = [{"history": "keep_last", "depth": 1, "reliability": "reliable", "durability": "transient_local",
                 "deadline": {"sec": 0, "nsec": 0}, "lifespan": {"sec": 0, "nsec": 0}, "liveliness": "automatic",
                 "liveliness_lease_duration": {"sec": 0, "nsec": 0}, "avoid_ros_namespace_conventions": False}]
    qos = publisher_qos(yaml.safe_dump(recorded))
    assert (qos.history, qos.depth, qos.durability) == (HistoryPolicy.KEEP_LAST, 1, DurabilityPolicy.TRANSIENT_LOCAL)
    live = [{**recorded[0], "history": "unknown", "depth": 0, "reliability": "best_effort"}]   # ros2 bag record
    qos = publisher_qos(yaml.safe_dump(live))
    assert (qos.history, qos.depth, qos.reliability) == (HistoryPolicy.KEEP_LAST, 10, ReliabilityPolicy.BEST_EFFORT)
    mixed = [recorded[0], {**recorded[0], "durability": "volatile"}]
    assert publisher_qos(yaml.safe_dump(mixed)).durability == DurabilityPolicy.VOLATILE


def test_replay_fast_in_process_delivers_the_recording(bag, pitch):
    trajectory, analysis = pitch
    graph = RosGraph()
    node = Node("pitch_replay", context=graph.context)
    samples, trajectories = [], []
    try:
        graph.client.create_subscription(UclSample, "/pitch/ucl_sample", samples.append, ALL_SAMPLES)
        result = replay(node, bag, fast=True, wait_subscribers=1)
        assert result.messages == 6 * N_SAMPLES + 2
        assert wait_for(lambda: len(samples) == N_SAMPLES)
        # Subscribed after the replay: only a transient-local publisher still delivers it.
        graph.client.create_subscription(PitchTrajectory, "/pitch/trajectory", trajectories.append, LATCHED)
        assert wait_for(lambda: len(trajectories) == 1)
        (info,) = graph.client.get_publishers_info_by_topic("/pitch/trajectory")
        assert info.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
        assert str(info.topic_type_hash) == type_hash("pitch_interfaces/msg/PitchTrajectory")  # the rmw's own hash
    finally:
        node.destroy_node()
        graph.close()
    assert_same_fields(Trajectory.from_message(trajectories[0]), read_trajectory(bag))
    assert np.array_equal([s.ucl_load for s in samples], analysis.ucl_load)
    assert [ns(s.header.stamp) for s in samples] == stamps(trajectory)


def test_replay_rate_scales_the_recorded_timing(bag):
    """Three replays at rate 4: each waits its scaled schedule (0.1125 s of the recorded 0.45 s),
    and the quickest is faster than the recording (the minimum: a stall of the machine lengthens
    single replays; no tighter bound: the quickest of three took 0.32 s on a contended CI machine)."""
    graph = RosGraph()
    node = Node("pitch_replay", context=graph.context)
    samples, results = [], []
    try:
        graph.client.create_subscription(UclSample, "/pitch/ucl_sample", samples.append, ALL_SAMPLES)
        for _ in range(3):
            samples.clear()
            results.append(replay(node, bag, rate=4.0, wait_subscribers=1))
            assert wait_for(lambda: len(samples) == N_SAMPLES)
    finally:
        node.destroy_node()
        graph.close()
    assert all(r.duration >= 0.45 / 4.0 for r in results), results
    assert min(r.duration for r in results) < 0.45, results


def test_replay_returns_promptly_when_its_context_shuts_down(bag):
    """The embedded route's Ctrl-C: another thread shuts the Context down mid-replay."""
    graph = RosGraph()
    node = Node("pitch_replay", context=graph.context)
    samples, outcome = [], []

    def play():
        try:
            outcome.append(replay(node, bag, rate=0.01, wait_subscribers=1))     # 45 s at this rate
        except Exception as error:  # noqa: BLE001 - the test reports it
            outcome.append(error)

    graph.client.create_subscription(UclSample, "/pitch/ucl_sample", samples.append, ALL_SAMPLES)
    thread = threading.Thread(target=play)
    thread.start()
    try:
        assert wait_for(lambda: len(samples) >= 1)
    finally:
        graph.close()
        thread.join(timeout=0.5)
    alive = thread.is_alive()
    thread.join()
    node.destroy_node()
    assert not alive
    (result,) = outcome
    assert isinstance(result, ReplayResult) and 0 < result.messages < 6 * N_SAMPLES + 2


def replay_command(bag, *options):
    return subprocess.Popen([sys.executable, "-m", "pitch_analysis.node.replay", str(bag), *options],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=os.environ.copy())


def test_replay_command_plays_and_exits(bag, pitch):
    _, analysis = pitch
    graph = RosGraph()
    loads = []
    try:
        graph.client.create_subscription(UclLoad, "/pitch/ucl_load", loads.append, LATCHED)
        process = replay_command(bag, "--fast", "--wait-subscribers", "1")
        output, _ = process.communicate(timeout=30)
        assert process.returncode == 0, output
        assert wait_for(lambda: len(loads) == 1)
    finally:
        graph.close()
    assert f"replayed {6 * N_SAMPLES + 2} messages" in output
    assert loads[0].peak_ucl_load == analysis.peak_ucl_load


@pytest.mark.parametrize("presses", [1, 2])
def test_replay_command_stops_cleanly_on_ctrl_c(bag, presses):
    """Ctrl-C once, or twice in quick succession (the second lands in the clean-up)."""
    graph = RosGraph()
    samples = []
    try:
        graph.client.create_subscription(UclSample, "/pitch/ucl_sample", samples.append, ALL_SAMPLES)
        process = replay_command(bag, "--rate", "0.01", "--wait-subscribers", "1")   # 45 s at this rate
        assert wait_for(lambda: len(samples) >= 1, timeout=20)
        for press in range(presses):
            time.sleep(0.02 * press)
            process.send_signal(signal.SIGINT)
        output, _ = process.communicate(timeout=5)
    finally:
        graph.close()
    assert process.returncode == 0, output
    assert "Traceback" not in output
