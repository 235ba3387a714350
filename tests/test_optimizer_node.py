"""The pitch_optimizer node over real DDS: refusals, honest non-converged results, progress,
transient-local trajectories and the busy answer."""
import threading
import time

import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from conftest import RosGraph
from pitch_interfaces.msg import PitchTrajectory, SolveProgress
from pitch_interfaces.srv import SolveCase
from pitch_optimizer.node.optimizer_node import PitchOptimizerNode

TRANSIENT = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    from rclpy.parameter import Parameter

    def make(context):
        return PitchOptimizerNode(context=context, parameter_overrides=[Parameter("output_root", value=str(root))])

    g = RosGraph(make)
    g.root = root
    yield g
    g.close()


@pytest.mark.parametrize("request_fields, reason", [
    ({"case_id": 7}, "case_id"),
    ({"case_id": 1, "target_ball_speed": float("nan")}, "finite"),
    ({"case_id": 1, "w1_ball_speed": -2.0}, "negative"),
    ({"case_id": 1, "mesh_intervals": 4}, "mesh_intervals"),
    ({"case_id": 1, "mesh_intervals": 1001}, "mesh_intervals"),
    ({"case_id": 1, "max_wall_time": -5.0}, "negative"),
    ({"case_id": 0}, "target_ball_speed"),
])
def test_bad_requests_are_refused_at_once(graph, request_fields, reason):
    start = time.perf_counter()
    answer = graph.call(SolveCase, "/solve_case", SolveCase.Request(**request_fields))
    assert not answer.success and reason in answer.message and answer.run_id == ""
    assert time.perf_counter() - start < 5.0


def test_a_solve_stopped_by_its_iteration_limit_is_reported_and_published_as_not_converged(graph):
    progress, trajectories = [], []
    graph.client.create_subscription(SolveProgress, "/pitch/solve_progress", progress.append, 100)
    request = SolveCase.Request(case_id=1, mesh_intervals=5, max_iterations=3, max_wall_time=60.0)
    answer = graph.call(SolveCase, "/solve_case", request, timeout=120)
    assert not answer.success
    assert answer.solver_status.endswith("Maximum_Iterations_Exceeded")
    assert "NOT converged" in answer.message and answer.run_id
    assert (graph.root / answer.run_id / "solution.npz").exists()
    deadline = time.time() + 10
    while len(progress) < 4 and time.time() < deadline:
        time.sleep(0.05)
    assert [p.iteration for p in progress[:4]] == [0, 1, 2, 3] and all(p.run_id == answer.run_id for p in progress)
    # A subscriber that arrives after the solve still gets it (transient local), marked.
    late = graph.client.create_subscription(PitchTrajectory, "/pitch/trajectory", trajectories.append, TRANSIENT)
    deadline = time.time() + 10
    while not trajectories and time.time() < deadline:
        time.sleep(0.05)
    assert trajectories and trajectories[-1].run_id == answer.run_id and not trajectories[-1].converged
    msg = trajectories[-1]
    assert len(msg.joints.points) == 6 and len(msg.joints.joint_names) == 34
    assert len(msg.muscle_forces) == 6 * 15 and len(msg.contact_forces) == 6 * 3 * 3
    graph.client.destroy_subscription(late)


def test_a_second_request_while_solving_is_answered_busy(graph):
    results, iterating = {}, threading.Event()
    progress = graph.client.create_subscription(SolveProgress, "/pitch/solve_progress", lambda _: iterating.set(), 100)

    def first():
        results["first"] = graph.call(SolveCase, "/solve_case", SolveCase.Request(case_id=1, mesh_intervals=5, max_iterations=40), timeout=180)

    thread = threading.Thread(target=first)
    thread.start()
    assert iterating.wait(timeout=120)   # the first solve reports its first iteration: 40 more to go
    second = graph.call(SolveCase, "/solve_case", SolveCase.Request(case_id=2, mesh_intervals=5, max_iterations=1))
    thread.join(timeout=200)
    graph.client.destroy_subscription(progress)
    assert not second.success and "busy" in second.message
    assert "first" in results and results["first"].run_id


def test_an_unreachable_target_fails_honestly_within_its_limits_and_the_node_keeps_serving(graph):
    start = time.perf_counter()
    request = SolveCase.Request(case_id=0, target_ball_speed=80.0, mesh_intervals=5, max_iterations=150, max_wall_time=90.0)
    answer = graph.call(SolveCase, "/solve_case", request, timeout=200)
    assert not answer.success and answer.solver_status and "NOT converged" in answer.message
    assert time.perf_counter() - start < 150
    refused = graph.call(SolveCase, "/solve_case", SolveCase.Request(case_id=9))
    assert not refused.success and "case_id" in refused.message


def test_the_solve_client_reports_a_refusal_and_its_options_map_to_the_request(graph):
    import argparse
    import io

    from pitch_optimizer.node.solve_client import add_request_arguments, report, request_of, solve

    parser = argparse.ArgumentParser()
    add_request_arguments(parser)
    request = request_of(parser.parse_args(["--case", "0", "--mesh", "12", "--w3", "2.5"]))
    assert (request.case_id, request.mesh_intervals, request.w3_valgus, request.target_ball_speed) == (0, 12, 2.5, 0.0)
    out = io.StringIO()
    response, ucl = solve(graph.client, request, analysis_timeout=1.0, out=out)
    assert not response.success and ucl is None
    text = report(response, ucl)
    assert text.startswith("FAILED / NOT CONVERGED: refused:") and "target_ball_speed" in text


def test_an_unknown_hessian_parameter_stops_the_node_at_start():
    import rclpy
    from rclpy.parameter import Parameter

    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        with pytest.raises(ValueError, match="tracking_hessian_approximation"):
            PitchOptimizerNode(context=context, parameter_overrides=[Parameter("tracking_hessian_approximation", value="bfgs")])
    finally:
        rclpy.shutdown(context=context)
