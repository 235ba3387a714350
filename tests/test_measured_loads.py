"""The elbow loads of a measured pitch (pitch_analysis.core.measured_loads and the measured_loads
command): on motions our model generates, the loads equal the inverse dynamics of the exact
kinematics; their sensitivity to the filter's cut-off; bad input; the analysis node's path."""
import argparse
import json
import re
import subprocess
import sys
import threading
import warnings

import numpy as np
import pytest

from conftest import AnalysisGraph, analysis_node
from pitch_analysis.core.analysis import analyse_in_process
from pitch_analysis.core.measured_loads import (MEASURED_STATUS, ProcessingSettings, contact_free_coordinates, cutoff_sensitivity, measured_trajectory,
                                                peak_loads, process)
from pitch_analysis.node.measured_loads import load_motion, main, sensitivity_table
from pitch_interfaces.msg import PitchTrajectory
from pitch_interfaces.srv import InverseDynamics
from pitch_model.core.dynamics import inverse_dynamics
from pitch_model.core.elbow import articulation_moment_arm, elbow_loads
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.trajectory import Trajectory
from pitch_model.node.model_node import PitchModelNode
from pitch_model.node.ros_common import LATCHED, as_float64
from pitch_optimizer.core.measured_pitch import write_visual3d_table
from pitch_optimizer.core.motion_files import load_reference, write_mot
from pitch_optimizer.core.reference import default_reference
from pitch_optimizer.core.reference_motion import ReferenceMotion

SETTINGS = ProcessingSettings.load()
COMMAND = [sys.executable, "-m", "pitch_analysis.node.measured_loads"]


@pytest.fixture(scope="module")
def muscles(pitcher):
    return MuscleSet.build(pitcher)


@pytest.fixture(scope="module")
def reference(pitcher):
    return default_reference(pitcher)


def exact_loads(model, muscles, q, v, a):
    """The model's inverse dynamics of exact kinematics: generalized forces, and Eq. (2)'s terms with
    no muscles (T the net shoulder-rotation moment, F_JC, M_Art, M_UCL) and the net varus moment."""
    tau, _ = inverse_dynamics(model, model.create_data(), q, v, a)
    elbow = elbow_loads(model, muscles, model.create_data(), q, v, a, np.zeros((q.shape[0], len(muscles.names))))
    torque = tau[:, model.names.index("shoulder_rotation_r")]
    articulation = elbow.joint_compression * articulation_moment_arm(model)
    return {"generalized_forces": tau, "shoulder_rotation_torque": torque, "joint_compression": elbow.joint_compression,
            "articulation_moment": articulation, "ucl_moment": torque - articulation, "varus": elbow.valgus_moment}


def command_loads(model, muscles, trajectory):
    analysis = analyse_in_process(trajectory, model, muscles)
    elbow = elbow_loads(model, muscles, model.create_data(), trajectory.q, trajectory.v, trajectory.a,
                        np.zeros((trajectory.n_samples, len(muscles.names))))
    return {"generalized_forces": trajectory.effort, **{name: getattr(analysis, name) for name in (
        "shoulder_rotation_torque", "joint_compression", "articulation_moment", "ucl_moment")}, "varus": elbow.valgus_moment}


def relative_error(got, expected, keep=slice(None)):
    """max |got - expected| over the kept samples, per column, over the column's peak |expected|."""
    got, expected = np.atleast_2d(np.asarray(got).T).T, np.atleast_2d(np.asarray(expected).T).T
    return np.max(np.abs(got - expected)[keep], axis=0) / np.maximum(np.max(np.abs(expected), axis=0), 1e-12)


