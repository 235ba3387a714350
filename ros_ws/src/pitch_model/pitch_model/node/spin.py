"""The entry-point loop the project's nodes share: init, spin until Ctrl-C or shutdown, clean up;
and the background spin of the clients that wait on a service from their main thread."""
import threading

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor


def spin(node_class, args=None, multithreaded: bool = False) -> None:
    """Run one node of ``node_class`` (multi-threaded if its callbacks must overlap)."""
    rclpy.init(args=args)
    node = node_class()
    executor = MultiThreadedExecutor() if multithreaded else SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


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
