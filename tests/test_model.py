"""The pitcher model against Appendix A (read from the paper itself) and Pinocchio's own algorithms."""
import pathlib
import re

import numpy as np
import pinocchio as pin
import pytest

from conftest import rnea_with_point_forces
from pitch_model.core.dynamics import inverse_dynamics
from pitch_model.core.model import PitcherModel
from pitch_model.core.pitcher_data import load_spec

pytestmark = pytest.mark.compute

PAPER = pathlib.Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "pitching-paper.txt"
TRANSLATIONS = ("pelvis_tx", "pelvis_ty", "pelvis_tz")


def appendix_a_rows():
    """(label, lower, upper, torque, initial) of each row of Appendix A's table, in order."""
    if not PAPER.exists():
        pytest.skip(f"the paper is not at {PAPER} (the project's shared/ reference folder is absent)")
    text = PAPER.read_text(encoding="utf-8")
    table = text[text.index("Appendix A Musculoskeletal Parameters"):text.index("Appendix B Diagram")]
    rows = []
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and re.match(r"^-?[\d.]+", cells[1]):
            num = lambda s: float(s.replace(" m", ""))  # noqa: E731
            rows.append((cells[0], num(cells[1]), num(cells[2]), num(cells[4]), num(cells[5])))
    return rows


def test_34_dof_in_appendix_a_order_with_its_bounds_torques_and_pose(pitcher):
    rows = appendix_a_rows()
    assert len(rows) == 34 == pitcher.nq
    for k, (label, lower, upper, torque, initial) in enumerate(rows):
        name = pitcher.names[k]
        unit = 1.0 if name in TRANSLATIONS else np.pi / 180
        assert pitcher.labels[k] == label
        assert pitcher.lower[k] == pytest.approx(lower * unit)
        assert pitcher.upper[k] == pytest.approx(upper * unit)
        assert pitcher.peak_torques[k] == torque
        expected = initial * unit + (pitcher.pelvis_height_adjustment if name == "pelvis_ty" else 0.0)
        assert pitcher.initial_pose[k] == pytest.approx(expected)
    # The URDF carries the same limits to Pinocchio (in its own order).
    assert np.allclose(pitcher.from_pin(pitcher.pin_model.lowerPositionLimit), pitcher.lower)
    assert np.allclose(pitcher.from_pin(pitcher.pin_model.upperPositionLimit), pitcher.upper)
    assert np.allclose(pitcher.from_pin(pitcher.pin_model.effortLimit), pitcher.peak_torques)


def test_body_mass_and_standing_height(pitcher):
    assert pitcher.total_mass - 0.145 == pytest.approx(97.5, abs=1e-9)
    assert pitcher.standing_height() == pytest.approx(1.905, abs=1e-6)


def test_second_pitcher_has_its_own_totals():
    other = PitcherModel.build(height=1.80, body_mass=85.0)
    assert other.total_mass - other.pitcher.ball.mass == pytest.approx(85.0, abs=1e-9)
    assert other.standing_height() == pytest.approx(1.80, abs=1e-6)
    assert other.names == PitcherModel.build().names


def test_implausible_pitcher_is_refused():
    with pytest.raises(ValueError, match="implausible"):
        PitcherModel.build(height=19.05)


def test_baseball_properties(pitcher):
    ball = pitcher.pin_model.frames[pitcher.frame_ids["ball"]]
    spec = load_spec()["baseball"]
    assert pitcher.pitcher.ball.mass == spec["mass"] == 0.145
    assert np.allclose(pitcher.pitcher.ball.inertia, 7.68e-5)
    # The ball is fixed to the right hand: its frame moves with the wrist joint.
    assert pitcher.pin_model.names[ball.parentJoint] == "wrist_flexion_r"


def test_initial_pose_puts_rear_foot_on_the_ground(pitcher):
    data = pitcher.create_data()
    foot = pitcher.frame_position(data, pitcher.initial_pose, "rear_foot")
    assert abs(foot[2]) < 1e-12
    assert np.allclose(foot, pitcher.rear_foot_anchor)
    # The adjustment is reported, and small against the 1.0 m of Appendix A.
    assert abs(pitcher.pelvis_height_adjustment) < 0.2
    # Peak lead-knee height: the lead foot is in the air, the lead knee above the lead hip.
    for frame in ("lead_heel", "lead_toe"):
        assert pitcher.frame_position(data, pitcher.initial_pose, frame)[2] > 0.3
    assert pitcher.frame_position(data, pitcher.initial_pose, "knee_l")[2] > pitcher.frame_position(data, pitcher.initial_pose, "hip_l")[2]


