"""IPOPT on a :class:`~pitch_optimizer.core.transcription.Transcription`, with exact derivatives.

CasADi differentiates the NLP algorithmically (skeleton, muscles, contact): first and second
derivatives are exact, no finite differences. They are assembled from one mesh point's
(core.derivatives), compiled to machine code once per model (core.compiled,
``SolverOptions.compiled_derivatives``) or evaluated by CasADi's virtual machine. A
finite-difference node function stays a black box inside CasADi's own derivatives of the NLP.
``SolverOptions.hessian_approximation`` chooses IPOPT's Hessian: "exact" (CasADi's) or
"limited-memory" (IPOPT's L-BFGS from the exact gradients, as Moco's default; no Hessian is
built or evaluated, and the only choice with finite differences).
MUMPS is the linear solver (HSL is not available here). The options are parameters of
:func:`solve`, not literals.

MUMPS runs on the OpenBLAS that CasADi bundles, which starts a thread per core by default.
:meth:`Solver.solve` sets ``SolverOptions.blas_threads`` (1) first: the other cores stay free for
a second solve or the ROS nodes, and since the thread count changes the rounding, hence the
solution, a case gives the same pitch on any machine (docs/decisions.md, BLAS threads).

Rounding still differs between machines (CPUs, libraries), and with it IPOPT's path: its
iteration counts, restorations, the digits of an optimum. ``PITCH_ROUNDING`` chooses a second
rounding regime for every solve of a process and of the processes it starts (:data:`ROUNDING_REGIMES`),
so that a test or a claim resting on one machine's path shows up on this one:
``PITCH_ROUNDING=perturbed ./scripts/test``.
"""
from __future__ import annotations

import ctypes
import dataclasses
import functools
import os
import pathlib
import threading
import time

import casadi as ca
import numpy as np

from .compiled import compiler, default_cache_directory
from .derivatives import NlpDerivatives
from .progress import IterationReporter
from .transcription import Transcription


HESSIAN_APPROXIMATIONS = ("exact", "limited-memory")

# PITCH_ROUNDING -> the defaults of SolverOptions it sets: another rounding, as another machine's,
# not another problem. "perturbed" (the suite's second regime): every initial guess moved by a
# relative 1e-9 (seeded, so repeatable; below every tolerance the project solves to).
# "two_threads": MUMPS's BLAS on 2 threads (not beside another solve: OpenBLAS's idle threads
# spin, docs/decisions.md, BLAS threads). Each alone moves IPOPT's path (docs/decisions.md,
# rounding regimes).
ROUNDING_REGIMES = {
    "default": {"guess_perturbation": 0.0, "blas_threads": 1},
    "perturbed": {"guess_perturbation": 1e-9, "blas_threads": 1},
    "two_threads": {"guess_perturbation": 0.0, "blas_threads": 2},
}


def rounding_regime() -> str:
    """The regime ``PITCH_ROUNDING`` names (unset or empty: "default"); another name is refused."""
    name = os.environ.get("PITCH_ROUNDING", "") or "default"
    if name not in ROUNDING_REGIMES:
        raise ValueError(f"PITCH_ROUNDING must be one of {tuple(ROUNDING_REGIMES)}, not {name!r}")
    return name


def _regime_default(key: str):
    return dataclasses.field(default_factory=lambda: ROUNDING_REGIMES[rounding_regime()][key])


def perturbed_guess(x0: np.ndarray, relative: float, seed: int = 0) -> np.ndarray:
    """``x0`` with each entry moved by up to ``relative`` of its size (at least of 1), seeded."""
    step = np.random.default_rng(seed).uniform(-relative, relative, np.shape(x0))
    return np.asarray(x0, dtype=float) + step * np.maximum(np.abs(x0), 1.0)


