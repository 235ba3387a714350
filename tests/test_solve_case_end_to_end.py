"""Case 1 solved for real through /solve_case on a small mesh, with the three nodes (model,
optimizer, analysis) and the solve client: the trajectory checked independently of the NLP
(bounds, Pinocchio's dynamics, the rear-foot constraint, the objective recomputed from the
published arrays), the run directory checked by external readers, and the recording replayed
into a fresh analysis node."""
import io
import json
import pathlib
import subprocess
import sys
import time

import numpy as np
import pinocchio as pin
import pytest
from mcap.reader import make_reader
from rclpy.parameter import Parameter

from conftest import LATCHED, RosGraph, analysis_node
from pitch_analysis.core.analysis import UCL_LOAD_SCALARS, UCL_LOAD_SERIES
from pitch_analysis.node.replay import replay
from pitch_interfaces.msg import PitchTrajectory, UclLoad
from pitch_interfaces.srv import SolveCase
from pitch_model.core.dynamics import forward_kinematics
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_model.node.model_node import PitchModelNode
from pitch_optimizer.core.results import DEFAULT_REFERENCE
from pitch_optimizer.node.optimizer_node import PitchOptimizerNode
from pitch_optimizer.node.solve_client import report, solve

MESH = 5    # the pipeline tests' mesh (docs/decisions.md)


def collect(graph, topic, msg_type):
    received = []
    graph.client.create_subscription(msg_type, topic, received.append, LATCHED)
    return received


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """(SolveCase answer, PitchTrajectory, UclLoad, the client's printed output, output root)."""
    root = tmp_path_factory.mktemp("runs")

    def optimizer(context):
        return PitchOptimizerNode(context=context, parameter_overrides=[
            Parameter("output_root", value=str(root)), Parameter("tolerance", value=1e-4)])

    graph = RosGraph(lambda context: PitchModelNode(context=context), optimizer, analysis_node(output_root=str(root)))
    trajectories = collect(graph, "/pitch/trajectory", PitchTrajectory)
    out = io.StringIO()
    try:
        answer, ucl = solve(graph.client, SolveCase.Request(case_id=1, mesh_intervals=MESH, max_wall_time=600.0),
                            analysis_timeout=60.0, out=out)
        deadline = time.time() + 10
        while not trajectories and time.time() < deadline:
            time.sleep(0.05)
        out.write(report(answer, ucl))
    finally:
        graph.close()  # before the replay: one analysis node on the domain at a time
    yield answer, trajectories[-1] if trajectories else None, ucl, out.getvalue(), root


def arrays(msg):
    n = len(msg.joints.points)
    q = np.array([p.positions for p in msg.joints.points])
    v = np.array([p.velocities for p in msg.joints.points])
    a = np.array([p.accelerations for p in msg.joints.points])
    t = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in msg.joints.points])
    return n, t, q, v, a


def test_case_1_converges_at_the_target_speed(solved):
    answer, msg, _, _, _ = solved
    assert answer.success, answer.message
    assert answer.solver_status == "Solve_Succeeded"
    assert answer.achieved_ball_speed == pytest.approx(41.6, abs=1e-3)
    assert 0.4 - 1e-6 <= answer.motion_duration <= 1.0 + 1e-6
    assert msg is not None and msg.converged and msg.run_id == answer.run_id
    release = np.reshape(msg.ball_velocity, (-1, 3))[-1]   # toward home plate, within the 10 deg cone
    assert np.degrees(np.arccos(release[0] / np.linalg.norm(release))) <= 10.0 + 1e-3


def test_trajectory_respects_bounds_and_the_rear_foot_constraint(solved, pitcher):
    _, msg, _, _, _ = solved
    n, t, q, v, _ = arrays(msg)
    assert n == MESH + 1
    assert np.all(q >= pitcher.lower - 1e-6) and np.all(q <= pitcher.upper + 1e-6)
    u = np.reshape(msg.actuator_controls, (n, 34))
    e = np.reshape(msg.excitations, (n, 15))
    assert np.all(np.abs(u) <= 1 + 1e-6) and np.all((e >= -1e-6) & (e <= 1 + 1e-6))
    foot, _, foot_vel = forward_kinematics(pitcher, pitcher.create_data(), q, ["rear_foot"], v)
    assert np.abs(foot[:, 0] - pitcher.rear_foot_anchor).max() < 1e-6
    assert np.abs(foot_vel[:, 0]).max() < 1e-5


