"""Benchmark: IPOPT with MUMPS against fatrop (CasADi's structure-exploiting OCP solver), side by side.

Run: `source scripts/setup_env.sh && python tests/benchmarks/ocp_solvers.py [--stages 50]
[--iterations 30]`. fatrop factors the KKT system stage by stage (a Riccati recursion on dense
blocks); it needs the dynamics explicit, x_{k+1} = F(x_k, u_k), which the pitching
transcription's trapezoidal defects are not. So before rewriting the transcription, this
measures the time per iteration of both solvers on a synthetic OCP of the pitching NLP's stage
sizes (from ``core.transcription.BLOCKS``: states q, v, a, act and the duration; controls u, e,
lam, gamma and the next point's a, which the explicit form of the trapezoidal rule needs; path
constraints the inverse-dynamics residual and the rear foot's three levels). Its stages couple
as sparsely as the pitching NLP's (sparse linear dynamics plus a nonlinearity per state; the
two Lagrangian-Hessian nonzero counts per stage are in docs/benchmarks.md). Exact Hessians, one
OpenBLAS thread; prints per solver
ms per iteration, the Hessian's nonzeros per stage, and the ratio.
"""
from __future__ import annotations

import argparse
import time

import casadi as ca
import numpy as np

from pitch_optimizer.core.solver import set_blas_threads
from pitch_optimizer.core.transcription import BLOCKS


def stage_sizes() -> tuple[int, int, int]:
    """States, controls and path constraints per stage of the pitching OCP in explicit form."""
    rows = {name: n for name, n, _ in BLOCKS}
    states = rows["q"] + rows["v"] + rows["a"] + rows["act"] + 1
    controls = rows["u"] + rows["e"] + rows["lam"] + rows["gamma"] + rows["a"]
    path = rows["q"] + 3 * rows["lam"]   # inverse-dynamics residual; rear foot at position, velocity, acceleration
    return states, controls, path


def synthetic_ocp(stages: int, seed: int = 0):
    """A random OCP of the pitching stage sizes: NLP dict, bounds, and which constraints are equalities."""
    nx, nu, ng = stage_sizes()
    rng = np.random.default_rng(seed)
    density = 0.05

    def matrix(rows, cols):
        values = rng.normal(size=(rows, cols)) * (rng.random((rows, cols)) < density)
        return ca.DM(values) / np.sqrt(max(1.0, density * cols))

    A, B, C, D = matrix(nx, nx), matrix(nx, nu), matrix(ng, nx), matrix(ng, nu)
    x, u, h = ca.SX.sym("x", nx), ca.SX.sym("u", nu), 0.02
    step = ca.Function("F", [x, u], [x + h * (A @ x + B @ u + ca.sin(x))])
    path = ca.Function("G", [x, u], [ca.sin(C @ x + D @ u)])
    X = [ca.MX.sym(f"x{k}", nx) for k in range(stages + 1)]
    U = [ca.MX.sym(f"u{k}", nu) for k in range(stages)]
    w, g, lbg, ubg, equality, f = [], [], [], [], [], 0
    for k in range(stages):
        w += [X[k], U[k]]
        g += [X[k + 1] - step(X[k], U[k]), path(X[k], U[k])]
        lbg += [0.0] * nx + [-0.5] * ng
        ubg += [0.0] * nx + [0.5] * ng
        equality += [True] * nx + [False] * ng
        f += 1e-3 * ca.sumsqr(U[k]) + ca.sumsqr(X[k] - 1.0)
    w.append(X[-1])
    f += 10.0 * ca.sumsqr(X[-1] - 2.0)
    nlp = {"x": ca.vertcat(*w), "f": f, "g": ca.vertcat(*g)}
    n = nlp["x"].shape[0]
    lbx, ubx = np.full(n, -10.0), np.full(n, 10.0)
    lbx[:nx] = ubx[:nx] = 0.0   # initial state fixed
    return nlp, (lbx, ubx, np.array(lbg), np.array(ubg)), equality


def run(solver_name: str, nlp, bounds, equality, iterations: int) -> dict:
    """Build and solve once: wall time of the solve per iteration (s), the Hessian's nonzeros."""
    if solver_name == "ipopt":
        options = {"ipopt": {"linear_solver": "mumps", "max_iter": iterations, "print_level": 0}}
    else:
        options = {"structure_detection": "auto", "equality": equality, "fatrop": {"max_iter": iterations, "print_level": 0}}
    start = time.perf_counter()
    solver = ca.nlpsol(solver_name, solver_name, nlp, {**options, "expand": True, "print_time": False})
    build = time.perf_counter() - start
    lbx, ubx, lbg, ubg = bounds
    start = time.perf_counter()
    solver(x0=0.1, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    wall = time.perf_counter() - start
    stats = solver.stats()
    n = max(int(stats["iter_count"]), 1)
    return {"build": build, "iterations": n, "per_iteration": wall / n,
            "hessian_nonzeros": solver.get_function("nlp_hess_l").sparsity_out(0).nnz(),
            "functions": sum(v for k, v in stats.items() if k.startswith("t_wall_nlp_")) / n}


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--stages", type=int, default=50)
    parser.add_argument("--iterations", type=int, default=30)
    args = parser.parse_args(argv)
    set_blas_threads(1)
    nx, nu, ng = stage_sizes()
    print(f"a synthetic OCP of the pitching stage sizes: {args.stages} stages, {nx} states, {nu} controls, "
          f"{ng} path constraints; {args.iterations} iterations at most", flush=True)
    nlp, bounds, equality = synthetic_ocp(args.stages)
    results = {name: run(name, nlp, bounds, equality, args.iterations) for name in ("ipopt", "fatrop")}
    print(f"Lagrangian Hessian: {results['ipopt']['hessian_nonzeros'] / args.stages:.0f} nonzeros per stage "
          "(IPOPT's triangle)", flush=True)
    for name, r in results.items():
        print(f"{name}: build {r['build']:5.1f} s, {r['iterations']} iterations, "
              f"{1e3 * r['per_iteration']:6.1f} ms/iteration ({1e3 * r['functions']:5.1f} in functions)", flush=True)
    print(f"time per iteration fatrop / IPOPT: "
          f"{results['fatrop']['per_iteration'] / results['ipopt']['per_iteration']:.2f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
