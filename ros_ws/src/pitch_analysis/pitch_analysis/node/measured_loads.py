"""Command ``measured_loads``: the elbow loads of a measured pitch, by inverse dynamics of its
joint angles (pitch_analysis.core.measured_loads), analysed like a predicted pitch.

    measured_loads FILE [--pitch-id ID] --height M --mass KG [--cutoff HZ | --no-filter]
                   [--rate HZ] [--output-root DIR] [--sensitivity] [--publish]
    measured_loads --default-reference ...    the built-in published-kinematics fastball

FILE: any file pitch_optimizer's ``motion_files.load_reference`` reads: .mot, .sto or .csv of
Appendix A coordinates, or a Visual3D-style measured-pitch table (pitch_optimizer.core.measured_pitch;
``--pitch-id`` chooses its pitch; its samples up to the filter's padding past release are kept,
so the filter sees real samples there). Without ``--publish`` it analyses in-process and writes a
run directory (run_outputs.write_run: summary.json, report.md, figures, MCAP, Rerun); with it,
the record goes to ``/pitch/trajectory`` (reliable, transient local) for a running analysis
node, which writes the run directory, after the model node's pitcher has been checked against
``--height``/``--mass``. Prints the headline loads; exit 0, 1 (not analysed), 2 (bad input).
"""
from __future__ import annotations

import argparse
import math
import sys
import threading
import time

from pitch_analysis.core.analysis import analyse_in_process
from pitch_analysis.core.measured_loads import (ProcessingSettings, cutoff_sensitivity, measured_trajectory, peak_loads,
                                                process)
from pitch_analysis.core.published_ranges import IN_BAND, NO_SOURCE, NOT_COMPUTED, band_count
from pitch_analysis.core.run_outputs import write_run
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.share import default_output_root
from pitch_optimizer.core.motion_files import load_reference
from pitch_optimizer.core.reference import default_reference


def _positive(what: str):
    def parse(text: str) -> float:
        value = float(text)
        if not (math.isfinite(value) and value > 0.0):
            raise argparse.ArgumentTypeError(f"{what} must be positive, got {text}")
        return value
    return parse


def _parser(settings: ProcessingSettings) -> argparse.ArgumentParser:
    def hz(values):
        return ", ".join(f"{c:g}" for c in values)

    parser = argparse.ArgumentParser(prog="measured_loads", description="The elbow loads of a measured pitch, by inverse "
                                     "dynamics of its joint angles, analysed like a predicted pitch.")
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("file", nargs="?", help="measured pitch: .mot/.sto/.csv of coordinates, or a measured-pitch table")
    source.add_argument("--default-reference", action="store_true",
                        help="the built-in published-kinematics fastball (not a real pitch)")
    parser.add_argument("--pitch-id", default="", help="the pitch of a measured-pitch table")
    parser.add_argument("--height", type=_positive("height"), default=None, help="the pitcher's height, m (default: the data file's)")
    parser.add_argument("--mass", type=_positive("mass"), default=None,
                        help="the pitcher's body mass without the ball, kg (default: the data file's)")
    cut = parser.add_mutually_exclusive_group()
    cut.add_argument("--cutoff", type=_positive("cut-off"), default=settings.cutoff,
                     help=f"low-pass cut-off, Hz (default {settings.cutoff:g}; labs use {hz(settings.lab_cutoffs)})")
    cut.add_argument("--no-filter", action="store_true", help="differentiate the coordinates unfiltered")
    parser.add_argument("--rate", type=_positive("rate"), default=settings.rate, help=f"resampling rate, Hz (default {settings.rate:g})")
    parser.add_argument("--output-root", default="", help="run directories (default: $PITCH_OUTPUT_ROOT, else runs/)")
    parser.add_argument("--sensitivity", action="store_true",
                        help=f"also print the peak loads at the cut-offs {hz(settings.sensitivity_cutoffs)} Hz")
    add_publish_options(parser)
    return parser


