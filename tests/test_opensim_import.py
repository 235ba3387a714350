"""OpenSim back into the record (pitch_analysis.core.opensim_solution, the opensim_loads command and
motion_files' /jointset paths): files that OpenSim itself writes, in one process of its own
(oracles/opensim_files.py), read back into the trajectory record unchanged and analysed as the
record of the same arrays is; bad files are refused naming the column."""
import dataclasses
import json
import pathlib
import re

import numpy as np
import pytest
import yaml

from conftest import AnalysisGraph, analysis_node
from oracles import OPENSIM_FILES, ask_opensim
from pitch_analysis.core.analysis import analyse_in_process
from pitch_analysis.core.opensim_solution import NO_SOLVER_STATUS, read_solution
from pitch_analysis.core.published_ranges import band_count
from pitch_analysis.node.opensim_loads import main
from pitch_model.core.actuators import Actuators
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.opensim_export import describe
from pitch_model.core.trajectory import Trajectory
from pitch_model.node.model_node import PitchModelNode
from pitch_optimizer.core.motion_files import load_reference, opensim_paths
from pitch_optimizer.core.reference_notes import ReferenceWarning

N, DURATION, START = 61, 0.45, 0.2     # samples, s, s: the solution's time runs from START
# MocoTrajectory.write prints 16 significant digits: a value comes back within 5e-16 of itself, relative.
PRINTED = dict(rtol=1e-15, atol=0.0)


@pytest.fixture(scope="module")
def muscles(pitcher):
    return MuscleSet.build(pitcher)


@pytest.fixture(scope="module")
def arrays(pitcher, muscles):
    """A smooth motion inside Appendix A's bounds with its exact v and a (every coordinate a
    0.5-2 Hz sinusoid about the initial pose), controls, excitations and activations."""
    rng = np.random.default_rng(11)
    t = np.linspace(0.0, DURATION, N)
    pose = pitcher.initial_pose
    amplitude = 0.9 * np.minimum(0.1 * (pitcher.upper - pitcher.lower), np.minimum(pitcher.upper - pose, pose - pitcher.lower))
    w, phase = 2 * np.pi * rng.uniform(0.5, 2.0, pitcher.nq), rng.uniform(0, 2 * np.pi, pitcher.nq)
    arg = w * t[:, None] + phase
    m = len(muscles.names)
    return {"time": t, "q": pose + amplitude * np.sin(arg), "v": amplitude * w * np.cos(arg), "a": -amplitude * w**2 * np.sin(arg),
            "amplitude": amplitude, "w": w,
            "u": rng.uniform(0.05, 0.3, pitcher.nq) * np.sin(2 * np.pi * t[:, None] / DURATION + rng.uniform(0, np.pi, pitcher.nq)),
            "excitation": 0.5 + 0.4 * np.sin(np.pi * t[:, None] / DURATION + rng.uniform(0, np.pi, m)),
            "activation": 0.45 + 0.4 * np.sin(np.pi * t[:, None] / DURATION + rng.uniform(0, np.pi, m))}


