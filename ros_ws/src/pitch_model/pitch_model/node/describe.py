"""Print a summary of the pitcher model, asked of a ``pitch_model`` node over ROS 2.

``describe`` starts the model node in this process (``--external`` uses one already running),
calls its services as any client would, and prints the coordinates, the body, key landmarks
at the initial pose and the inverse-dynamics latency.
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from rclpy.node import Node

from pitch_interfaces.srv import ForwardKinematics, GetModel, InverseDynamics
from pitch_model.node.model_node import PitchModelNode
from pitch_model.node.ros_common import as_float64, call, client_node

LANDMARKS = ("head_vertex", "shoulder_r", "elbow_r", "ball", "rear_foot", "lead_heel", "lead_toe")


def summary(client: Node, prefix: str = "/pitch_model") -> str:
    model = call(client, GetModel, f"{prefix}/get_model", GetModel.Request())
    lines = [
        f"Pitcher: {model.height:.3f} m, {model.body_mass:.1f} kg (+ {model.ball_mass:.3f} kg ball), "
        f"{len(model.coordinate_names)} DOF",
        f"{'#':>2} {'coordinate':<22} {'lower':>8} {'upper':>8} {'initial':>8} {'peak':>6}  Appendix A",
    ]
    for k, name in enumerate(model.coordinate_names):
        unit = 1.0 if name in ("pelvis_tx", "pelvis_ty", "pelvis_tz") else 180.0 / np.pi
        lines.append(
            f"{k + 1:>2} {name:<22} {model.lower_bounds[k] * unit:8.2f} {model.upper_bounds[k] * unit:8.2f} "
            f"{model.initial_pose[k] * unit:8.2f} {model.peak_torques[k]:6.0f}  {model.coordinate_labels[k]}"
        )
    lines.append(
        f"Muscles (athlete F_max, N; d_Art = {model.articulation_moment_arm * 1e3:.1f} mm): "
        + ", ".join(f"{n} {f:.0f}" for n, f in zip(model.muscle_names, model.max_isometric_forces))
    )
    fk = ForwardKinematics.Request(n_samples=1, q=model.initial_pose, frames=list(LANDMARKS))
    fk_answer = call(client, ForwardKinematics, f"{prefix}/forward_kinematics", fk)
    positions = np.frombuffer(fk_answer.positions).reshape(-1, 3)
    lines.append("Initial pose (peak lead-knee height), world frame (Z up, +X to home plate), m:")
    lines += [f"  {name:<12} {p[0]:+.3f} {p[1]:+.3f} {p[2]:+.3f}" for name, p in zip(LANDMARKS, positions)]

    n = 500
    q = np.tile(np.frombuffer(model.initial_pose), (n, 1))
    rng = np.random.default_rng(0)
    request = InverseDynamics.Request(
        n_samples=n, q=as_float64(q), v=as_float64(rng.normal(size=q.shape)), a=as_float64(rng.normal(size=q.shape)),
        reaction_joints=["elbow_r"], expressed_in="humerus_r",
    )
    start = time.perf_counter()
    answer = call(client, InverseDynamics, f"{prefix}/inverse_dynamics", request)
    elapsed = time.perf_counter() - start
    if not answer.success:
        raise RuntimeError(answer.message)
    lines.append(f"Inverse dynamics with elbow reaction, {n} samples, service round trip: {elapsed * 1e3:.1f} ms")
    # The elbow held still at the initial pose with the three triceps heads pulling 500 N each.
    still = InverseDynamics.Request(
        n_samples=1, q=model.initial_pose, v=as_float64(np.zeros(q.shape[1])), a=as_float64(np.zeros(q.shape[1])),
        reaction_joints=["elbow_r"], expressed_in="humerus_r",
        muscle_names=["TRImed", "TRIlat", "TRIlong"], muscle_forces=as_float64(np.full(3, 500.0)),
    )
    held = call(client, InverseDynamics, f"{prefix}/inverse_dynamics", still)
    if not held.success:
        raise RuntimeError(held.message)
    lines.append(
        f"Initial pose, triceps 3 x 500 N: elbow joint compression {held.joint_compression[0]:.0f} N, "
        f"articulation moment {held.articulation_moment[0]:.1f} N m"
    )
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--external", action="store_true", help="query a pitch_model node that is already running")
    args, ros_args = parser.parse_known_args(argv if argv is not None else sys.argv[1:])
    nodes = () if args.external else (PitchModelNode,)
    with client_node("pitch_model_describe", [sys.argv[0], *ros_args], nodes) as client:
        print(summary(client))


if __name__ == "__main__":
    main()
