"""Benchmark: our declared problems solved by OpenSim Moco and by our optimizer, side by side in
one run.

Run: `source scripts/setup_env.sh && python tests/benchmarks/moco_side_by_side.py [--problems arm
case1] [--arm-mesh 50] [--arm-tolerance 1e-4] [--case-mesh 50] [--moco-cap 3600] [--verify-cap 300]
[--arm-guess-mesh 25] [--strict-tolerance 1e-6] [--verbose] [--output DIR]`.

- ``arm``: cases.yaml's ``throwing_arm``, then both again from our optimum (do the optima agree,
  and what does each take to certify one?). The 7 right-arm coordinates move, with their reserve
  actuators and the 15 muscles; every other joint is held at the initial pose (a weld in
  Moco). The ball must reach ``arm_ball_speed`` at release at the least of Eq. (1)'s effort,
  over a fixed ``arm_duration``, from rest.
- ``case1``: Case 1 in full, both steps, as our pipeline solves it (moco_requests.py maps each
  term to Moco and lists what it cannot reproduce exactly).

The model is our pitcher exported by ``export_opensim``. Both solvers use trapezoidal collocation
on the same mesh, implicit multibody dynamics, the same tolerances and the same initial guess
(ours: the arm held still, or with ``--arm-guess-mesh K`` our arm optimum on K intervals refined
onto the mesh, the warm start of mesh refinement). Moco keeps its default derivative settings: finite differences, limited-memory Hessian,
all cores. Ours keeps its: exact derivatives, compiled, one BLAS thread. Moco runs in its own
process (moco_solve.py), stopped at ``--moco-cap`` s per problem; ``--verbose`` prints its IPOPT
iterations as they come.

Prints, per problem and solver: wall time (set-up included), iterations, status, objective, ball
speed at release, peak UCL load and peak elbow varus moment (by our analysis of each solution),
whether each solution is a motion of the model (its collocation error; for the arm, the ball
speed its controls make when played forward, pitch_optimizer core.forward_play), then the RMS difference of the two solutions' joint angles (deg, over normalized time). The
headline is Moco's wall time over ours, with the objectives' relative difference (agreement
means within 1 %). At the cap, Moco's last IPOPT line gives its objective and primal
infeasibility. For the arm, a conservative headline follows: Moco's run from our optimum over
ours from the common guess at ``--strict-tolerance``, every advantage given to Moco (the warm
start, the looser tolerance); it is a ratio of converged optima where the like-for-like one is not.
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

from moco_requests import arm_request, case_request, free_coordinates
from pitch_analysis.core.analysis import analyse_in_process
from pitch_analysis.core.opensim_solution import read_solution
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.opensim_export import export
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_optimizer.core.cases import resolve
from pitch_optimizer.core.collocation_error import record_error
from pitch_optimizer.core.forward_play import played_forward, played_release_speed
from pitch_optimizer.core.node_model import node_function
from pitch_optimizer.core.pipeline import solve_case
from pitch_optimizer.core.problem import declare
from pitch_optimizer.core.results import trajectory_record
from pitch_optimizer.core.solver import Solver, SolverOptions
from pitch_optimizer.core.transcription import Transcription

MOCO = pathlib.Path(__file__).with_name("moco_solve.py")
TOLERANCE = 1e-4           # IPOPT's tol and constr_viol_tol, both solvers (step 2 of Case 1 too)
MAX_ITERATIONS = 3000      # per step, both solvers


def limits(mesh: int) -> dict:
    return {"mesh_intervals": mesh, "max_iterations": MAX_ITERATIONS, "max_wall_time": 3600.0}


def arm_problem(model, mesh: int):
    """The throwing-arm step, declared (its values: Case 1's, the model's initial pose)."""
    return declare("predictive", {**resolve(1, {}, limits(mesh)).values(), "start_pose": None}, "throwing_arm")


def solve_moco(request: dict, cap: float, log=None) -> dict:
    """moco_solve.py in its own process, stopped at ``cap`` s, its IPOPT iterations copied to
    ``log`` as they come: its JSON result, or, at the cap, ``stopped`` with its last IPOPT line's
    iteration, objective and primal infeasibility."""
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
    return {"stopped": f"at the cap ({cap:.0f} s)", "wall_time": time.perf_counter() - start,
            "iteration": int(last[0].rstrip("r")) if last else 0, "objective": float(last[1]) if last else float("nan"),
            "primal_infeasibility": float(last[2]) if last else float("nan")}


def moco_row(moco: dict, step: str) -> dict:
    """Status, iterations and objective of Moco's ``step`` (its last: the pitch) and of the run."""
    if "stopped" in moco:
        return {"status": f"stopped {moco['stopped']}, in iteration {moco['iteration']} of the step it was in, "
                          f"objective {moco['objective']:.6g}, primal infeasibility {moco['primal_infeasibility']:.2g}",
                "iterations": None, "objective": moco["objective"], "wall_time": moco["wall_time"], "solution": None}
    done = {name: r for name, r in moco["steps"].items() if r}
    result = done.get(step) or list(done.values())[-1]
    return {"status": " then ".join(f"{name}: {r['status']}" for name, r in done.items()),
            "iterations": sum(r["iterations"] for r in done.values()), "objective": result["objective"],
            "wall_time": moco["wall_time"], "solution": result["solution"] if step in done else None}