@dataclasses.dataclass(frozen=True)
class SolverOptions:
    max_iterations: int = 1000
    tolerance: float = 1e-6
    constraint_tolerance: float = 1e-6
    complementarity_tolerance: float | None = None   # IPOPT's compl_inf_tol; None: IPOPT's default
    max_wall_time: float = 600.0      # s
    warm_start: bool = False          # start close to x0 (small bound push, small mu)
    print_level: int = 0
    blas_threads: int = _regime_default("blas_threads")   # threads of CasADi's OpenBLAS (MUMPS's dense kernels); 0: leave as is
    guess_perturbation: float = _regime_default("guess_perturbation")   # relative move of x0 (perturbed_guess); 0: none
    hessian_approximation: str = "exact"   # or "limited-memory" (IPOPT's L-BFGS)
    regularization_decrease: float | None = None   # IPOPT's perturb_dec_fact; None: IPOPT's (1/3)
    compiled_derivatives: bool = True  # compile the mesh point's derivatives (core.compiled) if a C compiler exists

    def __post_init__(self):
        if self.hessian_approximation not in HESSIAN_APPROXIMATIONS:
            raise ValueError(f"hessian_approximation must be one of {HESSIAN_APPROXIMATIONS}, "
                             f"not {self.hessian_approximation!r}")
        if self.regularization_decrease is not None and not 0.0 < self.regularization_decrease < 1.0:
            raise ValueError(f"regularization_decrease must be in (0, 1), not {self.regularization_decrease}")


@dataclasses.dataclass(frozen=True)
class Attempt:
    """One IPOPT run, by IPOPT's own statistics: ``iterations`` (its iteration count) and
    ``reports`` (the iterates it passed to the iteration callback: one per iteration from 0, and
    more where it enters a restoration phase)."""
    phase: str
    iterations: int
    reports: int


@dataclasses.dataclass(frozen=True)
class SolveResult:
    x: np.ndarray
    converged: bool
    status: str                       # IPOPT's return status
    iterations: int
    objective: float
    wall_time: float                  # s
    function_time: float              # s in the NLP's functions and derivatives (the rest of
                                      # wall_time: linear algebra, IPOPT itself, progress reports)
    hessian_evaluations: int = 0      # calls of the exact Hessian (0 with limited-memory)
    attempts: tuple[Attempt, ...] = ()   # the IPOPT runs behind this result, in order (one for a plain solve)


def _loaded_openblas():
    """CasADi's OpenBLAS if it is loaded, taken by the name it was loaded by (no second copy)."""
    for path in sorted(pathlib.Path(ca.__file__).parent.glob("libcasadi-tp-openblas*")):
        try:
            return ctypes.CDLL(path.name, mode=os.RTLD_NOLOAD | os.RTLD_LAZY)
        except OSError:     # not a name it was loaded by
            continue
    return None


@functools.cache
def _casadi_openblas():
    """The OpenBLAS that CasADi's IPOPT and MUMPS run on, or None where CasADi links another BLAS.

    The wheel ships it under several file names (not links). Opening one by its path loads a
    second copy once IPOPT has loaded the first, and MUMPS never reads that copy's thread count.
    So it is taken from the loaded libraries, after loading the IPOPT plugin if need be."""
    found = _loaded_openblas()
    if found is None:
        ca.load_nlpsol("ipopt")
        found = _loaded_openblas()
    return found


def set_blas_threads(threads: int) -> bool:
    """Set the thread count of CasADi's OpenBLAS for this process; False if it has none."""
    library = _casadi_openblas()
    if library is None:
        return False
    library.openblas_set_num_threads(int(threads))
    return True


def blas_threads() -> int | None:
    """The thread count of CasADi's OpenBLAS now, or None if it has none."""
    library = _casadi_openblas()
    return None if library is None else int(library.openblas_get_num_threads())


