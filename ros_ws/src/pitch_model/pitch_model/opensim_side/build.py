"""Build an OpenSim model from :func:`pitch_model.core.opensim_export.describe`'s data.

Run as its own process (it imports ``opensim``): ``python -m pitch_model.opensim_side.build
OUT.osim`` with the description as JSON on stdin. The model is checked with
``Model.initSystem()`` before it is printed; OpenSim's own message goes to stderr on failure.
"""
from __future__ import annotations

import json
import sys

import numpy as np
import opensim as osim

# No opensim.log in the working directory: OpenSim logs to stdout alone.
osim.Logger.removeFileSink()


def _vec3(v) -> osim.Vec3:
    return osim.Vec3(*(float(x) for x in v))


def _strings(items) -> osim.ArrayStr:
    out = osim.ArrayStr()
    for item in items:
        out.append(item)
    return out


def _complete_axes(axes: list) -> list:
    """``axes`` (unit vectors) completed to three independent ones with basis vectors, as a
    SpatialTransform needs its unused axes."""
    out = [np.asarray(a, dtype=float) for a in axes]
    for basis in np.eye(3):
        if len(out) == 3:
            break
        if np.linalg.matrix_rank(np.array(out + [basis])) == len(out) + 1:
            out.append(basis)
    return out


def _custom_joint(spec: dict, bodies: dict, model: osim.Model) -> osim.CustomJoint:
    """A CustomJoint whose rotations follow the coordinates' order (body-fixed, each axis in the
    frame the previous rotations reach) and whose translations are along parent-frame axes."""
    transform = osim.SpatialTransform()
    rotations = [c for c in spec["coordinates"] if not c["prismatic"]]
    translations = [c for c in spec["coordinates"] if c["prismatic"]]
    for kind, coords, offset in (("rotation", rotations, 0), ("translation", translations, 3)):
        axes = _complete_axes([c["axis"] for c in coords])
        for k, axis in enumerate(axes):
            transform_axis = transform.updTransformAxis(offset + k)
            transform_axis.setAxis(_vec3(axis))
            # set_function copies; setFunction would adopt a Python-owned object.
            if k < len(coords):
                transform_axis.setCoordinateNames(_strings([coords[k]["name"]]))
                transform_axis.set_function(osim.LinearFunction(1.0, 0.0))
            else:
                transform_axis.set_function(osim.Constant(0.0))
    parent = model.getGround() if spec["parent"] == "ground" else bodies[spec["parent"]]
    joint = osim.CustomJoint(spec["name"], parent, _vec3(spec["location"]), osim.Vec3(0),
                             bodies[spec["child"]], osim.Vec3(0), osim.Vec3(0), transform)
    return joint


def _polynomial(spec: dict) -> osim.MultivariatePolynomialFunction:
    coefficients = osim.Vector(len(spec["coefficients"]), 0.0)
    for k, c in enumerate(spec["coefficients"]):
        coefficients.set(k, c)
    return osim.MultivariatePolynomialFunction(coefficients, spec["dimension"], spec["order"])


def _muscle(spec: dict) -> osim.DeGrooteFregly2016Muscle:
    muscle = osim.DeGrooteFregly2016Muscle()
    muscle.setName(spec["name"])
    for name in ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length", "pennation_angle_at_optimal",
                 "max_contraction_velocity", "activation_time_constant", "deactivation_time_constant",
                 "tendon_strain_at_one_norm_force", "passive_fiber_strain_at_one_norm_force", "fiber_damping",
                 "activation_dynamics_smoothing", "ignore_tendon_compliance"):
        getattr(muscle, f"set_{name}")(spec[name])
    path = osim.FunctionBasedPath()
    length = _polynomial(spec["length_function"])
    path.setCoordinatePaths(osim.StdVectorString(spec["coordinate_paths"]))
    path.setLengthFunction(length)
    # Moment arm r_i = -dL/dq_i: the polynomial's exact derivative, negated.
    for i in range(spec["length_function"]["dimension"]):
        derivative = length.generateDerivativeFunction(i)
        negated = osim.Vector(derivative.getCoefficients().size(), 0.0)
        for k in range(negated.size()):
            negated.set(k, -derivative.getCoefficients().get(k))
        path.appendMomentArmFunction(osim.MultivariatePolynomialFunction(negated, derivative.getDimension(),
                                                                         derivative.getOrder()))
    muscle.set_path(path)
    return muscle


def build(spec: dict) -> osim.Model:
    """The OpenSim model of ``spec`` (see the module docstring), connected and initialized."""
    model = osim.Model()
    model.setName(spec["name"])
    model.setGravity(osim.Vec3(0.0, -spec["gravity"], 0.0))
    bodies = {}
    for b in spec["bodies"]:
        bodies[b["name"]] = osim.Body(b["name"], b["mass"], _vec3(b["com"]), osim.Inertia(*b["inertia"]))
        model.addBody(bodies[b["name"]])
    for j in spec["joints"]:
        model.addJoint(_custom_joint(j, bodies, model))
    model.finalizeFromProperties()   # makes the CustomJoints' coordinates
    for j in spec["joints"]:
        for c in j["coordinates"]:
            coordinate = model.updCoordinateSet().get(c["name"])
            coordinate.setRangeMin(c["range"][0])
            coordinate.setRangeMax(c["range"][1])
            coordinate.setDefaultValue(c["default"])
    for w in spec["welds"]:
        model.addJoint(osim.WeldJoint(w["name"], bodies[w["parent"]], _vec3(w["location"]), osim.Vec3(0),
                                      bodies[w["child"]], osim.Vec3(0), osim.Vec3(0)))
    for m in spec["markers"]:
        model.addMarker(osim.Marker(m["name"], bodies[m["body"]], _vec3(m["location"])))
    rear = spec["rear_foot_constraint"]
    model.addConstraint(osim.PointConstraint(model.getGround(), _vec3(rear["ground_point"]),
                                             bodies[rear["body"]], _vec3(rear["location"])))
    # The ground plane y = 0 of OpenSim's ground: a ContactHalfSpace's normal is its frame's -X.
    floor = osim.ContactHalfSpace(osim.Vec3(0), osim.Vec3(0, 0, -np.pi / 2), model.getGround(), "floor")
    model.addContactGeometry(floor)
    for s in spec["contact"]["spheres"]:
        sphere = osim.ContactSphere(s["radius"], _vec3(s["location"]), bodies[s["body"]], s["name"])
        model.addContactGeometry(sphere)
        force = osim.SmoothSphereHalfSpaceForce(f"{s['name']}_contact", sphere, floor)
        for name, value in spec["contact"]["parameters"].items():
            getattr(force, f"set_{name}")(value)
        model.addForce(force)
    for a in spec["actuators"]:
        actuator = osim.CoordinateActuator(a["coordinate"])
        actuator.setName(a["name"])
        actuator.setOptimalForce(a["optimal_force"])
        actuator.setMinControl(-1.0)
        actuator.setMaxControl(1.0)
        model.addForce(actuator)
    for m in spec["muscles"]:
        model.addForce(_muscle(m))
    model.finalizeConnections()
    model.initSystem()
    return model


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m pitch_model.opensim_side.build OUT.osim < description.json", file=sys.stderr)
        return 2
    try:
        model = build(json.load(sys.stdin))
        model.printToXML(argv[0])
    except Exception as error:   # OpenSim raises RuntimeError (and others) with its own message
        print(f"OpenSim: {error}".replace("\n", " "), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
