"""The ROS plumbing every node and client of the project shares.

- :data:`LATCHED`: the QoS of the topics a late subscriber must still receive (the last message kept).
- :func:`spin`: a node's entry point (init, spin until Ctrl-C or shutdown, clean up).
  Clean-up waits for rclpy's signal thread, ignores further stop signals and ends by
  SIGALRM if it hangs for :data:`CLEAN_UP_DEADLINE` s; docs/decisions.md says why.
- :func:`client_node`: the init / client node / background spin / shutdown sequence of the clients.
- :func:`call_and_wait`, :func:`call`: a blocking service call from a node another thread spins
  (a query of the model node is sent again while unanswered).
- :func:`as_float64`: a numpy array as a ``float64[]`` message field.
- :func:`set_fields`: an rclpy message filled from a plain nested dict of its fields.
- :func:`check_ament_prefix`: the pip route's environment is complete (else: what to source).
"""
from __future__ import annotations

import array
import contextlib
import faulthandler
import importlib
import os
import pathlib
import signal
import sys
import threading
import time

import numpy as np
import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from pitch_interfaces.srv import ForwardKinematics, GetModel, InverseDynamics

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
# Every parameter of the project's nodes is the operator's, set at launch: read-only, so no client
# on the domain changes one at run time (~/set_parameters answers "read-only"): docs/security.md.
LAUNCH_ONLY = ParameterDescriptor(read_only=True)
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)   # the ones rclpy's handlers shut ROS down on
SPIN_POLL = 0.1            # s between a node's main-thread checks of its context while spinning
SIGNAL_SHUTDOWN_WAIT = 1.0  # s at most for rclpy's signal thread to shut the context down after Ctrl-C
CLEAN_UP_DEADLINE = 10     # s for a node's clean-up before SIGALRM ends it (ros2 launch: SIGKILL 10 s after SIGINT)
QUERIES = (GetModel, ForwardKinematics, InverseDynamics)  # the model node's services: pure, safe to send again
RESEND_AFTER = 1.0         # s a query first waits for its answer before it is sent again


def as_float64(values: np.ndarray) -> array.array:
    """A numpy array as the ``array('d')`` that rclpy takes for float64[] without copying per item."""
    out = array.array("d")
    out.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return out


