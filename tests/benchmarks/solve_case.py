"""Benchmark: Case 1 from a cold start (tracking, then predictive), and the same with
finite-difference derivatives, side by side in one run.

Run: `source scripts/setup_env.sh && python tests/benchmarks/solve_case.py [--mesh 50]
[--fd-cap 5]` (``--fd-cap 0``: the exact-derivative run and the set-up times only). Prints wall
time, IPOPT iterations, time per iteration, the time IPOPT spent in function evaluations
against the rest (linear algebra and IPOPT itself), and peak RSS.

The finite-difference variant is the way Moco treats an OpenSim model: the mesh-point model
is a black box whose derivatives come from finite differences (CasADi's ``enable_fd``), so no
exact Hessian exists and IPOPT runs limited-memory in both steps. Its wall time is capped at
``--fd-cap`` times the AD run's (the ratio is then a lower bound, printed as such). The AD run
uses the pipeline's defaults: limited-memory in step 1, so step 1 compares the two derivative
modes under the same IPOPT algorithm (its ratio is printed too), and the exact Hessian in step 2.

Set-up, side by side: the time from the request to step 2's first iteration, cold (both
solvers built, step 1 solved) and warm (a second request on the same mesh, at another target
speed, reusing step 1 and step 2's built solver; stopped at that first iteration).
"""
from __future__ import annotations

import argparse
import resource
import sys
import time

from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_optimizer.core.cases import resolve
from pitch_optimizer.core.pipeline import SolverCache, TrackingCache, solve_case


class FirstPredictiveIteration:
    """A progress callback that notes when step 2 starts iterating (and can stop it there)."""

    def __init__(self, stop: bool):
        self.start, self.stop, self.at = time.perf_counter(), stop, None

    def __call__(self, progress):
        if progress.phase == "predictive" and self.at is None:
            self.at = time.perf_counter() - self.start
            return not self.stop
        return True


def timings(result) -> dict:
    """IPOPT statistics of both steps, added."""
    out = {"wall": result.wall_time, "iterations": result.iterations, "function": 0.0, "total": 0.0}
    for step in (result.tracking, result.predictive):
        if step is None:
            continue
        out["function"] += step.function_time
        out["total"] += step.wall_time
    return out


def run(label: str, model, muscles, mesh: int, wall: float, tolerance: float, finite_differences: bool,
        iterations: int = 3000, caches=(None, None)):
    spec = resolve(1, {"mesh_intervals": mesh, "max_wall_time": wall}, {"mesh_intervals": mesh, "max_iterations": iterations, "max_wall_time": wall})
    start = time.perf_counter()
    first = FirstPredictiveIteration(stop=False)
    result = solve_case(model, muscles, spec, report=first, tolerance=tolerance, finite_differences=finite_differences,
                        cache=caches[0], solvers=caches[1])
    t = timings(result)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    per_it = t["wall"] / max(t["iterations"], 1)
    print(f"{label:<34} {result.status:<34} wall {time.perf_counter() - start:7.1f} s, {t['iterations']:5d} iterations, "
          f"{per_it * 1e3:7.1f} ms/iteration, function evaluations {t['function']:6.1f} s of {t['total']:6.1f} s solving, "
          f"peak RSS {rss:6.0f} MiB", flush=True)
    for name, step in (("tracking", result.tracking), ("predictive", result.predictive)):
        if step is not None:
            print(f"  {name:<11} {step.status:<34} {step.iterations:5d} iterations, {step.wall_time:7.1f} s, "
                  f"function evaluations {step.function_time:6.1f} s", flush=True)
    reached = "not reached (stopped before step 2)" if first.at is None else f"{first.at:.1f} s"
    print(f"  set-up (request to step 2's first iteration): {reached}", flush=True)
    return result, t, first.at


def warm_setup(model, muscles, mesh: int, tolerance: float, caches) -> float:
    """Seconds from a second request (40 m/s, same mesh and caches) to its first step-2 iteration."""
    spec = resolve(0, {"target_ball_speed": 40.0, "mesh_intervals": mesh},
                   {"mesh_intervals": mesh, "max_iterations": 3000, "max_wall_time": 3600.0})
    first = FirstPredictiveIteration(stop=True)
    solve_case(model, muscles, spec, report=first, tolerance=tolerance, cache=caches[0], solvers=caches[1])
    return first.at


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--mesh", type=int, default=50)
    parser.add_argument("--fd-cap", type=float, default=5.0)
    parser.add_argument("--tolerance", type=float, default=1e-6)
    args = parser.parse_args(argv)
    print(f"Case 1 (41.6 m/s), {args.mesh} intervals, cold start (tracking then predictive), tol {args.tolerance}")
    model = PitcherModel.build()
    muscles = MuscleSet.build(model)
    caches = (TrackingCache(), SolverCache())
    ad, t_ad, cold = run("exact derivatives (CasADi AD)", model, muscles, args.mesh, 3600.0, args.tolerance, False,
                         caches=caches)
    warm = warm_setup(model, muscles, args.mesh, args.tolerance, caches)
    print(f"set-up to step 2: cold {cold:.1f} s, warm (a second request on this mesh) {warm:.1f} s, "
          f"ratio {cold / warm:.0f}", flush=True)
    del caches   # the FD run builds its own NLPs
    if args.fd_cap <= 0:
        print("finite differences: skipped (--fd-cap 0)")
        return 0
    cap = args.fd_cap * t_ad["wall"]
    # No iteration limit of its own: only the wall-time cap stops it, so a capped ratio is >= fd_cap.
    fd, t_fd, _ = run("finite differences, limited-memory", model, muscles, args.mesh, cap, args.tolerance, True,
                      iterations=10 ** 6)
    bound = "" if fd.converged else " (lower bound: the FD run stopped at its cap)"
    print(f"wall-time ratio FD / AD: {t_fd['wall'] / t_ad['wall']:.1f}{bound}")
    per_iteration = (t_fd["wall"] / max(t_fd["iterations"], 1)) / (t_ad["wall"] / max(t_ad["iterations"], 1))
    print(f"time-per-iteration ratio FD / AD: {per_iteration:.1f}")
    if fd.tracking.converged:
        a, f = ad.tracking, fd.tracking
        step1 = (f.wall_time / max(f.iterations, 1)) / (a.wall_time / max(a.iterations, 1))
        print(f"step 1 (limited-memory in both): wall-time ratio FD / AD {f.wall_time / a.wall_time:.1f}, "
              f"per iteration {step1:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
