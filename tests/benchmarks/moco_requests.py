"""Our declared problems as OpenSim Moco problems: the JSON requests of moco_solve.py for the
side-by-side benchmark (moco_side_by_side.py), built from our declarations (cases.yaml:
``throwing_arm``, and Case 1's formulation ``paper``; core.terms, core.pipeline ``solve_case``).

ROS-free and opensim-free (moco_solve.py imports opensim in its own process). Every term of
the two declared steps maps to Moco; a term this module does not know is refused
(NotImplementedError), so a change of the declaration cannot pass unmapped.

============================  ===================================================================
term                          Moco
============================  ===================================================================
effort (Eq. 1)                MocoControlGoal, weight 1, per control C_i: ``/forceset/<actuator>``,
                              ``/forceset/<muscle>`` (the Effort term's weight, coordinate_weights)
objective_scale               every cost goal's weight times it (the step's whole cost)
joint_angle_tracking          MocoStateTrackingGoal on the 34 ``/value`` states, weight 1/tf (tf
                              fixed at the reference duration): Moco integrates sum (q - q_ref)^2
                              (MocoStateTrackingGoal.cpp, calcIntegrandImpl) by the trapezoidal
                              rule on the mesh, ours trapz(...)/tf. The reference table holds the
                              term's reference at our mesh points (its own linear interpolation of
                              its 200 samples); Moco's GCV spline (degree 5, error variance 0)
                              passes through them, so the integrands agree at every mesh point
                              (checked at step 1's guess, 5 intervals: 1.80992e-7 both; the
                              effort there, after IPOPT's bound push, 0.00902849 both).
ball_speed                    MocoFinalOutputGoal, endpoint constraint, ``/bodyset/ball|linear_
                              velocity`` (its norm) in [target - tol, target + tol]
release_direction             the same output's X component (index 0) >= cos(cone) (target + tol)
lead_foot_planted_at_release  MocoFinalOutputGoal on the sum (second output, "addition") of the
                              lead spheres' ``sphere_force`` vertical components (SpatialVec index
                              4: force Y, OpenSim's up) >= threshold x BW
lead_foot_still_at_release    three MocoFinalOutputGoals on ``/bodyset/foot_l|linear_velocity``
                              (our foot_vel: the foot_l frame's origin), index 0, 1, 2, in +-tol
initial_activation            MocoInitialActivationGoal, endpoint constraint (a(0) = e(0))
coordinate_bound              the coordinate's state bounds, narrowed (ours: a constraint row per
                              mesh point; the same feasible set)
lead_foot_speed (W2)          MocoFinalOutputGoal cost, the same output's norm, exponent 2,
                              weight W2 / v_ref^2
inverse_dynamics, rear_foot_  the model (PointConstraint of the rear foot, the spheres, the
position/velocity/accele-     actuators, the DGF muscles) in Moco's implicit multibody dynamics,
ration, collocation           trapezoidal; the constraint at its three levels at every mesh point,
                              by Bordalba et al. 2023's projection (see below)
initial_pose                  MocoInitialBounds: q(0) the start pose, speeds 0
coordinate_speed              the elbow speed's state bounds
durations                     step 1 fixed at the reference duration, step 2 duration_bounds
step 1 guess                  ours (solve_case's: the reference at the mesh points, inverse-
                              dynamics controls), by OpenSim path; step 2 from step 1's solution
============================  ===================================================================

What the mapping does not reproduce exactly:

- ball_speed_error (W1) is left out: Moco's output goals cannot offset an output by the target.
  With the ball_speed constraint it is at most W1 (tol/target)^2 = 8.7e-11 (Case 1; checked
  below to stay under 1e-9).
- lead_foot_speed: ours is W2 (|v|^2 + 1e-12) / v_ref^2, a constant 5e-12 above Moco's.
- release_direction: ours bounds v_x by cos(cone) |v|, Moco by cos(cone) (target + tol): Moco's
  feasible set lies inside ours, the boundaries within 2 cos(cone) tol = 2.0e-4 m/s of v_x.
- rear_foot_pushes (lam_z >= 0) is not enforced: Moco bounds all of a phase's Lagrange
  multipliers at once (MocoProblem::setMultiplierBounds) and a PointConstraint's force is no
  Output a path constraint could bound. The multipliers are bounded by +-MULTIPLIER_BOUND (ours:
  unbounded; Moco's default +-1000 N is about the body weight, and our step-1 guess reaches 2.6 kN);
  Simbody's multiplier is minus the force on the foot: the rear foot pulls where the solution's
  ``lambda_*_p1`` column (ground Y, up) is positive.
- The kinematic constraint: Moco refuses its Posa 2016 method (ours: the velocity correction
  J^T gamma in the q defects) with the trapezoidal scheme ("Expected the 'hermite-simpson'
  transcription scheme when using the Posa et al. 2016 method"), so moco_solve.py uses
  Bordalba 2023 with Moco's defaults: per interval, projection states and slacks (bounds +-1e-3)
  and a cost 1e-6 x the squared projection distance (the objective term "state_projection":
  2e-11 and 4e-11 in the tiny-mesh check, 5 intervals, 3 iterations per step).
- Wide explicit bounds where ours has none: speeds +-SPEED_BOUND (but the elbow's limit),
  implicit accelerations +-ACCELERATION_BOUND (the side-by-side's values; Moco's defaults 50 and
  1000 may bind).
- The step-1 guess is ours, the rear-foot force as Moco's multipliers (Simbody's sign, converted
  in moco_solve.py); Moco's projection states and slacks start at its bounds guess.
- Solver settings, Moco's defaults against ours (solve_case): finite differences and IPOPT's
  limited-memory Hessian in both steps (ours: exact derivatives; limited-memory in step 1, exact
  Hessian in step 2); no IPOPT warm start in step 2 (ours: warm_start). Tolerances as ours:
  step 1 solve_case's ``tracking_tolerance``, step 2 the ``tolerance`` asked. Moco sets IPOPT's
  tol, constr_viol_tol, dual_inf_tol, compl_inf_tol and the acceptable_* to it; ours sets tol
  and constr_viol_tol (and compl_inf_tol in step 1), the others at IPOPT's defaults.
"""
from __future__ import annotations

