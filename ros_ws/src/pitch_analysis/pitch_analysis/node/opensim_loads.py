"""Command ``opensim_loads``: the elbow loads of an OpenSim Moco solution of the exported pitcher
(pitch_analysis.core.opensim_solution), analysed like a predicted pitch.

    opensim_loads FILE.sto --height M --mass KG [--output-root DIR] [--publish]

FILE: a ``MocoSolution``/``MocoTrajectory`` ``.sto`` of the model ``export_opensim`` wrote for
this pitcher (``--height``, ``--mass``: the export's). The record's UCL load is Eq. (2) with T
the shoulder_rotation_r reserve's torque of the file's control and F_JC with the muscle forces of
the file's activations (rigid tendons); a solution without muscle columns gives F_JC without
muscle forces, and the outputs say the record has none. Without ``--publish`` it writes a run
directory as a predicted run has: ``solution.npz`` (the record), then the analysis's outputs
(run_outputs.write_run); with it, the record goes to ``/pitch/trajectory`` for a running analysis
node, after the model node's pitcher has been checked. Prints the headline and the real-pitch
measures; exit 0, 1 (not analysed), 2 (bad input).
"""
from __future__ import annotations

import argparse
import pathlib
import sys

from pitch_analysis.core.analysis import analyse_in_process
from pitch_analysis.core.opensim_solution import read_solution
from pitch_analysis.core.run_outputs import write_run
from pitch_analysis.node.measured_loads import _positive, add_publish_options, measure_lines, publish
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.share import default_output_root
from pitch_optimizer.core.results import save_solution


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="opensim_loads", description="The elbow loads of an OpenSim Moco solution of "
                                     "the exported pitcher, analysed like a predicted pitch.")
    parser.add_argument("file", help="a MocoSolution or MocoTrajectory .sto of the exported pitcher")
    parser.add_argument("--height", type=_positive("height"), default=None,
                        help="the exported pitcher's height, m (default: the data file's)")
    parser.add_argument("--mass", type=_positive("mass"), default=None,
                        help="the exported pitcher's body mass without the ball, kg (default: the data file's)")
    parser.add_argument("--output-root", default="", help="run directories (default: $PITCH_OUTPUT_ROOT, else runs/)")
    add_publish_options(parser)
    return parser


def headline(source: str, trajectory, analysis, model, outputs: str) -> str:
    """The lines a user reads before the measures."""
    varus = analysis.measures["elbow_varus_moment"]
    muscles = ("forces of the file's activations (rigid tendons)" if trajectory.has_muscle_forces
               else "none in the file: F_JC without muscle forces")
    return "\n".join([
        f"OpenSim solution {source}: {model.pitcher.height:g} m, {model.pitcher.body_mass:g} kg; "
        f"{trajectory.n_samples} samples over {trajectory.time[-1]:.3f} s; {trajectory.solver_status}",
        f"  {analysis.headline()}",
        f"  {'peak elbow varus moment':<26}{varus.value:.1f} N m ({varus.also['%BW x BH']:.2f} %BW x BH)",
        f"  {'muscles':<26}{muscles}",
        f"  {'outputs':<26}{outputs}",
    ])


def main(args=None) -> int:
    argv = list(sys.argv if args is None else args)
    from rclpy.utilities import remove_ros_args
    options = _parser().parse_args(remove_ros_args(argv)[1:])
    try:
        model = PitcherModel.build(options.height, options.mass)
        muscles = MuscleSet.build(model)
        request = {"opensim_solution": options.file, "height": model.pitcher.height, "body_mass": model.pitcher.body_mass}
        trajectory = read_solution(options.file, model, muscles, request=request)
    except (ValueError, OSError) as error:
        print(f"opensim_loads: error: {error}", file=sys.stderr)
        return 2
    analysis = analyse_in_process(trajectory, model, muscles)
    if options.publish:
        outputs = f"published as {trajectory.run_id} on /pitch/trajectory"
    else:
        root = pathlib.Path(options.output_root or default_output_root())
        save_solution(root / trajectory.run_id, trajectory)
        outputs = str(write_run(root, trajectory, analysis, model).directory)
    print(headline(options.file, trajectory, analysis, model, outputs), flush=True)
    print(measure_lines(analysis), flush=True)
    return publish(trajectory, model, options, argv, "pitch_opensim_loads") if options.publish else 0


if __name__ == "__main__":
    sys.exit(main())
