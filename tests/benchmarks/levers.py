"""Benchmark: one case solved with a formulation and changed values, judged by the whole table.

Run: `source scripts/setup_env.sh && python tests/benchmarks/levers.py [--case 1] [--mesh 20]
[--formulation well_posed] [--set c_shoulder_rotation=0.001 lead_ground=mound ...]
[--primary-peak-scale 0.5] [--reference-set solver.pelvis_height_sd=0.02 ...] [--output DIR]`.
``--set`` changes a case value (a CaseSpec field or a cases.yaml default) by name; 0 turns off an
entry with ``when:`` that value. ``--reference-set`` changes a value of the default reference's
data file (reference_pitch.yaml) by its dotted path; the changed file is written beside the run.
``--primary-peak-scale`` multiplies the 27 primary actuators' peak torques: Appendix A's are
twice the mean peak torques of the paper's inverse dynamics (Section 2.1), so 0.5 gives those.

Prints the solve (status, iterations, wall time), the 13 real-pitch measures with their verdict
against the published ranges (pitch_analysis data/published_ranges.yaml), and issue 18's other
targets: the pelvis's drop below its height at peak knee height (m, target <= 0.15), the centre
of mass's drop by release (m) and the potential energy it gave (J), how far the rear foot slid
from its anchor by release (m), the arm reserves' peak (% of peak torque, target within 25),
chatter (the largest share of mesh points at which a control's step changes sign by more than
5 % of its range both ways, target 0), the share of the release ball speed gained in the last
interval, the RMS distance of the motion to the reference (deg, joint angles, time normalized) and
the collocation error (pitch_optimizer core.collocation_error: the dynamics residual between mesh
points, as a share of peak torque) and the ball speed that the last interval's controls make when
played forward from the point before release (the record's ``played_ball_speed``).
"""
from __future__ import annotations

import argparse
import dataclasses
import pathlib
import sys
import tempfile

import numpy as np
import pinocchio as pin
import yaml

from pitch_analysis.core.analysis import analyse_in_process
from pitch_analysis.core.published_ranges import band_count
from pitch_model.core.dynamics import forward_kinematics
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_optimizer.core.cases import resolve
from pitch_optimizer.core.collocation_error import record_error
from pitch_optimizer.core.pipeline import solve_case
from pitch_optimizer.core.reference import default_reference, load_spec
from pitch_optimizer.core.reference_motion import TRANSLATIONS
from pitch_optimizer.core.results import case_yaml, save_solution, trajectory_record

CHATTER_STEP = 0.05        # share of a control's range [-1, 1] / 2 that a step must exceed


def with_values(spec, settings):
    """``spec`` with ``name=value`` settings applied to its fields or its cases.yaml constants."""
    fields = {f.name for f in dataclasses.fields(spec)}
    constants = dict(spec.constants)
    for setting in settings:
        name, value = setting.split("=")
        if name in fields:
            spec = dataclasses.replace(spec, **{name: float(value)})
        elif name in constants:
            constants[name] = value if isinstance(constants[name], str) else float(value)
        else:
            raise SystemExit(f"--set {setting}: no case value named {name!r}")
    return dataclasses.replace(spec, constants=constants)


def reference_with(model, settings, data_file: pathlib.Path):
    """The default reference, with ``path.to.key=value`` settings applied to its data file (the
    changed file is written to ``data_file``)."""
    if not settings:
        return default_reference(model)
    spec = load_spec()
    for setting in settings:
        path, value = setting.split("=")
        *parents, key = path.split(".")
        entry = spec
        for parent in parents:
            entry = entry.get(parent) if isinstance(entry, dict) else None
        if not isinstance(entry, dict) or key not in entry:
            raise SystemExit(f"--reference-set {setting}: reference_pitch.yaml has no {path!r}")
        entry[key] = float(value)
    data_file.parent.mkdir(parents=True, exist_ok=True)
    data_file.write_text(yaml.safe_dump(spec, sort_keys=False), encoding="utf-8")
    return default_reference(model, data_file=data_file)


