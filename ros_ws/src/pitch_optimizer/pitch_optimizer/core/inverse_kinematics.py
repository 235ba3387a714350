"""Weighted inverse kinematics of one pose on the pitcher model (no ROS).

:class:`KeyframeSolver` finds the coordinates (Appendix A order, rad and m) that best meet
coordinate targets, segment orientations and point positions (world frame, m), by
Levenberg-Marquardt with Pinocchio's analytic frame Jacobians, projected onto given bounds.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin


class KeyframeSolver:
    """Weighted least squares for one pose of ``model`` (a
    :class:`pitch_model.core.model.PitcherModel`) within ``lower`` .. ``upper`` (``[nq]``, rad and
    m): coordinate targets, segment orientations (the rotation error's log in the segment's frame,
    rad) and frame origins (world frame, m)."""

    def __init__(self, model, lower, upper):
        self.model = model
        self.data = model.create_data()
        self.lower, self.upper = lower, upper
        self.fid = model.frame_ids
        self.nq = model.nq

    def _kinematics(self, q, frames):
        pm, pd = self.model.pin_model, self.data.pin_data
        q_pin = self.model.to_pin(q)
        pin.computeJointJacobians(pm, pd, q_pin)
        pin.updateFramePlacements(pm, pd)
        out = {}
        for name, kind in frames:
            fid = self.fid[name]
            if kind == "point":
                J = pin.getFrameJacobian(pm, pd, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
                out[(name, kind)] = (pd.oMf[fid].translation.copy(), J[:, self.model.q_index])
            else:
                J = pin.getFrameJacobian(pm, pd, fid, pin.ReferenceFrame.LOCAL)[3:]
                out[(name, kind)] = (pd.oMf[fid].rotation.copy(), J[:, self.model.q_index])
        return out

    def residuals(self, q, problem):
        """Stacked weighted residuals and their Jacobian for ``problem`` (see :meth:`solve`)."""
        rows, jac = [], []
        eye = np.eye(self.nq)
        for i, target, weight in problem["coordinates"]:
            rows.append(weight * (q[i] - target))
            jac.append(weight * eye[i])
        frames = set()
        for seg, _, _ in problem["segments"]:
            frames.add((seg, "rotation"))
        for term in problem["points"]:
            frames.add((term[1], "point"))
            if term[0] == "difference":
                frames.add((term[2], "point"))
        kin = self._kinematics(q, sorted(frames))
        for seg, R_target, weights in problem["segments"]:
            R, J = kin[(seg, "rotation")]
            E = R_target.T @ R
            e = pin.log3(E)
            Je = pin.Jlog3(E) @ J
            for k in range(3):
                rows.append(weights[k] * e[k])
                jac.append(weights[k] * Je[k])
        for term in problem["points"]:
            kind = term[0]
            if kind == "equal":  # ("equal", frame, axis, value, weight)
                _, frame, axis, value, weight = term
                p, J = kin[(frame, "point")]
                rows.append(weight * (p[axis] - value))
                jac.append(weight * J[axis])
            elif kind == "above":  # ("above", frame, axis, value, weight): one-sided
                _, frame, axis, value, weight = term
                p, J = kin[(frame, "point")]
                gap = p[axis] - value
                rows.append(weight * min(gap, 0.0))
                jac.append(weight * J[axis] if gap < 0.0 else np.zeros(self.nq))
            else:  # ("difference", frame_a, frame_b, axis, value, weight): p_a - p_b = value
                _, fa, fb, axis, value, weight = term
                pa, Ja = kin[(fa, "point")]
                pb, Jb = kin[(fb, "point")]
                rows.append(weight * (pa[axis] - pb[axis] - value))
                jac.append(weight * (Ja[axis] - Jb[axis]))
        return np.array(rows), np.array(jac)

    def solve(self, q0, problem, iterations=300):
        """``(q, cost)``: the residuals minimized from ``q0`` (Appendix A order) within the bounds,
        and their sum of squares. ``problem``: coordinates [(index, target, weight)], segments
        [(frame, R_target (world), (wx, wy, wz))], points [("equal"|"above", frame, axis, value,
        weight) | ("difference", a, b, axis, value, weight)] (world axis 0-2, m); weights are 1 /
        tolerance in the residual's unit."""
        q = np.clip(np.asarray(q0, dtype=float), self.lower, self.upper)
        r, J = self.residuals(q, problem)
        cost = float(r @ r)
        lam = 1e-3
        for _ in range(iterations):
            A = J.T @ J
            g = J.T @ r
            step = np.linalg.solve(A + lam * np.diag(np.diag(A)) + 1e-12 * np.eye(self.nq), -g)
            q_new = np.clip(q + step, self.lower, self.upper)
            r_new, J_new = self.residuals(q_new, problem)
            cost_new = float(r_new @ r_new)
            if cost_new < cost:
                done = cost - cost_new < 1e-12 * max(cost, 1e-30) or np.abs(q_new - q).max() < 1e-10
                q, r, J, cost = q_new, r_new, J_new, cost_new
                lam = max(lam / 3.0, 1e-9)
                if done:
                    break
            else:
                lam *= 4.0
                if lam > 1e8:
                    break
        return q, cost
