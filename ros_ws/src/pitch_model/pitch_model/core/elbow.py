"""Elbow joint reaction with muscle forces, and the joint compression of Attias et al. Sec. 2.3.

The rigid-body inverse dynamics gives the total wrench W that the humerus transmits to the
forearm-hand-ball chain through the elbow. Part of it is carried by the muscles that cross the
elbow (their pull on the forearm where their paths enter it), and the part about the hinge axis
by the elbow's actuator. The rest is the joint's own reaction, bone on bone and ligaments:

    reaction = W - sum_m F_m [u_m; (p_m - c) x u_m],   minus its moment about the flexion axis,

with F_m the tendon force, u_m the unit pull direction and p_m - c the entry point relative to
the elbow centre, all in the humerus frame (OpenSim axes: +Y along the humerus toward the
shoulder). Force on the forearm, moment about the elbow centre.

Valgus sign: with the elbow flexed, a valgus load turns the forearm about the humerus's long
axis in the sense of external rotation, -Y (Appendix C's "valgus ... about the negative Y
axis"); the joint resists it with a moment on the forearm about +Y. ``valgus_moment`` is that
resisting moment's +Y component: positive when the elbow carries a valgus load (the UCL side
opening), the same sign as the shoulder's internal-rotation torque T(t) of Eq. (2).

The joint compression F_JC is the reaction force's component along the radius's long axis made
orthogonal to the valgus axis (positive when the humerus pushes the forearm distally), and
M_Art = F_JC d_Art with d_Art = 18.6 mm at 1.905 m, scaled with height.
"""
from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

from .dynamics import forward_kinematics, inverse_dynamics
from .model import PitcherData, PitcherModel
from .muscles import MuscleSet

# Humerus-frame axis of the joint's resisting moment under a valgus load (see above).
VALGUS_RESISTING_AXIS = np.array([0.0, 1.0, 0.0])
FLEXION_AXIS_JOINT = "elbow_flexion_r"


def articulation_moment_arm(model: PitcherModel) -> float:
    """d_Art (m) of this pitcher."""
    elbow = model.pitcher.elbow
    return elbow["articulation_moment_arm"] * model.pitcher.height / elbow["reference_height"]


def compression_direction(radius_axis, smoothing: float, ops=np):
    """Unit-ish direction (humerus frame) along which compression is measured: minus the
    radius's proximal axis, projected orthogonal to the valgus (humerus long) axis and
    normalized smoothly. ``radius_axis``: (x, y, z) components in the humerus frame."""
    x, _, z = radius_axis
    norm = ops.sqrt(x * x + z * z + smoothing * smoothing)
    return (-x / norm, 0.0 * x, -z / norm)


@dataclasses.dataclass(frozen=True)
class ElbowLoads:
    """Per-sample elbow loads of a trajectory (humerus frame)."""

    reaction: np.ndarray              # [n, 6]: force on the forearm (N), moment about the centre (N m)
    muscle_wrench: np.ndarray         # [n, 6]: what the muscles carry, same convention
    joint_compression: np.ndarray     # [n], F_JC (N)
    articulation_moment: np.ndarray   # [n], M_Art = F_JC d_Art (N m)
    valgus_moment: np.ndarray         # [n], valgus load the joint carries (N m, positive = valgus)


def _hinge_axis(model: PitcherModel) -> np.ndarray:
    return np.array(next(c.axis for c in model.coordinates if c.name == FLEXION_AXIS_JOINT))


def _joint_reaction(model: PitcherModel, total, directions, arms, tendon, radius_axis):
    """The module docstring's formula for one sample, in CasADi SX (humerus frame): from the
    total wrench ``total`` (6), the muscles' unit pull directions and entry points ``directions``,
    ``arms`` (3 x m), their tendon forces ``tendon`` (m, N) and the radius's long axis
    ``radius_axis`` (3), the reaction (6, after its hinge moment), the muscles' wrench (6), F_JC
    and the valgus moment."""
    pull = directions @ ca.diag(tendon)                                   # 3 x m
    force = ca.sum2(pull)
    moment = ca.sum2(ca.horzcat(*[ca.cross(arms[:, k], pull[:, k]) for k in range(pull.shape[1])]))
    muscle_wrench = ca.vertcat(force, moment)
    reaction = total - muscle_wrench
    axis = ca.DM(_hinge_axis(model))
    reaction = ca.vertcat(reaction[:3], reaction[3:] - ca.dot(reaction[3:], axis) * axis)
    direction = ca.vertcat(*compression_direction([radius_axis[i] for i in range(3)], model.pitcher.elbow["direction_smoothing"], ops=ca))
    compression = ca.dot(reaction[:3], direction)
    valgus = ca.dot(reaction[3:], ca.DM(VALGUS_RESISTING_AXIS))
    return reaction, muscle_wrench, compression, valgus