@pytest.mark.parametrize("cutoff", [None, 13.4])
def test_a_band_limited_motion_gives_the_inverse_dynamics_of_its_exact_kinematics(pitcher, muscles, cutoff):
    # Every coordinate a sinusoid of 0.5-2 Hz, recorded 0.2 s beyond both events as a lab records
    # past release; the filter keeps a share 1 / (1 + (f / cut-off)^4) of frequency f.
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 1001)
    w = 2 * np.pi * rng.uniform(0.5, 2.0, pitcher.nq)
    phase, amplitude = rng.uniform(0, 2 * np.pi, pitcher.nq), 0.12 * (pitcher.upper - pitcher.lower)
    arg = w * t[:, None] + phase
    q, v, a = pitcher.initial_pose + amplitude * np.sin(arg), amplitude * w * np.cos(arg), -amplitude * w**2 * np.sin(arg)
    motion = ReferenceMotion(pitcher.names, t, q, events={"mkh": 0.2, "br": 0.8})
    tr = measured_trajectory(pitcher, muscles, process(motion, pitcher, cutoff, 1000.0, SETTINGS.padding))
    window = slice(200, 801)
    assert tr.time[0] == 0.0 and tr.time[-1] == pytest.approx(0.6) and tr.n_samples == 601
    # Central differences: (w h)^2 / 12 = 1.3e-5 at 2 Hz and 1 kHz; the filter: (2 / 13.4)^4 = 5e-4.
    bound = 1e-4 if cutoff is None else 4 * (w.max() / (2 * np.pi) / cutoff) ** 4
    expected = exact_loads(pitcher, muscles, q[window], v[window], a[window])
    for name, values in command_loads(pitcher, muscles, tr).items():
        assert relative_error(values, expected[name]).max() < bound, name
    assert tr.converged and tr.solver_status == MEASURED_STATUS
    assert not np.any(tr.muscle_forces) and not np.any(tr.activations) and not np.any(tr.contact_forces)
    assert not tr.has_muscle_forces and not tr.has_ground_forces
    np.testing.assert_allclose(tr.actuator_controls * pitcher.peak_torques, tr.effort, rtol=1e-12)


def test_the_default_reference_densely_sampled_and_unfiltered_gives_its_inverse_dynamics(pitcher, muscles, reference, tmp_path):
    # Written to a .mot file at 4 kHz and read back as the command reads it. The reference is C2 with
    # jumps of jerk at its 18 knots, where central differences converge only as h: within 2.5
    # samples of a knot the generalized forces differ by up to 4 %; elsewhere and at the peaks, far less.
    rate = 4000.0
    t = np.linspace(reference.start, reference.end, int(round(reference.duration * rate)) + 1)
    q, v, a = reference.at(t)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # nothing is clipped or filled; the reader may still note it
        motion = load_reference(write_mot(tmp_path / "reference.mot", ReferenceMotion(reference.names, t, q)), pitcher)
    tr = measured_trajectory(pitcher, muscles, process(motion, pitcher, None, rate, SETTINGS.padding))
    got, expected = command_loads(pitcher, muscles, tr), exact_loads(pitcher, muscles, q, v, a)
    away = np.all(np.abs(t[:, None] - reference.time[None, :]) > 2.5 / rate, axis=1)
    free = [pitcher.names.index(c) for c in contact_free_coordinates(pitcher)]
    assert relative_error(got["generalized_forces"][:, free], expected["generalized_forces"][:, free], away).max() < 5e-3
    for name in ("shoulder_rotation_torque", "joint_compression", "ucl_moment", "varus"):
        assert relative_error(got[name], expected[name], away).max() < 3e-3, name
        assert np.max(got[name]) == pytest.approx(np.max(expected[name]), rel=2e-3), name


def test_the_peak_loads_move_less_than_the_pitchers_spread_across_the_labs_cut_offs(pitcher, muscles, reference):
    # Bound: one between-pitcher SD of the collegiate fastball's peak elbow moment, 16.9 / 79.2 N m
    # = 21 % (Solomito et al. 2013, shared/reference/pitching-kinetics.md): the cut-off, anywhere
    # from 10 Hz to the labs' 13.4 (ASMI) and 20 Hz (Driveline), moves the result by less than
    # pitchers differ. A lower cut-off takes more off a peak.
    rows = cutoff_sensitivity(pitcher, muscles, reference, SETTINGS.sensitivity_cutoffs, SETTINGS.rate, SETTINGS.padding)
    assert [r.cutoff for r in rows] == [10.0, 13.4, 15.0, 20.0]
    base = rows[1]
    for name in ("elbow_varus_moment", "shoulder_internal_rotation_moment"):
        values = np.array([getattr(r, name) for r in rows])
        assert np.all(np.diff(values) > 0.0), name
        assert (values.max() - values.min()) / getattr(base, name) < 16.9 / 79.2, name
    table = sensitivity_table(rows, SETTINGS.lab_cutoffs)   # what --sensitivity prints
    assert re.findall(r"^ *(10|13\.4|15|20) +[\d.]+ +[\d.]+ +[\d.]+ +\d+$", table, re.MULTILINE) == ["10", "13.4", "15", "20"]
    assert f"spread {100 * (rows[-1].elbow_varus_moment - rows[0].elbow_varus_moment) / base.elbow_varus_moment:.1f} % of the 13.4 Hz" in table


