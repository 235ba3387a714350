"""The Moco side-by-side benchmark poses Moco our problem: a few Moco iterations on the exported
pitcher (OpenSim in its own process), read back, and our NLP's objective at Moco's iterate is
the objective Moco reports; the figures are measured on larger meshes (docs/benchmarks.md)."""
import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from pitch_analysis.core.opensim_solution import read_solution
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.opensim_export import coordinate_paths, export, to_ground
from pitch_optimizer.core.collocation_error import midpoint_residuals, record_error
from pitch_optimizer.core.transcription import Transcription

sys.path.insert(0, str(pathlib.Path(__file__).parent / "benchmarks"))
import moco_side_by_side as benchmark  # noqa: E402
from moco_requests import arm_request, free_coordinates  # noqa: E402

pytestmark = pytest.mark.compute


def test_moco_reports_the_objective_our_nlp_gives_its_iterate(pitcher, tmp_path):
    muscles = MuscleSet.build(pitcher)
    problem = benchmark.arm_problem(pitcher, 5)
    tr = Transcription(pitcher, muscles, problem, 5)
    osim = export(tmp_path / "pitcher.osim", pitcher, muscles)
    request = arm_request(pitcher, muscles, problem, tr, tr.static_guess(problem.duration[0]), osim, tmp_path,
                          benchmark.TOLERANCE, max_iterations=3)
    least = next(t.lower for t in problem.constraints if t.name == "coordinate_bound")   # deg
    abduction = request["steps"][0]["states"][f"{coordinate_paths(pitcher)['shoulder_abduction_r']}/value"]
    assert abduction[0] == pytest.approx(np.radians(least), abs=1e-12)    # the bound, as Moco's state bound
    moco = benchmark.solve_moco(request, cap=300.0)["steps"]["throwing_arm"]
    assert moco["status"] == "Maximum_Iterations_Exceeded" and not moco["success"] and 0 < moco["iterations"] <= 3
    assert not list(pathlib.Path.cwd().glob("delete_this_to_stop_optimization_*"))   # Moco's file, in tmp_path
    record = read_solution(moco["solution"], pitcher, muscles, welded=True)
    assert not record.converged and record.n_samples == tr.M
    values = {"q": record.q.T, "v": record.v.T, "a": record.a.T, "u": record.actuator_controls.T,
              "e": record.excitations.T, "act": record.activations.T, "lam": np.zeros((3, tr.M)), "gamma": np.zeros((3, tr.M))}
    ours = float(tr.outputs(tr.pack(problem.duration[0], values), tr.parameter_values)[-1])
    assert ours == pytest.approx(moco["objective"], rel=1e-9)
    # Its collocation error, from the record read back, is the one of our NLP's arrays
    free = free_coordinates(pitcher, problem)
    solution = tr.unpack(tr.pack(problem.duration[0], values))
    direct = midpoint_residuals(tr.node, solution["time"], *(solution[k] for k in ("q", "v", "a", "u", "e", "act", "lam")))
    rows = [pitcher.names.index(n) for n in free]
    assert record_error(tr.node, record, pitcher.names, free).peak == pytest.approx(np.abs(direct[:, rows]).max(), rel=1e-9)


def test_moco_welds_the_held_joints_at_the_initial_pose(pitcher, tmp_path):
    """moco_solve.py's arm model (OpenSim in its own process): the landmarks are where ours are at
    the initial pose; OpenSim's own ModOpReplaceJointsWithWelds would weld at the zero pose."""
    osim = export(tmp_path / "pitcher.osim", pitcher)
    free = sorted({coordinate_paths(pitcher)[n].split("/")[2] for n in pitcher.pitcher.reserve_coordinates})
    markers = ["mc2_base_r", "wrist_r", "elbow_r", "shoulder_r", "head_vertex", "lead_toe", "rear_foot"]
    code = ("import json, sys, moco_solve\n"
            "request = json.load(sys.stdin)\n"
            "model = moco_solve.arm_model(request)\n"
            "state = model.initSystem()\n"
            "print(json.dumps({'coordinates': model.getCoordinateSet().getSize(), 'markers': [list(model.getMarkerSet()"
            ".get(m).getLocationInGround(state).to_numpy()) for m in request['markers']]}))\n")
    out = subprocess.run([sys.executable, "-c", code], input=json.dumps({"osim": str(osim), "free_joints": free,
                                                                        "markers": markers}),
                         capture_output=True, text=True, cwd=pathlib.Path(__file__).parent / "benchmarks", check=True)
    answer = json.loads(out.stdout.strip().splitlines()[-1])
    assert answer["coordinates"] == len(pitcher.pitcher.reserve_coordinates)
    data = pitcher.create_data()
    ours = [to_ground(pitcher.frame_position(data, pitcher.initial_pose, m)) for m in markers]
    np.testing.assert_allclose(answer["markers"], ours, atol=1e-9, rtol=0)


def test_the_conservative_headline_agrees_only_for_two_converged_optima_within_one_percent(capsys):
    moco = {"objective": 0.4844, "solution": "moco_throwing_arm.sto", "status": "throwing_arm: Solve_Succeeded",
            "wall_time": 330.0}
    ours = {"objective": 0.4843, "status": "Solve_Succeeded", "wall_time": 20.0}
    benchmark.conservative(moco, 1e-4, ours, 1e-6)
    assert "= 16.5 (optima agree: objectives 0.021 % apart)" in capsys.readouterr().out
    for moco_case, ours_case in ((dict(moco, solution=None, status="stopped at the cap (900 s)"), ours),
                                 (dict(moco, objective=0.4843 * 1.011), ours),
                                 (moco, dict(ours, status="Maximum_Iterations_Exceeded"))):
        benchmark.conservative(moco_case, 1e-4, ours_case, 1e-6)
        assert "(optima do not agree" in capsys.readouterr().out


def test_a_strict_tolerance_not_below_the_arm_tolerance_is_refused(capsys):
    with pytest.raises(SystemExit):
        benchmark.main(["--problems", "arm", "--arm-tolerance", "1e-6", "--strict-tolerance", "1e-4"])
    assert "--strict-tolerance 0.0001 must be below --arm-tolerance 1e-06" in capsys.readouterr().err
