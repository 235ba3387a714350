"""The muscle-driven pitcher at one mesh point, as CasADi functions for the NLP.

One SX function evaluates, for a state, its controls and the implicit-dynamics variables
(accelerations, the rear-foot constraint force), everything the transcription needs:

- the inverse-dynamics residual rnea(q, v, a, contact forces) - tau_actuators - tau_muscles,
  divided by each coordinate's peak torque (order one);
- the activation rates (De Groote et al. 2016), the rear-foot point's position error,
  velocity and acceleration (the holonomic constraint and its two derivatives);
- the ball's and the lead foot's world velocities (release conditions) and the valgus load at
  the elbow.

The effort integrand (the controls' weighted squares) is the transcription's: the node function
does not depend on the weights C_i, so one compiled node serves every request (core.compiled).

Muscles use rigid tendons here (the cheaper of the two forms core.muscle_model offers). Lead-foot
forces come from the two smooth contact spheres; the rear foot is pinned by the constraint
force ``lam`` (world frame, N) applied at the ``rear_foot`` point.
"""
from __future__ import annotations

import casadi as ca

from pitch_model.core import muscle_model as mm
from pitch_model.core.actuators import Actuators
from pitch_model.core.contact import sphere_ground_force, sphere_mound_force
from pitch_model.core.elbow import elbow_loads_function
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.symbolic_dynamics import frame_motion_expressions, rnea_expressions

LEAD_SPHERES = (("lead_heel", "lead_heel_radius"), ("lead_toe", "lead_toe_radius"))


def node_function(model: PitcherModel, muscles: MuscleSet, finite_differences: bool = False,
                  mound: bool = False) -> ca.Function:
    """``(q, v, a, u, e, act, lam) -> (dyn, act_rate, rear_pos, rear_vel, ball_vel, foot_vel,
    valgus, contact, tendon, rear_jac_t, rear_acc)`` at one mesh point (see the module
    docstring; rear_jac_t is the transposed Jacobian of the rear-foot point, 34 x 3, and rear_acc
    its acceleration). ``mound``: the lead foot lands on the mound's slope (pitch_model
    core.contact.sphere_mound_force), not on flat ground."""
    nq, nm = model.nq, len(muscles.names)
    q, v, acc = ca.SX.sym("q", nq), ca.SX.sym("v", nq), ca.SX.sym("a", nq)
    u, e, act = ca.SX.sym("u", nq), ca.SX.sym("e", nm), ca.SX.sym("act", nm)
    lam = ca.SX.sym("lam", 3)
    frames = [name for name, _ in LEAD_SPHERES] + ["rear_foot", "ball", "foot_l"]
    motion = dict(zip(frames, frame_motion_expressions(model, q, v, frames)))
    contact = model.pitcher.contact
    lead_forces, point_forces = [], []
    slope_start = float(model.rear_foot_anchor[0]) + contact["mound_slope_ahead"]
    for name, radius_key in LEAD_SPHERES:
        p, pv, w = motion[name]
        state = ([p[i] for i in range(3)], [pv[i] for i in range(3)], [w[i] for i in range(3)], contact[radius_key], contact)
        force, point = (sphere_mound_force(*state, slope_start, ops=ca) if mound else
                        sphere_ground_force(*state, ops=ca))
        lead_forces.append(ca.vertcat(*force))
        point_forces.append((name, lead_forces[-1], ca.vertcat(*point)))  # at the contact point
    point_forces.append(("rear_foot", lam))
    tau_rb, _, _ = rnea_expressions(model, q, v, acc, point_forces)
    lengths = muscles.symbolic_lengths(q)
    jac = ca.jacobian(lengths, q)                      # dL/dq, = -moment arms
    speeds = jac @ v
    tendon = ca.vertcat(*[mm.rigid_tendon_force(p, act[k], lengths[k], speeds[k], ops=ca)
                          for k, p in enumerate(muscles.parameters)])
    tau_muscles = -jac.T @ tendon
    tau_act = Actuators.of(model).torques(u)
    dyn = (tau_rb - tau_act - tau_muscles) / ca.DM(model.peak_torques)
    rate = ca.vertcat(*[mm.activation_rate(act[k], e[k], p, muscles.activation_smoothing, ops=ca)
                        for k, p in enumerate(muscles.parameters)])
    rear_p, rear_v, _ = motion["rear_foot"]
    rear_a = ca.jacobian(rear_v, q) @ v + ca.jacobian(rear_v, v) @ acc   # d/dt (J v)
    elbow = elbow_loads_function(model, muscles, [name for name, _ in LEAD_SPHERES] + ["rear_foot"])
    _, _, valgus = elbow(q, v, acc, tendon, ca.horzcat(*lead_forces, lam))
    return ca.Function(
        "pitcher_node",
        [q, v, acc, u, e, act, lam],
        [dyn, rate, rear_p - ca.DM(model.rear_foot_anchor), rear_v, motion["ball"][1], motion["foot_l"][1],
         valgus, ca.horzcat(*lead_forces), tendon, ca.jacobian(rear_p, q).T, rear_a],
        ["q", "v", "a", "u", "e", "act", "lam"],
        ["dyn", "act_rate", "rear_pos", "rear_vel", "ball_vel", "foot_vel", "valgus", "contact", "tendon",
         "rear_jac_t", "rear_acc"],
        {"enable_fd": True, "enable_forward": False, "enable_reverse": False,
         "fd_method": "central"} if finite_differences else {},
    )


def stacked_outputs(node: ca.Function, names, black_box: bool = False) -> ca.Function:
    """``node`` with the outputs ``names`` stacked into one column (each output's column-major
    entries, in turn): the node's outputs as one vector y(z), for the NLP's structured derivatives.
    ``black_box``: call ``node`` (MX) instead of inlining its expressions (SX), so that its own
    derivative options (finite differences) stay in force."""
    symbols = node.mx_in() if black_box else node.sx_in()
    values = node.call(dict(zip(node.name_in(), symbols)))
    return ca.Function(f"{node.name()}_stacked", symbols, [ca.vertcat(*[ca.vec(values[n]) for n in names])],
                       node.name_in(), ["y"])


def unstack(node: ca.Function, names, Y):
    """The outputs ``names`` of M nodes from their stacked columns ``Y`` (rows x M), each shaped as
    ``node.map(M)`` returns it (rows x cols*M: the nodes' matrices side by side)."""
    parts, row = [], 0
    for name in names:
        rows, cols = node.size_out(name)
        parts.append(ca.reshape(Y[row:row + rows * cols, :], rows, cols * Y.shape[1]))
        row += rows * cols
    return parts
