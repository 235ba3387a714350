"""The pitcher as an OpenSim model (``.osim``): a plain description here, built by OpenSim in a
process of its own (``pitch_model.opensim_side.build``).

OpenSim's wheel bundles a CasADi library that clashes with the ``casadi`` package in one
process, so this module never imports ``opensim``: :func:`describe` turns a
:class:`~pitch_model.core.model.PitcherModel` and its :class:`~pitch_model.core.muscles.MuscleSet`
into JSON-able data, and :func:`export` hands that to the builder process. Names are ours:
joints as in pitcher.yaml, coordinates as Appendix A, actuators as
:class:`~pitch_model.core.actuators.Actuators`, muscles as muscles.yaml. OpenSim's ground is our
``ground`` frame (Y up); segment frames, lengths (m), masses (kg) and inertias (kg m^2, about the
centre of mass) are pitcher.yaml's.

    export_opensim OUT.osim [--height M] [--mass KG] [--overwrite]
"""
from __future__ import annotations

import argparse
import itertools
import json
import pathlib
import subprocess
import sys

import numpy as np

from .actuators import Actuators
from .files import replacing
from .model import PitcherModel
from .muscles import MuscleSet
from .urdf import FIXED_SEGMENTS, LANDMARK_FRAMES

BUILDER = "pitch_model.opensim_side.build"


def to_ground(world_point) -> list[float]:
    """A world point (REP 103, Z up) in OpenSim's ground frame (Y up), m."""
    x, y, z = (float(c) for c in world_point)
    return [x, z, -y]


def opensim_exponents(dimension: int, order: int) -> list[tuple[int, ...]]:
    """The monomials of OpenSim's MultivariatePolynomialFunction, in its coefficient order: the
    exponents of the first variable outermost and ascending, then the next, the total at most
    ``order``."""
    return [e for e in itertools.product(range(order + 1), repeat=dimension) if sum(e) <= order]


def _length_function(geometry, scale: float) -> dict:
    """A muscle's length polynomial (m) as OpenSim's coefficient vector."""
    exponents = geometry.length.exponents
    order = int(exponents.sum(axis=1).max())
    slot = {e: k for k, e in enumerate(opensim_exponents(exponents.shape[1], order))}
    coefficients = np.zeros(len(slot))
    for row, c in zip(exponents, np.atleast_1d(geometry.length.coefficients)):
        coefficients[slot[tuple(int(x) for x in row)]] += scale * float(c)
    return {"dimension": int(exponents.shape[1]), "order": order, "coefficients": coefficients.tolist()}


def _independent_groups(coordinates) -> list[list]:
    """``coordinates`` of one joint, in order, cut where a rotation axis would be collinear with an
    earlier one of its group (an OpenSim CustomJoint needs independent axis vectors: the
    shoulder's Y-X-Y sequence becomes a joint of two and a joint of one, as in Holzbaur's model)."""
    groups = [[]]
    for c in coordinates:
        axes = [g.axis for g in groups[-1] if not g.prismatic]
        if not c.prismatic and axes and np.linalg.matrix_rank(np.array([*axes, c.axis])) <= len(axes):
            groups.append([])
        groups[-1].append(c)
    return groups


def _joints(model: PitcherModel) -> tuple[list, list]:
    """The CustomJoints (pitcher.yaml's joints, split by :func:`_independent_groups`) and the
    massless bodies between the parts of a split joint."""
    pitcher = model.pitcher
    coordinate = {c.name: c for c in model.coordinates}
    default = dict(zip(model.names, model.initial_pose.tolist()))
    joints, links = [], []
    for joint in pitcher.joints:
        location = [0.0, 0.0, 0.0] if joint.at == "origin" else list(pitcher.landmarks[joint.at][1])
        groups = _independent_groups([coordinate[n] for n in joint.coordinates])
        parent = joint.parent
        for k, group in enumerate(groups):
            last = k == len(groups) - 1
            child = joint.child if last else f"{joint.name}_link{k + 1}"
            if not last:
                links.append({"name": child, "mass": 0.0, "com": [0.0, 0.0, 0.0], "inertia": [0.0, 0.0, 0.0]})
            joints.append({
                "name": joint.name if k == 0 else f"{joint.name}_{k + 1}", "parent": parent, "child": child,
                "location": location if k == 0 else [0.0, 0.0, 0.0],
                "coordinates": [{"name": c.name, "axis": list(c.axis), "prismatic": c.prismatic,
                                 "range": [c.lower, c.upper], "default": default[c.name]} for c in group],
            })
            parent = child
    return joints, links


def coordinate_paths(model: PitcherModel) -> dict[str, str]:
    """Coordinate name -> its OpenSim path, ``/jointset/<joint>/<coordinate>``, in the export."""
    return {c["name"]: f"/jointset/{j['name']}/{c['name']}" for j in _joints(model)[0] for c in j["coordinates"]}