def add_publish_options(parser: argparse.ArgumentParser) -> None:
    """--publish and its options (read by :func:`publish`)."""
    parser.add_argument("--publish", action="store_true", help="publish on /pitch/trajectory for the analysis node instead")
    parser.add_argument("--model-prefix", default="/pitch_model", help="with --publish: the model node whose pitcher is checked")
    parser.add_argument("--analysis-timeout", type=float, default=60.0, help="with --publish: s to wait for /pitch/ucl_load")


def load_motion(options, model, after_release: float):
    """The measured motion as a ReferenceMotion in the model's coordinates, a measured-pitch
    table's with up to ``after_release`` s of samples past release for the filter; raises ValueError."""
    if options.default_reference:
        return default_reference(model)
    return load_reference(options.file, model, pitch_id=options.pitch_id, after_release=after_release)


def headline(source: str, trajectory, loads, model, outputs: str) -> str:
    """The lines a user reads at the end."""
    beyond = ", beyond Appendix A's peak torque" if loads.max_control > 1.0 else ""
    rows = [
        ("peak elbow varus moment", f"{loads.elbow_varus_moment:.1f} N m ({loads.elbow_varus_moment_bw_height:.2f} %BW x BH)"),
        ("peak shoulder IR moment", f"{loads.shoulder_internal_rotation_moment:.1f} N m "
                                    f"({loads.shoulder_internal_rotation_moment_bw_height:.2f} %BW x BH)"),
        ("peak UCL load (Eq. 2)", f"{loads.peak_ucl_load:.1f} N m at {loads.peak_ucl_progress:.0f} % (T = the net IR moment)"),
        ("F_JC", f"peak compression {loads.peak_joint_compression:.0f} N, peak distraction {loads.peak_joint_distraction:.0f} N"),
        ("net moment / peak torque", f"up to {loads.max_control:.2f} ({loads.max_control_coordinate}; trunk and arms{beyond})"),
        ("ground forces", "none (inverse dynamics of the kinematics alone; the arm's loads need none)"),
        ("outputs", outputs),
    ]
    head = (f"measured pitch {source}: {model.pitcher.height:g} m, {model.pitcher.body_mass:g} kg; "
            f"{trajectory.n_samples} samples over {trajectory.time[-1]:.3f} s; {trajectory.solver_status}")
    return "\n".join([head, *(f"  {label:<26}{value}" for label, value in rows)])


def measure_lines(analysis) -> str:
    """The real-pitch measures (docs/analysis.md), one line each, with the verdict against the
    published ranges."""
    lines = []
    for name, m in analysis.measures.items():
        verdict = analysis.verdicts[name]
        said = {IN_BAND: f"in band ({', '.join(verdict.sources_in_band)})", NOT_COMPUTED: m.note or "not computed",
                NO_SOURCE: "no counted source"}.get(verdict.status, "OUTSIDE every counted band")
        lines.append(f"  {name:<38}{m.value:10.4g} {m.unit:<9}{said}")
    count = band_count(analysis.verdicts)
    return "\n".join([f"real-pitch measures: {count.in_band} of {count.total} in a published band", *lines])


def sensitivity_table(rows, lab_cutoffs) -> str:
    """The peak loads per cut-off, and their spread relative to the first lab cut-off's."""
    lines = ["cut-off (Hz)  elbow varus (N m)  shoulder IR (N m)  UCL load (N m)  F_JC compression (N)"]
    lines += [f"{r.cutoff:12g}  {r.elbow_varus_moment:17.1f}  {r.shoulder_internal_rotation_moment:17.1f}  "
              f"{r.peak_ucl_load:14.1f}  {r.peak_joint_compression:20.0f}" for r in rows]
    base = next((r for r in rows if r.cutoff == lab_cutoffs[0]), rows[0])
    for name, label in (("elbow_varus_moment", "elbow varus"), ("shoulder_internal_rotation_moment", "shoulder IR")):
        values = [getattr(r, name) for r in rows]
        lines.append(f"{label}: {min(values):.1f} to {max(values):.1f} N m, spread "
                     f"{100.0 * (max(values) - min(values)) / getattr(base, name):.1f} % of the {base.cutoff:g} Hz value")
    return "\n".join(lines)


