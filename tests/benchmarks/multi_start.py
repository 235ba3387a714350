"""Benchmark of the solution's robustness: one case solved from several initial guesses, and the
spread of what it predicts (the problem has local optima: docs/results.md, Local optima).

Run: `source scripts/setup_env.sh && python tests/benchmarks/multi_start.py [--case 1]
[--mesh 50] [--durations 0.6 0.7 0.8] [--output DIR]`. Each start tracks the default reference
pitch stretched to one duration (s, peak knee height to release; its events keep their
fractions), then solves the predictive problem from it, as the pipeline does. Prints, per start,
the solver's figures and the predicted pitch's (duration, peak UCL load, peak elbow compression,
arm slot), then the spread over the converged starts; writes every start's solution.npz and
the study figures (all starts on one set) under ``--output``.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import tempfile

import yaml

from pitch_analysis.core.figures import write_figures
from pitch_analysis.core.study import load_study
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_optimizer.core.cases import resolve
from pitch_optimizer.core.pipeline import solve_case
from pitch_optimizer.core.reference import default_reference
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_optimizer.core.results import case_yaml, save_solution, trajectory_record


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--case", type=int, default=1)
    parser.add_argument("--mesh", type=int, default=50)
    parser.add_argument("--durations", type=float, nargs="+", default=[0.6, 0.7, 0.8])
    parser.add_argument("--max-wall-time", type=float, default=1800.0)
    parser.add_argument("--output", default=None, help="directory for the starts (default: a new temporary one)")
    args = parser.parse_args(argv)
    output = pathlib.Path(args.output or tempfile.mkdtemp(prefix="multi-start-"))
    model = PitcherModel.build()
    muscles = MuscleSet.build(model)
    limits = {"mesh_intervals": args.mesh, "max_iterations": 3000, "max_wall_time": args.max_wall_time}
    spec = resolve(args.case, {}, limits)
    print(f"Case {args.case} ({spec.target_ball_speed} m/s), {args.mesh} intervals, starts from references of "
          f"{args.durations} s; runs in {output}", flush=True)
    directories = []
    for duration in args.durations:
        result = solve_case(model, muscles, spec, default_reference(model, duration))
        request = yaml.safe_dump({"case_id": args.case, "mesh_intervals": args.mesh, "reference_duration": duration})
        name = f"start-{duration:g}s"
        record = trajectory_record(model, muscles, result, name, request, case_yaml(spec, f"published-kinematics fastball, {duration:g} s"),
                                   PitcherIdentity.of(model))
        directory = save_solution(output / name, record)
        directories.append(directory)
        print(f"start {duration:g} s: {result.status:<26} {result.tracking.iterations:4d} + "
              f"{result.predictive.iterations if result.predictive else 0:4d} iterations, {result.wall_time:6.1f} s, "
              f"objective {result.solution['objective']:.3e}", flush=True)
    analyses = load_study(directories, model, muscles)
    converged = []
    for directory, a in zip(directories, analyses.values()):
        mark = "" if a.converged else "  NOT CONVERGED (not counted)"
        print(f"{directory.name}: duration {a.time[-1] - a.time[0]:.3f} s, peak UCL load {a.peak_ucl_load:6.1f} N m at "
              f"{a.peak_ucl_progress:3.0f} %, peak F_JC {a.peak_joint_compression:6.0f} N, arm slot {a.arm_slot_release:6.1f} deg{mark}")
        if a.converged:
            converged.append(a)
    if len(converged) > 1:
        loads = [a.peak_ucl_load for a in converged]
        durations = [a.time[-1] - a.time[0] for a in converged]
        print(f"spread over {len(converged)} converged starts: peak UCL load {min(loads):.1f} to {max(loads):.1f} N m "
              f"(max/min {max(loads) / min(loads):.2f}), duration {min(durations):.3f} to {max(durations):.3f} s")
    for path in write_figures(output, analyses):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