def describe(model: PitcherModel, muscles: MuscleSet | None = None) -> dict:
    """The OpenSim model of ``model`` (and its ``muscles``) as plain data."""
    pitcher = model.pitcher
    segment = lambda s: {"name": s.name, "mass": s.mass, "com": list(s.com), "inertia": list(s.inertia)}  # noqa: E731
    joints, links = _joints(model)
    welds = [{"name": f"{child}_fixed", "parent": parent, "child": child, "location": list(pitcher.landmarks[at][1])}
             for child, (parent, at) in FIXED_SEGMENTS.items()]
    ball_parent, ball_location = pitcher.landmarks["ball"]
    welds.append({"name": "ball_grip", "parent": ball_parent, "child": "ball", "location": list(ball_location)})
    contact = pitcher.contact
    spheres = [{"name": name, "body": pitcher.landmarks[name][0], "location": list(pitcher.landmarks[name][1]),
                "radius": contact[f"{name}_radius"]} for name in ("lead_heel", "lead_toe")]
    actuators = Actuators.of(model)
    paths = coordinate_paths(model)
    description = {
        "name": f"pitcher_{pitcher.height:g}m_{pitcher.body_mass:g}kg",
        "gravity": pitcher.gravity,
        "bodies": [segment(pitcher.segments[j.child]) for j in pitcher.joints] + links
                  + [segment(pitcher.segments[s]) for s in FIXED_SEGMENTS] + [segment(pitcher.ball)],
        "joints": joints,
        "welds": welds,
        "markers": [{"name": lm, "body": pitcher.landmarks[lm][0], "location": list(pitcher.landmarks[lm][1])}
                    for lm in LANDMARK_FRAMES],
        "rear_foot_constraint": {"body": pitcher.landmarks["rear_foot"][0],
                                 "location": list(pitcher.landmarks["rear_foot"][1]),
                                 "ground_point": to_ground(model.rear_foot_anchor)},
        "contact": {"spheres": spheres, "parameters": {k: contact[k] for k in (
            "stiffness", "dissipation", "static_friction", "dynamic_friction", "viscous_friction",
            "transition_velocity", "constant_contact_force", "hertz_smoothing", "hunt_crossley_smoothing")}},
        "actuators": [{"name": n, "coordinate": c, "optimal_force": float(f)}
                      for n, c, f in zip(actuators.names, actuators.coordinates, actuators.peak_torques)],
        "muscles": [],
    }
    for p, g in zip(muscles.parameters if muscles else (), muscles.geometry if muscles else ()):
        names = [model.names[int(i)] for i in g.coordinates]
        description["muscles"].append({
            "name": p.name, "max_isometric_force": p.max_isometric_force,
            "optimal_fiber_length": p.optimal_fiber_length, "tendon_slack_length": p.tendon_slack_length,
            "pennation_angle_at_optimal": p.pennation_angle, "max_contraction_velocity": p.max_contraction_velocity,
            "activation_time_constant": p.activation_time_constant,
            "deactivation_time_constant": p.deactivation_time_constant,
            "tendon_strain_at_one_norm_force": p.tendon_strain_at_one_norm_force,
            "passive_fiber_strain_at_one_norm_force": p.passive_fiber_strain_at_one_norm_force,
            "fiber_damping": p.fiber_damping, "activation_dynamics_smoothing": muscles.activation_smoothing,
            # The optimizer's muscles have rigid tendons (pitch_optimizer.core.node_model).
            "ignore_tendon_compliance": True,
            "coordinate_paths": [paths[n] for n in names],
            "length_function": _length_function(g, muscles.arm_scale),
        })
    return description


class OpenSimError(RuntimeError):
    """OpenSim refused the model; the message is OpenSim's own."""


def export(path, model: PitcherModel, muscles: MuscleSet | None = None, overwrite: bool = False) -> pathlib.Path:
    """Write the ``.osim`` model of ``model`` at ``path`` (atomically); OpenSim builds it and
    checks it with ``Model.initSystem()`` in a child process. A path that exists is kept unless
    ``overwrite``."""
    path = pathlib.Path(path)
    if path.exists() and not overwrite:
        raise FileExistsError(f"{path} exists: pass overwrite=True (--overwrite) to replace it")
    if path.suffix != ".osim":
        raise ValueError(f"{path}: an OpenSim model file ends in .osim")
    with replacing(path) as partial:
        out = subprocess.run([sys.executable, "-m", BUILDER, str(partial)], input=json.dumps(describe(model, muscles)),
                             capture_output=True, text=True)
        if out.returncode != 0:
            raise OpenSimError(out.stderr.strip().splitlines()[-1] if out.stderr.strip() else f"exit {out.returncode}")
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="export_opensim", description=__doc__.split("\n\n")[0])
    parser.add_argument("output", help="the .osim file to write")
    parser.add_argument("--height", type=float, help="m (default: pitcher.yaml's)")
    parser.add_argument("--mass", type=float, help="kg, the ball excluded (default: pitcher.yaml's)")
    parser.add_argument("--no-muscles", action="store_true", help="torque actuators only")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing file")
    options = parser.parse_args(argv)
    try:
        model = PitcherModel.build(options.height, options.mass)
        path = export(options.output, model, None if options.no_muscles else MuscleSet.build(model), options.overwrite)
    except (FileExistsError, ValueError, OpenSimError) as error:
        print(f"export_opensim: {error}", file=sys.stderr)
        return 2
    print(f"wrote {path}: {model.pitcher.height:g} m, {model.pitcher.body_mass:g} kg, {model.nq} coordinates")
    return 0


if __name__ == "__main__":
    sys.exit(main())
