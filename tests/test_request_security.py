"""A request cannot read the optimizer's host (docs/security.md), over real DDS: a reference_file
outside the reference roots is refused before it is read (``..``, symlinks and FIFOs included);
no answer or /rosout line carries a file's text; request strings are bounded and never echoed;
a file inside the roots still solves; the operator's own reference_file parameter may name any path."""
import os
import pathlib
import time

import pytest
import yaml
from rcl_interfaces.msg import Log
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy

from conftest import RosGraph
from pitch_interfaces.msg import PitchTrajectory
from pitch_interfaces.srv import ForwardKinematics, SolveCase
from pitch_model.core.request_limits import MAX_NAME_LENGTH, MAX_NAMES, MAX_PATH_LENGTH, RequestStringError, check_lengths
from pitch_model.node.model_node import PitchModelNode
from pitch_model.node.ros_common import LATCHED
from pitch_optimizer.core.cases import RequestError
from pitch_optimizer.core.motion_files import write_mot
from pitch_optimizer.core.reference import default_reference
from pitch_optimizer.core.reference_roots import PITCH_DATA, confined, default_reference_roots, reference_roots
from pitch_optimizer.node.optimizer_node import PitchOptimizerNode

SECRET = "hunter2-athlete-elbow-mri"   # a line of a file no client may read


def optimizer(**parameters):
    overrides = [Parameter(k, value=v) for k, v in parameters.items()]
    return lambda context: PitchOptimizerNode(context=context, parameter_overrides=overrides)


def secret_file(path: pathlib.Path, line: int = 2) -> pathlib.Path:
    """A file whose line ``line`` holds SECRET, the rest shell start-up lines."""
    lines = [f"export PATH_{k}=/opt/tool{k}/bin" for k in range(25)]
    lines[line - 1] = f"export TOKEN={SECRET}"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def refusal(path, roots) -> str:
    return f"refused: reference_file {str(path)!r} is not under the allowed reference roots {[str(r) for r in roots]}"


# -- the rules, without ROS ------------------------------------------------------------------------
def test_a_path_is_confined_after_resolving_dot_dot_and_symlinks(tmp_path):
    roots, outside = tmp_path / "roots", tmp_path / "outside"
    (roots / "team").mkdir(parents=True)
    secret = secret_file(outside / "notes.txt")
    (roots / "escape.mot").symlink_to(secret)
    (roots / "team" / "inside.mot").write_text("")
    (roots / "alias.mot").symlink_to(roots / "team" / "inside.mot")
    assert confined(str(roots / "team" / ".." / "team" / "inside.mot"), [str(roots)]) == roots / "team" / "inside.mot"
    assert confined(str(roots / "alias.mot"), [str(roots)]) == roots / "team" / "inside.mot"
    for path in (secret, roots / ".." / "outside" / "notes.txt", roots / "escape.mot", tmp_path / "roots-sibling.mot"):
        with pytest.raises(RequestError, match="not under the allowed reference roots"):
            confined(str(path), [str(roots)])
    with pytest.raises(RequestError):
        confined(str(roots / "team" / "inside.mot"), [])          # no roots: nothing is allowed


def test_the_default_roots_are_the_packages_data_and_pitch_data(tmp_path, monkeypatch):
    monkeypatch.delenv(PITCH_DATA, raising=False)
    (shipped,) = default_reference_roots()
    assert (pathlib.Path(shipped) / "cases.yaml").is_file()
    monkeypatch.setenv(PITCH_DATA, str(tmp_path))
    assert default_reference_roots() == [shipped, str(tmp_path)]
    assert reference_roots([""]) == [shipped, str(tmp_path)]                      # the parameter's default
    assert reference_roots(["/data/team", ""]) == ["/data/team", shipped, str(tmp_path)]
    assert reference_roots(["/data/team"]) == ["/data/team"]


def test_request_strings_are_bounded_and_the_refusal_names_the_field_not_the_value():
    check_lengths(names={"pitch_id": "1623_3", "frames": ["hand_r"] * 3}, paths={"reference_file": "/data/x.csv"})
    for names, paths in (({"pitch_id": "x" * (MAX_NAME_LENGTH + 1)}, {}), ({"frames": ["x"] * 5000}, {}),
                         ({}, {"reference_file": "/" + "x" * MAX_PATH_LENGTH}), ({}, {"reference_file": "/data/a\0b"})):
        with pytest.raises(RequestStringError) as error:
            check_lengths(names=names, paths=paths)
        assert "xxx" not in str(error.value) and len(str(error.value)) < 100


