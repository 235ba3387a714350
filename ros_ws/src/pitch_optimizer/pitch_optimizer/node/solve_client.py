"""``solve``: what ``ros2 service call /solve_case`` does, for the pip route, with progress.

    ros2 run pitch_optimizer solve --case 1 --mesh 20          (or python -m pitch_optimizer.node.solve_client)

Calls ``/solve_case`` on a graph that is already running, shows the IPOPT iterations from
``/pitch/solve_progress`` while it solves, then prints the answer and, when an analysis node
is running, the elbow results of the same run from ``/pitch/ucl_load``.
"""
from __future__ import annotations

import argparse
import sys
import threading
import time

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from pitch_interfaces.msg import SolveProgress, UclLoad
from pitch_interfaces.srv import SolveCase
from pitch_model.node.spin import spin_in_background

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
OPTIONS = {  # option -> SolveCase request field (0 = the case's default)
    "speed": "target_ball_speed", "w1": "w1_ball_speed", "w2": "w2_foot_speed", "w3": "w3_valgus",
    "c_shoulder": "c_shoulder_rotation", "support": "support_fraction", "mesh": "mesh_intervals", "max_iterations": "max_iterations",
    "max_wall_time": "max_wall_time",
}


def add_request_arguments(parser: argparse.ArgumentParser, several_cases: bool = False) -> None:
    """The SolveCase fields as options; ``several_cases``: --case takes a list (solved in turn)."""
    if several_cases:
        parser.add_argument("--case", type=int, nargs="+", default=[1], help="cases to solve in turn: 1, 2, 3 (the paper's) or 0 (custom, needs --speed)")
    else:
        parser.add_argument("--case", type=int, default=1, help="1, 2, 3 (the paper's cases) or 0 (custom, needs --speed)")
    parser.add_argument("--speed", type=float, default=0.0, help="target ball speed, m/s")
    for name in ("w1", "w2", "w3", "c_shoulder"):
        parser.add_argument(f"--{name.replace('_', '-')}", dest=name, type=float, default=0.0, help=f"cost weight {OPTIONS[name]}")
    parser.add_argument("--support", type=float, default=0.0,
                        help="beyond the paper: the feet carry >= 1 body weight over this last share of the motion (0.2: the last fifth)")
    parser.add_argument("--mesh", type=int, default=0, help="mesh intervals")
    parser.add_argument("--max-iterations", type=int, default=0, help="IPOPT iterations per step")
    parser.add_argument("--max-wall-time", type=float, default=0.0, help="s, both steps")


def request_of(args: argparse.Namespace, case: int | None = None) -> SolveCase.Request:
    """The request of the parsed options, for ``case`` if given (else ``args.case``)."""
    case = args.case if case is None else case
    return SolveCase.Request(case_id=case, **{field: getattr(args, option) for option, field in OPTIONS.items()})


class ProgressPrinter:
    """One line per IPOPT iteration: rewritten in place on a terminal, every 25th otherwise."""

    def __init__(self, out=sys.stdout):
        self.out, self.tty = out, out.isatty()

    def __call__(self, msg: SolveProgress) -> None:
        line = (f"[{msg.phase:<10}] iteration {msg.iteration:5d}  objective {msg.objective:11.4e}  "
                f"primal inf {msg.primal_infeasibility:8.1e}  dual inf {msg.dual_infeasibility:8.1e}  {msg.elapsed:7.1f} s")
        if self.tty:
            self.out.write("\r" + line)
        elif msg.iteration % 25 == 0:
            self.out.write(line + "\n")
        self.out.flush()


def solve(node: Node, request: SolveCase.Request, analysis_timeout: float = 120.0, out=sys.stdout):
    """Call /solve_case from ``node`` (spun by an executor in another thread), printing
    progress; return (response, UclLoad of the run or None)."""
    printer = ProgressPrinter(out)
    results: dict[str, UclLoad] = {}
    analysed = threading.Condition()

    def on_ucl(msg: UclLoad):
        with analysed:
            results[msg.run_id] = msg
            analysed.notify_all()

    progress = node.create_subscription(SolveProgress, "/pitch/solve_progress", printer, 100)
    ucl = node.create_subscription(UclLoad, "/pitch/ucl_load", on_ucl, LATCHED)
    client = node.create_client(SolveCase, "/solve_case")
    try:
        if not client.wait_for_service(timeout_sec=30.0):
            raise RuntimeError("/solve_case is not available: is the pitch_optimizer node running?")
        future = client.call_async(request)
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())
        while not done.wait(timeout=0.25):   # a timeout lets Ctrl-C reach this thread
            if not node.context.ok():
                raise KeyboardInterrupt("ROS was shut down while /solve_case was running")
        response = future.result()
        out.write("\n" if printer.tty else "")
        if not response.run_id:
            return response, None
        deadline = time.monotonic() + analysis_timeout
        with analysed:
            analysed.wait_for(lambda: response.run_id in results, timeout=max(deadline - time.monotonic(), 0.0))
        return response, results.get(response.run_id)
    finally:
        node.destroy_subscription(progress)
        node.destroy_subscription(ucl)
        node.destroy_client(client)


def report(response: SolveCase.Response, ucl: UclLoad | None) -> str:
    """The summary a user reads at the end."""
    lines = [f"{'converged' if response.success else 'FAILED / NOT CONVERGED'}: {response.message}",
             f"  solver status     {response.solver_status}, {response.iterations} iterations, {response.wall_time:.1f} s"]
    if response.run_id:
        lines += [f"  ball speed        {response.achieved_ball_speed:.2f} m/s in {response.motion_duration:.3f} s",
                  f"  run               {response.run_id}"]
    if ucl is not None:
        if ucl.valid:
            lines += [f"  peak UCL load     {ucl.peak_ucl_load:.1f} N m at {ucl.peak_ucl_progress:.0f} % of the throw",
                      f"  peak compression  {ucl.peak_joint_compression:.0f} N",
                      f"  release           trunk tilt {ucl.trunk_tilt_release:+.1f} deg, arm slot {ucl.arm_slot_release:.1f} deg",
                      f"  outputs           {ucl.output_directory or '(not written) ' + ucl.message}"]
        else:
            lines.append(f"  analysis          {ucl.message}")
    elif response.run_id:
        lines.append(f"  analysis          none received (is the pitch_analysis node running?); arrays in {response.output_directory}")
    return "\n".join(lines)


def main(args=None):
    import rclpy
    from rclpy.executors import MultiThreadedExecutor

    parser = argparse.ArgumentParser(prog="solve", description=__doc__.splitlines()[0])
    add_request_arguments(parser)
    parser.add_argument("--analysis-timeout", type=float, default=120.0, help="s to wait for /pitch/ucl_load after the solve")
    ros_args = rclpy.utilities.remove_ros_args(args if args is not None else sys.argv)[1:]
    options = parser.parse_args(ros_args)
    rclpy.init(args=args)
    node = Node("pitch_solve_client")
    executor = MultiThreadedExecutor()
    executor.add_node(node)
    spin_in_background(executor)
    try:
        response, ucl = solve(node, request_of(options), options.analysis_timeout)
        print(report(response, ucl))
        code = 0 if response.success else 1
    except KeyboardInterrupt:
        code = 130
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(code)


if __name__ == "__main__":
    main()
