"""The main job: the three nodes as processes, cases solved end to end, as a launch file would.

    python scripts/main_job.py [--case 1 [2 3]] [--mesh 50] [--height 1.85 --mass 90] ...   (./scripts/main)
    python scripts/main_job.py --reference session.csv --pitch-id 1623_3   (a measured pitch tracked in step 1)
    python scripts/main_job.py --case 1 3 --budget 2 5 10 20   (each case within each deviation budget, deg)

Starts ``pitch_model`` (with the pitcher of ``--height``/``--mass``), ``pitch_optimizer`` and
``pitch_analysis`` as separate processes, runs the ``solve`` client once per case (its
progress display and report, the run directory and the headline numbers), then, for several
cases, the study figures ``<first run>-study/figures`` (``python -m pitch_analysis.core.study``),
and stops the nodes. It imports no node code: the graph is what any client sees over DDS.
Exit code: 0 every case converged and analysed, 1 otherwise, 130 on Ctrl-C (the optimizer
stops IPOPT at its next iteration and keeps the solution, marked not converged).
ROS traffic stays on this machine (discovery LOCALHOST) unless ROS_AUTOMATIC_DISCOVERY_RANGE
says otherwise: athlete data does not reach a team network by accident.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import signal
import sys
import tempfile
import time

from pitch_optimizer.core.request_options import add_pitcher_arguments, add_request_arguments, request_argv

from child_processes import Child, stop

START_TIMEOUT = 300.0     # s for /solve_case to appear (the nodes' start on a busy machine)
ANALYSIS_TIMEOUT = 300.0  # s for a run's analysis after its solve
STOP_GRACE = 10.0         # s between SIGINT and SIGKILL when the job stops its processes


class NodeExited(RuntimeError):
    """A node process ended while the job still needed it."""


class Stopped(KeyboardInterrupt):
    """SIGTERM or SIGHUP: stop as on Ctrl-C."""


def _module(name: str, *args: str) -> list[str]:
    return [sys.executable, "-m", name, *args]


def _ros_parameters(**values) -> list[str]:
    """``--ros-args -p name:=value`` for the values given (None and "" are left to the node)."""
    given = {k: v for k, v in values.items() if v not in (None, "")}
    argv = [arg for k, v in given.items() for arg in ("-p", f"{k}:={json.dumps(v)}")]
    return ["--ros-args", *argv] if argv else []


def node_commands(options: argparse.Namespace) -> dict[str, list[str]]:
    """node name -> command line, with the job's options as the nodes' parameters."""
    root = str(pathlib.Path(options.output_root).resolve()) if options.output_root else ""
    reference = str(pathlib.Path(options.reference).expanduser().resolve()) if options.reference else ""
    return {
        "pitch_model": _module("pitch_model.node.model_node", *_ros_parameters(height=options.height, body_mass=options.mass)),
        # The job is the operator of its optimizer: --reference is its launch parameter (any path),
        # not a request's reference_file (confined to the reference roots: docs/security.md).
        "pitch_optimizer": _module("pitch_optimizer.node.optimizer_node", *_ros_parameters(output_root=root, reference_file=reference)),
        "pitch_analysis": _module("pitch_analysis.node.analysis_node", *_ros_parameters(output_root=root, rerun_url=options.rerun_url)),
    }


def _wait(child: Child, nodes: list[Child]) -> int:
    """``child``'s exit code; raises :class:`NodeExited` if a node ends first."""
    while (code := child.poll()) is None:
        for node in nodes:
            if node.poll() is not None:
                raise NodeExited(f"{node.name} exited with code {node.poll()} while {child.name} ran")
        time.sleep(0.1)
    return code


def solve_case(options: argparse.Namespace, case: int, budget: float, nodes: list[Child], children: list[Child]) -> dict:
    """Run the solve client for ``case`` at deviation ``budget`` (deg; 0: none); return its
    result (see solve_client.write_result)."""
    with tempfile.TemporaryDirectory(prefix="pitch-main-") as scratch:
        result_file = pathlib.Path(scratch) / "result.json"
        argv = [*request_argv(options, case, budget), "--service-timeout", str(START_TIMEOUT),
                "--analysis-timeout", str(ANALYSIS_TIMEOUT), "--require-analysis", "--result-file", str(result_file)]
        for flag, value in (("--height", options.height), ("--mass", options.mass)):
            if value is not None:
                argv += [flag, str(value)]
        client = Child(f"solve (case {case}{f', budget {budget:g} deg' if budget else ''})", _module("pitch_optimizer.node.solve_client", *argv))
        children.append(client)
        code = _wait(client, nodes)
        if code == 130:
            raise KeyboardInterrupt
        result = json.loads(result_file.read_text()) if result_file.exists() else {"success": False, "analysis": None}
        return {**result, "ok": code == 0}


def run_study(directories: list[str], nodes: list[Child], children: list[Child]) -> bool:
    """The runs on one figure set, next to the first run; True if it was written."""
    first = pathlib.Path(directories[0])
    argv = [*directories, "--output", str(first.with_name(first.name + "-study"))]
    study = Child("study", _module("pitch_analysis.core.study", *argv))
    children.append(study)
    return _wait(study, nodes) == 0


def parse(args=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="main", description=__doc__.splitlines()[0])
    add_request_arguments(parser, several_cases=True)
    add_pitcher_arguments(parser, "choose")
    parser.add_argument("--output-root", default="", help="run directories (default: $PITCH_OUTPUT_ROOT or runs/)")
    parser.add_argument("--rerun-url", default="", help="also stream to a running Rerun viewer at this gRPC URL")
    return parser.parse_args(args)


def main(args=None):
    options = parse(args)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")   # inherited by every child

    def on_signal(number, _frame):
        raise Stopped(signal.Signals(number).name)

    for number in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(number, on_signal)
    nodes: list[Child] = []
    children: list[Child] = []
    code = 1
    try:
        for name, argv in node_commands(options).items():
            nodes.append(Child(name, argv))
        children.extend(nodes)
        outputs, failed = [], 0
        for case in options.case:
            for budget in options.budget:
                result = solve_case(options, case, budget, nodes, children)
                failed += not result["ok"]
                if result["analysis"] and result["analysis"]["output_directory"]:
                    outputs.append(result["analysis"]["output_directory"])
        if len(outputs) > 1 and not run_study(outputs, nodes, children):
            failed += 1
        code = 1 if failed else 0
    except KeyboardInterrupt:
        code = 130
    except NodeExited as error:
        print(f"main: {error}", file=sys.stderr)
    finally:
        for number in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(number, signal.SIG_IGN)   # a second signal must not cut the clean-up short
        stop(children, STOP_GRACE)
    sys.exit(code)


if __name__ == "__main__":
    main()
