"""Elbow joint reaction with muscles, joint compression and the valgus sign."""
import numpy as np
import pytest

from pitch_model.core.dynamics import forward_kinematics, inverse_dynamics
from pitch_model.core.elbow import articulation_moment_arm, elbow_loads, elbow_loads_function
from pitch_model.core.muscles import MuscleSet

pytestmark = pytest.mark.compute

CONTACTS = ["lead_heel", "rear_foot"]


@pytest.fixture(scope="module")
def muscles(pitcher):
    return MuscleSet.build(pitcher)


def cocked_pose(pitcher, n=1):
    """Arm abducted 90 deg, externally rotated 90 deg, elbow flexed 90 deg."""
    q = np.tile(pitcher.initial_pose, (n, 1))
    for name, deg in (("shoulder_abduction_r", 90), ("shoulder_flexion_r", 0), ("shoulder_rotation_r", -90),
                      ("elbow_flexion_r", 90), ("pro_sup_r", 45), ("wrist_flexion_r", 0), ("wrist_deviation_r", 0)):
        q[:, pitcher.names.index(name)] = np.radians(deg)
    return q


def test_numeric_and_symbolic_elbow_loads_agree(pitcher, muscles):
    rng = np.random.default_rng(8)
    n = 6
    q = cocked_pose(pitcher, n) + rng.normal(size=(n, 34)) * 0.05
    v, a = rng.normal(size=(n, 34)), rng.normal(size=(n, 34)) * 20
    tendon = rng.random((n, 15)) * 500
    forces = rng.normal(size=(n, 2, 3)) * 300
    loads = elbow_loads(pitcher, muscles, pitcher.create_data(), q, v, a, tendon, CONTACTS, forces)
    fn = elbow_loads_function(pitcher, muscles, CONTACTS)
    for i in range(n):
        reaction, compression, valgus = fn(q[i], v[i], a[i], tendon[i], forces[i].T)
        scale = np.abs(loads.reaction[i]).max()
        assert np.abs(np.array(reaction).ravel() - loads.reaction[i]).max() < 1e-12 * scale
        assert float(compression) == pytest.approx(loads.joint_compression[i], rel=1e-12, abs=1e-12 * scale)
        assert float(valgus) == pytest.approx(loads.valgus_moment[i], rel=1e-12, abs=1e-12 * scale)
    assert np.allclose(loads.articulation_moment, loads.joint_compression * articulation_moment_arm(pitcher))


def test_without_muscles_the_reaction_is_the_rigid_body_one_minus_the_hinge_moment(pitcher, muscles):
    rng = np.random.default_rng(9)
    q = cocked_pose(pitcher, 4) + rng.normal(size=(4, 34)) * 0.1
    v, a = rng.normal(size=(4, 34)), rng.normal(size=(4, 34))
    data = pitcher.create_data()
    loads = elbow_loads(pitcher, muscles, data, q, v, a, np.zeros((4, 15)))
    _, total = inverse_dynamics(pitcher, data, q, v, a, reaction_joints=["elbow_r"], expressed_in="humerus_r")
    assert np.allclose(loads.reaction[:, :3], total[:, 0, :3], atol=1e-12)
    axis = np.array([0.0, 0.0, 1.0])  # elbow_flexion_r's axis in the humerus frame
    assert np.allclose(loads.reaction[:, 3:] @ axis, 0.0, atol=1e-12)
    assert np.allclose(loads.muscle_wrench, 0.0)


def test_triceps_pull_compresses_the_elbow(pitcher, muscles):
    q = cocked_pose(pitcher)
    zeros = np.zeros_like(q)
    data = pitcher.create_data()
    tendon = np.zeros((1, 15))
    base = elbow_loads(pitcher, muscles, data, q, zeros, zeros, tendon).joint_compression[0]
    tendon[0, muscles.index(["TRImed", "TRIlat", "TRIlong"])] = 1000.0
    pulled = elbow_loads(pitcher, muscles, data, q, zeros, zeros, tendon).joint_compression[0]
    # The joint must push back on the forearm about as hard as the triceps pull it in.
    assert pulled - base > 1000.0


def test_valgus_load_has_the_sign_of_shoulder_internal_rotation_torque(pitcher, muscles):
    """A push on the ball that turns the forearm into external rotation (the lagging hand of arm
    cocking) is a valgus load: positive valgus_moment, and the shoulder must resist it with an
    internal-rotation (positive) torque."""
    q = cocked_pose(pitcher)
    zeros = np.zeros_like(q)
    data = pitcher.create_data()
    k = pitcher.names.index("shoulder_rotation_r")
    dq = np.zeros_like(q)
    dq[0, k] = -1e-6  # external rotation
    pos = lambda x: forward_kinematics(pitcher, data, x, ["ball"])[0][0, 0]  # noqa: E731
    direction = (pos(q + dq) - pos(q)) / np.linalg.norm(pos(q + dq) - pos(q))
    push = 50.0 * direction[None, None, :]
    still = elbow_loads(pitcher, muscles, data, q, zeros, zeros, np.zeros((1, 15)))
    pushed = elbow_loads(pitcher, muscles, data, q, zeros, zeros, np.zeros((1, 15)), ["ball"], push)
    assert pushed.valgus_moment[0] - still.valgus_moment[0] > 5.0
    tau_still, _ = inverse_dynamics(pitcher, data, q, zeros, zeros)
    tau_pushed, _ = inverse_dynamics(pitcher, data, q, zeros, zeros, ["ball"], push)
    assert tau_pushed[0, k] - tau_still[0, k] > 5.0


def test_articulation_moment_arm_scales_with_height(pitcher):
    assert articulation_moment_arm(pitcher) == pytest.approx(0.0186)
    other = type(pitcher).build(height=1.80, body_mass=85.0)
    assert articulation_moment_arm(other) == pytest.approx(0.0186 * 1.80 / 1.905)
