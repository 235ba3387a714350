"""Benchmark: one problem solved by OpenSim Moco and by our optimizer, side by side in one run.

Run: `source scripts/setup_env.sh && python tests/benchmarks/moco_side_by_side.py [--mesh 20]
[--moco-cap 3600] [--output DIR]`.

The problem is cases.yaml's ``throwing_arm``: the 7 right-arm coordinates with their reserve
actuators and the 15 muscles, every other joint held at the initial pose (a weld in OpenSim),
the ball's speed at release reaching ``arm_ball_speed`` at the least of Eq. (1)'s effort, for a
fixed ``arm_duration``, from rest. The model is our pitcher exported by ``export_opensim``. Both
use trapezoidal collocation on the same mesh, implicit multibody dynamics, the same tolerance and
the same initial guess (ours, the arm held still); Moco keeps its default derivative settings
(finite differences, limited-memory Hessian, its threads), ours its (exact, compiled, one thread).
Moco runs in its own process (tests/benchmarks/moco_solve.py), stopped at ``--moco-cap`` s.

Prints, for each: wall time (set-up included) and solver time, iterations, status, objective,
ball speed at release, peak UCL load and peak elbow varus moment (by our analysis of each
solution), and the RMS difference of the
two solutions' arm angles (deg); the headline is Moco's wall time over ours, with the
objectives' relative difference (agreement: within 1 %).
"""
from __future__ import annotations

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
import threading
import time
import types

import numpy as np

from pitch_analysis.core.analysis import analyse_in_process
from pitch_analysis.core.opensim_solution import read_solution
from pitch_model.core.actuators import Actuators
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.opensim_export import coordinate_paths, export
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_optimizer.core.cases import resolve
from pitch_optimizer.core.problem import declare
from pitch_optimizer.core.results import trajectory_record
from pitch_optimizer.core.solver import Solver, SolverOptions
from pitch_optimizer.core.terms import Effort, HeldCoordinates
from pitch_optimizer.core.transcription import Transcription

MOCO = pathlib.Path(__file__).with_name("moco_solve.py")
TOLERANCE = 1e-4           # IPOPT's tol and constr_viol_tol, both solvers
SPEED_BOUND = 1000.0       # rad/s on the arm's speeds without a limit: Moco's default (50) would bind
ACCELERATION_BOUND = 1e5   # rad/s^2 on Moco's implicit accelerations: its default (1000) would bind


def arm_problem(model, mesh: int):
    spec = resolve(1, {}, {"mesh_intervals": mesh, "max_iterations": 3000, "max_wall_time": 3600.0})
    problem = declare("predictive", {**spec.values(), "start_pose": None}, "throwing_arm")
    return spec, problem


def moco_request(model, muscles, problem, tr, x0, osim: pathlib.Path, solution: pathlib.Path, max_iterations: int) -> dict:
    """The same problem for moco_solve.py: bounds, weights, constraint and guess by OpenSim path."""
    free = next(t for t in problem.bounds if isinstance(t, HeldCoordinates)).free
    paths = coordinate_paths(model)
    lower, upper, guess = tr.unpack(tr.lbx), tr.unpack(tr.ubx), tr.unpack(x0)
    actuators = Actuators.of(model)
    effort = next(t for t in problem.objectives if isinstance(t, Effort))
    weights = dict(effort.coordinate_weights)
    states, guessed, controls, derivatives, control_weights = {}, {}, {}, {}, {}
    for name in free:
        k, path = model.names.index(name), paths[name]
        speed = [max(float(lower["v"][1:, k].min()), -SPEED_BOUND), min(float(upper["v"][1:, k].max()), SPEED_BOUND)]
        states[f"{path}/value"] = [float(model.lower[k]), float(model.upper[k]), float(lower["q"][0, k])]
        states[f"{path}/speed"] = [*speed, 0.0]
        guessed[f"{path}/value"], guessed[f"{path}/speed"] = guess["q"][:, k].tolist(), guess["v"][:, k].tolist()
        derivatives[f"{path}/accel"] = guess["a"][:, k].tolist()
        controls[f"/forceset/{actuators.names[k]}"] = guess["u"][:, k].tolist()
        control_weights[f"/forceset/{actuators.names[k]}"] = float(weights.get(name, effort.weight))
    for j, name in enumerate(muscles.names):
        states[f"/forceset/{name}/activation"] = [0.0, 1.0, None]
        guessed[f"/forceset/{name}/activation"] = guess["act"][:, j].tolist()
        controls[f"/forceset/{name}"] = guess["e"][:, j].tolist()
        control_weights[f"/forceset/{name}"] = float(effort.weight)
    ball = next(t for t in problem.constraints if t.name == "ball_speed")
    return {"osim": str(osim), "free_joints": sorted({paths[n].split("/")[2] for n in free}), "mesh_intervals": tr.N,
            "duration": float(problem.duration[0]), "states": states, "control_weights": control_weights,
            "ball_speed": [float(ball.target), float(ball.tolerance)], "tolerance": TOLERANCE,
            "max_iterations": max_iterations, "acceleration_bounds": ACCELERATION_BOUND, "solution": str(solution),
            "guess": {"time": np.linspace(0.0, float(problem.duration[0]), tr.M).tolist(), "states": guessed,
                      "controls": controls, "derivatives": derivatives}}


