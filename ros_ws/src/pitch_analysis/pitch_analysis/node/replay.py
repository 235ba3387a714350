"""ROS 2 node ``pitch_replay``: republishes a recorded pitch (a rosbag2 bag directory or a bare
.mcap file), ``ros2 run pitch_analysis replay FILE [--rate R | --fast] [--wait-subscribers N]``.

One publisher per recorded topic, with the recorded type and offered QoS:
reliability, durability (transient local where recorded), deadline, lifespan and liveliness as
recorded; a history of ``unknown`` (what ``ros2 bag record`` stores for a live topic) becomes
keep-last 10, as ``ros2 bag play`` does (rosbag2_storage/src/rosbag2_storage/qos.cpp,
``Rosbag2QoS::adapt_offer_to_recorded_offers``; mixed offers fall back to its default profile).
The raw CDR is published unchanged at the recorded log times divided by ``rate`` (or back to back
with ``--fast``); reliable messages are then awaited until acknowledged, as rosbag2's player does
(rosbag2_transport/src/rosbag2_transport/player.cpp, ``wait_for_all_acked``).

Embedded route: :func:`replay` with any node, e.g. one in a test's own rclpy Context.
"""
from __future__ import annotations

import argparse
import dataclasses
import functools
import importlib
import pathlib
import time

import rclpy
import yaml
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args

from pitch_analysis.core.recording import iter_messages, read_topics
from pitch_model.node.ros_common import spin

DEFAULT_DEPTH = 10            # rmw_qos_profile_default.depth, Rosbag2QoS's default history
DISCOVERY_WAIT = 0.5          # s before playing when no subscriber count is awaited
SUBSCRIBER_TIMEOUT = 10.0     # s at most for --wait-subscribers
ACK_TIMEOUT = 5.0             # s at most for the acknowledgements after the last message
# Policies that decide compatibility (qos.cpp, all_profiles_effectively_same).
_COMPATIBILITY_KEYS = ("reliability", "durability", "deadline", "liveliness", "liveliness_lease_duration")


@dataclasses.dataclass(frozen=True)
class ReplayResult:
    messages: int
    duration: float           # s, wall time from the first to the last publish


def message_class(type_name: str):
    """The class of ``pkg/msg/Type``: rosidl_runtime_py's ``get_message`` (stock ROS 2), or the
    same module import where it is missing (the Jazzy PyPI wheels do not ship it)."""
    try:
        from rosidl_runtime_py.utilities import get_message
    except ImportError:
        package, kind, name = type_name.split("/")
        return getattr(importlib.import_module(f"{package}.{kind}"), name)
    return get_message(type_name)


def _policy(enum, value):
    """A policy from rosbag2's version 9 name (``reliable``) or version 8 number."""
    return enum(value) if isinstance(value, int) else enum(enum.get_from_short_key(value))


def _duration(value: dict) -> Duration:
    return Duration(seconds=int(value["sec"]), nanoseconds=int(value["nsec"]))


def _effectively_same(profiles: list) -> bool:
    return all(p[k] == profiles[0][k] for p in profiles for k in _COMPATIBILITY_KEYS)


def publisher_qos(qos_yaml: str) -> QoSProfile:
    """The profile to offer for a recorded ``offered_qos_profiles`` YAML list: the recorded one
    when all agree, else rosbag2's default (reliable, volatile, keep-last 10)."""
    profiles = yaml.safe_load(qos_yaml) if qos_yaml else None
    if not profiles or not _effectively_same(profiles):
        return QoSProfile(depth=DEFAULT_DEPTH)
    first = profiles[0]
    history = _policy(HistoryPolicy, first["history"])
    known = history == HistoryPolicy.KEEP_ALL or (history == HistoryPolicy.KEEP_LAST and first["depth"] > 0)
    return QoSProfile(
        history=history if known else HistoryPolicy.KEEP_LAST, depth=first["depth"] if known else DEFAULT_DEPTH,
        reliability=_policy(ReliabilityPolicy, first["reliability"]),
        durability=_policy(DurabilityPolicy, first["durability"]),
        deadline=_duration(first["deadline"]), lifespan=_duration(first["lifespan"]),
        liveliness=_policy(LivelinessPolicy, first["liveliness"]),
        liveliness_lease_duration=_duration(first["liveliness_lease_duration"]),
        avoid_ros_namespace_conventions=bool(first["avoid_ros_namespace_conventions"]))