# -- over DDS --------------------------------------------------------------------------------------
def test_the_operators_reference_file_parameter_may_name_any_path(tmp_path):
    """Not confined (the operator owns the host): a node launched with a reference_file outside
    its roots takes it when a request names none (a node of its own on another domain, not spun:
    the suite's domain has one /solve_case)."""
    import rclpy

    outside = secret_file(tmp_path / "operator" / "pitch.csv")
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(os.environ["ROS_DOMAIN_ID"]) % 100 + 101)
    try:
        node = optimizer(reference_file=str(outside), reference_roots=[str(tmp_path / "roots")])(context)
        assert node._reference_choice(SolveCase.Request(case_id=1)) == (str(outside), "")
        with pytest.raises(RequestError, match="not under the allowed reference roots"):
            node._reference_choice(SolveCase.Request(case_id=1, reference_file=str(outside)))
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    """The nodes, a reference root with a motion and a non-motion file, and outside it the
    files a client must not read, with /rosout recorded."""
    roots, outside = tmp_path_factory.mktemp("roots"), tmp_path_factory.mktemp("outside")
    g = RosGraph(lambda context: PitchModelNode(context=context),
                 optimizer(output_root=str(tmp_path_factory.mktemp("runs")), reference_roots=[str(roots)]))
    g.roots, g.outside, g.logs, g.trajectories = roots, outside, [], []
    g.client.create_subscription(Log, "/rosout", g.logs.append, QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    g.client.create_subscription(PitchTrajectory, "/pitch/trajectory", g.trajectories.append, LATCHED)
    g.startup = secret_file(outside / "home" / ".profile", line=20)
    g.fifo = outside / "pipe.csv"
    os.mkfifo(g.fifo)                    # read by anyone, it would block the node: it must not be opened
    (roots / "escape.csv").symlink_to(secret_file(outside / "session.csv"))
    secret_file(roots / "notes.csv")     # inside the roots, but no motion: refused by its reader
    (roots / "team").mkdir()
    write_mot(roots / "team" / "pitch.mot", default_reference(g.nodes[0].model))
    yield g
    g.close()


def outside_paths(host):
    return {"/etc/passwd": pathlib.Path("/etc/passwd"), "a shell start-up file": host.startup, "/etc/hostname": pathlib.Path("/etc/hostname"),
            "a FIFO": host.fifo, "'..' out of the roots": host.roots / ".." / host.outside.name / "session.csv",
            "a symlink in the roots to a file outside": host.roots / "escape.csv"}


def texts_of(path: pathlib.Path) -> list[str]:
    """The lines of a regular file outside the roots worth looking for in an answer."""
    return [line.strip() for line in path.read_text(errors="replace").splitlines() if len(line.strip()) >= 4] if path.is_file() else []


@pytest.mark.parametrize("which", ["/etc/passwd", "a shell start-up file", "/etc/hostname", "a FIFO", "'..' out of the roots",
                                   "a symlink in the roots to a file outside"])
def test_a_reference_file_outside_the_roots_is_refused_unread_and_unechoed(host, which):
    path = outside_paths(host)[which]
    start = time.perf_counter()
    answer = host.call(SolveCase, "/solve_case", SolveCase.Request(case_id=1, mesh_intervals=5, reference_file=str(path)))
    assert not answer.success and answer.run_id == "" and time.perf_counter() - start < 5.0
    assert answer.message == refusal(path, [host.roots])       # exactly: nothing of any file in it
    assert SECRET not in answer.message


@pytest.mark.parametrize("field", ["pitch_id", "formulation", "reference_file"])
def test_an_overlong_request_string_is_refused_without_being_echoed(host, field):
    answer = host.call(SolveCase, "/solve_case", SolveCase.Request(case_id=1, mesh_intervals=5, **{field: "x" * 100_000}))
    assert not answer.success and answer.run_id == "" and answer.message.startswith(f"refused: {field} has")
    assert "x" * 20 not in answer.message and len(answer.message) < 120


def test_an_overlong_frame_name_is_refused_by_the_model_node_without_being_echoed(host):
    model = host.nodes[0].model
    answer = host.call(ForwardKinematics, "/pitch_model/forward_kinematics",
                       ForwardKinematics.Request(n_samples=1, q=list(model.initial_pose), frames=["hand_r" * 20_000]))
    assert not answer.success and "frames has a name of 120000 characters" in answer.message and "hand_rhand_r" not in answer.message


@pytest.mark.parametrize("node, name, value", [("pitch_optimizer", "reference_roots", ["/"]),
                                               ("pitch_optimizer", "output_root", "/etc"),
                                               ("pitch_model", "data_file", "/etc/passwd")])
def test_no_client_changes_a_nodes_parameter_at_run_time(host, node, name, value):
    """The parameters are the operator's, set at launch (read-only): a client cannot widen the
    roots or move the outputs through ~/set_parameters."""
    from rcl_interfaces.srv import SetParameters

    before = {n.get_name(): n for n in host.nodes}[node].get_parameter(name).value
    request = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
    (result,) = host.call(SetParameters, f"/{node}/set_parameters", request).results
    assert not result.successful and "read-only" in result.reason
    assert {n.get_name(): n for n in host.nodes}[node].get_parameter(name).value == before


def test_a_non_motion_file_inside_the_roots_is_refused_by_line_and_column_without_its_text(host):
    answer = host.call(SolveCase, "/solve_case", SolveCase.Request(case_id=1, mesh_intervals=5,
                                                                   reference_file=str(host.roots / "notes.csv")))
    assert not answer.success and answer.run_id == "" and answer.message.startswith("refused: reference_file")
    assert answer.message.endswith("line 2, column 1: not a number")
    assert not any(text in answer.message for text in texts_of(host.roots / "notes.csv"))


def test_a_reference_file_inside_the_roots_still_solves(host):
    path = host.roots / "team" / "pitch.mot"
    answer = host.call(SolveCase, "/solve_case", SolveCase.Request(case_id=1, mesh_intervals=5, max_iterations=3, max_wall_time=60.0,
                                                                   reference_file=str(path)), timeout=180)
    assert answer.run_id and answer.solver_status.endswith("Maximum_Iterations_Exceeded"), answer.message
    deadline = time.time() + 10
    while not any(t.run_id == answer.run_id for t in host.trajectories) and time.time() < deadline:
        time.sleep(0.05)
    (msg,) = [t for t in host.trajectories if t.run_id == answer.run_id]
    assert yaml.safe_load(msg.case_yaml)["reference"] == str(path.resolve()) and not msg.converged


def test_no_line_sent_to_rosout_carries_a_files_text(host):
    """Last in the module: every refusal above was logged by the nodes; none carries what it refused."""
    time.sleep(0.5)
    logged = [log.msg for log in host.logs]
    assert any("not under the allowed reference roots" in m for m in logged)      # the refusals did reach /rosout
    texts = [SECRET, "x" * 20, "hand_rhand_r"]
    for path in outside_paths(host).values():
        texts += [t for t in texts_of(path) if not any(t in str(root) for root in (host.roots, host.outside))]
    leaked = [(t, m) for m in logged for t in texts if t in m]
    assert not leaked, leaked[:3]


def test_the_interface_and_the_docs_state_the_bounds_the_code_enforces():
    root = pathlib.Path(__file__).resolve().parents[1]
    srv = (root / "ros_ws/src/pitch_interfaces/srv/SolveCase.srv").read_text()
    stated = {line.split()[1]: line for line in srv.split("\n---")[0].splitlines() if line.startswith("string ")}
    assert f"at most {MAX_PATH_LENGTH} characters" in srv.split("string pitch_id")[0].split("string reference_file")[1]
    for field in ("pitch_id", "formulation"):
        assert f"at most {MAX_NAME_LENGTH} characters" in stated[field]
    docs = (root / "docs/security.md").read_text()
    assert f"| {MAX_PATH_LENGTH} characters" in docs and f"| {MAX_NAME_LENGTH} characters |" in docs and f"| {MAX_NAMES} names |" in docs
