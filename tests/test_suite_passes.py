"""The suite's passes (scripts/test): a test file marked ``compute`` shares the machine with
another worker, so it starts no ROS node: neither the suite's node graphs nor rclpy nor a node's
process. The tests marked ``solver`` (run again under the other rounding regime: those whose
assertions rest on IPOPT's solves) are in compute files that solve."""
import pathlib
import re

import pytest

pytestmark = pytest.mark.compute

TESTS = pathlib.Path(__file__).parent
MARK = re.compile(r"^pytestmark = (pytest\.mark\.compute|\[pytest\.mark\.compute, pytest\.mark\.solver\])$", re.M)
SOLVER_MARK = re.compile(r"^(pytestmark = \[pytest\.mark\.compute, pytest\.mark\.solver\]|@pytest\.mark\.solver)$", re.M)
STARTS_A_NODE = re.compile(r"RosGraph\(|AnalysisGraph\(|rclpy\.init\(|\"-m\", \"pitch_\w+\.node\.|scripts\" / \"main")


def compute_files() -> list[pathlib.Path]:
    return sorted(p for p in TESTS.glob("test_*.py") if MARK.search(p.read_text()))


def test_the_shared_pass_holds_files_and_none_of_them_starts_a_node():
    files = compute_files()
    assert len(files) >= 10
    assert [p.name for p in files if STARTS_A_NODE.search(p.read_text())] == []


def test_the_node_tests_are_in_the_pass_alone():
    alone = [p for p in TESTS.glob("test_*.py") if p not in compute_files()]
    assert any(STARTS_A_NODE.search(p.read_text()) for p in alone)
    assert (TESTS / "test_recording.py") in alone and (TESTS / "test_main_job_interrupt.py") in alone


def test_the_solver_files_are_compute_files_that_solve_and_the_pipelines_are_among_them():
    solver = {p.name for p in TESTS.glob("test_*.py") if SOLVER_MARK.search(p.read_text())}
    assert {"test_support.py", "test_transcription.py", "test_deviation_budget.py"} <= solver
    assert solver <= {p.name for p in compute_files()}
    assert all(re.search(r"solve(_case)?\(|\.solve\(", (TESTS / name).read_text()) for name in solver)
