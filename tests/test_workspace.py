"""The workspace itself: the repaired ROS wheels and the interface definitions users call."""
import pathlib
import subprocess
import sys

from pitch_interfaces.msg import PitchTrajectory, SolveProgress, UclLoad
from pitch_interfaces.srv import SolveCase

ROOT = pathlib.Path(__file__).resolve().parents[1]
VENV = pathlib.Path(sys.prefix)


def test_ros_wheel_cmake_exports_are_repaired_and_repair_is_idempotent():
    broken = [p for p in VENV.rglob("*.cmake") if "/opt/python/cp311-cp311" in p.read_text(errors="ignore")]
    assert broken == []
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "repair_ros_wheels.py"), str(VENV)],
                         capture_output=True, text=True, check=True)
    assert "repaired 0 CMake export file(s)" in out.stderr


def test_solve_case_request_and_response_carry_the_documented_fields():
    request = SolveCase.Request(case_id=1)
    for field in ("target_ball_speed", "w1_ball_speed", "w2_foot_speed", "w3_valgus", "c_shoulder_rotation",
                  "support_fraction", "mesh_intervals", "max_iterations", "max_wall_time"):
        assert hasattr(request, field)
    response = SolveCase.Response()
    for field in ("success", "message", "solver_status", "achieved_ball_speed", "motion_duration", "objective",
                  "iterations", "wall_time", "run_id", "output_directory"):
        assert hasattr(response, field)
    assert SolveCase.Request.CASE_MIN_VALGUS == 3


def test_pipeline_messages_exist_with_their_key_fields():
    assert hasattr(PitchTrajectory(), "converged") and hasattr(PitchTrajectory(), "joints")
    assert hasattr(UclLoad(), "ucl_load") and hasattr(UclLoad(), "joint_compression")
    assert hasattr(SolveProgress(), "primal_infeasibility")


def test_solve_case_request_carries_the_reference_file():
    assert SolveCase.Request(reference_file="/data/pitch.mot").reference_file == "/data/pitch.mot"


def test_every_launch_file_starts_installed_executables_with_existing_parameter_files():
    """The stock ROS 2 route (ros2 launch): each Node(package=, executable=) of a launch file is an
    installed console script of that package, and its config/<package>.yaml exists."""
    import ast

    launch_files = sorted((ROOT / "ros_ws" / "src").glob("*/launch/*.launch.py"))
    assert launch_files
    install = ROOT / "ros_ws" / "install"
    for path in launch_files:
        calls = [n for n in ast.walk(ast.parse(path.read_text())) if isinstance(n, ast.Call)
                 and getattr(n.func, "id", None) == "Node"]
        assert calls, path
        for call in calls:
            kw = {k.arg: k.value.value for k in call.keywords if isinstance(k.value, ast.Constant)}
            package, executable = kw["package"], kw["executable"]
            assert (install / package / "lib" / package / executable).exists(), (path.name, package, executable)
            assert (ROOT / "ros_ws" / "src" / package / "config" / f"{package}.yaml").exists()