def test_world_frame_is_rep103_and_glove_side_faces_home_plate(pitcher):
    data = pitcher.create_data()
    q = pitcher.initial_pose
    assert pitcher.frame_position(data, q, "head_vertex")[2] > 1.5  # Z up
    # At peak knee height a right-hander's glove side (left hip) is closer to home plate (+X).
    assert pitcher.frame_position(data, q, "hip_l")[0] > pitcher.frame_position(data, q, "hip_r")[0]
    # Gravity: the pelvis's vertical translation carries the whole weight, ball included.
    tau = pin.rnea(pitcher.pin_model, data.pin_data, pitcher.to_pin(q), np.zeros(34), np.zeros(34))
    assert pitcher.from_pin(tau)[pitcher.names.index("pelvis_ty")] == pytest.approx(pitcher.total_mass * pitcher.pitcher.gravity)


def test_gravity_and_body_weight_come_from_the_data_file(pitcher):
    spec = load_spec()
    assert np.array_equal(pitcher.pin_model.gravity.linear, [0.0, 0.0, -spec["gravity"]])
    # BW is the athlete's: body mass times gravity, the ball excluded (Attias et al. Fig. E3 prints
    # "97.5 kg = 956.2 N"; with the ball it would be 957.6 N).
    assert pitcher.body_weight == pytest.approx(956.2, abs=0.1)
    assert pitcher.body_weight == pytest.approx(spec["pitcher"]["body_mass"] * spec["gravity"], rel=1e-15)
    other = PitcherModel.build(height=1.80, body_mass=85.0)
    assert other.body_weight == pytest.approx(85.0 * spec["gravity"], rel=1e-15)


@pytest.mark.parametrize(
    "coordinate, frame, reference, direction",
    [
        ("hip_flexion_r", "knee_r", "hip_r", (1, 0, 0)),         # flexion swings the knee forward
        ("knee_angle_r", "ankle_r", "knee_r", (1, 0, 0)),        # extension(+) swings the ankle forward
        ("elbow_flexion_r", "wrist_r", "elbow_r", (1, 0, 0)),    # flexion brings the hand forward
        ("shoulder_abduction_r", "elbow_r", "shoulder_r", (0, -1, 0)),  # abduction: arm out to the right
        ("ankle_angle_r", "toe_tip_r", "ankle_r", (0, 0, 1)),    # dorsiflexion lifts the toes
    ],
)
def test_sign_conventions_in_the_neutral_pose(pitcher, coordinate, frame, reference, direction):
    """Positive coordinates move segments the way Appendix A's (+) wording says. The neutral
    pose faces +X (OpenSim's forward); world Y is the pitcher's left."""
    data = pitcher.create_data()
    q0 = np.zeros(34)
    q0[pitcher.names.index("pelvis_ty")] = 1.0
    q1 = q0.copy()
    q1[pitcher.names.index(coordinate)] = 0.3
    rel = lambda q: pitcher.frame_position(data, q, frame) - pitcher.frame_position(data, q, reference)  # noqa: E731
    assert np.dot(rel(q1) - rel(q0), direction) > 0.01


def test_shoulder_external_rotation_cocks_the_forearm_up(pitcher):
    """At 90 deg abduction and 90 deg elbow flexion, external rotation (negative) raises the hand."""
    data = pitcher.create_data()
    q = np.zeros(34)
    q[pitcher.names.index("pelvis_ty")] = 1.0
    q[pitcher.names.index("shoulder_abduction_r")] = np.pi / 2
    q[pitcher.names.index("elbow_flexion_r")] = np.pi / 2
    low = pitcher.frame_position(data, q, "wrist_r")[2]
    q[pitcher.names.index("shoulder_rotation_r")] = -np.pi / 2
    assert pitcher.frame_position(data, q, "wrist_r")[2] > low + 0.2


def test_rnea_and_aba_agree(pitcher):
    rng = np.random.default_rng(1)
    data = pitcher.pin_model.createData()
    for _ in range(20):
        q = pitcher.to_pin(pitcher.lower + (pitcher.upper - pitcher.lower) * rng.random(34))
        v, a = rng.normal(size=34) * 3, rng.normal(size=34) * 30
        tau = pin.rnea(pitcher.pin_model, data, q, v, a)
        assert np.abs(pin.aba(pitcher.pin_model, data, q, v, tau) - a).max() < 1e-9


