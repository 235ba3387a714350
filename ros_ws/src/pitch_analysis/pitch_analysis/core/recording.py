"""The rosbag2 recording of an analysed pitch: a bag directory as rosbag2 Jazzy's mcap storage
writes it, and the readers for its replay (ROS-free: no rclpy).

``<directory>/<name>_0.mcap`` (``name`` = the directory's own name) and ``metadata.yaml``
(rosbag2_bagfile_information version 9). Inside the MCAP: profile ``ros2``, one schema per type
(encoding ``ros2msg``, the full definition text with every nested type appended), message
encoding ``cdr``, channel metadata ``offered_qos_profiles`` (YAML) and ``topic_type_hash``
(RIHS01), and a ``rosbag2`` metadata record holding the bag metadata. CDR is written by
mcap-ros2-support from plain dicts.

Topics; every stamp, log_time and publish_time is ``start_time_ns`` + simulation time (ns):

- ``/pitch/trajectory`` (PitchTrajectory, once at the first sample; reliable, transient local)
- ``/pitch/joint_states`` (JointState: coordinate names, q, v, actuator effort)
- ``/pitch/ball`` (Odometry, frame ``world``, child ``ball``; the ball frame is given the world's
  orientation, so the twist is in world axes: m, m/s)
- ``/pitch/grf/<contact>`` (WrenchStamped per contact, force in N, world axes, frame ``world``)
- ``/pitch/ucl_sample`` (UclSample) and ``/pitch/ucl_load`` (UclLoad, once at release;
  reliable, transient local)

Matched against rosbag2's jazzy branch:
- rosbag2_cpp/src/rosbag2_cpp/writers/sequential_writer.cpp: ``open`` (an existing bag directory
  is refused; file ``format_storage_uri`` = ``<dir>/<dirname>_0``), ``init_metadata``, ``write``
  (starting_time and duration from the receive stamps), ``finalize_metadata``, ``close``
  (``update_metadata`` into the MCAP, then ``metadata.yaml``).
- rosbag2_storage_mcap/src/mcap_storage.cpp: ``McapWriterOptions("ros2")``, no compression
  (rosbag2 also drops chunk CRCs; they are kept here, optional in MCAP and checked by readers);
  ``create_topic`` (schema named by type, one per type; channel metadata ``offered_qos_profiles``
  = ``serialize_rclcpp_qos_vector`` and ``topic_type_hash``); ``write_lock_free`` (sequence 0,
  logTime = receive, publishTime = send stamp); ``update_metadata`` (Metadata record
  ``rosbag2``, key ``serialized_metadata``); ``read_metadata`` (the last such record wins, so
  only the final one is written, not the provisional one rosbag2 also writes at ``open``).
- rosbag2_storage/include/rosbag2_storage/yaml.hpp: ``convert<BagMetadata>``,
  ``convert<TopicMetadata>`` (version 9: offered_qos_profiles as a YAML sequence),
  ``convert<FileInformation>``, nanoseconds and time-point encodings.
- rosbag2_storage/src/rosbag2_storage/qos.cpp: ``convert<rclcpp::QoS>::encode`` (version 9:
  policy names), ``serialize_rclcpp_qos_vector``, ``Rosbag2QoS::adapt_offer_to_recorded_offers``.
- rosbag2_storage/src/rosbag2_storage/metadata_io.cpp: ``write_metadata`` (root key).
- rosbag2_cpp/src/rosbag2_cpp/message_definitions/local_message_definition_source.cpp:
  ``get_full_text`` (dependency regex, sorted and depth first, ``delimiter``).
"""
from __future__ import annotations

import dataclasses
import json
import os
import pathlib
import re
import shutil
from typing import Iterator, NamedTuple

import yaml
from ament_index_python.packages import get_package_share_directory
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.writer import Writer

from pitch_model.core.files import write_atomically
from pitch_model.core.trajectory import WORLD, flat_floats, time_fields

from .analysis import PitchAnalysis
from pitch_model.core.trajectory import Trajectory
from .ucl_load import ucl_load_fields

METADATA_FILE = "metadata.yaml"
ROS_DISTRO = "jazzy"                      # the format written is Jazzy's, whatever the host has
BAG_VERSION = 9
TRAJECTORY = "/pitch/trajectory"
JOINT_STATES = "/pitch/joint_states"
BALL = "/pitch/ball"
GRF_PREFIX = "/pitch/grf/"
UCL_SAMPLE = "/pitch/ucl_sample"
UCL_LOAD = "/pitch/ucl_load"

DELIMITER = "=" * 80 + "\n"
# local_message_definition_source.cpp: MSG_FIELD_TYPE_REGEX and PRIMITIVE_TYPES.
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
               "int32", "uint32", "int64", "uint64", "string"}