import inspect
import math
import pathlib
import types

import numpy as np

from pitch_model.core.actuators import Actuators
from pitch_model.core.opensim_export import coordinate_paths, export, to_ground
from pitch_optimizer.core import pipeline
from pitch_optimizer.core.cases import resolve
from pitch_optimizer.core.node_model import LEAD_SPHERES
from pitch_optimizer.core.problem import declare
from pitch_optimizer.core.reference import default_reference
from pitch_optimizer.core.terms import HeldCoordinates, Parameter
from pitch_optimizer.core.transcription import Transcription

SPEED_BOUND = 1000.0              # rad/s on speeds without a limit: Moco's default (50) would bind
ACCELERATION_BOUND = 1e5          # rad/s^2 on Moco's implicit accelerations: its default (1000) would bind
MULTIPLIER_BOUND = 1e5            # N, on each rear-foot multiplier (ours: unbounded)
DROPPED_BOUND = 1e-9              # a cost term left out must stay below this at any feasible point
BALL = "/bodyset/ball|linear_velocity"
FOOT = "/bodyset/foot_l|linear_velocity"
# The export's SmoothSphereHalfSpaceForces are named <sphere>_contact (pitch_model.opensim_side.build).
SPHERE_FORCES = [f"/forceset/{name}_contact|sphere_force" for name, _ in LEAD_SPHERES]
# Terms the model and the transcription carry (no goal of their own), bounds read from our NLP's.
IN_THE_MODEL = {"inverse_dynamics", "rear_foot_position", "rear_foot_velocity", "rear_foot_acceleration", "collocation"}
VARIABLE_BOUNDS = {"initial_pose", "coordinate_speed", "held_coordinates"}
NOT_EXPRESSIBLE = {"rear_foot_pushes"}


def _bounds(lower: np.ndarray, upper: np.ndarray, wide: float) -> list:
    """[lower, upper, value at t = 0 or None] of one variable over the mesh (Moco: one MocoBounds
    for the phase, a MocoInitialBounds), each infinite side at +-``wide``."""
    uniform = np.all(lower[1:] == lower[1]) and np.all(upper[1:] == upper[1])
    if not uniform or (lower[0] != upper[0] and (lower[0], upper[0]) != (lower[1], upper[1])):
        raise NotImplementedError("a bound that changes along the mesh other than at t = 0")
    return [max(float(lower[1]), -wide), min(float(upper[1]), wide), float(lower[0]) if lower[0] == upper[0] else None]


def free_coordinates(model, problem) -> list[str]:
    """The coordinates ``problem`` moves: all, or those its held_coordinates term leaves free
    (the others are welds in Moco's model)."""
    held = next((t for t in problem.bounds if isinstance(t, HeldCoordinates)), None)
    return [n for n in model.names if held is None or n in held.free]


