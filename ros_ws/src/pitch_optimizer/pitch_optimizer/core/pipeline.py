"""The two-step solve of one case (Attias et al., Section 2.2).

Step 1 tracks the reference pitch (sum of squared joint-angle errors, as MocoTrackingGoal)
from a guess that follows the reference with inverse-dynamics controls; step 2 solves the
predictive problem (Eq. (1), or Eq. (3) with the valgus term) warm-started from step 1. The
result is converged only if both steps are; a failed step's iterate is still returned, marked.

Step 1 only makes step 2's initial guess, so it stops at a loose ``tracking_tolerance`` (1e-2
on the NLP error, the constraint violation and the complementarity), not at step 2's. Measured
on Case 1 (README, "A solve is two steps"): from a step 1 solved to 1e-6, step 2 settled in
local optima of 2.6 to 3.9 times the objective it reaches from the loose one, in as many
iterations or more.

Step 1 also runs IPOPT's limited-memory Hessian by default (``tracking_hessian_approximation``),
step 2 the exact one (``hessian_approximation``). Measured on Case 1 at 50 intervals (README,
"A solve is two steps"): with the exact Hessian step 1 took 459 iterations and ended at a
tracking objective of about 1.2; limited-memory took 135 iterations at less than half the time
per iteration, with no Hessian to build, and tracked the reference closer (0.025). Step 2 with
limited-memory had not converged after 2600 iterations, so it keeps the exact Hessian.

Step 2's Hessian is indefinite at nearly every iteration, and IPOPT regularizes it; its next
iteration first tries the last regularization times ``regularization_decrease`` (IPOPT's
perturb_dec_fact, 1/3 by default). 0.1 took a third fewer iterations in three of four cases at
50 intervals and more in the fourth (to a lower optimum); at 10 intervals it failed in Cases 1
and 2 where 1/3 converged, at 12 the reverse (README, "A solve is two steps"). The default stays
IPOPT's.

A request's support condition (beyond the paper: the feet carry the body weight over the last
share of the motion, ``CaseSpec.support_fraction``) is a constraint of step 2; where IPOPT finds
it infeasible from step 1, step 2 continues: without it first, then with it from that optimum.

With a :class:`SolverCache`, both steps' built solvers serve later requests on the same mesh:
another target speed, W1-W3 or M_ref only changes the NLP's parameters. Building one takes
seconds (core.derivatives), after the mesh point's derivatives are compiled once per model.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet

from .cache import LruCache
from .cases import CaseSpec
from .reference import ReferenceMotion, default_reference
from .solver import HESSIAN_APPROXIMATIONS, SolveResult, Solver, SolverOptions
from .transcription import Goal, Transcription, Weights


@dataclasses.dataclass(frozen=True)
class CaseResult:
    spec: CaseSpec
    tracking: SolveResult
    predictive: SolveResult | None     # None if step 1 failed and step 2 was not attempted
    solution: dict                     # Transcription.unpack of the last step's iterate
    transcription: Transcription
    converged: bool
    status: str
    wall_time: float                   # s, both steps (step 2 only if step 1 was reused)
    tracking_reused: bool = False      # step 1 came from a TrackingCache: not solved again

    @property
    def iterations(self) -> int:
        """IPOPT iterations this solve ran (step 1's only if it was solved here)."""
        own = 0 if self.tracking_reused else self.tracking.iterations
        return own + (self.predictive.iterations if self.predictive else 0)


class TrackingCache(LruCache):
    """Converged step-1 solutions of one model, by everything step 1 depends on: the mesh, the
    reference motion, the effort weights C_i, the tracking tolerance and Hessian, the iteration
    limit and the derivative mode. Step 1 does not depend on the target speed or W1-W3, so a
    node serving many requests solves it once per mesh and reference. Keeps the ``capacity``
    most recently used."""

    def __init__(self, capacity: int = 4):
        super().__init__(capacity)


class SolverCache(LruCache):
    """Built solvers (:class:`~pitch_optimizer.core.solver.Solver`) by transcription signature,
    model and IPOPT options. Each holds its NLP and derivatives: about 50 MB for step 2 at 50
    intervals (1.9 GB when CasADi expanded the whole NLP)."""

    def __init__(self, capacity: int = 8):
        super().__init__(capacity)

    def solver(self, tr: Transcription, options: SolverOptions) -> Solver:
        """The cached solver for ``tr`` and ``options`` (any max_wall_time), built if absent."""
        key = (tr.signature, id(tr.model), id(tr.muscles), dataclasses.replace(options, max_wall_time=0.0))
        found = self.get(key)
        if found is None:
            found = Solver(tr, options)
            self.put(key, found)
        return found


def case_weights(model: PitcherModel, muscles: MuscleSet, spec: CaseSpec) -> Weights:
    """C_i of Eq. (1): the shoulder rotation reserve's, and every other actuator's and muscle's."""
    actuators = np.full(model.nq, spec.c_other)
    actuators[model.names.index("shoulder_rotation_r")] = spec.c_shoulder_rotation
    return Weights(actuators, np.full(len(muscles.names), spec.c_other))


def _support_by_continuation(supported: Transcription, weights: Weights, x0: np.ndarray, failed: SolveResult | None,
                             options: SolverOptions, solvers: SolverCache, report, deadline: float) -> SolveResult:
    """Step 2 with the support condition from the optimum without it (both from ``x0``); the
    result counts the iterations and times of all three attempts (``failed``: the direct one)."""
    free = Transcription(supported.model, supported.muscles, weights,
                         dataclasses.replace(supported.goal, support_points=0), supported.N, supported.finite_differences)
    attempts = [failed] if failed else []
    attempts.append(solvers.solver(free, options).solve(free, x0, report, "unsupported", deadline))
    if attempts[-1].converged:
        attempts.append(solvers.solver(supported, options).solve(supported, attempts[-1].x, report, "supported", deadline))
    return dataclasses.replace(attempts[-1], **{k: sum(getattr(a, k) for a in attempts) for k in
                                                ("iterations", "wall_time", "function_time", "hessian_evaluations")})


def support_points(fraction: float, n_intervals: int) -> int:
    """How many of the last mesh points lie at normalized time >= 1 - ``fraction`` (0 for 0)."""
    if fraction <= 0:
        return 0
    return n_intervals - math.ceil(n_intervals * (1.0 - fraction) - 1e-9) + 1


def solve_case(model: PitcherModel, muscles: MuscleSet, spec: CaseSpec, reference: ReferenceMotion | None = None,
               report=None, tolerance: float = 1e-6, finite_differences: bool = False,
               cache: TrackingCache | None = None, tracking_tolerance: float = 1e-2,
               tracking_hessian_approximation: str = "limited-memory", hessian_approximation: str = "exact",
               solvers: SolverCache | None = None, regularization_decrease: float | None = None,
               support_continuation: str = "on_infeasible") -> CaseResult:
    """Step 1 (to ``tracking_tolerance``, IPOPT's ``tracking_hessian_approximation``) then step 2
    (to ``tolerance``, ``hessian_approximation``) within ``spec.max_wall_time`` together and
    ``spec.max_iterations`` each. With a ``cache``, a converged step 1 of the same inputs is
    reused instead of solved again; with ``solvers``, built solvers are.
    ``regularization_decrease``: step 2's IPOPT perturb_dec_fact (None: IPOPT's 1/3).
    ``support_continuation``: with a support condition (``spec.support_fraction``), step 2 is
    solved with it from step 1 and, if IPOPT finds that infeasible ("on_infeasible"), or at
    once ("always"), by continuation: without it first, then with it from that optimum."""
    start = time.perf_counter()
    deadline = start + spec.max_wall_time
    solvers = solvers if solvers is not None else SolverCache()
    reference = reference or default_reference(model)
    weights = case_weights(model, muscles, spec)
    c = spec.constants
    t_ref = np.linspace(0.0, reference.time[-1], 200)
    q_ref, _, _ = reference.at(t_ref)

    # Both steps' options first: a bad Hessian name is refused before any solve.
    if support_continuation not in ("on_infeasible", "always"):
        raise ValueError(f"support_continuation must be 'on_infeasible' or 'always', not {support_continuation!r}")
    loose = SolverOptions(max_iterations=spec.max_iterations, tolerance=tracking_tolerance,
                          constraint_tolerance=tracking_tolerance, complementarity_tolerance=tracking_tolerance,
                          hessian_approximation=tracking_hessian_approximation)
    tight = SolverOptions(max_iterations=spec.max_iterations, tolerance=tolerance, constraint_tolerance=tolerance,
                          warm_start=True, hessian_approximation=hessian_approximation,
                          regularization_decrease=regularization_decrease)
    key = TrackingCache.key(spec.mesh_intervals, t_ref, q_ref, weights.actuators, weights.muscles, tracking_tolerance,
                            finite_differences, spec.max_iterations,
                            HESSIAN_APPROXIMATIONS.index(tracking_hessian_approximation))
    cached = cache.get(key) if cache is not None else None
    if cached is None:
        tracking = Transcription(model, muscles, weights, Goal(kind="tracking", reference_time=t_ref, reference_q=q_ref),
                                 spec.mesh_intervals, finite_differences)
        mesh_time = np.linspace(0.0, reference.time[-1], spec.mesh_intervals + 1)
        guess = tracking.motion_guess(float(reference.time[-1]), *reference.at(mesh_time))
        step1 = solvers.solver(tracking, loose).solve(tracking, guess, report, "tracking", deadline)
        first = tracking.unpack(step1.x)
        if not step1.converged:
            return CaseResult(spec, step1, None, first, tracking, False, f"tracking: {step1.status}",
                              time.perf_counter() - start)
        if cache is not None:
            cache.put(key, (step1, first))
    else:
        step1, first = cached
    valgus_reference = max(float(np.max(first["valgus"])), 1.0) if spec.w3_valgus else 1.0   # M_ref: step 1's peak
    goal = Goal(
        kind="predictive", target_ball_speed=spec.target_ball_speed, w1_ball_speed=spec.w1_ball_speed,
        w2_foot_speed=spec.w2_foot_speed, w3_valgus=spec.w3_valgus, valgus_reference=valgus_reference,
        valgus_smoothing=c["valgus_smoothing"], foot_speed_reference=c["foot_speed_reference"],
        ball_speed_tolerance=c["ball_speed_tolerance"], foot_speed_tolerance=c["foot_speed_tolerance"],
        duration_bounds=tuple(c["duration_bounds"]), elbow_speed_limit=np.radians(c["elbow_speed_limit"]),
        release_cone=np.radians(c["release_cone"]),
        release_lead_foot_load=model.pitcher.contact["ground_contact_threshold_bw"] * model.body_weight,
        support_points=support_points(spec.support_fraction, spec.mesh_intervals),
        support_load=c["support_load_bw"] * model.body_weight,
    )
    predictive = Transcription(model, muscles, weights, goal, spec.mesh_intervals, finite_differences)
    step2 = None
    if not (goal.support_points and support_continuation == "always"):
        step2 = solvers.solver(predictive, tight).solve(predictive, step1.x, report, "predictive", deadline)
    if goal.support_points and (step2 is None or step2.status == "Infeasible_Problem_Detected"):
        step2 = _support_by_continuation(predictive, weights, step1.x, step2, tight, solvers, report, deadline)
    return CaseResult(spec, step1, step2, predictive.unpack(step2.x), predictive, step2.converged,
                      step2.status, time.perf_counter() - start, cached is not None)