# RMW_DURATION_INFINITE as Jazzy's rmw reports an offered deadline, lifespan and lease. (A live
# `ros2 bag record` stores history "unknown" and depth 0, which discovery does not carry; the
# publisher's own keep-last depth is written here. `ros2 bag play` replaces history either way.)
_INFINITE = {"sec": 9223372036, "nsec": 854775807}


def offered_qos(durability: str, depth: int) -> dict:
    """A reliable keep-last profile in rosbag2's version 9 encoding (qos.cpp)."""
    return {"history": "keep_last", "depth": depth, "reliability": "reliable", "durability": durability,
            "deadline": _INFINITE, "lifespan": _INFINITE, "liveliness": "automatic",
            "liveliness_lease_duration": _INFINITE, "avoid_ros_namespace_conventions": False}


LATCHED_QOS = offered_qos("transient_local", 1)   # as the optimizer and analysis nodes publish
SAMPLE_QOS = offered_qos("volatile", 10)          # rclpy's default publisher profile


@dataclasses.dataclass(frozen=True)
class Topic:
    name: str
    type: str       # pkg/msg/Type
    qos: dict       # the offered profile, rosbag2 version 9 keys and values


class RecordedMessage(NamedTuple):
    topic: str
    type_name: str
    cdr: bytes
    log_time_ns: int
    qos_yaml: str   # the channel's offered_qos_profiles


class RecordedTopic(NamedTuple):
    name: str
    type_name: str
    qos_yaml: str


def recording_topics(trajectory: Trajectory) -> list[Topic]:
    """The recorded topics, in the order they are created."""
    return [Topic(TRAJECTORY, "pitch_interfaces/msg/PitchTrajectory", LATCHED_QOS),
            Topic(JOINT_STATES, "sensor_msgs/msg/JointState", SAMPLE_QOS),
            Topic(BALL, "nav_msgs/msg/Odometry", SAMPLE_QOS),
            *[Topic(GRF_PREFIX + name, "geometry_msgs/msg/WrenchStamped", SAMPLE_QOS)
              for name in trajectory.contact_names],
            Topic(UCL_SAMPLE, "pitch_interfaces/msg/UclSample", SAMPLE_QOS),
            Topic(UCL_LOAD, "pitch_interfaces/msg/UclLoad", LATCHED_QOS)]


# --- definitions and type hashes from the installed share/ directories --------------------------

def _interface_file(type_name: str, extension: str) -> pathlib.Path:
    """``share/<pkg>/msg/<Type><extension>`` for ``pkg/Type`` or ``pkg/msg/Type``."""
    package, *_, name = type_name.split("/")
    return pathlib.Path(get_package_share_directory(package)) / "msg" / (name + extension)


def _dependencies(text: str, package: str) -> set[str]:
    """The non-primitive field types of a .msg text, package-qualified as written."""
    found = set()
    for match in _FIELD_TYPE.finditer(text):
        name = match.group(1)
        if name not in _PRIMITIVES:
            found.add(name if "/" in name else f"{package}/{name}")
    return found


def message_definition(type_name: str) -> str:
    """The full ``ros2msg`` text of a type as rosbag2 stores it: its .msg file, then each nested
    type once (sorted, depth first) after a delimiter and ``MSG: pkg/Type`` header."""
    seen: set[str] = set()

    def append(name: str) -> str:
        text = _interface_file(name, ".msg").read_text(encoding="utf-8")
        for dependency in sorted(_dependencies(text, name.split("/")[0])):
            if dependency not in seen:
                seen.add(dependency)
                text += "\n" + DELIMITER + f"MSG: {dependency}\n" + append(dependency)
        return text

    return append(type_name)


def type_hash(type_name: str) -> str:
    """The RIHS01 type description hash of ``pkg/msg/Type`` (its installed .json)."""
    description = json.loads(_interface_file(type_name, ".json").read_text(encoding="utf-8"))
    return next(h["hash_string"] for h in description["type_hashes"] if h["type_name"] == type_name)


# --- messages as dicts --------------------------------------------------------------------------

def _ns(seconds: float) -> int:
    return int(round(float(seconds) * 1e9))


def _header(stamp_ns: int, frame_id: str = "") -> dict:
    return {"stamp": time_fields(stamp_ns), "frame_id": frame_id}


def _vector(values) -> dict:
    x, y, z = flat_floats(values)
    return {"x": x, "y": y, "z": z}


def _joint_state(tr: Trajectory, k: int, stamp_ns: int) -> dict:
    return {"header": _header(stamp_ns), "name": list(tr.coordinate_names), "position": flat_floats(tr.q[k]),
            "velocity": flat_floats(tr.v[k]), "effort": flat_floats(tr.effort[k])}