def test_batched_inverse_dynamics_matches_pinocchio_with_external_forces(pitcher):
    rng = np.random.default_rng(2)
    n = 7
    q = pitcher.lower + (pitcher.upper - pitcher.lower) * rng.random((n, 34))
    v, a = rng.normal(size=(n, 34)), rng.normal(size=(n, 34)) * 10
    frames = ["lead_heel", "lead_toe", "rear_foot", "ball"]
    forces = rng.normal(size=(n, len(frames), 3)) * 200
    tau, wrenches = inverse_dynamics(pitcher, pitcher.create_data(), q, v, a, frames, forces, ["elbow_r", "hip_l"], "humerus_r")
    pm = pitcher.pin_model
    for i in range(n):
        expected, pd = rnea_with_point_forces(pitcher, q[i], v[i], a[i], frames, forces[i])
        assert np.abs(expected - tau[i]).max() < 1e-9
        R_in = pin.updateFramePlacement(pm, pd, pitcher.frame_ids["humerus_r"]).rotation
        for k, joint in enumerate(["elbow_r", "hip_l"]):
            jid = pitcher.joints[joint]
            R = R_in.T @ pd.oMi[jid].rotation
            ref = np.r_[R @ pd.f[jid].linear, R @ pd.f[jid].angular]
            assert np.abs(ref - wrenches[i, k]).max() < 1e-9


def test_elbow_reaction_about_its_axis_is_the_elbow_torque(pitcher):
    rng = np.random.default_rng(3)
    q = pitcher.lower + (pitcher.upper - pitcher.lower) * rng.random((5, 34))
    v, a = rng.normal(size=(5, 34)), rng.normal(size=(5, 34))
    tau, wrench = inverse_dynamics(pitcher, pitcher.create_data(), q, v, a, reaction_joints=["elbow_r"])
    axis = np.array(next(c.axis for c in pitcher.coordinates if c.name == "elbow_flexion_r"))
    assert np.allclose(wrench[:, 0, 3:] @ axis, tau[:, pitcher.names.index("elbow_flexion_r")], atol=1e-9)


@pytest.mark.parametrize("joint, frame", [("elbow_r", "humerus_r"), ("elbow_r", "torso"), ("wrist_r", "humerus_r"), ("elbow_r", "foot_l")])
def test_reaction_in_a_frame_up_the_chain_or_elsewhere_matches_world_rotation(pitcher, joint, frame):
    """Reactions without point forces take a local shortcut when the frame is above the joint;
    both routes must equal Pinocchio's data.f rotated through the world placements."""
    rng = np.random.default_rng(4)
    q = pitcher.lower + (pitcher.upper - pitcher.lower) * rng.random((6, 34))
    v, a = rng.normal(size=(6, 34)), rng.normal(size=(6, 34))
    _, wrench = inverse_dynamics(pitcher, pitcher.create_data(), q, v, a, reaction_joints=[joint], expressed_in=frame)
    pm, pd = pitcher.pin_model, pitcher.pin_model.createData()
    jid = pitcher.joints[joint]
    for i in range(6):
        qp = pitcher.to_pin(q[i])
        pin.forwardKinematics(pm, pd, qp)
        pin.rnea(pm, pd, qp, pitcher.to_pin(v[i]), pitcher.to_pin(a[i]))
        R = pin.updateFramePlacement(pm, pd, pitcher.frame_ids[frame]).rotation.T @ pd.oMi[jid].rotation
        assert np.abs(np.r_[R @ pd.f[jid].linear, R @ pd.f[jid].angular] - wrench[i, 0]).max() < 1e-9


def test_reaction_in_ground_frame_through_the_pelvis_translations(pitcher):
    """The local shortcut also walks prismatic joints (ground -> hip)."""
    rng = np.random.default_rng(7)
    q = pitcher.lower + (pitcher.upper - pitcher.lower) * rng.random((3, 34))
    v, a = rng.normal(size=(3, 34)), rng.normal(size=(3, 34))
    _, wrench = inverse_dynamics(pitcher, pitcher.create_data(), q, v, a, reaction_joints=["hip_l"], expressed_in="ground")
    pm, pd = pitcher.pin_model, pitcher.pin_model.createData()
    jid = pitcher.joints["hip_l"]
    for i in range(3):
        qp = pitcher.to_pin(q[i])
        pin.forwardKinematics(pm, pd, qp)
        pin.rnea(pm, pd, qp, pitcher.to_pin(v[i]), pitcher.to_pin(a[i]))
        R = pin.updateFramePlacement(pm, pd, pitcher.frame_ids["ground"]).rotation.T @ pd.oMi[jid].rotation
        assert np.abs(np.r_[R @ pd.f[jid].linear, R @ pd.f[jid].angular] - wrench[i, 0]).max() < 1e-9
