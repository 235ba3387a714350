"""Benchmark: Case 1 from a cold start (tracking, then predictive), and the same with
finite-difference derivatives, side by side in one run.

Run: `source scripts/setup_env.sh && python tests/benchmarks/solve_case.py [--mesh 50]
[--fd-cap 5]`. Prints wall time, IPOPT iterations, time per iteration, the time IPOPT spent in
function evaluations against the rest (linear algebra and IPOPT itself), and peak RSS.

The finite-difference variant is the way Moco treats an OpenSim model: the mesh-point model
is a black box whose derivatives come from finite differences (CasADi's ``enable_fd``), so no
exact Hessian exists and IPOPT runs limited-memory in both steps. Its wall time is capped at
``--fd-cap`` times the AD run's (the ratio is then a lower bound, printed as such). The AD run
uses the pipeline's defaults: limited-memory in step 1, so step 1 compares the two derivative
modes under the same IPOPT algorithm (its ratio is printed too), and the exact Hessian in step 2.
"""
from __future__ import annotations

import argparse
import resource
import sys
import time

from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_optimizer.core.cases import resolve
from pitch_optimizer.core.pipeline import solve_case


def timings(result) -> dict:
    """IPOPT statistics of both steps, added."""
    out = {"wall": result.wall_time, "iterations": result.iterations, "function": 0.0, "total": 0.0}
    for step in (result.tracking, result.predictive):
        if step is None:
            continue
        out["function"] += step.function_time
        out["total"] += step.wall_time
    return out


def run(label: str, mesh: int, wall: float, tolerance: float, finite_differences: bool, iterations: int = 3000):
    model = PitcherModel.build()
    muscles = MuscleSet.build(model)
    spec = resolve(1, {"mesh_intervals": mesh, "max_wall_time": wall}, {"mesh_intervals": mesh, "max_iterations": iterations, "max_wall_time": wall})
    start = time.perf_counter()
    result = solve_case(model, muscles, spec, tolerance=tolerance, finite_differences=finite_differences)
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
    return result, t


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--mesh", type=int, default=50)
    parser.add_argument("--fd-cap", type=float, default=5.0)
    parser.add_argument("--tolerance", type=float, default=1e-6)
    args = parser.parse_args(argv)
    print(f"Case 1 (41.6 m/s), {args.mesh} intervals, cold start (tracking then predictive), tol {args.tolerance}")
    ad, t_ad = run("exact derivatives (CasADi AD)", args.mesh, 3600.0, args.tolerance, False)
    cap = args.fd_cap * t_ad["wall"]
    # No iteration limit of its own: only the wall-time cap stops it, so a capped ratio is >= fd_cap.
    fd, t_fd = run("finite differences, limited-memory", args.mesh, cap, args.tolerance, True, iterations=10 ** 6)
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
