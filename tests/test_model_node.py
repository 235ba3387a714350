"""The pitch_model node over real DDS: good queries, bad queries, and serving on after them."""
import os
import pathlib
import signal
import subprocess

import numpy as np
import pinocchio as pin
import pytest

from conftest import RosGraph
from pitch_interfaces.srv import ForwardKinematics, GetModel, InverseDynamics
from pitch_model.core.dynamics import forward_kinematics, inverse_dynamics
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_model.node.model_node import PitchModelNode, as_float64

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def graph():
    g = RosGraph(PitchModelNode)
    yield g
    g.close()


def states(pitcher, n, seed=0):
    rng = np.random.default_rng(seed)
    q = pitcher.lower + (pitcher.upper - pitcher.lower) * rng.random((n, 34))
    return q, rng.normal(size=(n, 34)), rng.normal(size=(n, 34)) * 10


def test_get_model_describes_a_loadable_34_dof_pitcher(graph, pitcher):
    answer = graph.call(GetModel, "/pitch_model/get_model", GetModel.Request())
    assert answer.success
    assert list(answer.coordinate_names) == list(pitcher.names)
    assert np.allclose(answer.initial_pose, pitcher.initial_pose)
    assert answer.height == pytest.approx(1.905) and answer.body_mass == pytest.approx(97.5)
    assert PitcherIdentity.from_fields(answer) == PitcherIdentity.of(pitcher)   # the identity travels with it
    assert "elbow_r" in answer.reaction_joints and "ball" in answer.frame_names
    assert pin.buildModelFromXML(answer.urdf).nq == 34


def test_forward_kinematics_matches_the_core(graph, pitcher):
    q, v, _ = states(pitcher, 4)
    frames = ["ball", "elbow_r", "lead_toe"]
    request = ForwardKinematics.Request(n_samples=4, q=as_float64(q), v=as_float64(v), frames=frames)
    answer = graph.call(ForwardKinematics, "/pitch_model/forward_kinematics", request)
    assert answer.success, answer.message
    pos, rot, vel = forward_kinematics(pitcher, pitcher.create_data(), q, frames, v)
    assert np.allclose(np.reshape(answer.positions, pos.shape), pos, atol=1e-12)
    assert np.allclose(np.reshape(answer.rotations, rot.shape), rot, atol=1e-12)
    assert np.allclose(np.reshape(answer.linear_velocities, vel.shape), vel, atol=1e-12)


def test_inverse_dynamics_matches_the_core(graph, pitcher):
    n = 50
    q, v, a = states(pitcher, n, seed=1)
    forces = np.random.default_rng(2).normal(size=(n, 2, 3)) * 300
    request = InverseDynamics.Request(
        n_samples=n, q=as_float64(q), v=as_float64(v), a=as_float64(a),
        contact_frames=["lead_heel", "rear_foot"], contact_forces=as_float64(forces),
        reaction_joints=["elbow_r", "shoulder_r"], expressed_in="humerus_r",
    )
    answer = graph.call(InverseDynamics, "/pitch_model/inverse_dynamics", request)
    assert answer.success, answer.message
    tau, wrenches = inverse_dynamics(pitcher, pitcher.create_data(), q, v, a, ["lead_heel", "rear_foot"], forces, ["elbow_r", "shoulder_r"], "humerus_r")
    assert np.allclose(np.reshape(answer.generalized_forces, tau.shape), tau, atol=1e-9)
    assert np.allclose(np.reshape(answer.reaction_wrenches, wrenches.shape), wrenches, atol=1e-9)


def _fk(n, q, frames=("ball",), v=()):
    return ForwardKinematics.Request(n_samples=n, q=as_float64(np.asarray(q, float)), v=as_float64(np.asarray(v, float)), frames=list(frames))


def _id(n, q, v=None, a=None, **extra):
    q = np.asarray(q, float)
    return InverseDynamics.Request(
        n_samples=n, q=as_float64(q), v=as_float64(q * 0 if v is None else np.asarray(v, float)),
        a=as_float64(q * 0 if a is None else np.asarray(a, float)), **extra,
    )


GOOD_Q = np.zeros((2, 34))
NAN_Q = GOOD_Q.copy()
NAN_Q[1, 3] = np.nan
INF_V = GOOD_Q.copy()
INF_V[0, 0] = np.inf

BAD_REQUESTS = [
    ("fk wrong size", ForwardKinematics, "forward_kinematics", _fk(2, np.zeros(33)), "expected"),
    ("fk NaN", ForwardKinematics, "forward_kinematics", _fk(2, NAN_Q), "NaN"),
    ("fk inf velocity", ForwardKinematics, "forward_kinematics", _fk(2, GOOD_Q, v=INF_V), "NaN or inf"),
    ("fk unknown frame", ForwardKinematics, "forward_kinematics", _fk(2, GOOD_Q, frames=["baseball_bat"]), "unknown frame"),
    ("fk no frame", ForwardKinematics, "forward_kinematics", _fk(2, GOOD_Q, frames=[]), "no frames"),
    ("fk empty batch", ForwardKinematics, "forward_kinematics", _fk(0, []), "empty batch"),
    ("id wrong size", InverseDynamics, "inverse_dynamics", _id(3, GOOD_Q), "expected"),
    ("id NaN", InverseDynamics, "inverse_dynamics", _id(2, NAN_Q), "NaN"),
    ("id inf", InverseDynamics, "inverse_dynamics", _id(2, GOOD_Q, v=INF_V), "NaN or inf"),
    ("id empty batch", InverseDynamics, "inverse_dynamics", _id(0, []), "empty batch"),
    ("id unknown joint", InverseDynamics, "inverse_dynamics", _id(2, GOOD_Q, reaction_joints=["elbow_x"]), "unknown joint"),
    ("id unknown frame", InverseDynamics, "inverse_dynamics", _id(2, GOOD_Q, reaction_joints=["elbow_r"], expressed_in="humerus_x"), "unknown frame"),
    ("id force size", InverseDynamics, "inverse_dynamics", _id(2, GOOD_Q, contact_frames=["lead_toe"], contact_forces=as_float64(np.ones(5))), "contact_forces"),
    ("id force NaN", InverseDynamics, "inverse_dynamics", _id(2, GOOD_Q, contact_frames=["lead_toe"], contact_forces=as_float64(np.full(6, np.nan))), "NaN"),
    ("id force no frame", InverseDynamics, "inverse_dynamics", _id(2, GOOD_Q, contact_forces=as_float64(np.ones(6))), "without contact_frames"),
]