@pytest.fixture(scope="module")
def files(pitcher, muscles, arrays, tmp_path_factory):
    """Written by OpenSim in one process, from the exported pitcher it builds (describe's data),
    with its own state and actuator names: ``solution`` (a MocoTrajectory of every state and
    control, the rear-foot constraint's multipliers and the accelerations), ``torque_driven``
    (values and torque controls only), ``failed`` (values, speeds, torque controls under a
    MocoSolution's header of a failed solve) and ``motion`` (a .mot of the values in degrees)."""
    root = tmp_path_factory.mktemp("opensim")
    by_name = lambda names, values: {n: list(values[:, k]) for k, n in enumerate(names)}  # noqa: E731
    blocks = {"value": by_name(pitcher.names, arrays["q"]), "speed": by_name(pitcher.names, arrays["v"]),
              "accel": by_name(pitcher.names, arrays["a"]), "control": by_name(Actuators.of(pitcher).names, arrays["u"]),
              "excitation": by_name(muscles.names, arrays["excitation"]),
              "activation": by_name(muscles.names, arrays["activation"]),
              "multiplier": {f"lambda_cid0_p{k}": [100.0 * k] * N for k in range(3)}}
    files = [
        {"path": str(root / "solution.sto"), "moco": True, "blocks": list(blocks)},
        {"path": str(root / "torque_driven.sto"), "moco": True, "blocks": ["value", "control"]},
        {"path": str(root / "failed.sto"), "blocks": ["value", "speed", "control"], "degrees": False,
         "metadata": {"inDegrees": "no", "success": "false", "status": "Maximum_Iterations_Exceeded",
                      "num_iterations": "3000", "objective": "12.5", "solver_duration": "61.25"}},
        {"path": str(root / "motion.mot"), "blocks": ["value"], "degrees": True, "metadata": {"inDegrees": "yes"}},
    ]
    request = {"model": describe(pitcher, muscles), "time": list(START + arrays["time"]), "arrays": blocks, "files": files}
    return dict(zip(("solution", "torque_driven", "failed", "motion"), map(pathlib.Path, ask_opensim(request, OPENSIM_FILES))))


@pytest.fixture(scope="module")
def record(pitcher, muscles, files):
    return read_solution(files["solution"], pitcher, muscles)


def path_of(model, coordinate, kind="value"):
    """The exported pitcher's OpenSim path of ``coordinate``'s ``kind``."""
    return next(p for p, state in opensim_paths(model).items() if state == (coordinate, kind))


def arrays_record(record, pitcher, muscles, arrays):
    """``record`` with every array the analysis reads replaced by the fixture's own arrays."""
    q, v, act = arrays["q"], arrays["v"], arrays["activation"]
    return dataclasses.replace(record, time=arrays["time"], q=q, v=v, a=arrays["a"], actuator_controls=arrays["u"],
                               effort=arrays["u"] * pitcher.peak_torques, excitations=arrays["excitation"], activations=act,
                               muscle_forces=muscles.rigid_tendon_forces(act, q, v))


def _edited(source, target, rename=None, drop=None, cell=None):
    """``source`` (a tab-separated .sto) written to ``target`` with a column renamed
    ``(old, new)``, a column dropped, or the value of ``(column, row)`` replaced by ``text``
    (``cell``: (column, row, text))."""
    head, _, body = source.read_text().partition("endheader\n")
    rows = [line.split("\t") for line in body.splitlines()]
    labels = rows[0]
    if rename:
        labels[labels.index(rename[0])] = rename[1]
    if drop:
        k = labels.index(drop)
        rows = [row[:k] + row[k + 1:] for row in rows]
    if cell:
        rows[1 + cell[1]][labels.index(cell[0])] = cell[2]
    target.write_text(head + "endheader\n" + "\n".join("\t".join(row) for row in rows) + "\n")
    return target


def test_a_moco_solution_written_by_opensim_reads_back_into_the_record_unchanged(pitcher, muscles, arrays, files, record):
    text = files["solution"].read_text()
    assert "num_states=83" in text   # OpenSim's count of the model's states: 34 values, 34 speeds, 15 activations
    labels = text.split("endheader\n")[1].split("\n")[0].split("\t")
    assert [opensim_paths(pitcher)[x][0] for x in labels if x.endswith("/value")] != list(pitcher.names)   # OpenSim's order
    np.testing.assert_allclose(record.time, arrays["time"], rtol=0.0, atol=1e-15)
    assert yaml.safe_load(record.case_yaml)["start_time"] == START
    for field, key in (("q", "q"), ("v", "v"), ("a", "a"), ("actuator_controls", "u"), ("excitations", "excitation"),
                       ("activations", "activation")):
        np.testing.assert_allclose(getattr(record, field), arrays[key], **PRINTED, err_msg=field)
    np.testing.assert_allclose(record.effort, arrays["u"] * pitcher.peak_torques, **PRINTED)
    np.testing.assert_allclose(record.muscle_forces, muscles.rigid_tendon_forces(arrays["activation"], arrays["q"], arrays["v"]),
                               rtol=1e-12)
    assert record.has_muscle_forces and not record.has_ground_forces
    assert record.converged and record.solver_status == NO_SOLVER_STATUS
    assert yaml.safe_load(record.case_yaml)["not_read"] == ["lambda_cid0_p0", "lambda_cid0_p1", "lambda_cid0_p2"]
    assert record.actuator_names == Actuators.of(pitcher).names and record.muscle_names == muscles.names