def compare(name: str, model, muscles, ours: dict, moco: dict, welded: bool) -> None:
    """The table of one problem: both rows, the RMS difference, the headline ratio."""
    print(f"\n{name}: {'':6} {'wall s':>8} {'iter':>5} {'objective':>12} {'ball m/s':>9} {'peak UCL N m':>13} {'varus N m':>10}")
    records = {"ours": ours["record"]}
    if moco["solution"]:
        records["Moco"] = read_solution(moco["solution"], model, muscles, welded=welded)
    for label, row in (("ours", ours), ("Moco", moco)):
        if label in records:
            analysis = analyse_in_process(records[label], model, muscles)
            figures = (f"{analysis.ball_speed_release:9.3f} {analysis.peak_ucl_load:13.2f} "
                       f"{analysis.measures['elbow_varus_moment'].value:10.2f}")
        else:
            figures = f"{'-':>9} {'-':>13} {'-':>10}"
        iterations = f"{row['iterations']:5d}" if row["iterations"] is not None else f"{'-':>5}"
        print(f"{name}: {label:6} {row['wall_time']:8.1f} {iterations} {row['objective']:12.6g} {figures}   {row['status']}")
    for label, record in records.items():
        check(name, label, model, muscles, record, ours["free"] if welded else None)
    gap = abs(moco["objective"] - ours["objective"]) / abs(ours["objective"])
    if "Moco" in records:
        free = [model.names.index(n) for n in ours["free"]]
        s = np.linspace(0.0, 1.0, 101)   # normalized time: the durations may differ
        resampled = [np.stack([np.interp(s, r.time / r.time[-1], r.q[:, k]) for k in free], axis=1) for r in records.values()]
        rms = float(np.degrees(np.sqrt(np.mean((resampled[0] - resampled[1]) ** 2))))
        print(f"{name}: RMS difference of the joint angles: {rms:.3f} deg ({len(free)} coordinates, normalized time)")
    agree = "optima agree" if gap <= 0.01 and moco["solution"] else "optima do not agree"
    print(f"{name}: headline: Moco's wall time / ours = {moco['wall_time'] / ours['wall_time']:.1f} "
          f"({agree}: objectives {100 * gap:.2f} % apart)", flush=True)


def check(name: str, label: str, model, muscles, record, free) -> None:
    """Is the solution a motion of the model? Its collocation error and, for the welded arm
    (``free``: its moving coordinates), the ball speed its controls make when played forward."""
    node = node_function(model, muscles)
    error = record_error(node, record, model.names, free)
    line = (f"{name}: {label:6} collocation error {error.peak:.3f} of peak torque ({error.coordinate}, interval "
            f"{error.interval + 1} of {len(record.time) - 1}), {error.release_interval:.3f} in the last")
    if free is not None:
        _, speed = played_forward(model, node, record, free=free)
        line += f"; played forward, the ball leaves at {speed[-1]:.2f} m/s"
    print(line, flush=True)