class Solver:
    """IPOPT built once for a transcription's NLP, then solved from any transcription of the same
    signature (another target speed, W1-W3 or M_ref: the NLP's parameters). Building assembles the
    NLP's derivatives from one mesh point's (core.derivatives); the first build of a model compiles
    them (core.compiled). ``options.max_wall_time`` is enforced per solve, by the iteration callback,
    so a built solver serves any budget. One solve at a time."""

    def __init__(self, tr: Transcription, options: SolverOptions = SolverOptions()):
        self.signature, self.model, self.muscles, self.options = tr.signature, tr.model, tr.muscles, options
        ipopt = {
            "max_iter": options.max_iterations,
            "tol": options.tolerance,
            "constr_viol_tol": options.constraint_tolerance,
            "linear_solver": "mumps",
            "print_level": options.print_level,
            "hessian_approximation": "limited-memory" if tr.finite_differences else options.hessian_approximation,
        }
        if options.complementarity_tolerance is not None:
            ipopt["compl_inf_tol"] = options.complementarity_tolerance
        if options.regularization_decrease is not None:
            ipopt["perturb_dec_fact"] = options.regularization_decrease
        if options.warm_start:
            ipopt.update({"bound_push": 1e-8, "bound_frac": 1e-8, "mu_init": 1e-4})
        nlp, options_nlp = tr.nlp, {"print_time": False, "ipopt": ipopt}
        if tr.finite_differences:   # CasADi's derivatives of the MX NLP around the black-box node function
            lam = ca.MX.sym("lam_g", nlp["g"].shape[0])
            gradient = ca.Function("lagrangian_gradient", [nlp["x"], nlp["p"], lam],
                                   [ca.gradient(nlp["f"] + ca.dot(lam, nlp["g"]), nlp["x"])])
        else:                       # exact, assembled from one mesh point (core.derivatives)
            compile_here = default_cache_directory() if options.compiled_derivatives and compiler() else None
            derivatives = NlpDerivatives(tr, compile_here)
            options_nlp.update(derivatives.options())
            gradient = derivatives.lagrangian_gradient
        monitor = IterationReporter(gradient)
        self.nlpsol = ca.nlpsol("pitch", "ipopt", nlp, {**options_nlp, "iteration_callback": monitor})
        self.monitor = monitor   # after nlpsol: it must outlive the nlpsol, which calls it (see __del__)
        self._lock = threading.Lock()

    def __del__(self):
        # CasADi holds no Python reference to the callback: release the nlpsol first, even when
        # the interpreter tears objects down in any order at exit.
        self.nlpsol = None

    def solve(self, tr: Transcription, x0: np.ndarray, report=None, phase: str = "", deadline: float | None = None) -> SolveResult:
        """Solve ``tr`` from ``x0``; ``converged`` is True only for IPOPT's Solve_Succeeded.
        ``report``, if given, receives a :class:`~pitch_optimizer.core.progress.Progress` after
        every iteration (returning False stops the solve). The solve stops at ``deadline``
        (time.perf_counter(), s; default: now plus ``options.max_wall_time``) with the status
        Maximum_WallTime_Exceeded."""
        if tr.signature != self.signature or tr.model is not self.model or tr.muscles is not self.muscles:
            raise ValueError("this solver was built for another NLP (mesh, model, weights or goal structure)")
        if self.options.blas_threads:
            set_blas_threads(self.options.blas_threads)
        with self._lock:
            start = time.perf_counter()
            if self.options.guess_perturbation:
                x0 = perturbed_guess(x0, self.options.guess_perturbation)
            self.monitor.begin((tr.lbx, tr.ubx, tr.lbg, tr.ubg), tr.parameter_values, phase, report,
                               start + self.options.max_wall_time if deadline is None else deadline)
            result = self.nlpsol(x0=x0, p=tr.parameter_values, lbx=tr.lbx, ubx=tr.ubx, lbg=tr.lbg, ubg=tr.ubg)
            stats = self.nlpsol.stats()
            status = "Maximum_WallTime_Exceeded" if self.monitor.timed_out else stats["return_status"]
            iterations = int(stats["iter_count"])
            return SolveResult(
                x=np.array(result["x"]).ravel(),
                converged=status == "Solve_Succeeded",
                status=status,
                iterations=iterations,
                objective=float(result["f"]),
                wall_time=time.perf_counter() - start,
                function_time=sum(v for k, v in stats.items() if k.startswith("t_wall_nlp_")),
                hessian_evaluations=int(stats.get("n_call_nlp_hess_l", 0)),
                attempts=(Attempt(phase, iterations, len(stats.get("iterations", {}).get("obj", ()))),),
            )


def solve(tr: Transcription, x0: np.ndarray, options: SolverOptions = SolverOptions(), report=None, phase: str = "") -> SolveResult:
    """Build a :class:`Solver` for ``tr`` and solve it once (see :meth:`Solver.solve`)."""
    return Solver(tr, options).solve(tr, x0, report, phase)