def publish(trajectory, model, options, argv, node_name: str = "pitch_measured_loads") -> int:
    """Publish ``trajectory`` for a running analysis node after checking the model node's pitcher
    (from node ``node_name``, with the options of :func:`add_publish_options`); print the analysis
    node's answer. Returns the exit code."""
    from pitch_interfaces.msg import PitchTrajectory, UclLoad
    from pitch_interfaces.srv import GetModel
    from pitch_model.core.pitcher_identity import PitcherIdentity
    from pitch_model.node.ros_common import LATCHED, ServiceCallError, call, client_node, set_fields

    results, arrived = {}, threading.Condition()

    def on_result(msg):
        with arrived:
            results[msg.run_id] = msg
            arrived.notify_all()

    with client_node(node_name, argv) as node:
        try:
            description = call(node, GetModel, f"{options.model_prefix}/get_model", GetModel.Request(), options.analysis_timeout)
        except ServiceCallError as error:
            print(f"not published: {error} (is the pitch_model node running?)", file=sys.stderr)
            return 1
        theirs = PitcherIdentity.from_fields(description)
        if not trajectory.pitcher.same_as(theirs):
            print(f"not published: the model node's pitcher ({theirs}) is not this pitch's ({trajectory.pitcher}); start it with "
                  f"--ros-args -p height:={model.pitcher.height:g} -p body_mass:={model.pitcher.body_mass:g}", file=sys.stderr)
            return 1
        node.create_subscription(UclLoad, "/pitch/ucl_load", on_result, LATCHED)
        publisher = node.create_publisher(PitchTrajectory, "/pitch/trajectory", LATCHED)
        publisher.publish(set_fields(PitchTrajectory(), trajectory.message_fields(time.time_ns())))
        with arrived:
            arrived.wait_for(lambda: trajectory.run_id in results, options.analysis_timeout)
        result = results.get(trajectory.run_id)
    if result is None:
        print(f"published {trajectory.run_id}; no analysis within {options.analysis_timeout:g} s "
              "(is the pitch_analysis node running?)", file=sys.stderr)
        return 1
    print(f"analysis node: {result.message}\n  outputs {result.output_directory or '(not written)'}")
    return 0 if result.valid else 1


def main(args=None) -> int:
    argv = list(sys.argv if args is None else args)
    settings = ProcessingSettings.load()
    from rclpy.utilities import remove_ros_args
    options = _parser(settings).parse_args(remove_ros_args(argv)[1:])
    cutoff = None if options.no_filter else options.cutoff
    try:
        model = PitcherModel.build(options.height, options.mass)
        muscles = MuscleSet.build(model)
        motion = load_motion(options, model, settings.padding)
        kinematics = process(motion, model, cutoff, options.rate, settings.padding)
    except (ValueError, OSError) as error:
        print(f"measured_loads: error: {error}", file=sys.stderr)
        return 2
    source = "default reference (published kinematics, not a real pitch)" if options.default_reference else options.file
    request = {"measured_pitch": source, "pitch_id": options.pitch_id, "height": model.pitcher.height,
               "body_mass": model.pitcher.body_mass, "cutoff": cutoff, "rate": options.rate}
    trajectory = measured_trajectory(model, muscles, kinematics, source=source, request=request)
    analysis = analyse_in_process(trajectory, model, muscles)
    loads = peak_loads(model, trajectory, analysis)
    if options.publish:
        outputs = f"published as {trajectory.run_id} on /pitch/trajectory"
    else:
        outputs = str(write_run(options.output_root or default_output_root(), trajectory, analysis, model).directory)
    print(headline(source, trajectory, loads, model, outputs), flush=True)
    print(measure_lines(analysis), flush=True)
    if options.sensitivity:
        rows = cutoff_sensitivity(model, muscles, motion, settings.sensitivity_cutoffs, options.rate, settings.padding)
        print(sensitivity_table(rows, settings.lab_cutoffs), flush=True)
    return publish(trajectory, model, options, argv) if options.publish else 0


if __name__ == "__main__":
    sys.exit(main())