def targets(model, record, reference) -> dict:
    """Issue 18's targets beyond the measures, from the solved record."""
    names = list(model.names)
    frames, _, _ = forward_kinematics(model, model.create_data(), record.q, ["pelvis", "rear_foot"])
    pelvis, rear = frames[:, 0, 2], frames[:, 1]
    reserves = [names.index(c) for c in model.pitcher.reserve_coordinates]
    du = np.diff(record.actuator_controls, axis=0)
    flips = (du[1:] * du[:-1] < 0) & (np.abs(du[1:]) > CHATTER_STEP) & (np.abs(du[:-1]) > CHATTER_STEP)
    t_ref = reference.start + (record.time - record.time[0]) / (record.time[-1] - record.time[0]) * reference.duration
    angles = [i for i, n in enumerate(names) if n not in TRANSLATIONS]
    rms = np.sqrt(np.mean((record.q[:, angles] - reference.at(t_ref)[0][:, angles]) ** 2))
    data = model.pin_model.createData()
    ball = np.linalg.norm(record.ball_velocity, axis=1)
    com = np.array([pin.centerOfMass(model.pin_model, data, qk)[2] for qk in model.to_pin(record.q)])
    return {"pelvis_drop_m": float(pelvis[0] - pelvis.min()),
            "com_drop_m": float(com[0] - com[-1]),
            "fall_energy_j": float(-pin.computeTotalMass(model.pin_model) * model.pin_model.gravity.linear[2]
                                   * (com[0] - com[-1])),
            "rear_foot_slide_m": float(np.linalg.norm(rear[-1, :2] - model.rear_foot_anchor[:2])),
            "arm_reserve_peak_percent": float(100 * np.abs(record.actuator_controls[:, reserves]).max()),
            "chatter_share": float(flips.mean(axis=0).max()),
            "ball_speed_share_last_interval": float((ball[-1] - ball[-2]) / ball[-1]),
            "rms_to_reference_deg": float(np.degrees(rms))}


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--case", type=int, default=1)
    parser.add_argument("--mesh", type=int, default=20)
    parser.add_argument("--formulation", default="well_posed")
    parser.add_argument("--set", nargs="*", default=[], dest="settings", metavar="NAME=VALUE")
    parser.add_argument("--primary-peak-scale", type=float, default=1.0,
                        help="the primary actuators' peak torques times this (0.5: the paper's inverse-dynamics means)")
    parser.add_argument("--reference-set", nargs="*", default=[], metavar="PATH=VALUE",
                        help="a value of reference_pitch.yaml by its dotted path, e.g. solver.pelvis_height_sd=0.02")
    parser.add_argument("--max-wall-time", type=float, default=3600.0)
    parser.add_argument("--output", default=None)
    args = parser.parse_args(argv)
    model = PitcherModel.build()
    primary = [model.names.index(c) for c in model.names if c not in model.pitcher.reserve_coordinates]
    model.peak_torques[primary] *= args.primary_peak_scale
    muscles = MuscleSet.build(model)
    limits = {"mesh_intervals": args.mesh, "max_iterations": 3000, "max_wall_time": args.max_wall_time}
    spec = with_values(resolve(args.case, {"formulation": args.formulation}, limits), args.settings)
    output = pathlib.Path(args.output or tempfile.mkdtemp(prefix="levers-")) / f"case{args.case}-{args.formulation}"
    reference = reference_with(model, args.reference_set, output.with_name(f"{output.name}-reference_pitch.yaml"))
    result = solve_case(model, muscles, spec, reference)
    record = trajectory_record(model, muscles, result, output.name, f"levers: {' '.join(args.settings + args.reference_set)}",
                               case_yaml(spec, "published-kinematics fastball"), PitcherIdentity.of(model))
    save_solution(output, record)
    analysis = analyse_in_process(record, model, muscles)
    steps = f"{result.tracking.iterations} + {result.predictive.iterations if result.predictive else 0}"
    print(f"Case {args.case}, {args.formulation} {' '.join(args.settings + args.reference_set)}, {args.mesh} intervals: {result.status}, "
          f"{steps} iterations, {result.wall_time:.0f} s, objective {result.solution['objective']:.6e}; run in {output}")
    for name, measure in analysis.measures.items():
        print(f"  {name:38s} {measure.value:9.2f} {measure.unit:5s} {analysis.verdicts[name].status}")
    count = band_count(analysis.verdicts)
    print(f"  in the published ranges: {count.in_band} of {count.total}; peak UCL load {analysis.peak_ucl_load:.1f} N m "
          f"at {analysis.peak_ucl_progress:.0f} %")
    for name, value in targets(model, record, reference).items():
        print(f"  {name:38s} {value:9.3f}")
    error = record_error(result.transcription.node, record, model.names)
    print(f"  collocation error: {error.peak:.2f} of peak torque ({error.coordinate}, interval {error.interval + 1} "
          f"of {args.mesh}); {error.release_interval:.2f} in the last interval")
    print(f"  played forward over the last interval, the ball leaves at {record.played_ball_speed:.2f} m/s "
          f"(the solution: {np.linalg.norm(record.ball_velocity[-1]):.2f})")
    return 0 if result.converged else 1


if __name__ == "__main__":
    sys.exit(main())
