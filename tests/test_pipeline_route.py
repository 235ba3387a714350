"""The pip route in several terminals: ./scripts/shell gives the environment a node needs; a
node started without it says what to source; the solve client checks the running pitcher;
Rerun's usage analytics are turned off by default."""
import json
import os
import pathlib
import subprocess
import sys

from pitch_interfaces.srv import GetModel
from pitch_model.node.model_node import PitchModelNode

from conftest import RosGraph

ROOT = pathlib.Path(__file__).resolve().parents[1]


def bare_environment() -> dict:
    """A new terminal's environment: no venv, no ROS sourced."""
    keep = ("HOME", "USER", "LANG", "TERM", "ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")
    return {"PATH": "/usr/local/bin:/usr/bin:/bin", **{k: os.environ[k] for k in keep if k in os.environ}}


def test_the_shell_gives_the_message_definitions_the_recording_needs():
    code = ("from pitch_analysis.core.recording import message_definition; "
            "print(message_definition('pitch_interfaces/msg/UclLoad').count('MSG: std_msgs/'))")
    out = subprocess.run([str(ROOT / "scripts" / "shell"), "python", "-c", code], env=bare_environment(),
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert int(out.stdout.split()[-1]) >= 1


def test_a_node_started_without_the_venv_prefix_says_what_to_source():
    listed = [p for p in os.environ["AMENT_PREFIX_PATH"].split(os.pathsep) if os.path.realpath(p) != os.path.realpath(sys.prefix)]
    env = dict(os.environ, AMENT_PREFIX_PATH=os.pathsep.join(listed))
    out = subprocess.run([sys.executable, "-m", "pitch_analysis.node.analysis_node"], env=env,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode != 0
    assert "scripts/shell" in out.stderr and "setup_env.sh" in out.stderr and sys.prefix in out.stderr


def test_the_solve_client_refuses_another_pitcher_than_the_model_nodes_naming_both():
    graph = RosGraph(PitchModelNode)
    try:
        model = graph.call(GetModel, "/pitch_model/get_model", GetModel.Request())
        client = [sys.executable, "-m", "pitch_optimizer.node.solve_client", "--service-timeout"]
        # a new process may take seconds to discover the model node on a loaded machine: the
        # refusal returns as soon as the model answers; the second call waits out its timeout
        other = subprocess.run([*client, "30", "--height", f"{model.height + 0.1:g}", "--mass", f"{model.body_mass:g}"],
                               capture_output=True, text=True, timeout=120)
        assert other.returncode == 1
        assert f"{model.height:g} m, {model.body_mass:g} kg" in other.stderr
        assert f"{model.height + 0.1:g} m, {model.body_mass:g} kg" in other.stderr
        same = subprocess.run([*client, "8", "--height", f"{model.height!r}", "--mass", f"{model.body_mass!r}"],
                              capture_output=True, text=True, timeout=120)
        assert same.returncode == 1 and "/solve_case is not available" in same.stderr   # checked, then no optimizer
    finally:
        graph.close()


def test_rerun_analytics_are_turned_off_unless_kept(tmp_path):
    run = [sys.executable, "-m", "pitch_analysis.core.rerun_analytics"]
    env = dict(os.environ, XDG_CONFIG_HOME=str(tmp_path / "off"), XDG_DATA_HOME=str(tmp_path / "data"))
    env.pop("PITCH_RERUN_ANALYTICS", None)
    subprocess.run(run, env=env, check=True, timeout=120)
    assert json.loads((tmp_path / "off" / "rerun" / "analytics.json").read_text())["analytics_enabled"] is False
    kept = dict(env, XDG_CONFIG_HOME=str(tmp_path / "kept"), PITCH_RERUN_ANALYTICS="1")
    subprocess.run(run, env=kept, check=True, timeout=120)
    assert not (tmp_path / "kept").exists()


def test_no_node_module_imports_another_packages_node_modules_but_the_shared_ros_helpers():
    import ast

    for path in sorted((ROOT / "ros_ws" / "src").glob("*/*/node/*.py")):
        own = path.parents[1].name
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module] if isinstance(node, ast.ImportFrom) and node.module else [])
            for name in names:
                package, _, rest = name.partition(".")
                if package.startswith("pitch_") and package != own and rest.startswith("node"):
                    assert name == "pitch_model.node.ros_common", f"{path.relative_to(ROOT)} imports {name}"


def test_the_main_job_loads_no_node_code_and_passes_its_options_as_node_parameters(tmp_path):
    code = "import sys, main_job; print(sorted(m for m in sys.modules if m.startswith('pitch_') and '.node' in m))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60,
                         cwd=ROOT / "scripts")
    assert out.stdout.strip() == "[]"
    sys.path.insert(0, str(ROOT / "scripts"))
    from main_job import node_commands, parse

    commands = node_commands(parse(["--height", "1.8", "--mass", "90", "--output-root", str(tmp_path), "--rerun-url", "rerun+http://h:9876/proxy",
                                    "--reference", str(tmp_path / "session.csv")]))
    model = commands["pitch_model"]
    assert model[model.index("--ros-args"):] == ["--ros-args", "-p", "height:=1.8", "-p", "body_mass:=90.0"]
    assert f'output_root:={json.dumps(str(tmp_path))}' in commands["pitch_optimizer"]
    assert 'rerun_url:="rerun+http://h:9876/proxy"' in commands["pitch_analysis"]
    assert f'reference_file:={json.dumps(str(tmp_path / "session.csv"))}' in commands["pitch_optimizer"]   # the operator's: any path
    assert "--ros-args" not in node_commands(parse([]))["pitch_model"]   # no option: the node's own parameters


def test_the_reference_option_fills_the_request_with_an_absolute_path(tmp_path, monkeypatch):
    import argparse

    from pitch_optimizer.core.request_options import add_pitcher_arguments, add_request_arguments
    from pitch_optimizer.node.solve_client import request_of

    parser = argparse.ArgumentParser()
    add_request_arguments(parser)
    add_pitcher_arguments(parser, "check")
    monkeypatch.chdir(tmp_path)
    request = request_of(parser.parse_args(["--case", "2", "--reference", "team/pitch.mot"]))
    assert (request.case_id, request.reference_file) == (2, str(tmp_path / "team" / "pitch.mot"))
    assert request_of(parser.parse_args([])).reference_file == ""