def test_a_failed_solve_and_a_torque_driven_solution(pitcher, muscles, arrays, files):
    failed = read_solution(files["failed"], pitcher, muscles)
    assert not failed.converged and failed.solver_status == "Maximum_Iterations_Exceeded"
    assert (failed.iterations, failed.objective, failed.wall_time) == (3000, 12.5, 61.25)
    torque_driven = read_solution(files["torque_driven"], pitcher, muscles)
    assert not torque_driven.has_muscle_forces and not np.any(torque_driven.activations) and not np.any(torque_driven.excitations)
    # Central differences of q, second order: |error| <= (w h)^2 / 3 of the amplitude x w for v (the
    # ends' one-sided formula; inside, / 6), 11 / 12 (w h)^2 of the amplitude x w^2 for a.
    h, moving = DURATION / (N - 1), arrays["amplitude"] > 0.0   # coordinates whose initial pose is at a bound stay still
    wh = arrays["w"].max() * h
    scale = (arrays["amplitude"] * arrays["w"])[moving]
    assert np.max(np.abs(torque_driven.v - arrays["v"])[:, moving] / scale) < wh**2 / 3
    assert np.max(np.abs(torque_driven.a - arrays["a"])[:, moving] / (scale * arrays["w"][moving])) < 11 / 12 * wh**2
    assert np.max(np.abs(failed.a - arrays["a"])[:, moving] / (scale * arrays["w"][moving])) < wh**2 / 3   # of the exact v
    np.testing.assert_allclose(torque_driven.q, arrays["q"], **PRINTED)
    analysis = analyse_in_process(torque_driven, pitcher, muscles)
    assert "no muscle forces in this record" in analysis.lacks and np.all(np.isnan(analysis.peak_activation))


def test_an_opensim_motion_of_jointset_paths_reads_as_a_reference(pitcher, arrays, files, tmp_path):
    motion = load_reference(files["motion"], pitcher)
    assert motion.names == pitcher.names and motion.warnings == ()
    np.testing.assert_allclose(motion.q, arrays["q"], rtol=1e-14, atol=1e-15)
    # Another model's joint (Rajagopal's walker knee) is an unknown column, as an unknown name is.
    other = _edited(files["motion"], tmp_path / "other.mot", rename=(path_of(pitcher, "knee_angle_r"),
                                                                    "/jointset/walker_knee_r/knee_angle_r/value"))
    column = 1 + [line for line in other.read_text().splitlines() if line.startswith("time")][0].split("\t").index(
        "/jointset/walker_knee_r/knee_angle_r/value")
    with pytest.warns(ReferenceWarning, match=rf"ignored columns {column} \(not coordinates"):   # by number, not its text
        motion = load_reference(other, pitcher)
    assert np.all(motion.q[:, pitcher.names.index("knee_angle_r")] == pitcher.initial_pose[pitcher.names.index("knee_angle_r")])


