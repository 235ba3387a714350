"""The pitch_optimizer node over real DDS, beside a real model node: refusals, the pitcher taken
from the model node, honest non-converged results, progress, transient-local trajectories
carrying the pitcher and the resolved case, and the busy answer."""
import pathlib
import threading
import time

import pytest
import yaml
from rclpy.parameter import Parameter

from conftest import RosGraph
from pitch_interfaces.msg import PitchTrajectory, SolveProgress
from pitch_interfaces.srv import SolveCase
from pitch_model.core.pitcher_data import default_data_file
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_model.core.trajectory import Trajectory
from pitch_model.node.model_node import PitchModelNode
from pitch_model.node.ros_common import LATCHED
from pitch_optimizer.core.cases import resolve
from pitch_optimizer.core.results import DEFAULT_REFERENCE
from pitch_optimizer.node.optimizer_node import PitchOptimizerNode


def optimizer(**parameters):
    overrides = [Parameter(k, value=v) for k, v in parameters.items()]
    return lambda context: PitchOptimizerNode(context=context, parameter_overrides=overrides)


def model_node(**parameters):
    overrides = [Parameter(k, value=v) for k, v in parameters.items()]
    return lambda context: PitchModelNode(context=context, parameter_overrides=overrides)


# These two start their own graph, before the module's graph exists (one /solve_case on the domain).
def test_without_the_model_node_a_request_is_refused_at_once(tmp_path):
    g = RosGraph(optimizer(output_root=str(tmp_path), model_prefix="/no_such_model", service_timeout=1.0))
    try:
        answer = g.call(SolveCase, "/solve_case", SolveCase.Request(case_id=1, mesh_intervals=5))
    finally:
        g.close()
    assert not answer.success and "no pitcher" in answer.message and "/no_such_model/get_model" in answer.message
    assert answer.run_id == "" and not list(tmp_path.iterdir())


def test_a_model_node_with_other_data_files_is_refused_naming_both_pitchers(tmp_path):
    data = tmp_path / "pitcher.yaml"
    data.write_bytes(default_data_file().read_bytes() + b"\n# another team's copy\n")
    g = RosGraph(model_node(data_file=str(data)), optimizer(output_root=str(tmp_path / "runs")))
    try:
        answer = g.call(SolveCase, "/solve_case", SolveCase.Request(case_id=1, mesh_intervals=5))
    finally:
        g.close()
    theirs, ours = g.nodes[0].identity, PitcherIdentity.of(g.nodes[0].model)
    assert not answer.success and "is not the one this optimizer builds" in answer.message
    assert str(theirs) in answer.message and str(ours) in answer.message and theirs != ours
    assert not (tmp_path / "runs").exists()


@pytest.fixture(scope="module")
def graph(tmp_path_factory, monkeypatch_module):
    root, references = tmp_path_factory.mktemp("runs"), tmp_path_factory.mktemp("references")
    monkeypatch_module.chdir(root.parent)    # a relative output_root: the response names the absolute directory
    g = RosGraph(model_node(), optimizer(output_root=root.name, reference_roots=[str(references)]))
    g.root, g.references = root, references
    yield g
    g.close()


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as patch:
        yield patch


@pytest.mark.parametrize("request_fields, reason", [
    ({"case_id": 7}, "case_id"),
    ({"case_id": 1, "target_ball_speed": float("nan")}, "finite"),
    ({"case_id": 1, "w1_ball_speed": -2.0}, "negative"),
    ({"case_id": 1, "mesh_intervals": 4}, "mesh_intervals"),
    ({"case_id": 1, "mesh_intervals": 1001}, "mesh_intervals"),
    ({"case_id": 1, "max_wall_time": -5.0}, "negative"),
    ({"case_id": 0}, "target_ball_speed"),
    ({"case_id": 1, "formulation": "no_such_formulation"}, "formulation must be one of"),
    ({"case_id": 1, "pitch_id": "7"}, "no reference_file names one"),
    ({"case_id": 1, "deviation_budget": -2.0}, "deviation_budget must not be negative, got -2.0"),
    ({"case_id": 1, "deviation_budget_throwing_arm": float("nan")}, "deviation_budget_throwing_arm must be a finite number, got nan"),
])
def test_bad_requests_are_refused_at_once(graph, request_fields, reason):
    start = time.perf_counter()
    answer = graph.call(SolveCase, "/solve_case", SolveCase.Request(**request_fields))
    assert not answer.success and reason in answer.message and answer.run_id == ""
    assert time.perf_counter() - start < 5.0