def _wait_for_subscribers(node: Node, publishers, count: int) -> None:
    """Until ``count`` subscriptions are matched over all publishers (at most
    SUBSCRIBER_TIMEOUT s), or DISCOVERY_WAIT s when ``count`` is 0."""
    if count <= 0:
        _sleep_until(time.monotonic() + DISCOVERY_WAIT, node.context)
        return
    deadline = time.monotonic() + SUBSCRIBER_TIMEOUT
    while node.context.ok() and sum(p.get_subscription_count() for p in publishers) < count:
        if time.monotonic() > deadline:
            node.get_logger().warning(f"fewer than {count} subscribers after {SUBSCRIBER_TIMEOUT:g} s; playing anyway")
            return
        time.sleep(0.01)


def _sleep_until(due: float, context) -> bool:
    """Sleep until monotonic time ``due`` (s) in short steps; False once the context is shut
    down (Ctrl-C: rclpy's signal handler shuts it down)."""
    while context.ok() and (remaining := due - time.monotonic()) > 0.0:
        time.sleep(min(remaining, 0.05))
    return context.ok()


def _unless_shut_down(context, action, *args) -> bool:
    """Run ``action(*args)`` (a publish, a wait for acknowledgements); False if it failed because
    ``context`` was shut down meanwhile (Ctrl-C)."""
    try:
        action(*args)
    except Exception:
        if context.ok():
            raise
        return False
    return True


def replay(node: Node, path, rate: float = 1.0, fast: bool = False, wait_subscribers: int = 0) -> ReplayResult:
    """Publish every recorded message of ``path`` from ``node``; blocks until done or until the
    node's context is shut down."""
    if not rate > 0.0:
        raise ValueError(f"rate must be positive, got {rate}")
    publishers = {t.name: node.create_publisher(message_class(t.type_name), t.name, publisher_qos(t.qos_yaml))
                  for t in read_topics(path)}
    _wait_for_subscribers(node, publishers.values(), wait_subscribers)
    count, first_log, start, last = 0, 0, 0.0, 0.0
    for record in iter_messages(path):
        if count == 0:
            first_log, start = record.log_time_ns, time.monotonic()
        elif not fast and not _sleep_until(start + 1e-9 * (record.log_time_ns - first_log) / rate, node.context):
            break
        if not _unless_shut_down(node.context, publishers[record.topic].publish, record.cdr):
            break
        count, last = count + 1, time.monotonic()
    for publisher in publishers.values():
        if not _unless_shut_down(node.context, publisher.wait_for_all_acked, Duration(seconds=ACK_TIMEOUT)):
            break
    return ReplayResult(count, last - start)


class ReplayNode(Node):
    """Plays the recording once from a one-shot timer, then shuts its context down."""

    def __init__(self, options: argparse.Namespace, **kwargs):
        super().__init__("pitch_replay", **kwargs)
        self._options = options
        self._timer = self.create_timer(0.0, self._play)

    def _play(self) -> None:
        self._timer.cancel()
        o = self._options
        result = replay(self, o.file, o.rate, o.fast, o.wait_subscribers)
        if self.context.ok():       # not interrupted (Ctrl-C shuts the context down)
            self.get_logger().info(f"replayed {result.messages} messages of {o.file} in {result.duration:.3f} s")
            rclpy.try_shutdown(context=self.context)


def _existing(path: str) -> pathlib.Path:
    if not pathlib.Path(path).exists():
        raise argparse.ArgumentTypeError(f"{path} does not exist")
    return pathlib.Path(path)


def _positive(value: str) -> float:
    if not float(value) > 0.0:
        raise argparse.ArgumentTypeError(f"rate must be positive, got {value}")
    return float(value)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="replay", description="Republish a recorded pitch (bag directory or .mcap).")
    parser.add_argument("file", type=_existing, help="rosbag2 bag directory or .mcap file")
    timing = parser.add_mutually_exclusive_group()
    timing.add_argument("--rate", type=_positive, default=1.0, help="playback speed factor (default 1.0)")
    timing.add_argument("--fast", action="store_true", help="publish back to back, ignoring the recorded timing")
    parser.add_argument("--wait-subscribers", type=int, default=0, metavar="N",
                        help=f"wait (at most {SUBSCRIBER_TIMEOUT:g} s) for N subscriptions over the replayed topics")
    return parser


def main(args=None):
    options = _parser().parse_args(remove_ros_args(args)[1:])
    spin(functools.partial(ReplayNode, options), args)


if __name__ == "__main__":
    main()
