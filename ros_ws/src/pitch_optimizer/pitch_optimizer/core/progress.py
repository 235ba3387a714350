"""Per-iteration progress of an IPOPT solve, for a progress bar of a minutes-long solve.

CasADi calls :class:`IterationReporter` after every IPOPT iteration with the iterate. It
reports the iteration number, the objective, the primal infeasibility (largest violation of
the constraint and variable bounds), the dual infeasibility (largest entry of the Lagrangian's
gradient, sign-aware at active bounds) and the elapsed time to a plain callable, e.g. a ROS
publisher's adapter. Returning False from that callable stops the solve (user abort). It also
stops the solve at its deadline (a wall-clock budget shared by both steps of a case).
"""
from __future__ import annotations

import dataclasses
import time
from typing import Callable

import casadi as ca
import numpy as np


@dataclasses.dataclass(frozen=True)
class Progress:
    phase: str
    iteration: int
    objective: float
    primal_infeasibility: float
    dual_infeasibility: float
    elapsed: float          # s


class IterationReporter(ca.Callback):
    """An ``iteration_callback`` for nlpsol, built once with the NLP; :meth:`begin` arms it
    for each solve with ``report(Progress) -> bool | None`` (or None) and a deadline."""

    def __init__(self, lagrangian_gradient: ca.Function):
        """``lagrangian_gradient``: (x, p, lam_g) -> the gradient of f + lam_g^T g in x."""
        ca.Callback.__init__(self)
        self.nx, self.np, self.ng = (lagrangian_gradient.size1_in(i) for i in range(3))
        self._gradient = lagrangian_gradient
        self.begin((None,) * 4, None, "", None, float("inf"))
        self.construct("iteration_reporter", {})

    def begin(self, bounds: tuple, parameters, phase: str, report: Callable[[Progress], object] | None,
              deadline: float) -> None:
        """Arm for one solve: bounds (lbx, ubx, lbg, ubg), p, and ``deadline`` (time.perf_counter(), s)."""
        self.lbx, self.ubx, self.lbg, self.ubg = bounds
        self.parameters, self.phase, self.report, self.deadline = parameters, phase, report, deadline
        self.iteration = 0
        self.timed_out = False
        self.start = time.perf_counter()

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        name = ca.nlpsol_out(i)
        if name in ("f",):
            return ca.Sparsity.scalar()
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        if name == "lam_p":
            return ca.Sparsity.dense(self.np)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        self.iteration += 1
        if time.perf_counter() > self.deadline:
            self.timed_out = True
            return [1]
        if self.report is None:
            return [0]
        values = dict(zip([ca.nlpsol_out(i) for i in range(ca.nlpsol_n_out())], arg))
        x = np.array(values["x"]).ravel()
        g = np.array(values["g"]).ravel()
        primal = max(
            float(np.max(np.maximum(self.lbg - g, 0.0), initial=0.0)),
            float(np.max(np.maximum(g - self.ubg, 0.0), initial=0.0)),
            float(np.max(np.maximum(self.lbx - x, 0.0), initial=0.0)),
            float(np.max(np.maximum(x - self.ubx, 0.0), initial=0.0)),
        )
        grad = (np.array(self._gradient(values["x"], self.parameters, values["lam_g"])).ravel()
                + np.array(values["lam_x"]).ravel())
        progress = Progress(self.phase, self.iteration - 1, float(values["f"]), primal, float(np.abs(grad).max()),
                            time.perf_counter() - self.start)
        keep_going = self.report(progress)
        return [0 if keep_going is None or keep_going else 1]