def _ball(tr: Trajectory, k: int, stamp_ns: int) -> dict:
    """The ball's position (m) and velocity (m/s), world axes; covariances unknown (zero)."""
    return {"header": _header(stamp_ns, WORLD), "child_frame_id": "ball",
            "pose": {"pose": {"position": _vector(tr.ball_position[k]), "orientation": {"w": 1.0}}},
            "twist": {"twist": {"linear": _vector(tr.ball_velocity[k])}}}


def _wrench(tr: Trajectory, k: int, contact: int, stamp_ns: int) -> dict:
    """A contact's ground reaction force (N, world axes), no moment."""
    return {"header": _header(stamp_ns, WORLD), "wrench": {"force": _vector(tr.contact_forces[k, contact])}}


def _ucl_sample(an: PitchAnalysis, k: int, stamp_ns: int) -> dict:
    """Eq. (2) at one sample: T, F_JC, M_Art, M_UCL and ucl_load (N, N m)."""
    values = {name: float(getattr(an, name)[k]) for name in (
        "throw_progress", "shoulder_rotation_torque", "joint_compression", "articulation_moment", "ucl_moment",
        "ucl_load")}
    return {"header": _header(stamp_ns), "run_id": an.run_id, "converged": bool(an.converged), **values}


def _messages(tr: Trajectory, an: PitchAnalysis, start_time_ns: int, output_directory: str):
    """(topic, log_time_ns, message dict) in time order, built as they are written."""
    stamps = [start_time_ns + _ns(t) for t in tr.time]
    yield TRAJECTORY, stamps[0], tr.message_fields(stamps[0])
    for k, stamp in enumerate(stamps):
        yield JOINT_STATES, stamp, _joint_state(tr, k, stamp)
        yield BALL, stamp, _ball(tr, k, stamp)
        for c, name in enumerate(tr.contact_names):
            yield GRF_PREFIX + name, stamp, _wrench(tr, k, c, stamp)
        yield UCL_SAMPLE, stamp, _ucl_sample(an, k, stamp)
    yield UCL_LOAD, stamps[-1], {"header": _header(stamps[-1]), **ucl_load_fields(an, output_directory, an.headline())}


# --- the bag ------------------------------------------------------------------------------------

class _BagWriter(Writer):
    """mcap-ros2-support's writer, with channels carrying rosbag2's metadata: its own
    ``write_message`` registers a channel without any, so the channel is registered first on its
    inner mcap writer (``_writer``, ``_channel_ids`` of mcap-ros2-support 0.6, pinned)."""

    def __init__(self, stream):
        super().__init__(stream, compression=CompressionType.NONE)
        self._schemas = {}

    def create_topic(self, topic: Topic) -> None:
        if topic.type not in self._schemas:
            self._schemas[topic.type] = self.register_msgdef(topic.type, message_definition(topic.type))
        schema = self._schemas[topic.type]
        self._channel_ids[topic.name] = self._writer.register_channel(
            topic=topic.name, message_encoding="cdr", schema_id=schema.id,
            metadata={"offered_qos_profiles": _dump([topic.qos]).rstrip("\n"),
                      "topic_type_hash": type_hash(topic.type)})

    def write(self, topic: Topic, log_time_ns: int, message: dict) -> None:
        self.write_message(topic.name, self._schemas[topic.type], message, log_time=log_time_ns,
                           publish_time=log_time_ns, sequence=0)


class _IndentedDumper(yaml.SafeDumper):
    """Block YAML as yaml-cpp emits it: sequences indented under their key, no aliases."""

    def increase_indent(self, flow=False, indentless=False):
        return super().increase_indent(flow, False)

    def ignore_aliases(self, data):
        return True


def _dump(content) -> str:
    return yaml.dump(content, Dumper=_IndentedDumper, sort_keys=False, default_flow_style=False, width=1 << 16)


def bag_metadata(file_name: str, topics: list[Topic], counts: dict, first_ns: int, last_ns: int) -> dict:
    """``convert<BagMetadata>::encode`` (version 9) of one finished file."""
    total = sum(counts.values())
    duration, starting = {"nanoseconds": last_ns - first_ns}, {"nanoseconds_since_epoch": first_ns}
    return {
        "version": BAG_VERSION, "storage_identifier": "mcap", "duration": duration, "starting_time": starting,
        "message_count": total,
        "topics_with_message_count": [
            {"topic_metadata": {"name": t.name, "type": t.type, "serialization_format": "cdr",
                                "offered_qos_profiles": [t.qos], "type_description_hash": type_hash(t.type)},
             "message_count": counts[t.name]} for t in topics],
        "compression_format": "", "compression_mode": "", "relative_file_paths": [file_name],
        "files": [{"path": file_name, "starting_time": starting, "duration": duration, "message_count": total}],
        "custom_data": None,        # yaml-cpp's empty map
        "ros_distro": ROS_DISTRO,
    }