def test_a_missing_reference_file_is_refused_and_nothing_is_solved(graph):
    missing = graph.references / "no_such_reference.mot"
    answer = graph.call(SolveCase, "/solve_case", SolveCase.Request(case_id=1, mesh_intervals=5, reference_file=str(missing)))
    assert not answer.success and answer.message.startswith("refused: reference_file") and str(missing) in answer.message
    assert answer.run_id == ""


def test_a_measured_pitch_table_without_the_asked_pitch_is_refused_naming_it(graph):
    from pitch_optimizer.core.measured_pitch import write_visual3d_table
    from pitch_optimizer.core.reference import default_reference

    reference = default_reference(graph.nodes[0].model)
    table = write_visual3d_table(graph.references / "session.csv", reference, None, "1623_3", {**reference.events, "fp": reference.events["fc"]})
    answer = graph.call(SolveCase, "/solve_case", SolveCase.Request(case_id=1, mesh_intervals=5, reference_file=str(table),
                                                                    pitch_id="1623_4"))
    assert not answer.success and answer.run_id == ""
    assert answer.message.startswith("refused: reference_file") and "no pitch '1623_4' among its 1 pitch(es)" in answer.message
    assert "1623_3" not in answer.message      # the file's own pitch ids are its content: not answered


def test_a_solve_stopped_by_its_iteration_limit_is_reported_and_published_as_not_converged(graph):
    progress, trajectories = [], []
    graph.client.create_subscription(SolveProgress, "/pitch/solve_progress", progress.append, 100)
    request = SolveCase.Request(case_id=1, mesh_intervals=5, max_iterations=3, max_wall_time=60.0)
    answer = graph.call(SolveCase, "/solve_case", request, timeout=120)
    assert not answer.success
    assert answer.solver_status.endswith("Maximum_Iterations_Exceeded")
    assert "NOT converged" in answer.message and answer.run_id
    assert answer.output_directory == str(graph.root / answer.run_id) and pathlib.Path(answer.output_directory).is_absolute()
    saved = Trajectory.load(graph.root / answer.run_id / "solution.npz")
    assert saved.run_id == answer.run_id and not saved.converged
    deadline = time.time() + 10
    while len(progress) < 4 and time.time() < deadline:
        time.sleep(0.05)
    assert [p.iteration for p in progress[:4]] == [0, 1, 2, 3] and all(p.run_id == answer.run_id for p in progress)
    # A subscriber that arrives after the solve still gets it (transient local), marked.
    late = graph.client.create_subscription(PitchTrajectory, "/pitch/trajectory", trajectories.append, LATCHED)
    deadline = time.time() + 10
    while not trajectories and time.time() < deadline:
        time.sleep(0.05)
    assert trajectories and trajectories[-1].run_id == answer.run_id and not trajectories[-1].converged
    msg = trajectories[-1]
    assert len(msg.joints.points) == 6 and len(msg.joints.joint_names) == 34
    assert len(msg.muscle_forces) == 6 * 15 and len(msg.contact_forces) == 6 * 3 * 3
    # The pitcher is the model node's; the resolved case and its reference travel with the pitch.
    assert PitcherIdentity.from_fields(msg.pitcher) == graph.nodes[0].identity
    case = yaml.safe_load(msg.case_yaml)
    spec = resolve(1, {}, {"mesh_intervals": 5, "max_iterations": 3, "max_wall_time": 60.0})
    assert case["target_ball_speed"] == spec.target_ball_speed and case["mesh_intervals"] == 5
    assert case["reference"] == DEFAULT_REFERENCE and yaml.safe_load(msg.request_yaml)["reference_file"] == ""
    assert Trajectory.from_message(msg).case_yaml == saved.case_yaml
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
    request = SolveCase.Request(case_id=0, target_ball_speed=80.0, mesh_intervals=5, max_iterations=60, max_wall_time=90.0)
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