def _joint_reaction_function(model: PitcherModel, n_muscles: int) -> ca.Function:
    """:func:`_joint_reaction` as a Function of numeric inputs (for :func:`elbow_loads`)."""
    total, radius_axis = ca.SX.sym("total", 6), ca.SX.sym("radius_axis", 3)
    directions, arms = ca.SX.sym("directions", 3, n_muscles), ca.SX.sym("arms", 3, n_muscles)
    tendon = ca.SX.sym("F_T", n_muscles)
    inputs = [total, directions, arms, tendon, radius_axis]
    return ca.Function("elbow_reaction", inputs, list(_joint_reaction(model, *inputs)))


def _side_by_side(vectors: np.ndarray) -> np.ndarray:
    """[n, m, 3] -> 3 x (n m): each sample's 3 x m matrix, side by side (a mapped Function's input)."""
    return vectors.transpose(2, 0, 1).reshape(3, -1)


def elbow_loads(
    model: PitcherModel,
    muscles: MuscleSet,
    data: PitcherData,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    tendon_forces: np.ndarray,
    contact_frames=(),
    contact_forces=None,
) -> ElbowLoads:
    """Elbow loads over a trajectory ``[n, 34]`` with tendon forces ``[n, 15]`` (N): Pinocchio's
    total elbow wrench and kinematics, then :func:`_joint_reaction`."""
    _, total = inverse_dynamics(model, data, q, v, a, contact_frames, contact_forces, ["elbow_r"], "humerus_r")
    n, m = q.shape[0], len(muscles.names)
    directions = muscles.pull_directions(q)                              # [n, m, 3]
    arms = muscles.entry_points(q)                                       # [n, m, 3], from the elbow centre
    _, rot, _ = forward_kinematics(model, data, q, ["humerus_r", "radius_r"])
    radius_axis = np.einsum("nba,nb->na", rot[:, 0], rot[:, 1, :, 1])   # radius +Y in humerus axes
    reaction, muscle_wrench, compression, valgus = (out.full() for out in _joint_reaction_function(model, m).map(n)(
        total[:, 0].T, _side_by_side(directions), _side_by_side(arms), np.atleast_2d(tendon_forces).T, radius_axis.T))
    return ElbowLoads(
        reaction=reaction.T,
        muscle_wrench=muscle_wrench.T,
        joint_compression=compression[0],
        articulation_moment=compression[0] * articulation_moment_arm(model),
        valgus_moment=valgus[0],
    )


def elbow_loads_function(model: PitcherModel, muscles: MuscleSet, contact_frames=()):
    """CasADi Function ``(q, v, a, F_T, F) -> (reaction, F_JC, valgus_moment)``: the same loads
    as :func:`elbow_loads` for one sample (F_T: 15 tendon forces, F: 3 x k contact forces), with
    the CasADi RNEA and the muscles' symbolic geometry."""
    from .symbolic_dynamics import rnea_expressions

    q, v, a = ca.SX.sym("q", model.nq), ca.SX.sym("v", model.nq), ca.SX.sym("a", model.nq)
    tendon = ca.SX.sym("F_T", len(muscles.names))
    F = ca.SX.sym("F", 3, len(contact_frames))
    _, spatial, world = rnea_expressions(model, q, v, a, [(name, F[:, k]) for k, name in enumerate(contact_frames)])
    pm = model.pin_model
    elbow = model.joints["elbow_r"]
    humerus = pm.frames[model.frame_ids["humerus_r"]].parentJoint
    radius = pm.frames[model.frame_ids["radius_r"]].parentJoint
    R = world[humerus][0].T @ world[elbow][0]
    total = ca.vertcat(R @ spatial[elbow][:3], R @ spatial[elbow][3:])
    radius_axis = world[humerus][0].T @ world[radius][0][:, 1]
    reaction, _, compression, valgus = _joint_reaction(
        model, total, muscles.symbolic_pull_directions(q), muscles.symbolic_entry_points(q), tendon, radius_axis)
    return ca.Function(
        "elbow_loads", [q, v, a, tendon, F], [reaction, compression, valgus],
        ["q", "v", "a", "F_T", "F"], ["reaction", "joint_compression", "valgus_moment"],
    )