def check_ament_prefix() -> None:
    """Exit with what to source if this interpreter's prefix holds an ament index (the pip
    route: the ROS 2 wheels install their share/ there) that AMENT_PREFIX_PATH does not list;
    message definitions, looked up there, would then be missing."""
    index = pathlib.Path(sys.prefix) / "share" / "ament_index" / "resource_index" / "packages"
    listed = [os.path.realpath(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    if index.is_dir() and os.path.realpath(sys.prefix) not in listed:
        raise SystemExit(
            f"incomplete environment: AMENT_PREFIX_PATH does not list {sys.prefix}, where the pip-installed ROS 2 "
            "packages keep their message definitions. Start this from ./scripts/shell, or source "
            "scripts/setup_env.sh (not only the venv and ros_ws/install/setup.bash).")


def _set_stop_handlers(handler) -> dict:
    """Set ``handler`` for the stop signals; return the earlier ones."""
    return {number: signal.signal(number, handler) for number in STOP_SIGNALS}


def _after_interrupt(context) -> None:
    """After a KeyboardInterrupt: ignore further stop signals (another would trigger again), then
    wait (at most SIGNAL_SHUTDOWN_WAIT s) until rclpy's signal thread has shut ``context`` down.
    It triggers every executor's guard conditions first, and destroying them meanwhile (the
    clean-up does) is a use after free."""
    _set_stop_handlers(signal.SIG_IGN)
    end = time.monotonic() + SIGNAL_SHUTDOWN_WAIT
    while context.ok() and time.monotonic() < end:
        time.sleep(0.005)


def spin(node_class, args=None, multithreaded: bool = False) -> None:
    """Run one node of ``node_class`` (multi-threaded if its callbacks must overlap) until
    Ctrl-C, SIGTERM or a shutdown of ROS; the main thread polls the context every SPIN_POLL s.
    A crash (SIGSEGV, SIGABRT) prints every thread's Python traceback."""
    faulthandler.enable()
    check_ament_prefix()
    rclpy.init(args=args)
    executor = MultiThreadedExecutor() if multithreaded else SingleThreadedExecutor()
    node = None
    try:
        node = node_class()
        executor.add_node(node)
        while executor.context.ok():
            executor.spin_once(timeout_sec=SPIN_POLL)
    except KeyboardInterrupt:
        _after_interrupt(executor.context)
    except (ExternalShutdownException, RCLError):
        if executor.context.ok():
            raise   # not ROS shut down under the wait (rclpy's signal thread does on SIGTERM)
    finally:
        _set_stop_handlers(signal.SIG_IGN)
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
        signal.alarm(CLEAN_UP_DEADLINE)
        rclpy.try_shutdown()   # a callback still running (a solve) sees it and ends
        executor.shutdown()
        if node is not None:
            node.destroy_node()


def spin_in_background(executor) -> threading.Thread:
    """Spin ``executor`` in a daemon thread that ends quietly when Ctrl-C shuts ROS down."""
    def run():
        try:
            executor.spin()
        except (ExternalShutdownException, RCLError):
            pass   # the context was shut down under the executor: the main thread handles it

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return thread


@contextlib.contextmanager
def client_node(name: str, args=None, node_classes=()):
    """Init ROS with ``args`` (argv, ROS arguments included), make a client node ``name`` and
    one node of each of ``node_classes``, spin them all in a background thread and yield the
    client; on leaving, stop the executor, destroy the nodes and shut ROS down."""
    check_ament_prefix()
    rclpy.init(args=args)
    executor = MultiThreadedExecutor()
    nodes = [node_class() for node_class in node_classes]
    client = Node(name)
    for node in [*nodes, client]:
        executor.add_node(node)
    thread = spin_in_background(executor)
    handlers = {number: signal.getsignal(number) for number in STOP_SIGNALS}
    try:
        yield client
    except KeyboardInterrupt:
        _after_interrupt(client.context)
        raise
    finally:
        _set_stop_handlers(signal.SIG_IGN)
        executor.shutdown()
        thread.join(timeout=10.0)   # a spin thread still in rcl at exit aborts the process (std::terminate)
        for node in [*nodes, client]:
            node.destroy_node()
        rclpy.try_shutdown()
        for number, handler in handlers.items():
            signal.signal(number, signal.SIG_DFL if handler is None else handler)


class ServiceCallError(RuntimeError):
    """The service is not available, or did not answer in time."""


def call_and_wait(client, request, timeout: float, resend_after: float = RESEND_AFTER):
    """Send ``request`` through ``client`` and return the answer; raises :class:`ServiceCallError`.
    A query of the model node (:data:`QUERIES`) is sent again while unanswered, after
    ``resend_after`` s, then twice as long each time: Fast DDS drops a response when the server
    has not yet matched the client's reader (docs/decisions.md)."""
    if not client.wait_for_service(timeout_sec=timeout):
        raise ServiceCallError(f"service {client.srv_name} not available within {timeout} s")
    deadline = time.monotonic() + timeout
    repeat, wait = client.srv_type in QUERIES, resend_after
    done, sent = threading.Event(), []
    while not done.is_set() and not (sent and not repeat):
        left = deadline - time.monotonic()
        if left <= 0:
            break
        future = client.call_async(request)
        future.add_done_callback(lambda _: done.set())
        sent.append(future)
        done.wait(min(wait, left) if repeat else left)
        wait *= 2
    answered = [future for future in sent if future.done()]
    for future in sent:
        if not future.done():
            client.remove_pending_request(future)
    if not answered:
        raise ServiceCallError(f"service {client.srv_name} did not answer within {timeout} s")
    return answered[0].result()


def call(node: Node, srv_type, name: str, request, timeout: float = 30.0):
    """Call service ``name`` of type ``srv_type`` from ``node`` and wait for the answer."""
    client = node.create_client(srv_type, name)
    try:
        return call_and_wait(client, request, timeout)
    finally:
        node.destroy_client(client)


def set_fields(message, fields: dict):
    """Fill the rclpy ``message`` from ``fields`` (its field names; a nested message as a dict, a
    sequence of messages as a list of dicts, float64[] as a list) and return it."""
    slots = dict(zip(message.get_fields_and_field_types(), message.SLOT_TYPES))
    for name, value in fields.items():
        kind = getattr(slots[name], "value_type", None)
        if isinstance(value, dict):
            set_fields(getattr(message, name), value)
        elif hasattr(kind, "namespaces"):
            element = getattr(importlib.import_module(".".join(kind.namespaces)), kind.name)
            setattr(message, name, [set_fields(element(), item) for item in value])
        elif getattr(kind, "typename", None) == "double":
            setattr(message, name, as_float64(value))
        else:
            setattr(message, name, value)
    return message