def step_request(model, muscles, problem, tr, tolerance: float, solution: pathlib.Path) -> dict:
    """One declared step (its transcription ``tr``) as moco_solve.py's step: bounds, goals,
    solver tolerance."""
    paths, actuators = coordinate_paths(model), Actuators.of(model)
    lower, upper = tr.unpack(tr.lbx), tr.unpack(tr.ubx)
    states, controls, weights, goals = {}, {}, {}, []
    for k, name in ((model.names.index(n), n) for n in free_coordinates(model, problem)):
        states[f"{paths[name]}/value"] = _bounds(lower["q"][:, k], upper["q"][:, k], math.inf)
        states[f"{paths[name]}/speed"] = _bounds(lower["v"][:, k], upper["v"][:, k], SPEED_BOUND)
        controls[f"/forceset/{actuators.names[k]}"] = _bounds(lower["u"][:, k], upper["u"][:, k], math.inf)[:2]
    for j, name in enumerate(muscles.names):
        states[f"/forceset/{name}/activation"] = _bounds(lower["act"][:, j], upper["act"][:, j], math.inf)
        controls[f"/forceset/{name}"] = _bounds(lower["e"][:, j], upper["e"][:, j], math.inf)[:2]
    value, scale = dict(problem.parameters), problem.objective_scale

    def number(field):
        return value[field.name] if isinstance(field, Parameter) else float(field)

    step = {"name": problem.name.split("/")[1], "duration": list(problem.duration), "tolerance": tolerance,
            "states": states, "controls": controls, "control_weights": weights, "final_outputs": goals,
            "solution": str(solution)}
    ball = next((t for t in problem.constraints if t.name == "ball_speed"), None)
    for term in (*problem.objectives, *problem.constraints):
        if term.name == "effort":
            own = dict(term.coordinate_weights)
            weights.update({f"/forceset/{actuators.names[model.names.index(n)]}": scale * float(own.get(n, term.weight))
                            for n in free_coordinates(model, problem)})
            weights.update({f"/forceset/{n}": scale * float(term.weight) for n in muscles.names})
        elif term.name == "joint_angle_tracking":
            if problem.duration[0] != problem.duration[1]:
                raise NotImplementedError("joint_angle_tracking divides by tf: Moco's weight 1/tf needs tf fixed")
            t = np.linspace(0.0, term.time[-1], tr.M)   # the term's samples: our mesh points (terms.py)
            step["state_tracking"] = {"weight": scale / problem.duration[0], "time": t.tolist(), "values": {
                f"{paths[n]}/value": np.interp(t, term.time, term.q[:, k]).tolist() for k, n in enumerate(model.names)}}
        elif term.name == "ball_speed_error":
            bound = scale * number(term.weight) * (ball.tolerance / number(term.target)) ** 2 if ball else math.inf
            if bound > DROPPED_BOUND:
                raise NotImplementedError(f"ball_speed_error: not expressible in Moco, and {bound:.2g} with ball_speed")
        elif term.name == "lead_foot_speed":
            goals.append({"name": term.name, "output": FOOT, "exponent": 2,
                          "weight": scale * number(term.weight) / term.reference ** 2})
        elif term.name == "ball_speed":
            target = number(term.target)
            goals.append({"name": term.name, "output": BALL,
                          "bounds": [target - term.tolerance, target + term.tolerance]})
        elif term.name == "release_direction":
            # v_x >= cos(cone) |v|, with |v| at most target + tol (ball_speed): Moco's set inside ours.
            least = math.cos(math.radians(term.cone)) * (number(ball.target) + ball.tolerance)
            goals.append({"name": term.name, "output": BALL, "index": 0, "bounds": [least, math.inf]})
        elif term.name == "lead_foot_planted_at_release":
            least = model.pitcher.contact["ground_contact_threshold_bw"] * model.body_weight
            goals.append({"name": term.name, "output": SPHERE_FORCES[0], "second_output": SPHERE_FORCES[1],
                          "operation": "addition", "index": 4, "bounds": [least, math.inf]})
        elif term.name == "initial_activation":
            step["initial_activation"] = True
        elif term.name == "coordinate_bound":
            path = f"{paths[term.coordinate]}/value"
            least, most = term.bounds(types.SimpleNamespace(model=model))
            states[path] = [max(states[path][0], least), min(states[path][1], most), states[path][2]]
        elif term.name == "lead_foot_still_at_release":
            goals.extend({"name": f"{term.name}_{axis}", "output": FOOT, "index": i,
                          "bounds": [-term.tolerance, term.tolerance]} for i, axis in enumerate("xyz"))
        elif term.name not in IN_THE_MODEL:
            raise NotImplementedError(f"no Moco mapping for the term {term.name!r}")
    unknown = {t.name for t in problem.bounds} - VARIABLE_BOUNDS - NOT_EXPRESSIBLE
    if unknown:
        raise NotImplementedError(f"no Moco mapping for the bounds {sorted(unknown)}")
    return step


