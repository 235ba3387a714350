"""Benchmark: IPOPT with CasADi's OpenBLAS on one thread against one per core, side by side.

Run: `source scripts/setup_env.sh && python tests/benchmarks/blas_threads.py [--mesh 20]
[--iterations 120]`. Runs the same step-1 (tracking) solve for a fixed number of IPOPT
iterations with each thread count, alternately, and prints per iteration IPOPT's wall time and
its CPU time (all threads of the process: the call's CPU time less the NLP build, which runs on
one thread), and their ratios. The optimizer uses one thread
(``SolverOptions.blas_threads``): what the extra threads cost in CPU, a second solve or the
ROS nodes on the same 2 cores do not get.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_optimizer.core.cases import resolve
from pitch_optimizer.core.pipeline import case_values
from pitch_optimizer.core.problem import declare
from pitch_optimizer.core.reference import default_reference
from pitch_optimizer.core.solver import SolverOptions, solve
from pitch_optimizer.core.transcription import Transcription


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--mesh", type=int, default=20)
    parser.add_argument("--iterations", type=int, default=120)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args(argv)
    model = PitcherModel.build()
    muscles = MuscleSet.build(model)
    spec = resolve(1, {}, {"mesh_intervals": args.mesh, "max_iterations": args.iterations, "max_wall_time": 3600.0})
    reference = default_reference(model)
    tracking = Transcription(model, muscles, declare("tracking", case_values(spec, reference)), args.mesh)
    guess = tracking.motion_guess(float(reference.time[-1]), *reference.at(np.linspace(0.0, reference.time[-1], args.mesh + 1)))
    cores = os.cpu_count() or 1
    print(f"step 1 (tracking), {args.mesh} intervals, {args.iterations} IPOPT iterations, {cores} cores")
    per_iteration = {}
    for _ in range(args.repeats):
        for threads in (1, cores):
            cpu, call = time.process_time(), time.perf_counter()
            result = solve(tracking, guess, SolverOptions(max_iterations=args.iterations, max_wall_time=3600.0,
                                                          blas_threads=threads))
            wall, build = result.wall_time, time.perf_counter() - call - result.wall_time
            cpu = time.process_time() - cpu - build
            n = max(result.iterations, 1)
            per_iteration.setdefault(threads, []).append((wall / n, cpu / n))
            print(f"  OpenBLAS threads {threads}: {result.iterations} iterations, IPOPT wall {wall:6.1f} s "
                  f"({1e3 * wall / n:6.1f} ms/iteration), CPU {cpu:6.1f} s ({1e3 * cpu / n:6.1f} ms/iteration)", flush=True)
    one, many = (np.mean(per_iteration[k], axis=0) for k in (1, cores))
    print(f"per iteration, {cores} threads / 1 thread: wall {many[0] / one[0]:.2f}, CPU {many[1] / one[1]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