def test_the_lead_foot_is_planted_at_release_and_the_ground_never_pulls_the_rear_foot(solved, pitcher):
    _, msg, _, _, _ = solved
    n = len(msg.joints.points)
    forces = np.reshape(msg.contact_forces, (n, 3, 3))       # lead heel, lead toe, rear foot
    threshold = pitcher.pitcher.contact["ground_contact_threshold_bw"] * pitcher.body_weight
    assert forces[-1, :2, 2].sum() >= threshold - 1e-3
    assert forces[:, 2, 2].min() >= -1e-3


def test_dynamics_hold_when_re_evaluated_with_pinocchio(solved, pitcher):
    """rnea(q, v, a) - J_c^T f_c = actuator + muscle torques at every mesh point, with the lead
    sphere forces applied at their contact points (half-way into the overlap, as the model does)."""
    _, msg, _, _, _ = solved
    n, _, q, v, a = arrays(msg)
    tau_act = np.array([p.effort for p in msg.joints.points])
    muscles = MuscleSet.build(pitcher)
    tendon = np.reshape(msg.muscle_forces, (n, 15))
    tau_muscle = muscles.generalized_forces(q, tendon)
    forces = np.reshape(msg.contact_forces, (n, 3, 3))       # lead heel, lead toe, rear foot
    pm, pd = pitcher.pin_model, pitcher.pin_model.createData()
    contact = pitcher.pitcher.contact
    radii = {"lead_heel": contact["lead_heel_radius"], "lead_toe": contact["lead_toe_radius"]}
    worst = 0.0
    for i in range(n):
        qp, vp, ap = pitcher.to_pin(q[i]), pitcher.to_pin(v[i]), pitcher.to_pin(a[i])
        tau = pin.rnea(pm, pd, qp, vp, ap).copy()
        pin.computeJointJacobians(pm, pd, qp)
        for k, frame in enumerate(["lead_heel", "lead_toe", "rear_foot"]):
            fid = pitcher.frame_ids[frame]
            J = pin.getFrameJacobian(pm, pd, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            centre = pin.updateFramePlacement(pm, pd, fid).translation
            offset = np.zeros(3)
            if frame in radii:
                depth = radii[frame] - centre[2]
                offset[2] = -radii[frame] + 0.5 * depth
            # Jacobian of the point centre + offset on the same body.
            J_point = J[:3] - pin.skew(offset) @ J[3:]
            tau -= J_point.T @ forces[i, k]
        residual = (pitcher.from_pin(tau) - tau_act[i] - tau_muscle[i]) / pitcher.peak_torques
        worst = max(worst, np.abs(residual).max())
    assert worst < 1e-4


def test_objective_recomputed_from_the_published_arrays_equals_the_reported_one(solved, pitcher):
    answer, msg, _, _, _ = solved
    n, t, q, v, _ = arrays(msg)
    u = np.reshape(msg.actuator_controls, (n, 34))
    e = np.reshape(msg.excitations, (n, 15))
    C = np.full(34, 0.001)
    C[pitcher.names.index("shoulder_rotation_r")] = 1.0
    effort = (u ** 2) @ C + 0.001 * (e ** 2).sum(axis=1)
    h = t[-1] / (n - 1)
    integral = h * (effort.sum() - 0.5 * (effort[0] + effort[-1]))
    _, _, vel = forward_kinematics(pitcher, pitcher.create_data(), q[-1:], ["ball", "foot_l"], v[-1:])
    ball, foot = np.linalg.norm(vel[0, 0]), np.linalg.norm(vel[0, 1])
    objective = 15 * ((ball - 41.6) / 41.6) ** 2 + 5 * (foot / 1.0) ** 2 + integral
    assert objective == pytest.approx(answer.objective, rel=1e-6, abs=1e-9)


def test_the_client_shows_iterations_and_the_headline_numbers(solved):
    answer, _, ucl, printed, _ = solved
    assert "[tracking  ] iteration     0" in printed and "[predictive] iteration     0" in printed
    assert f"run               {answer.run_id}" in printed
    assert f"peak UCL load     {ucl.peak_ucl_load:.1f} N m" in printed


def test_the_analysis_of_the_solve_is_a_complete_run_directory(solved):
    answer, msg, ucl, _, root = solved
    assert ucl is not None and ucl.valid and ucl.converged and ucl.run_id == answer.run_id, ucl and ucl.message
    directory = root / answer.run_id
    assert ucl.output_directory == str(directory) == answer.output_directory
    assert (root / "latest").resolve() == directory.resolve()
    summary = json.loads((directory / "summary.json").read_text())
    assert summary["solver"] == {"status": "Solve_Succeeded", "converged": True, "iterations": answer.iterations,
                                 "wall_time": pytest.approx(answer.wall_time), "objective": pytest.approx(answer.objective)}
    assert summary["request"]["case_id"] == 1 and summary["request"]["mesh_intervals"] == MESH
    # The resolved case, the pitcher and the absolute directory, beside the raw request.
    assert summary["case"]["case_id"] == 1 and summary["case"]["mesh_intervals"] == MESH
    assert summary["case"]["target_ball_speed"] == pytest.approx(answer.achieved_ball_speed, abs=1e-3)
    assert summary["case"]["reference"] == DEFAULT_REFERENCE
    assert summary["pitcher"] == PitcherIdentity.from_fields(msg.pitcher).fields()
    assert summary["output_directory"] == answer.output_directory
    assert summary["analysis"]["ball_speed_release"] == pytest.approx(answer.achieved_ball_speed)
    assert summary["analysis"]["peak_ucl_load"] == ucl.peak_ucl_load
    assert (directory / "solution.npz").is_file()  # the optimizer's arrays, in the same directory
    with open(directory / summary["files"]["mcap"], "rb") as stream:
        counts = {}
        for _, channel, _ in make_reader(stream, validate_crcs=True).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    assert counts["/pitch/joint_states"] == counts["/pitch/ucl_sample"] == MESH + 1
    assert counts["/pitch/trajectory"] == counts["/pitch/ucl_load"] == 1
    rerun = subprocess.run([str(pathlib.Path(sys.executable).parent / "rerun"), "rrd", "verify",
                            str(directory / summary["files"]["rerun"])], capture_output=True, text=True, timeout=120)
    assert rerun.returncode == 0, rerun.stderr
    report_text = (directory / "report.md").read_text()
    assert answer.run_id in report_text and all((directory / f).is_file() for f in summary["files"]["figures"])


def test_replaying_the_recording_into_a_fresh_analysis_node_reproduces_the_results(solved, tmp_path):
    answer, _, original, _, root = solved
    graph = RosGraph(lambda context: PitchModelNode(context=context), analysis_node(output_root=str(tmp_path)))
    results = collect(graph, "/pitch/ucl_load", UclLoad)
    try:
        replay(graph.client, root / answer.run_id / "recording", fast=True, wait_subscribers=1)
        deadline = time.time() + 60
        fresh = []
        while not fresh and time.time() < deadline:
            fresh = [m for m in results if m.output_directory.startswith(str(tmp_path))]
            time.sleep(0.05)
    finally:
        graph.close()
    assert fresh, "the fresh analysis node published no result for the replayed trajectory"
    again = fresh[0]
    assert again.run_id == original.run_id and again.valid and again.converged
    for name in UCL_LOAD_SERIES:
        np.testing.assert_array_equal(getattr(again, name), getattr(original, name), err_msg=name)
    for name in UCL_LOAD_SCALARS:
        assert getattr(again, name) == getattr(original, name), name
    np.testing.assert_array_equal(again.peak_activation, original.peak_activation)