def arm_guess(model, muscles, tr: Transcription, guess_mesh: int, tolerance: float) -> np.ndarray:
    """The common guess: the arm held still, or (``guess_mesh`` > 0) our optimum on that coarser
    mesh refined onto ``tr``'s (its wall time is printed, and in neither solver's)."""
    if not guess_mesh:
        return tr.static_guess(tr.problem.duration[0])
    start = time.perf_counter()
    coarse = Transcription(model, muscles, arm_problem(model, guess_mesh), guess_mesh)
    result = solve_ours(coarse, coarse.static_guess(coarse.problem.duration[0]), tolerance)
    print(f"arm: the common guess: ours at {guess_mesh} intervals from the arm held still, {time.perf_counter() - start:.1f} s, "
          f"{result.iterations} iterations, {result.status}, refined onto {tr.N} intervals", flush=True)
    return tr.refined(coarse.unpack(result.x))


def solve_ours(tr: Transcription, x0: np.ndarray, tolerance: float):
    return Solver(tr, SolverOptions(max_iterations=MAX_ITERATIONS, tolerance=tolerance, constraint_tolerance=tolerance,
                                    max_wall_time=3600.0)).solve(tr, x0)


def ours_row(model, muscles, tr: Transcription, problem, x0: np.ndarray, tolerance: float, set_up: float, label: str) -> dict:
    """Our solve from ``x0`` on ``tr`` (wall time: ``set_up`` s plus the solve), its record and row."""
    start = time.perf_counter() - set_up
    result = solve_ours(tr, x0, tolerance)
    wall = time.perf_counter() - start
    print(f"arm: ours from {label}: {wall:.1f} s, {result.iterations} iterations, {result.status}, "
          f"objective {result.objective:.6g}", flush=True)
    solution = tr.unpack(result.x)
    free = free_coordinates(model, problem)
    played = played_release_speed(model, tr.node, solution, free=free)
    record = trajectory_record(model, muscles, types.SimpleNamespace(
        solution=solution, converged=result.converged, status=result.status, iterations=result.iterations,
        wall_time=wall, played_ball_speed=played), "ours-arm", "", "", PitcherIdentity.of(model))
    return {"status": result.status, "iterations": result.iterations, "objective": result.objective, "wall_time": wall,
            "record": record, "free": free, "x": result.x}


def run_arm(model, muscles, mesh: int, cap: float, verify_cap: float, out: pathlib.Path, log,
            tolerance: float = TOLERANCE, guess_mesh: int = 0, strict_tolerance: float = 0.0) -> None:
    problem = arm_problem(model, mesh)
    start = time.perf_counter()
    tr = Transcription(model, muscles, problem, mesh)
    set_up = time.perf_counter() - start
    x0 = arm_guess(model, muscles, tr, guess_mesh, tolerance)
    ours = ours_row(model, muscles, tr, problem, x0, tolerance, set_up, "the common guess")
    osim = export(out / "pitcher.osim", model, muscles, overwrite=True)
    moco = solve_moco(arm_request(model, muscles, problem, tr, x0, osim, out, tolerance, MAX_ITERATIONS), cap, log)
    compare("arm", model, muscles, ours, moco_row(moco, "throwing_arm"), welded=True)
    if not verify_cap:
        return
    # Both again from our optimum: do the optima agree, and what does certifying one cost each?
    again = out / "from_ours"
    again.mkdir(exist_ok=True)
    warm = ours_row(model, muscles, tr, problem, ours["x"], tolerance, set_up, "our optimum")
    moco = solve_moco(arm_request(model, muscles, problem, tr, ours["x"], osim, again, tolerance, MAX_ITERATIONS),
                      verify_cap, log)
    moco = moco_row(moco, "throwing_arm")
    compare("arm, both from our optimum", model, muscles, warm, moco, welded=True)
    if strict_tolerance:
        strict = ours_row(model, muscles, tr, problem, x0, strict_tolerance, set_up, f"the common guess at tol {strict_tolerance:g}")
        conservative(moco, tolerance, strict, strict_tolerance)


