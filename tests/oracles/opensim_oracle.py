"""OpenSim 4.6 as a numerical oracle, run as its own process.

OpenSim's wheel bundles a CasADi library that clashes with the casadi package in one process,
so tests call this script instead of importing opensim. stdin: a JSON request with a "kind":
- "contact": {"params": {...}, "radius": r, "states": [[centre, v, w], ...]} in the world
  frame (Z up) -> list of sphere forces (N, world frame) from SmoothSphereHalfSpaceForce;
- "muscle_curves": {"params": {property: value}, "points": {curve: [x, ...]}} -> {curve: [y, ...]}
  from DeGrooteFregly2016Muscle's curve functions (active_force_length, passive_force_length,
  force_velocity, tendon_force_length).
- "model": {"osim": path, "coordinates": [name, ...], "q", "u", "udot": [[...], ...],
  "points": {name: [body, [x, y, z]]}, "muscles": [name, ...], "activations": [[...], ...]} -> the loaded model's OpenSim log
  ("log"), total mass, the constraints' largest position error (m) at the default pose, and per sample: centre of mass and the points (ground frame, m), inverse
  dynamics with every force element off (gravity only; N m or N, in "coordinates" order), muscle
  path lengths (m), moment arms ([muscle][coordinate], m) and tendon forces at the activations (N).
stdout: the JSON answer.
"""
import json
import os
import sys

import numpy as np
import opensim as osim

# No opensim.log in the working directory: OpenSim logs to stdout alone.
osim.Logger.removeFileSink()


def contact(params, radius, states):
    model = osim.Model()
    body = osim.Body("b", 1.0, osim.Vec3(0), osim.Inertia(0.1))
    model.addBody(body)
    model.addJoint(osim.FreeJoint("j", model.getGround(), body))
    sphere = osim.ContactSphere(radius, osim.Vec3(0), body, "sphere")
    floor = osim.ContactHalfSpace(osim.Vec3(0), osim.Vec3(0, 0, -np.pi / 2), model.getGround(), "floor")
    model.addContactGeometry(sphere)
    model.addContactGeometry(floor)
    force = osim.SmoothSphereHalfSpaceForce("contact", sphere, floor)
    for name, value in params.items():
        getattr(force, f"set_{name}")(value)
    model.addForce(force)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    to_opensim = lambda x: [x[0], x[2], -x[1]]  # noqa: E731  world (Z up) -> OpenSim ground (Y up)
    out = []
    for centre, v, w in states:
        for i, value in enumerate([0.0, 0.0, 0.0, *to_opensim(centre)]):
            coords.get(i).setValue(state, value, False)
        # FreeJoint speeds: angular velocity, then linear velocity, in the ground frame.
        for i, value in enumerate([*to_opensim(w), *to_opensim(v)]):
            coords.get(i).setSpeedValue(state, value)
        model.realizeDynamics(state)
        rec = force.getRecordValues(state)
        fx, fy, fz = (rec.get(i) for i in range(3))
        out.append([fx, -fz, fy])
    return out


CURVES = {
    "active_force_length": "calcActiveForceLengthMultiplier",
    "passive_force_length": "calcPassiveForceMultiplier",
    "force_velocity": "calcForceVelocityMultiplier",
    "tendon_force_length": "calcTendonForceMultiplier",
}


def muscle_curves(params, points):
    muscle = osim.DeGrooteFregly2016Muscle()
    for name, value in params.items():
        getattr(muscle, f"set_{name}")(value)
    muscle.finalizeFromProperties()
    return {curve: [getattr(muscle, CURVES[curve])(x) for x in xs] for curve, xs in points.items()}


def model_queries(request):
    log = request["osim"] + ".log"
    osim.Logger.addFileSink(log)
    model = osim.Model(request["osim"])
    state = model.initSystem()
    coords = [model.getCoordinateSet().get(n) for n in request["coordinates"]]
    # Each coordinate's slot in the state's Q and U (the mobility order of the generalized forces).
    slot = []
    for c in coords:
        state.setU(osim.Vector(state.getNU(), 0.0))
        c.setSpeedValue(state, 1.0)
        slot.append(int(np.argmax([abs(state.getU().get(i)) for i in range(state.getNU())])))
    forces = model.getForceSet()
    for i in range(forces.getSize()):
        forces.get(i).setAppliesForce(state, False)
    muscles = [model.getMuscles().get(n) for n in request["muscles"]]
    ground = model.getGround()
    solver = osim.InverseDynamicsSolver(model)
    model.realizePosition(state)
    out = {"mass": model.getTotalMass(state), "default_constraint_error": max((abs(state.getQErr().get(i)) for i in range(state.getNQErr())), default=0.0), "com": [], "points": [], "inverse_dynamics": [], "lengths": [],
           "moment_arms": [], "tendon_forces": []}
    for q, u, udot, activation in zip(request["q"], request["u"], request["udot"], request["activations"]):
        for c, value, speed in zip(coords, q, u):
            c.setValue(state, value, False)
            c.setSpeedValue(state, speed)
        model.realizeVelocity(state)
        out["com"].append(list(model.calcMassCenterPosition(state).to_numpy()))
        out["points"].append([list(model.getBodySet().get(body).findStationLocationInGround(state, osim.Vec3(*p)).to_numpy())
                              if body != "ground" else list(p) for body, p in request["points"].values()])
        accelerations = osim.Vector(state.getNU(), 0.0)
        for k, value in zip(slot, udot):
            accelerations.set(k, value)
        tau = solver.solve(state, accelerations)
        out["inverse_dynamics"].append([tau.get(k) for k in slot])
        out["lengths"].append([m.getLength(state) for m in muscles])
        for m, a in zip(muscles, activation):
            m.setActivation(state, a)
        model.realizeDynamics(state)
        out["tendon_forces"].append([m.getTendonForce(state) for m in muscles])
        out["moment_arms"].append([[m.computeMomentArm(state, c) for c in coords] for m in muscles])
    osim.Logger.removeFileSink()
    with open(log, encoding="utf-8") as stream:
        out["log"] = stream.read()
    return out


if __name__ == "__main__":
    # OpenSim logs to the process's stdout: the answer alone goes there, its log to stderr.
    answer_stream = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    request = json.load(sys.stdin)
    if request["kind"] == "contact":
        answer = contact(request["params"], request["radius"], request["states"])
    elif request["kind"] == "model":
        answer = model_queries(request)
    else:
        answer = muscle_curves(request["params"], request["points"])
    json.dump(answer, answer_stream)
    answer_stream.close()