def solve_ours(model, muscles, problem, mesh: int):
    """Our solve: transcription, solver build and IPOPT, timed; returns (tr, x0, result, set-up s)."""
    start = time.perf_counter()
    tr = Transcription(model, muscles, problem, mesh)
    solver = Solver(tr, SolverOptions(max_iterations=3000, tolerance=TOLERANCE, constraint_tolerance=TOLERANCE,
                                      max_wall_time=3600.0))
    x0 = tr.static_guess(problem.duration[0])
    setup = time.perf_counter() - start
    return tr, x0, solver.solve(tr, x0), setup


def solve_moco(request: dict, cap: float, log=None) -> dict:
    """moco_solve.py in its own process, stopped at ``cap`` s, its IPOPT iterations copied to
    ``log`` as they come: its JSON line, or where IPOPT stood at the cap (its last iteration line:
    objective and primal infeasibility)."""
    start = time.perf_counter()
    process = subprocess.Popen([sys.executable, str(MOCO)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    process.stdin.write(json.dumps(request))
    process.stdin.close()
    stopped = threading.Event()

    def stop():
        stopped.set()
        process.kill()

    timer = threading.Timer(cap, stop)
    timer.start()
    lines, last = [], []
    for line in process.stdout:
        lines.append(line)
        if line.strip()[:1].isdigit():
            last = line.split()
            if log:
                log.write("Moco " + line)
                log.flush()
    process.wait()
    timer.cancel()
    if process.returncode == 0:
        return json.loads(lines[-1])
    if not stopped.is_set():
        raise RuntimeError("moco_solve.py failed: " + "".join(lines[-30:]))
    return {"status": f"stopped at the cap ({cap:.0f} s)", "success": False, "wall_time": time.perf_counter() - start,
            "iterations": int(last[0].rstrip("r")) if last else 0, "objective": float(last[1]) if last else float("nan"),
            "primal_infeasibility": float(last[2]) if last else float("nan")}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--mesh", type=int, default=20, help="mesh intervals (both solvers)")
    parser.add_argument("--moco-cap", type=float, default=3600.0, help="s: Moco is stopped there")
    parser.add_argument("--verbose", action="store_true", help="print Moco's IPOPT iterations as they come")
    parser.add_argument("--output", type=pathlib.Path, help="directory for the .osim and Moco's solution (default: a temporary one)")
    options = parser.parse_args(argv)
    out = options.output or pathlib.Path(tempfile.mkdtemp(prefix="moco_side_by_side_"))
    out.mkdir(parents=True, exist_ok=True)
    model = PitcherModel.build()
    muscles = MuscleSet.build(model)
    spec, problem = arm_problem(model, options.mesh)
    osim = export(out / "pitcher.osim", model, muscles, overwrite=True)
    tr, x0, ours, setup = solve_ours(model, muscles, problem, options.mesh)
    print(f"ours: {ours.status}, {ours.iterations} iterations, set-up {setup:.1f} s + solve {ours.wall_time:.1f} s, "
          f"objective {ours.objective:.6g}", flush=True)
    solution = out / "moco_solution.sto"
    solution.unlink(missing_ok=True)
    moco = solve_moco(moco_request(model, muscles, problem, tr, x0, osim, solution, 3000), options.moco_cap,
                      sys.stdout if options.verbose else None)
    print(f"Moco: {moco['status']}, {moco['iterations']} iterations, wall {moco['wall_time']:.1f} s"
          + (f" (solver {moco['solver_duration']:.1f} s, {moco['threads']} threads)" if "solver_duration" in moco else "")
          + f", objective {moco['objective']:.6g}"
          + (f", primal infeasibility {moco['primal_infeasibility']:.2g}" if "primal_infeasibility" in moco else ""), flush=True)
    record = trajectory_record(model, muscles, types.SimpleNamespace(
        solution=tr.unpack(ours.x), converged=ours.converged, status=ours.status, iterations=ours.iterations,
        wall_time=setup + ours.wall_time), "ours", "", "", PitcherIdentity.of(model))
    rows = [("ours", record, setup + ours.wall_time, ours.iterations, ours.objective)]
    if solution.exists():
        moco_record = read_solution(solution, model, muscles, welded=True)
        rows.append(("Moco", moco_record, moco["wall_time"], moco["iterations"], moco["objective"]))
    free = [model.names.index(n) for n in next(t for t in problem.bounds if isinstance(t, HeldCoordinates)).free]
    print(f"{'':6} {'wall s':>8} {'iter':>5} {'objective':>11} {'ball m/s':>9} {'peak UCL N m':>13} {'varus N m':>10}")
    for name, rec, wall, iterations, objective in rows:
        analysis = analyse_in_process(rec, model, muscles)
        print(f"{name:6} {wall:8.1f} {iterations:5d} {objective:11.6g} {analysis.ball_speed_release:9.3f} "
              f"{analysis.peak_ucl_load:13.2f} {analysis.measures['elbow_varus_moment'].value:10.2f}")
    if len(rows) == 2:
        q_ours, q_moco = rows[0][1].q[:, free], rows[1][1].q[:, free]
        rms = float(np.degrees(np.sqrt(np.mean((q_ours - q_moco) ** 2))))
        gap = abs(rows[1][4] - rows[0][4]) / abs(rows[0][4])
        print(f"RMS difference of the arm's angles: {rms:.3f} deg; objectives differ by {100 * gap:.2f} %")
        print(f"headline: Moco's wall time / ours = {rows[1][2] / rows[0][2]:.1f}"
              f" ({'optima agree' if gap <= 0.01 else 'optima DIFFER'}: objectives within {100 * gap:.2f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