@pytest.mark.parametrize("label, srv, name, request_msg, reason", BAD_REQUESTS, ids=[b[0] for b in BAD_REQUESTS])
def test_bad_request_gets_a_clear_error_and_the_node_keeps_serving(graph, label, srv, name, request_msg, reason):
    answer = graph.call(srv, f"/pitch_model/{name}", request_msg)
    assert not answer.success
    assert reason in answer.message
    good = graph.call(ForwardKinematics, "/pitch_model/forward_kinematics", _fk(2, GOOD_Q))
    assert good.success and len(good.positions) == 6


def test_installed_entry_point_runs_as_its_own_process(tmp_path):
    """The executable that `ros2 run pitch_model model_node` starts, as a separate process."""
    exe = ROOT / "ros_ws" / "install" / "pitch_model" / "lib" / "pitch_model" / "model_node"
    proc = subprocess.Popen([str(exe), "--ros-args", "-r", "__ns:=/other", "-p", "height:=1.8", "-p", "body_mass:=85.0"],
                            env=os.environ.copy(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    g = RosGraph()
    try:
        answer = g.call(GetModel, "/other/pitch_model/get_model", GetModel.Request())
        assert answer.success and answer.height == pytest.approx(1.8) and answer.body_mass == pytest.approx(85.0)
    finally:
        g.close()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=20)
    assert proc.returncode == 0, out.decode()


def test_get_model_lists_the_muscles(graph):
    answer = graph.call(GetModel, "/pitch_model/get_model", GetModel.Request())
    assert len(answer.muscle_names) == 15 and "TRIlong" in answer.muscle_names
    assert len(answer.max_isometric_forces) == 15
    assert answer.articulation_moment_arm == pytest.approx(0.0186)


def test_inverse_dynamics_with_muscle_forces_gives_the_elbow_loads_of_the_core(graph, pitcher):
    from pitch_model.core.dynamics import reexpress
    from pitch_model.core.elbow import elbow_loads
    from pitch_model.core.muscles import MuscleSet

    n = 8
    q, v, a = states(pitcher, n, seed=4)
    q[:] = pitcher.initial_pose  # inside the muscles' fitted ranges
    names = ["TRIlong", "BRA", "PT"]
    forces = np.random.default_rng(5).random((n, 3)) * 800
    request = InverseDynamics.Request(
        n_samples=n, q=as_float64(q), v=as_float64(v), a=as_float64(a),
        reaction_joints=["elbow_r"], expressed_in="torso", muscle_names=names, muscle_forces=as_float64(forces),
    )
    answer = graph.call(InverseDynamics, "/pitch_model/inverse_dynamics", request)
    assert answer.success, answer.message
    muscles = MuscleSet.build(pitcher)
    tendon = np.zeros((n, 15))
    tendon[:, muscles.index(names)] = forces
    loads = elbow_loads(pitcher, muscles, pitcher.create_data(), q, v, a, tendon)
    assert np.allclose(answer.joint_compression, loads.joint_compression, atol=1e-9)
    assert np.allclose(answer.articulation_moment, loads.articulation_moment, atol=1e-9)
    expected = reexpress(pitcher, pitcher.create_data(), q, loads.reaction, "humerus_r", "torso")
    assert np.allclose(np.reshape(answer.reaction_wrenches, (n, 6)), expected, atol=1e-9)
    assert np.allclose(np.reshape(answer.muscle_generalized_forces, (n, 34)), muscles.generalized_forces(q, tendon), atol=1e-9)


@pytest.mark.parametrize("names, values, reason", [
    (["deltoid"], [1.0, 1.0], "unknown muscle"),
    (["BRA", "BRA"], [1.0] * 4, "repeats"),
    (["BRA"], [1.0], "expected n_samples"),
    (["BRA"], [1.0, float("nan")], "NaN"),
    ([], [1.0, 2.0], "expected n_samples"),
])
def test_bad_muscle_requests_are_refused(graph, names, values, reason):
    request = _id(2, GOOD_Q, reaction_joints=["elbow_r"], muscle_names=names, muscle_forces=as_float64(np.array(values)))
    answer = graph.call(InverseDynamics, "/pitch_model/inverse_dynamics", request)
    assert not answer.success and reason in answer.message
    assert graph.call(ForwardKinematics, "/pitch_model/forward_kinematics", _fk(2, GOOD_Q)).success