def guess_request(model, muscles, problem, guess: dict) -> dict:
    """A guess (Transcription.unpack of x) by OpenSim path, of ``problem``'s free coordinates; the
    rear-foot force too where the rear foot carries one."""
    paths, actuators = coordinate_paths(model), Actuators.of(model)
    given = {"time": guess["time"].tolist(), "states": {}, "controls": {}, "derivatives": {}}
    free = free_coordinates(model, problem)
    if len(free) == model.nq:
        given["rear_foot_force"] = [to_ground(force) for force in guess["lam"]]   # to_ground: a rotation
    for k, name in ((model.names.index(n), n) for n in free):
        given["states"][f"{paths[name]}/value"] = guess["q"][:, k].tolist()
        given["states"][f"{paths[name]}/speed"] = guess["v"][:, k].tolist()
        given["derivatives"][f"{paths[name]}/accel"] = guess["a"][:, k].tolist()
        given["controls"][f"/forceset/{actuators.names[k]}"] = guess["u"][:, k].tolist()
    for j, name in enumerate(muscles.names):
        given["states"][f"/forceset/{name}/activation"] = guess["act"][:, j].tolist()
        given["controls"][f"/forceset/{name}"] = guess["e"][:, j].tolist()
    return given


def arm_request(model, muscles, problem, tr, x0, osim, output_dir, tolerance: float, max_iterations: int) -> dict:
    """moco_solve.py's request for the throwing-arm problem (one step, transcription ``tr``, our
    guess ``x0``) on the exported model ``osim``: every joint but the arm's a weld."""
    paths = coordinate_paths(model)
    out = pathlib.Path(output_dir)
    return {"osim": str(osim), "output_dir": str(out), "mesh_intervals": tr.N, "max_iterations": max_iterations,
            "free_joints": sorted({paths[n].split("/")[2] for n in free_coordinates(model, problem)}),
            "acceleration_bound": ACCELERATION_BOUND, "multiplier_bound": MULTIPLIER_BOUND, "always_predict": False,
            "guess": guess_request(model, muscles, problem, tr.unpack(x0)),
            "steps": [{**step_request(model, muscles, problem, tr, tolerance, out / "moco_throwing_arm.sto"),
                       "name": "throwing_arm"}]}


def case_request(model, muscles, mesh: int, output_dir, tolerance: float, max_iterations: int,
                 always_predict: bool = False) -> dict:
    """moco_solve.py's request for Case 1 of ``model`` with ``muscles`` on ``mesh``
    intervals: exports the model to ``output_dir``/pitcher.osim; the solutions go to
    ``output_dir``/moco_tracking.sto and moco_predictive.sto. ``tolerance``: step 2's (step 1:
    solve_case's tracking_tolerance); ``max_iterations``: per step. ``always_predict``: solve
    step 2 from step 1's iterate even if step 1 did not converge (solve_case stops there)."""
    out = pathlib.Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    spec = resolve(1, {}, {"mesh_intervals": mesh, "max_iterations": 3000, "max_wall_time": 3600.0})
    reference = default_reference(model)
    values = pipeline.case_values(spec, reference)
    values["valgus_reference"] = 1.0   # solve_case's M_ref without a valgus term (Case 1: w3 = 0)
    tracking, predictive = (declare(step, values, spec.formulation) for step in ("tracking", "predictive"))
    tracking_tolerance = inspect.signature(pipeline.solve_case).parameters["tracking_tolerance"].default
    # Step 1's guess as solve_case makes it.
    tr = Transcription(model, muscles, tracking, mesh)
    mesh_time = np.linspace(reference.start, reference.end, mesh + 1)
    guessed = guess_request(model, muscles, tracking, tr.unpack(tr.motion_guess(reference.duration, *reference.at(mesh_time))))
    osim = export(out / "pitcher.osim", model, muscles, overwrite=True)
    return {"osim": str(osim), "output_dir": str(out), "mesh_intervals": mesh, "max_iterations": max_iterations,
            "acceleration_bound": ACCELERATION_BOUND, "multiplier_bound": MULTIPLIER_BOUND,
            "always_predict": always_predict,
            "guess": guessed,
            "steps": [step_request(model, muscles, tracking, tr, tracking_tolerance, out / "moco_tracking.sto"),
                      step_request(model, muscles, predictive, Transcription(model, muscles, predictive, mesh), tolerance,
                                   out / "moco_predictive.sto")]}
