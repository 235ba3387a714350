"""Smooth sphere / ground half-space contact: OpenSim's SmoothSphereHalfSpaceForce formula.

Hunt-Crossley normal force on a Hertz spring with tanh switches, and a Stribeck-like friction
law, after Serrancoli et al. 2019 as Simbody/OpenSim implement it. The ground is the plane
z = 0 of the world frame (REP 103, Z up). Written component by component with the elementary
functions of ``ops`` so the same code evaluates on numpy arrays (batched samples) and on
CasADi symbols (``ops=casadi``): no branches. The one non-smooth point of OpenSim's law, the
``min(v_slip / v_transition, 1)`` of the friction, is kept as ``fmin`` for fidelity.

Units: m, m/s, rad/s, N.
"""
from __future__ import annotations

import numpy as np

PARAMETERS = (
    "stiffness", "dissipation", "static_friction", "dynamic_friction", "viscous_friction",
    "transition_velocity", "constant_contact_force", "hertz_smoothing", "hunt_crossley_smoothing",
)


def sphere_ground_force(centre, velocity, angular_velocity, radius: float, params: dict, ops=np):
    """Force (fx, fy, fz) on a sphere of ``radius`` from the ground, and the point where it
    acts, given the sphere centre's world position and linear velocity and its body's angular
    velocity (3-sequences of scalars or arrays). Returns ``(force, point)``, world frame."""
    cx, cy, cz = centre
    vx, vy, vz = velocity
    wx, wy, wz = angular_velocity
    k_param = params["stiffness"]
    c = params["dissipation"]
    eps = params["constant_contact_force"]
    bd, bv = params["hertz_smoothing"], params["hunt_crossley_smoothing"]

    indentation = radius - cz
    # The force acts half-way into the overlap, below the centre.
    arm = -radius + 0.5 * indentation  # z offset of that point from the centre
    px, py, pz = cx, cy, cz + arm
    # Velocity of the body point there: v + w x (0, 0, arm).
    pvx, pvy, pvz = vx + wy * arm, vy - wx * arm, vz
    indentation_rate = -pvz

    k = 0.5 * k_param ** (2.0 / 3.0)
    hertz = (4.0 / 3.0) * k * np.sqrt(radius * k) * ops.sqrt(indentation * indentation + eps) ** 1.5
    damped = hertz * (1.0 + 1.5 * c * indentation_rate)
    normal = (
        damped
        * (0.5 + 0.5 * ops.tanh(bd * indentation))
        * (0.5 + 0.5 * ops.tanh(bv * (indentation_rate + 2.0 / (3.0 * c))))
    )
    fx, fy = ground_friction(normal, pvx, pvy, params, ops)
    return (fx, fy, normal), (px, py, pz)


def sphere_mound_force(centre, velocity, angular_velocity, radius: float, params: dict, slope_start: float, ops=np):
    """:func:`sphere_ground_force` on the slope of a pitching mound instead of the plane z = 0:
    the half-space below z = -(x - x_s) tan(theta), which falls toward home plate (+X) from
    x_s = ``slope_start`` (m, world) at theta = ``params["mound_slope"]`` (deg). The sphere's
    state is expressed in the slope's frame (X' down the slope, Y, Z' its normal), the force and
    its point computed there and turned back to the world frame."""
    theta = np.radians(params["mound_slope"])
    c, s, x_s = float(np.cos(theta)), float(np.sin(theta)), slope_start

    def to_slope(x, y, z):
        return c * x - s * z, y, s * x + c * z

    def to_world(x, y, z):
        return c * x + s * z, y, -s * x + c * z

    cx, cy, cz = centre
    force, point = sphere_ground_force(to_slope(cx - x_s, cy, cz), to_slope(*velocity), to_slope(*angular_velocity),
                                       radius, params, ops)
    px, py, pz = to_world(*point)
    return to_world(*force), (px + x_s, py, pz)


def ground_friction(normal, vx, vy, params: dict, ops=np):
    """Friction (fx, fy) on a body point sliding at (vx, vy) on the ground under the ``normal``
    force (N): the Stribeck-like law of OpenSim's SmoothSphereHalfSpaceForce, opposing the slip."""
    us, ud, uv = params["static_friction"], params["dynamic_friction"], params["viscous_friction"]
    slip = ops.sqrt(vx * vx + vy * vy + params["constant_contact_force"])
    rel = slip / params["transition_velocity"]
    friction = normal * (ops.fmin(rel, 1.0) * (ud + 2.0 * (us - ud) / (1.0 + rel * rel)) + uv * slip)
    return -friction * vx / slip, -friction * vy / slip
