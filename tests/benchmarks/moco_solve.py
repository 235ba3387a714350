"""One OpenSim Moco solve of an exported pitcher, as its own process (OpenSim's CasADi clashes
with ours): the side-by-side benchmark's Moco half (moco_side_by_side.py).

stdin, JSON: "osim" (the exported model), "free_joints" (joints kept; the others become welds at
the default pose, their actuators, contacts and the rear-foot constraint removed), "mesh_intervals",
"duration" (s, fixed), "states" ({state path: [lower, upper, value at t = 0 or null]}), "control_weights" ({control path: C_i}; MocoControlGoal, exponent 2), "ball_speed"
([target, tolerance], m/s, an endpoint constraint on the ball's speed at the final time),
"tolerance", "max_iterations", "acceleration_bounds" (rad/s^2, |du/dt|), "guess" ({"time": [...], "states"/"controls"/"derivatives": {name:
[...]}}), "solution" (the .sto to write).
MocoCasADiSolver: trapezoidal, implicit multibody dynamics, its default derivative settings.
stdout (the last line), JSON: status, success, iterations, objective, solver_duration (s),
wall_time (s, problem set-up included), threads.
"""
import json
import os
import sys
import time

import opensim as osim


def arm_model(request) -> osim.Model:
    model = osim.Model(request["osim"])
    model.finalizeConnections()
    free = set(request["free_joints"])
    joints = [model.getJointSet().get(i) for i in range(model.getJointSet().getSize())]
    kept_coordinates = {j.get_coordinates(k).getName() for j in joints if j.getName() in free for k in range(j.numCoordinates())}
    welded = osim.StdVectorString([j.getName() for j in joints if j.getName() not in free and j.numCoordinates() > 0])
    forces = model.updForceSet()
    for i in reversed(range(forces.getSize())):
        force = forces.get(i)
        actuator = osim.CoordinateActuator.safeDownCast(force)
        if osim.SmoothSphereHalfSpaceForce.safeDownCast(force) or (actuator and actuator.get_coordinate() not in kept_coordinates):
            forces.remove(i)
    constraints = model.updConstraintSet()
    for i in reversed(range(constraints.getSize())):
        constraints.remove(i)
    processed = osim.ModelProcessor(model)
    processed.append(osim.ModOpReplaceJointsWithWelds(welded))
    return processed.process()


def main():
    start = time.perf_counter()
    request = json.load(sys.stdin)
    study = osim.MocoStudy()
    problem = study.updProblem()
    problem.setModel(arm_model(request))
    problem.setTimeBounds(0.0, request["duration"])
    for path, (lower, upper, initial) in request["states"].items():
        problem.setStateInfo(path, osim.MocoBounds(lower, upper), osim.MocoInitialBounds(initial) if initial is not None
                             else osim.MocoInitialBounds())
    effort = osim.MocoControlGoal("effort", 1.0)
    for path, weight in request["control_weights"].items():
        effort.setWeightForControl(path, weight)
    problem.addGoal(effort)
    speed = osim.MocoFinalOutputGoal("ball_speed")
    speed.setOutputPath("/bodyset/ball|linear_velocity")
    speed.setMode("endpoint_constraint")
    target, tolerance = request["ball_speed"]
    speed.setEndpointConstraintBounds(osim.StdVectorMocoBounds([osim.MocoBounds(target - tolerance, target + tolerance)]))
    problem.addGoal(speed)
    solver = study.initCasADiSolver()
    solver.set_num_mesh_intervals(request["mesh_intervals"])
    solver.set_transcription_scheme("trapezoidal")
    solver.set_multibody_dynamics_mode("implicit")
    solver.set_optim_convergence_tolerance(request["tolerance"])
    solver.set_optim_constraint_tolerance(request["tolerance"])
    solver.set_optim_max_iterations(request["max_iterations"])
    bounds = request.get("acceleration_bounds")
    if bounds:
        solver.set_implicit_multibody_acceleration_bounds(osim.MocoBounds(-bounds, bounds))
    if request.get("guess"):
        guess = solver.createGuess()
        given = request["guess"]
        guess.resampleWithNumTimes(len(given["time"]))
        guess.setTime(osim.Vector(given["time"]))
        for kind in ("states", "controls", "derivatives"):
            for name, values in given.get(kind, {}).items():
                getattr(guess, {"states": "setState", "controls": "setControl", "derivatives": "setDerivative"}[kind])(
                    name, osim.Vector(values))
        solver.setGuess(guess)
    solution = study.solve()
    solution.unseal()
    solution.write(request["solution"])
    print(json.dumps({"status": solution.getStatus(), "success": solution.success(),
                      "iterations": solution.getNumIterations(), "objective": solution.getObjective(),
                      "solver_duration": solution.getSolverDuration(), "wall_time": time.perf_counter() - start,
                      "threads": os.cpu_count()}))


if __name__ == "__main__":
    main()
