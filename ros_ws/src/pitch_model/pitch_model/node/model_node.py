"""ROS 2 node ``pitch_model``: serves the pitcher's Pinocchio dynamics.

Services (pitch_interfaces/srv, default QoS):
    ~/get_model           GetModel           URDF, coordinates, bounds, initial pose, frames
    ~/forward_kinematics  ForwardKinematics  batched frame positions, rotations, velocities
    ~/inverse_dynamics    InverseDynamics    batched generalized forces and joint reactions
Parameters: ``height`` (m) and ``body_mass`` (kg) (0: the data file's), ``data_file`` (path;
empty = the installed ``pitcher.yaml``). On the ROS route they are the one place that chooses
the pitcher: the optimizer and the analysis take it from GetModel, with its identity (height,
body mass, data digest). A bad request is answered with ``success: false`` and the reason; its
names are bounded (core.request_limits: a longer one is refused, not echoed).
"""
from __future__ import annotations

import numpy as np
from rclpy.node import Node

from pitch_interfaces.srv import ForwardKinematics, GetModel, InverseDynamics
from pitch_model.core.dynamics import QueryError, check_states, forward_kinematics, inverse_dynamics, reexpress
from pitch_model.core.elbow import articulation_moment_arm, elbow_loads
from pitch_model.core.model import FRAMES, PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_model.core.request_limits import RequestStringError, check_lengths
from pitch_model.node.ros_common import LAUNCH_ONLY, as_float64, set_fields, spin


class PitchModelNode(Node):
    """Builds one :class:`PitcherModel` from its parameters and answers dynamics queries."""

    def __init__(self, **kwargs):
        super().__init__("pitch_model", **kwargs)
        self.declare_parameter("height", 0.0, LAUNCH_ONLY)        # m; 0: the data file's
        self.declare_parameter("body_mass", 0.0, LAUNCH_ONLY)     # kg; 0: the data file's
        self.declare_parameter("data_file", "", LAUNCH_ONLY)
        data_file = self.get_parameter("data_file").value or None
        self.model = PitcherModel.build(
            self.get_parameter("height").value or None, self.get_parameter("body_mass").value or None, data_file
        )
        self.muscles = MuscleSet.build(self.model)
        self.identity = PitcherIdentity.of(self.model, data_file)
        self.data = self.model.create_data()
        self.create_service(GetModel, "~/get_model", self.on_get_model)
        self.create_service(ForwardKinematics, "~/forward_kinematics", self.on_forward_kinematics)
        self.create_service(InverseDynamics, "~/inverse_dynamics", self.on_inverse_dynamics)
        self.get_logger().info(
            f"pitcher {self.identity}, {self.model.nq} DOF; pelvis height adjusted by {self.model.pelvis_height_adjustment:+.4f} m"
        )

    def _refuse(self, response, error: Exception):
        response.success = False
        response.message = str(error)
        self.get_logger().warning(f"refused request: {error}")
        return response

    def on_get_model(self, request, response):
        m = self.model
        response.success = True
        response.message = "ok"
        response.urdf = m.urdf
        response.coordinate_names = list(m.names)
        response.coordinate_labels = list(m.labels)
        response.lower_bounds = as_float64(m.lower)
        response.upper_bounds = as_float64(m.upper)
        response.initial_pose = as_float64(m.initial_pose)
        response.peak_torques = as_float64(m.peak_torques)
        response.frame_names = list(FRAMES)
        response.reaction_joints = list(m.joints)
        set_fields(response, self.identity.fields())
        response.ball_mass = m.pitcher.ball.mass
        response.muscle_names = list(self.muscles.names)
        response.max_isometric_forces = as_float64(np.array([p.max_isometric_force for p in self.muscles.parameters]))
        response.articulation_moment_arm = articulation_moment_arm(m)
        return response

    def on_forward_kinematics(self, request, response):
        try:
            check_lengths(names={"frames": request.frames})
            arrays = {"q": request.q}
            if len(request.v):
                arrays["v"] = request.v
            states = check_states(self.model, request.n_samples, **arrays)
            pos, rot, vel = forward_kinematics(self.model, self.data, states["q"], list(request.frames), states.get("v"))
        except (QueryError, RequestStringError) as error:
            return self._refuse(response, error)
        response.success = True
        response.message = "ok"
        response.positions = as_float64(pos)
        response.rotations = as_float64(rot)
        if vel is not None:
            response.linear_velocities = as_float64(vel)
        return response

    def on_inverse_dynamics(self, request, response):
        try:
            check_lengths(names={"contact_frames": request.contact_frames, "reaction_joints": request.reaction_joints,
                                 "muscle_names": request.muscle_names, "expressed_in": request.expressed_in})
            states = check_states(self.model, request.n_samples, q=request.q, v=request.v, a=request.a)
            q, v, a = states["q"], states["v"], states["a"]
            contact_forces = np.frombuffer(request.contact_forces, dtype=float) if len(request.contact_forces) else None
            joints = list(request.reaction_joints)
            tau, wrenches = inverse_dynamics(
                self.model, self.data, q, v, a, list(request.contact_frames), contact_forces, joints, request.expressed_in
            )
            if len(request.muscle_names) or len(request.muscle_forces):
                tendon = self._tendon_forces(request)
                loads = elbow_loads(self.model, self.muscles, self.data, q, v, a, tendon, list(request.contact_frames), contact_forces)
                if "elbow_r" in joints:
                    target = request.expressed_in or "ulna_r"
                    wrenches[:, joints.index("elbow_r")] = reexpress(self.model, self.data, q, loads.reaction, "humerus_r", target)
                response.muscle_generalized_forces = as_float64(self.muscles.generalized_forces(q, tendon))
                response.joint_compression = as_float64(loads.joint_compression)
                response.articulation_moment = as_float64(loads.articulation_moment)
        except (QueryError, RequestStringError, KeyError) as error:
            return self._refuse(response, error)
        response.success = True
        response.message = "ok"
        response.generalized_forces = as_float64(tau)
        response.reaction_wrenches = as_float64(wrenches)
        return response

    def _tendon_forces(self, request) -> np.ndarray:
        """The request's tendon forces as ``[n, 15]`` in MuscleSet order (unnamed muscles: 0 N)."""
        names = list(request.muscle_names)
        if len(set(names)) != len(names):
            raise QueryError(f"muscle_names repeats a name: {names}")
        columns = self.muscles.index(names)
        given = np.asarray(request.muscle_forces, dtype=float)
        if given.size != request.n_samples * len(names) or not names:
            raise QueryError(f"muscle_forces has {given.size} values, expected n_samples x {len(names)} (muscle_names)")
        if not np.all(np.isfinite(given)):
            raise QueryError("muscle_forces contains NaN or inf")
        tendon = np.zeros((request.n_samples, len(self.muscles.names)))
        tendon[:, columns] = given.reshape(request.n_samples, len(names))
        return tendon

def main(args=None):
    spin(PitchModelNode, args)


if __name__ == "__main__":
    main()
