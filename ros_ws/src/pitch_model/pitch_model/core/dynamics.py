"""Batched kinematics and inverse dynamics of the pitcher over whole trajectories.

Inputs are arrays ``[n_samples, 34]`` in Appendix A order (rad, m, rad/s, m/s, rad/s^2,
m/s^2). Point forces are world-frame 3-vectors (N) applied at named frames' origins.
Outputs are in the world frame (REP 103) unless stated. Every function takes the immutable
:class:`PitcherModel` and a :class:`PitcherData` workspace, as Pinocchio's algorithms do.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from .model import PitcherData, PitcherModel


class QueryError(ValueError):
    """A request that cannot be evaluated: wrong sizes, non-finite values, unknown names."""


def check_states(model: PitcherModel, n_samples: int, **arrays: np.ndarray) -> dict[str, np.ndarray]:
    """Reshape flat or 2-D arrays to ``[n_samples, 34]`` and check that they are finite."""
    if n_samples <= 0:
        raise QueryError("empty batch: n_samples must be at least 1")
    out = {}
    for name, value in arrays.items():
        arr = np.asarray(value, dtype=float)
        if arr.size != n_samples * model.nq:
            raise QueryError(f"{name} has {arr.size} values, expected n_samples x {model.nq} = {n_samples * model.nq}")
        arr = arr.reshape(n_samples, model.nq)
        if not np.all(np.isfinite(arr)):
            raise QueryError(f"{name} contains NaN or inf")
        out[name] = arr
    return out


def _frame_ids(model: PitcherModel, frames) -> list[int]:
    unknown = [f for f in frames if f not in model.frame_ids]
    if unknown:
        raise QueryError(f"unknown frame(s) {unknown}; known: {sorted(model.frame_ids)}")
    return [model.frame_ids[f] for f in frames]


def forward_kinematics(model: PitcherModel, data: PitcherData, q: np.ndarray, frames, v: np.ndarray | None = None):
    """Positions ``[n, k, 3]`` (m), rotations ``[n, k, 3, 3]`` and, if ``v`` is given,
    linear velocities ``[n, k, 3]`` (m/s) of the ``k`` named frames, world frame."""
    ids = _frame_ids(model, frames)
    if not ids:
        raise QueryError("no frames requested")
    n = q.shape[0]
    pos = np.empty((n, len(ids), 3))
    rot = np.empty((n, len(ids), 3, 3))
    vel = np.empty((n, len(ids), 3)) if v is not None else None
    pm, pd = model.pin_model, data.pin_data
    q_pin = model.to_pin(q)
    v_pin = model.to_pin(v) if v is not None else None
    world_aligned = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for i in range(n):
        if v_pin is None:
            pin.forwardKinematics(pm, pd, q_pin[i])
        else:
            pin.forwardKinematics(pm, pd, q_pin[i], v_pin[i])
        for k, fid in enumerate(ids):
            placement = pin.updateFramePlacement(pm, pd, fid)
            pos[i, k] = placement.translation
            rot[i, k] = placement.rotation
            if vel is not None:
                vel[i, k] = pin.getFrameVelocity(pm, pd, fid, world_aligned).linear
    return pos, rot, vel


def _chain(pm: pin.Model, frame_id: int, joint_id: int) -> list[int] | None:
    """Joints from just below ``frame_id``'s joint down to ``joint_id`` (top first), or None
    if that frame is not on the chain above the joint."""
    top = pm.frames[frame_id].parentJoint
    path = []
    j = joint_id
    while j != top:
        if j == 0:
            return None
        path.append(j)
        j = pm.parents[j]
    return path[::-1]


def inverse_dynamics(
    model: PitcherModel,
    data: PitcherData,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    contact_frames=(),
    contact_forces: np.ndarray | None = None,
    reaction_joints=(),
    expressed_in: str = "",
):
    """Generalized forces ``[n, 34]`` (N m, N; Appendix A order) that produce ``a`` at
    ``(q, v)`` under gravity and the given point forces, and the reaction wrench of each
    requested joint ``[n, j, 6]`` (force N, then moment N m about the joint centre): the
    wrench the parent segment applies to the child's subtree through the joint, in the
    axes of ``expressed_in`` (default: the joint's child frame). It is the total load the
    joint transmits; its component about a coordinate's axis is that coordinate's
    generalized force.
    """
    n = q.shape[0]
    contact_ids = _frame_ids(model, contact_frames)
    if contact_ids:
        if contact_forces is None:
            raise QueryError("contact_frames given without contact_forces")
        f = np.asarray(contact_forces, dtype=float)
        if f.size != n * len(contact_ids) * 3:
            raise QueryError(f"contact_forces has {f.size} values, expected n_samples x {len(contact_ids)} x 3")
        f = f.reshape(n, len(contact_ids), 3)
        if not np.all(np.isfinite(f)):
            raise QueryError("contact_forces contains NaN or inf")
    elif contact_forces is not None and np.asarray(contact_forces).size:
        raise QueryError("contact_forces given without contact_frames")
    unknown = [j for j in reaction_joints if j not in model.joints]
    if unknown:
        raise QueryError(f"unknown joint(s) {unknown}; known: {sorted(model.joints)}")
    joint_ids = [model.joints[j] for j in reaction_joints]
    frame_in = _frame_ids(model, [expressed_in])[0] if expressed_in else None

    pm, pd = model.pin_model, data.pin_data
    q_pin, v_pin, a_pin = model.to_pin(q), model.to_pin(v), model.to_pin(a)
    tau = np.empty((n, model.nq))
    local = np.empty((n, len(joint_ids), 6))  # pd.f: parent-on-subtree wrench, joint frame
    # Without point forces, a reaction expressed in the joint's own frame or in a frame up
    # its chain needs only the local placements that rnea computes: no forward kinematics.
    paths = [_chain(pm, frame_in, jid) for jid in joint_ids] if frame_in is not None else []
    local_only = not contact_ids and all(path is not None for path in paths)
    path_joints = sorted({j for path in paths for j in path}) if local_only else []
    R_local = np.empty((n, len(path_joints), 3, 3))  # pd.liMi: child in parent axes
    R_joint = np.empty((n, len(joint_ids), 3, 3))
    o_joint = np.empty((n, len(joint_ids), 3))
    R_in = np.empty((n, 3, 3))
    p_contact = np.empty((n, len(contact_ids), 3))
    world_aligned = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    forces_local = pd.f
    for i in range(n):
        # Placements first when they are needed: Pinocchio's rnea does not update data.oMi.
        if contact_ids:
            pin.computeJointJacobians(pm, pd, q_pin[i])
        elif joint_ids and not local_only:
            pin.forwardKinematics(pm, pd, q_pin[i])
        tau[i] = pin.rnea(pm, pd, q_pin[i], v_pin[i], a_pin[i])
        for k, j in enumerate(path_joints):
            R_local[i, k] = pd.liMi[j].rotation
        for k, jid in enumerate(joint_ids):
            local[i, k] = forces_local[jid].vector
            if not local_only:
                placement = pd.oMi[jid]
                R_joint[i, k], o_joint[i, k] = placement.rotation, placement.translation
        if frame_in is not None and not local_only:
            R_in[i] = pin.updateFramePlacement(pm, pd, frame_in).rotation
        if contact_ids:
            # Point forces enter as -J^T f (J: world-aligned linear Jacobian of the point).
            for k, fid in enumerate(contact_ids):
                p_contact[i, k] = pin.updateFramePlacement(pm, pd, fid).translation
                tau[i] -= pin.getFrameJacobian(pm, pd, fid, world_aligned)[:3].T @ f[i, k]
    if local_only:
        if not paths:  # expressed in each joint's own (child) frame, as rnea gives it
            return model.from_pin(tau), local
        R_frame = pm.frames[frame_in].placement.rotation.T
        R_rel = np.empty((n, len(joint_ids), 3, 3))
        for k, path in enumerate(paths):
            R = np.broadcast_to(R_frame, (n, 3, 3))
            for j in path:
                R = R @ R_local[:, path_joints.index(j)]
            R_rel[:, k] = R
        wrenches = np.concatenate(
            [np.einsum("nkab,nkb->nka", R_rel, local[..., :3]), np.einsum("nkab,nkb->nka", R_rel, local[..., 3:])], axis=-1
        )
        return model.from_pin(tau), wrenches
    # Reactions in world axes, then the point forces that act inside each joint's subtree.
    force = np.einsum("nkab,nkb->nka", R_joint, local[..., :3])
    moment = np.einsum("nkab,nkb->nka", R_joint, local[..., 3:])
    for k, jid in enumerate(joint_ids):
        subtree = set(pm.subtrees[jid])
        for c, fid in enumerate(contact_ids):
            if pm.frames[fid].parentJoint in subtree:
                force[:, k] -= f[:, c]
                moment[:, k] -= np.cross(p_contact[:, c] - o_joint[:, k], f[:, c])
    # Express in the requested axes (default: each joint's child frame).
    R_out = np.broadcast_to(R_in[:, None], R_joint.shape) if frame_in is not None else R_joint
    wrenches = np.concatenate(
        [np.einsum("nkba,nkb->nka", R_out, force), np.einsum("nkba,nkb->nka", R_out, moment)], axis=-1
    )
    return model.from_pin(tau), wrenches


def reexpress(model: PitcherModel, data: PitcherData, q: np.ndarray, wrenches: np.ndarray, from_frame: str, to_frame: str) -> np.ndarray:
    """Wrenches ``[n, 6]`` given in the axes of ``from_frame``, in the axes of ``to_frame``
    (same reference point: only the axes change)."""
    if from_frame == to_frame:
        return wrenches
    _, rot, _ = forward_kinematics(model, data, q, [from_frame, to_frame])
    R = np.einsum("nba,nbc->nac", rot[:, 1], rot[:, 0])  # to^T from
    return np.concatenate([np.einsum("nab,nb->na", R, wrenches[:, :3]), np.einsum("nab,nb->na", R, wrenches[:, 3:])], axis=1)