def conservative(moco: dict, tolerance: float, ours: dict, strict_tolerance: float) -> None:
    """The ratio with every advantage given to Moco: Moco warm-started at our optimum and at
    ``tolerance``, over ours from the common guess at the stricter ``strict_tolerance``."""
    gap = abs(moco["objective"] - ours["objective"]) / abs(ours["objective"])
    converged = moco["solution"] is not None and "Solve_Succeeded" in moco["status"]
    agree = "optima agree" if gap <= 0.01 and converged and ours["status"] == "Solve_Succeeded" else "optima do not agree"
    print(f"arm: conservative headline: Moco from our optimum at tol {tolerance:g} ({moco['wall_time']:.1f} s, {moco['status']}) "
          f"/ ours from the common guess at tol {strict_tolerance:g} ({ours['wall_time']:.1f} s, {ours['status']}) = "
          f"{moco['wall_time'] / ours['wall_time']:.1f} ({agree}: objectives {100 * gap:.3f} % apart)", flush=True)


def run_case1(model, muscles, mesh: int, cap: float, out: pathlib.Path, log) -> None:
    spec = resolve(1, {}, limits(mesh))
    start = time.perf_counter()
    result = solve_case(model, muscles, spec, tolerance=TOLERANCE)
    wall = time.perf_counter() - start
    record = trajectory_record(model, muscles, result, "ours-case1", "", "", PitcherIdentity.of(model))
    ours = {"status": f"tracking: {result.tracking.status} then predictive: {result.status}",
            "iterations": result.iterations, "objective": float(result.solution["objective"]), "wall_time": wall,
            "record": record, "free": list(model.names)}
    moco = solve_moco(case_request(model, muscles, mesh, out, TOLERANCE, MAX_ITERATIONS), cap, log)
    compare("case1", model, muscles, ours, moco_row(moco, "predictive"), welded=False)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--problems", nargs="+", choices=("arm", "case1"), default=["arm", "case1"])
    parser.add_argument("--arm-mesh", type=int, default=50,
                        help="mesh intervals of the arm problem (both solvers; below 50 its optimum is no motion of the model)")
    parser.add_argument("--arm-tolerance", type=float, default=TOLERANCE,
                        help="IPOPT's tol and constr_viol_tol on the arm, both solvers (ours settles within 1 %% from 1e-6)")
    parser.add_argument("--case-mesh", type=int, default=50, help="mesh intervals of Case 1 (both; the node's default)")
    parser.add_argument("--moco-cap", type=float, default=3600.0, help="s per problem: Moco is stopped there")
    parser.add_argument("--verify-cap", type=float, default=300.0,
                        help="s: the cap of Moco from our arm optimum (both solvers start there; 0: not run)")
    parser.add_argument("--arm-guess-mesh", type=int, default=0,
                        help="the arm's common guess: our optimum on this coarser mesh, refined (default 0: held still)")
    parser.add_argument("--strict-tolerance", type=float, default=1e-6,
                        help="ours again from the common guess at this tol, for the conservative headline (0: not run)")
    parser.add_argument("--verbose", action="store_true", help="print Moco's IPOPT iterations as they come")
    parser.add_argument("--output", type=pathlib.Path, help="directory for the .osim and Moco's solutions (default: a temporary one)")
    options = parser.parse_args(argv)
    if options.strict_tolerance and options.strict_tolerance >= options.arm_tolerance:
        parser.error(f"--strict-tolerance {options.strict_tolerance:g} must be below --arm-tolerance {options.arm_tolerance:g}")
    out = options.output or pathlib.Path(tempfile.mkdtemp(prefix="moco_side_by_side_"))
    model = PitcherModel.build()
    muscles = MuscleSet.build(model)
    log = sys.stdout if options.verbose else None
    for name in options.problems:
        directory = out / name
        directory.mkdir(parents=True, exist_ok=True)
        for stale in directory.glob("moco_*.sto"):
            stale.unlink()
        if name == "arm":
            run_arm(model, muscles, options.arm_mesh, options.moco_cap, options.verify_cap, directory, log,
                    options.arm_tolerance, options.arm_guess_mesh, options.strict_tolerance)
        else:
            run_case1(model, muscles, options.case_mesh, options.moco_cap, directory, log)
    return 0


if __name__ == "__main__":
    sys.exit(main())
