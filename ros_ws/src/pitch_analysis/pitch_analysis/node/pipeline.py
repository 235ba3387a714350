"""The main job, embedded: the three nodes in one process, cases solved end to end.

    python -m pitch_analysis.node.pipeline [--case 1 [2 3]] [--mesh 50] ...   (./scripts/main)

Starts ``pitch_model``, ``pitch_optimizer`` and ``pitch_analysis`` (real rclpy nodes over DDS)
in one executor, calls ``/solve_case`` as any client would, shows the IPOPT iterations, waits
for the analysis on ``/pitch/ucl_load`` and prints the run directory and the headline numbers.
Several cases are solved in turn (step 1 once: the optimizer node reuses it) and then compared
on one figure set, ``<output root>/<first run id>-study/figures``.
ROS traffic stays on this machine (discovery LOCALHOST) unless ROS_AUTOMATIC_DISCOVERY_RANGE
says otherwise: athlete data does not reach a team network by accident.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import sys


def main(args=None):
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    import rclpy
    from rclpy.executors import MultiThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    from pitch_analysis.node.analysis_node import PitchAnalysisNode
    from pitch_model.node.model_node import PitchModelNode
    from pitch_model.node.spin import spin_in_background
    from pitch_optimizer.node.optimizer_node import PitchOptimizerNode
    from pitch_optimizer.node.solve_client import add_request_arguments, report, request_of, solve

    parser = argparse.ArgumentParser(prog="pipeline", description=__doc__.splitlines()[0])
    add_request_arguments(parser, several_cases=True)
    parser.add_argument("--output-root", default="", help="run directories (default: $PITCH_OUTPUT_ROOT or runs/)")
    parser.add_argument("--rerun-url", default="", help="also stream to a running Rerun viewer at this gRPC URL")
    options = parser.parse_args(args)
    rclpy.init()
    root = [Parameter("output_root", value=options.output_root)]
    nodes = [PitchModelNode(), PitchOptimizerNode(parameter_overrides=root),
             PitchAnalysisNode(parameter_overrides=[*root, Parameter("rerun_url", value=options.rerun_url)])]
    client = Node("pitch_main")
    executor = MultiThreadedExecutor(num_threads=8)  # a solve, an analysis waiting on model queries, the queries
    for node in [*nodes, client]:
        executor.add_node(node)
    spin_in_background(executor)
    code = 1
    try:
        outputs, failed = [], 0
        for case in options.case:
            response, ucl = solve(client, request_of(options, case), analysis_timeout=300.0)
            print(report(response, ucl), flush=True)
            failed += not (response.success and ucl is not None and ucl.valid)
            if ucl is not None and ucl.output_directory:
                outputs.append(ucl.output_directory)
        if len(outputs) > 1:
            print_study(outputs, nodes[0].model, nodes[0].muscles)
        code = 1 if failed else 0
    except KeyboardInterrupt:
        code = 130
    finally:
        executor.shutdown()
        for node in [*nodes, client]:
            node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(code)


def print_study(directories, model, muscles) -> None:
    """The runs on one figure set, next to the first run."""
    from pitch_analysis.core.figures import write_figures
    from pitch_analysis.core.study import load_study

    first = pathlib.Path(directories[0])
    study = first.with_name(first.name + "-study")
    for path in write_figures(study, load_study(directories, model, muscles)):
        print(f"  study figure      {path}")


if __name__ == "__main__":
    main()