def test_the_command_analyses_the_file_as_the_record_of_its_arrays(pitcher, muscles, arrays, files, record, tmp_path, capsys):
    assert main(["opensim_loads", str(files["solution"]), "--output-root", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    directory = next(p for p in tmp_path.iterdir() if p.name.endswith("-opensim"))
    summary = json.loads((directory / "summary.json").read_text())["analysis"]
    expected = analyse_in_process(arrays_record(record, pitcher, muscles, arrays), pitcher, muscles)
    varus = expected.measures["elbow_varus_moment"].value
    assert np.isfinite(expected.peak_ucl_load) and np.isfinite(varus) and expected.peak_ucl_load > 0.0
    assert summary["peak_ucl_load"] == pytest.approx(expected.peak_ucl_load, rel=1e-9)
    assert summary["peak_joint_compression"] == pytest.approx(expected.peak_joint_compression, rel=1e-9)
    assert summary["measures"]["elbow_varus_moment"]["value"] == pytest.approx(varus, rel=1e-9)
    assert summary["measures_in_band"] == band_count(expected.verdicts).fields()
    assert [r["peak_activation"] for r in summary["table_2"]] == pytest.approx(list(expected.peak_activation), rel=1e-12)
    assert re.search(rf"peak elbow varus moment +{varus:.1f} N m", out) and f"peak UCL load {expected.peak_ucl_load:.1f} N m" in out
    assert re.search(rf"real-pitch measures: {band_count(expected.verdicts).in_band} of 13 in a published band", out)
    # The activations carry the muscles' share of F_JC: without them it is another series.
    muscle_free = dataclasses.replace(arrays_record(record, pitcher, muscles, arrays), muscle_forces=np.zeros_like(record.muscle_forces))
    assert np.max(np.abs(analyse_in_process(muscle_free, pitcher, muscles).joint_compression - expected.joint_compression)) > 50.0
    saved = Trajectory.load(directory / "solution.npz")   # the run directory holds the record, as a predicted run's does
    np.testing.assert_array_equal(saved.q, record.q)
    np.testing.assert_array_equal(saved.muscle_forces, record.muscle_forces)


def test_the_analysis_node_analyses_the_published_solution(pitcher, muscles, files, record, capsys):
    graph = AnalysisGraph(lambda context: PitchModelNode(context=context), analysis_node(write_outputs=False, service_timeout=10.0))
    try:
        assert main(["opensim_loads", str(files["solution"]), "--publish", "--analysis-timeout", "30"]) == 0
        run_id = re.search(r"published as (\S+)", capsys.readouterr().out).group(1)
        with graph.arrived:
            assert graph.arrived.wait_for(lambda: run_id in graph.results, 10.0)
        result = graph.results[run_id]
    finally:
        graph.close()
    expected = analyse_in_process(record, pitcher, muscles)
    assert result.valid and result.converged, result.message
    for name in ("shoulder_rotation_torque", "joint_compression", "ucl_load"):
        np.testing.assert_allclose(getattr(result, name), getattr(expected, name), rtol=1e-9, atol=1e-9, err_msg=name)
    varus = next(m.value for m in result.measures if m.name == "elbow_varus_moment")
    assert varus == pytest.approx(expected.measures["elbow_varus_moment"].value, rel=1e-9)


def test_bad_input_is_refused_naming_the_column(pitcher, muscles, files, tmp_path, capsys):
    source = files["solution"]
    elbow = path_of(pitcher, "elbow_flexion_r")
    cases = [
        ({"drop": elbow}, re.escape(f"missing columns ['{elbow}'] (the file has 33 of the 34)")),
        ({"drop": path_of(pitcher, "knee_angle_l", "speed")}, re.escape(path_of(pitcher, "knee_angle_l", "speed"))),
        ({"drop": "/forceset/TRIlong"}, re.escape("missing columns ['/forceset/TRIlong'] (the file has 14 of the 15)")),
        ({"drop": "/forceset/elbow_flexion_r_reserve"}, re.escape("missing columns ['/forceset/elbow_flexion_r_reserve']")),
        ({"rename": ("/forceset/TRIlong/activation", "/forceset/triceps/activation")},
         "'/forceset/triceps/activation': 'triceps' is not a muscle of the pitcher"),
        ({"rename": ("/forceset/elbow_flexion_r_reserve", "/forceset/elbow_flexion_r_primary")},
         "'/forceset/elbow_flexion_r_primary' is not a state, control or derivative of the exported pitcher"),
        ({"rename": (elbow, "/jointset/knee_r/elbow_flexion_r/value")},   # a coordinate of another joint
         "'/jointset/knee_r/elbow_flexion_r/value' is not a state, control or derivative of the exported pitcher"),
        ({"rename": ("lambda_cid0_p0", "/forceset/TRIlong|max_isometric_force")},
         "'/forceset/TRIlong|max_isometric_force' is a Moco parameter"),
        ({"cell": ("/forceset/TRIlong/activation", 7, "nan")}, re.escape("NaN or inf in columns ['/forceset/TRIlong/activation']")),
    ]
    for k, (edit, message) in enumerate(cases):
        with pytest.raises(ValueError, match=message):
            read_solution(_edited(source, tmp_path / f"bad{k}.sto", **edit), pitcher, muscles)
    uneven = _edited(files["torque_driven"], tmp_path / "uneven.sto", cell=("time", 5, repr(START + 5.5 * DURATION / (N - 1))))
    with pytest.raises(ValueError, match="no /speed columns, and the 61 samples are not at least 4 evenly spaced"):
        read_solution(uneven, pitcher, muscles)
    garbled = tmp_path / "garbled.sto"
    garbled.write_text(files["failed"].read_text().replace("objective=12.5", "objective=twelve"))
    with pytest.raises(ValueError, match="header objective='twelve' is not a number"):
        read_solution(garbled, pitcher, muscles)
    lines = source.read_text().splitlines()
    width = len(lines[lines.index("endheader") + 1].split("\t"))
    lines[-3] = lines[-3].rsplit("\t", 1)[0]        # one value short in the third row from the end
    short = tmp_path / "short.sto"
    short.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=f"line {len(lines) - 2}: {width - 1} values for {width} columns"):
        read_solution(short, pitcher, muscles)
    assert main(["opensim_loads", str(tmp_path / "bad0.sto"), "--output-root", str(tmp_path / "runs")]) == 2
    assert f"opensim_loads: error: {tmp_path / 'bad0.sto'}: missing columns ['{elbow}']" in capsys.readouterr().err
    assert not (tmp_path / "runs").exists()


def test_a_solution_of_the_welded_pitcher_holds_what_it_lacks_at_the_initial_pose(pitcher, muscles, arrays, files, tmp_path):
    """The Moco side-by-side's arm problem welds every joint but the throwing arm's: its solution
    has only their columns; ``welded=True`` holds the others at the initial pose, at rest, off."""
    arm = set(pitcher.pitcher.reserve_coordinates)
    actuators = Actuators.of(pitcher)
    dropped = {p for p, (c, _) in opensim_paths(pitcher).items() if c not in arm}
    dropped |= {f"/forceset/{a}" for a, c in zip(actuators.names, pitcher.names) if c not in arm}
    head, _, body = files["solution"].read_text().partition("endheader\n")
    rows = [line.split("\t") for line in body.splitlines()]
    keep = [k for k, label in enumerate(rows[0]) if label not in dropped]
    welded = tmp_path / "welded.sto"
    welded.write_text(head + "endheader\n" + "\n".join("\t".join(row[k] for k in keep) for row in rows) + "\n")
    with pytest.raises(ValueError, match="missing columns"):
        read_solution(welded, pitcher, muscles)
    record = read_solution(welded, pitcher, muscles, welded=True)
    held = [k for k, n in enumerate(pitcher.names) if n not in arm]
    free = [k for k, n in enumerate(pitcher.names) if n in arm]
    np.testing.assert_array_equal(record.q[:, held], np.tile(pitcher.initial_pose[held], (N, 1)))
    assert not np.any(record.v[:, held]) and not np.any(record.a[:, held]) and not np.any(record.actuator_controls[:, held])
    np.testing.assert_allclose(record.q[:, free], arrays["q"][:, free], **PRINTED)
    np.testing.assert_allclose(record.actuator_controls[:, free], arrays["u"][:, free], **PRINTED)
    assert set(yaml.safe_load(record.case_yaml)["welded_coordinates"]) == {pitcher.names[k] for k in held}