def _write_mcap(stream, file_name: str, topics: list[Topic], messages) -> dict:
    """The MCAP of ``messages`` ((topic, log_time_ns, dict) in time order), finished with its
    summary; returns the bag metadata it also stores as the ``rosbag2`` record."""
    writer = _BagWriter(stream)
    by_name = {t.name: t for t in topics}
    for topic in topics:
        writer.create_topic(topic)
    counts, times = dict.fromkeys(by_name, 0), []
    for name, log_time, message in messages:
        writer.write(by_name[name], log_time, message)
        counts[name] += 1
        times.append(log_time)
    metadata = bag_metadata(file_name, topics, counts, min(times), max(times))
    writer.add_metadata("rosbag2", {"serialized_metadata": _dump(metadata)})
    writer.finish()
    return metadata


def write_recording(directory, trajectory: Trajectory, analysis: PitchAnalysis, start_time_ns: int) -> pathlib.Path:
    """Write the bag directory ``directory`` (it must not exist, as for ``ros2 bag record``) and
    return it. The bag is written as ``.<name>.partial`` beside it and renamed when complete; on
    any failure (or Ctrl-C) the partial directory is removed and the error raised. Stamps are
    ``start_time_ns`` (ns since the epoch) + simulation time. ``UclLoad.output_directory`` is the
    bag's parent (the run directory)."""
    directory = pathlib.Path(directory)
    if directory.exists():
        raise FileExistsError(f"bag directory {directory} already exists; a recording is never overwritten")
    if analysis.time.shape != trajectory.time.shape:
        raise ValueError(f"analysis has {analysis.time.shape[0]} samples, trajectory {trajectory.n_samples}")
    partial = directory.with_name(f".{directory.name}.partial")
    shutil.rmtree(partial, ignore_errors=True)
    partial.mkdir(parents=True)
    try:
        file_name = f"{directory.name}_0.mcap"
        messages = _messages(trajectory, analysis, int(start_time_ns), str(directory.parent.resolve()))
        written = {}
        write_atomically(partial / file_name, lambda stream: written.update(
            metadata=_write_mcap(stream, file_name, recording_topics(trajectory), messages)))
        write_atomically(partial / METADATA_FILE, lambda stream: stream.write(
            _dump({"rosbag2_bagfile_information": written["metadata"]}).encode()))
        os.rename(partial, directory)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    return directory


# --- reading ------------------------------------------------------------------------------------

def mcap_files(path) -> list[pathlib.Path]:
    """The MCAP files of a bag directory (``metadata.yaml``'s order) or a single .mcap file."""
    path = pathlib.Path(path)
    if not path.is_dir():
        return [path]
    metadata = path / METADATA_FILE
    if metadata.exists():
        info = yaml.safe_load(metadata.read_text(encoding="utf-8"))["rosbag2_bagfile_information"]
        return [path / pathlib.PurePath(p).name for p in info["relative_file_paths"]]
    files = sorted(path.glob("*.mcap"))
    if not files:
        raise FileNotFoundError(f"{path} holds no metadata.yaml and no .mcap file")
    return files


def read_topics(path) -> list[RecordedTopic]:
    """The recorded topics (name, type, offered_qos_profiles YAML), from the files' summaries."""
    topics = {}
    for file in mcap_files(path):
        with open(file, "rb") as stream:
            summary = make_reader(stream).get_summary()
        for channel in summary.channels.values():
            type_name = summary.schemas[channel.schema_id].name
            qos_yaml = channel.metadata.get("offered_qos_profiles", "")
            topics.setdefault(channel.topic, RecordedTopic(channel.topic, type_name, qos_yaml))
    return list(topics.values())


def iter_messages(path) -> Iterator[RecordedMessage]:
    """Every recorded message as raw CDR, in log-time order within each file; CRCs checked."""
    for file in mcap_files(path):
        with open(file, "rb") as stream:
            reader = make_reader(stream, validate_crcs=True)
            for schema, channel, message in reader.iter_messages(log_time_order=True):
                yield RecordedMessage(channel.topic, schema.name, message.data, message.log_time,
                                      channel.metadata.get("offered_qos_profiles", ""))


def read_trajectory(path) -> Trajectory:
    """The recorded /pitch/trajectory as a checked :class:`Trajectory` (time from the
    Duration, sec + 1e-9 nanosec, as the analysis node reads the message)."""
    for file in mcap_files(path):
        with open(file, "rb") as stream:
            reader = make_reader(stream, validate_crcs=True, decoder_factories=[DecoderFactory()])
            for _, _, _, msg in reader.iter_decoded_messages(topics=[TRAJECTORY]):
                return Trajectory.from_message(msg)
    raise LookupError(f"{path} has no {TRAJECTORY} message")
