"""The CasADi transcription of RNEA against Pinocchio itself."""
import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from conftest import rnea_with_point_forces
from pitch_model.core.symbolic_dynamics import inverse_dynamics_function

pytestmark = pytest.mark.compute

CONTACTS = ["lead_heel", "lead_toe", "rear_foot", "ball"]



def test_symbolic_rnea_equals_pinocchio_on_random_states(pitcher):
    fn = inverse_dynamics_function(pitcher, CONTACTS, ["elbow_r", "shoulder_r", "hip_l"], "humerus_r")
    rng = np.random.default_rng(11)
    for _ in range(25):
        q = pitcher.lower + (pitcher.upper - pitcher.lower) * rng.random(34)
        v, a = rng.normal(size=34) * 5, rng.normal(size=34) * 50
        forces = rng.normal(size=(len(CONTACTS), 3)) * 500
        tau_ref, pd = rnea_with_point_forces(pitcher, q, v, a, CONTACTS, forces)
        tau, W = fn(q, v, a, forces.T)
        assert np.abs(np.array(tau).ravel() - tau_ref).max() < 1e-9
        R_in = pin.updateFramePlacement(pitcher.pin_model, pd, pitcher.frame_ids["humerus_r"]).rotation
        for k, joint in enumerate(["elbow_r", "shoulder_r", "hip_l"]):
            jid = pitcher.joints[joint]
            R = R_in.T @ pd.oMi[jid].rotation
            expected = np.r_[R @ pd.f[jid].linear, R @ pd.f[jid].angular]
            assert np.abs(np.array(W[:, k]).ravel() - expected).max() < 1e-9


def test_symbolic_rnea_has_exact_derivatives(pitcher):
    """Algorithmic differentiation of the transcription against Pinocchio's analytical RNEA derivatives."""
    fn = inverse_dynamics_function(pitcher)
    q, v, a = ca.SX.sym("q", 34), ca.SX.sym("v", 34), ca.SX.sym("a", 34)
    tau = fn(q, v, a, ca.SX(3, 0))[0]
    jac = ca.Function("rnea_derivatives", [q, v, a], [ca.jacobian(tau, q), ca.jacobian(tau, v), ca.jacobian(tau, a)])
    rng = np.random.default_rng(12)
    qn = pitcher.lower + (pitcher.upper - pitcher.lower) * rng.random(34)
    vn, an = rng.normal(size=34), rng.normal(size=34) * 10
    dq, dv, da = (np.array(x) for x in jac(qn, vn, an))
    pm = pitcher.pin_model
    pd = pm.createData()
    pin.computeRNEADerivatives(pm, pd, pitcher.to_pin(qn), pitcher.to_pin(vn), pitcher.to_pin(an))
    upper = np.triu(pd.M)  # Pinocchio fills the mass matrix's upper triangle only
    ref_dq, ref_dv, ref_da = np.array(pd.dtau_dq), np.array(pd.dtau_dv), upper + upper.T - np.diag(np.diag(upper))
    P = np.eye(34)[pitcher.q_index]  # Appendix A <- Pinocchio
    for ours, ref in ((dq, ref_dq), (dv, ref_dv), (da, ref_da)):
        assert np.abs(ours - P @ np.array(ref) @ P.T).max() < 1e-8


def test_symbolic_frame_motion_equals_pinocchio(pitcher):
    from pitch_model.core.dynamics import forward_kinematics
    from pitch_model.core.symbolic_dynamics import frame_motion_expressions

    frames = ["ball", "lead_heel", "lead_toe", "rear_foot", "head_vertex"]
    q, v = ca.SX.sym("q", 34), ca.SX.sym("v", 34)
    motion = frame_motion_expressions(pitcher, q, v, frames)
    fn = ca.Function("frame_motion", [q, v], [ca.horzcat(*[p for p, _, _ in motion]), ca.horzcat(*[w for _, w, _ in motion]),
                                               ca.horzcat(*[w for _, _, w in motion])])
    rng = np.random.default_rng(13)
    qn = pitcher.lower + (pitcher.upper - pitcher.lower) * rng.random((5, 34))
    vn = rng.normal(size=(5, 34))
    pos, _, vel = forward_kinematics(pitcher, pitcher.create_data(), qn, frames, vn)
    pm, pd = pitcher.pin_model, pitcher.pin_model.createData()
    for i in range(5):
        P, V, W = fn(qn[i], vn[i])
        assert np.abs(np.array(P).T - pos[i]).max() < 1e-12
        assert np.abs(np.array(V).T - vel[i]).max() < 1e-12
        pin.forwardKinematics(pm, pd, pitcher.to_pin(qn[i]), pitcher.to_pin(vn[i]))
        for k, name in enumerate(frames):
            w = pin.getFrameVelocity(pm, pd, pitcher.frame_ids[name], pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).angular
            assert np.abs(np.array(W[:, k]).ravel() - w).max() < 1e-12