def test_the_command_writes_a_run_directory_and_prints_the_loads(tmp_path, capsys):
    assert main(["measured_loads", "--default-reference", "--rate", "250", "--output-root", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    directory = next(p for p in tmp_path.iterdir() if p.name.endswith("-measured"))
    assert str(directory) in out
    varus = float(re.search(r"peak elbow varus moment +([\d.]+) N m", out).group(1))
    assert re.search(r"peak shoulder IR moment +[\d.]+ N m", out)
    assert "peak UCL load (Eq. 2)" in out and "F_JC" in out and "real-pitch measures:" in out
    summary = json.loads((directory / "summary.json").read_text())
    assert summary["solver"]["status"] == MEASURED_STATUS and summary["solver"]["converged"] is True
    assert summary["case"]["cutoff"] == SETTINGS.cutoff and summary["case"]["ground_forces"].startswith("none")
    assert summary["analysis"]["measures"]["elbow_varus_moment"]["value"] == pytest.approx(varus, abs=0.051)
    for name in [summary["files"]["mcap"], summary["files"]["rerun"], "report.md", *summary["files"]["figures"]]:
        assert (directory / name).is_file(), name
    # What the record lacks is said, not drawn or tabled as zeros.
    analysis = summary["analysis"]
    assert analysis["has_ground_forces"] is False and analysis["has_muscle_forces"] is False
    assert analysis["lead_foot_air_share"] is None and all(r["peak_activation"] is None for r in analysis["table_2"])
    assert sorted(summary["files"]["figures"]) == ["figures/pitch_measures.png", "figures/reserve_actuators.png",
                                                   "figures/ucl_load.png"]
    report = (directory / "report.md").read_text(encoding="utf-8")
    assert "| Lead foot in the air | not known: no ground forces in this record |" in report
    assert "None: no muscle forces in this record." in report and "| TRIlong |" not in report
    assert "Net joint moments (inverse dynamics; no muscle forces in this record)" in report
    assert "Reserve torques beyond" not in report
    assert "Ground reaction forces (after Attias et al., Appendix E): not drawn, no ground forces in this record" in report


def test_the_command_reads_a_tables_samples_past_release_for_its_filter(pitcher, muscles, reference, tmp_path):
    # The reference's 10 ms samples, then its release pose held for 0.3 s: 0.2 s of them (the padding) are read.
    sampled = reference.resampled(71)
    held = np.arange(1, 31)
    recorded = ReferenceMotion(reference.names, np.concatenate([sampled.time, sampled.end + 0.01 * held]),
                               np.vstack([sampled.q, np.tile(sampled.q[-1], (held.size, 1))]))
    events = {**reference.events, "fp": reference.events["fc"]}
    table = write_visual3d_table(tmp_path / "table.csv", recorded, None, "p1", events)
    motion = load_motion(argparse.Namespace(default_reference=False, file=str(table), pitch_id=""), pitcher, SETTINGS.padding)
    assert motion.end == pytest.approx(events["br"] + SETTINGS.padding) and dict(motion.events) == pytest.approx(events)
    kinematics = process(motion, pitcher, SETTINGS.cutoff, SETTINGS.rate, SETTINGS.padding)
    assert kinematics.time[-1] == pytest.approx(events["br"]) and kinematics.window == pytest.approx((0.0, events["br"]))


def test_bad_input_is_refused_saying_why(reference, tmp_path, capsys):
    garbage = tmp_path / "pitch.mot"
    garbage.write_text("not a motion file\n")
    assert main(["measured_loads", str(garbage)]) == 2
    assert "endheader" in capsys.readouterr().err
    assert main(["measured_loads", str(tmp_path / "missing.csv")]) == 2
    assert "no such file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as refused:
        main(["measured_loads", "--default-reference", "--height", "-1.8"])
    assert refused.value.code == 2 and "height must be positive, got -1.8" in capsys.readouterr().err
    for rate, cutoff, reason in ((50.0, 30, "Nyquist frequency 25 Hz of the measured samples"),
                                 (1000.0, 60, "Nyquist frequency 50 Hz of the 100 Hz samples")):
        recording = tmp_path / f"elbow_{rate:g}.csv"   # --rate 100: resampled at 100 Hz
        recording.write_text("time,elbow_flexion_r\n" + "".join(f"{k / rate!r},{90.0 + 0.1 * k}\n" for k in range(101)))
        assert main(["measured_loads", str(recording), "--rate", "100", "--cutoff", str(cutoff)]) == 2
        assert reason in capsys.readouterr().err
    events = {**reference.events, "fp": reference.events["fc"]}
    table = write_visual3d_table(tmp_path / "table.csv", reference.resampled(50), None, "p1", events)
    assert main(["measured_loads", str(table), "--pitch-id", "p9"]) == 2
    assert "no pitch 'p9' among its 1 pitch(es)" in capsys.readouterr().err
    assert not list(tmp_path.glob("*-measured"))


def test_a_published_measured_pitch_is_analysed_by_the_analysis_node_like_a_predicted_one(pitcher, muscles):
    graph = AnalysisGraph(lambda context: PitchModelNode(context=context), analysis_node(write_outputs=False, service_timeout=10.0))
    records, arrived = [], threading.Event()
    graph.client.create_subscription(PitchTrajectory, "/pitch/trajectory", lambda msg: (records.append(msg), arrived.set()), LATCHED)
    try:
        other = subprocess.run([*COMMAND, "--default-reference", "--rate", "250", "--publish", "--height", "1.8"],
                               capture_output=True, text=True, timeout=120)
        assert other.returncode == 1 and "not published" in other.stderr
        assert "1.905 m, 97.5 kg" in other.stderr and "1.8 m" in other.stderr
        done = subprocess.run([*COMMAND, "--default-reference", "--rate", "250", "--publish"], capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stdout + done.stderr
        run_id = re.search(r"published as (\S+)", done.stdout).group(1)
        assert "analysis node: peak UCL load" in done.stdout
        with graph.arrived:
            assert graph.arrived.wait_for(lambda: run_id in graph.results, 10.0)
        assert arrived.wait(10.0)
        record = Trajectory.from_message(next(m for m in records if m.run_id == run_id))
        result = graph.results[run_id]
        answer = graph.call(InverseDynamics, "/pitch_model/inverse_dynamics", InverseDynamics.Request(
            n_samples=record.n_samples, q=as_float64(record.q), v=as_float64(record.v), a=as_float64(record.a)))
    finally:
        graph.close()
    assert result.valid and result.converged, result.message
    np.testing.assert_allclose(np.reshape(answer.generalized_forces, record.q.shape), record.effort, rtol=1e-9, atol=1e-9)
    expected = analyse_in_process(record, pitcher, muscles)
    for name in ("shoulder_rotation_torque", "joint_compression", "articulation_moment", "ucl_moment", "ucl_load"):
        np.testing.assert_allclose(getattr(result, name), getattr(expected, name), rtol=1e-9, atol=1e-9, err_msg=name)
    published = {m.name: m.value for m in result.measures}
    for name in ("elbow_varus_moment", "shoulder_internal_rotation_moment"):
        assert published[name] == pytest.approx(expected.measures[name].value, rel=1e-9), name
    assert peak_loads(pitcher, record, expected).peak_ucl_load == pytest.approx(result.peak_ucl_load, rel=1e-9)
