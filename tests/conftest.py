"""Shared fixtures. DDS isolation: every test run gets its own random ROS_DOMAIN_ID and keeps
discovery on localhost, so two runs on one machine (or a team network) never see each other.
The NLP's derivatives are compiled unoptimised (PITCH_COMPILE_FLAGS, for every node a test starts
too): the same C in a third of -O1's compilation time, for a machine with an empty compile cache."""
import os
import random
import threading

os.environ["ROS_DOMAIN_ID"] = str(random.Random().randint(1, 100))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.pop("ROS_STATIC_PEERS", None)
os.environ["PITCH_COMPILE_FLAGS"] = "-O0 -fPIC -shared"

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import MultiThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402

from rclpy.parameter import Parameter  # noqa: E402

from pitch_interfaces.msg import PitchTrajectory, UclLoad  # noqa: E402
from pitch_model.core.actuators import Actuators  # noqa: E402
from pitch_model.core.model import PitcherModel  # noqa: E402
from pitch_model.core.muscles import MuscleSet  # noqa: E402
from pitch_model.node.ros_common import LATCHED, call, spin_in_background  # noqa: E402


def pytest_configure(config):
    config.addinivalue_line("markers", "compute: a test file that may share the machine (it starts no node, serves "
                            "no other process and bounds no wall time); ./scripts/test runs these files on two workers")
    config.addinivalue_line("markers", "solver: a compute test (or file) whose assertions rest on IPOPT's solves; ./scripts/test "
                            "runs these once more under the other rounding regime (PITCH_ROUNDING, pitch_optimizer.core.solver)")


@pytest.fixture(scope="session")
def pitcher() -> PitcherModel:
    """The default pitcher (1.905 m, 97.5 kg), built once."""
    return PitcherModel.build()


@pytest.fixture(scope="session")
def pitcher_muscles(pitcher) -> MuscleSet:
    """The default pitcher's 15 muscles, built once."""
    return MuscleSet.build(pitcher)


def rnea_with_point_forces(pitcher, q, v, a, frames, forces):
    """Pinocchio's own rnea with world point forces at named frames, as an oracle: tau in
    Appendix A order, and the Pinocchio data (placements and data.f filled)."""
    import numpy as np
    import pinocchio as pin

    pm = pitcher.pin_model
    pd = pm.createData()
    qp = pitcher.to_pin(q)
    pin.forwardKinematics(pm, pd, qp)
    fext = pin.StdVec_Force()
    for _ in range(pm.njoints):
        fext.append(pin.Force.Zero())
    for k, name in enumerate(frames):
        frame = pm.frames[pitcher.frame_ids[name]]
        local = pd.oMi[frame.parentJoint].rotation.T @ forces[k]
        fext[frame.parentJoint] = fext[frame.parentJoint] + pin.Force(local, np.cross(frame.placement.translation, local))
    tau = pin.rnea(pm, pd, qp, pitcher.to_pin(v), pitcher.to_pin(a), fext)
    return pitcher.from_pin(tau), pd


class RosGraph:
    """Real nodes spinning in a background executor, and a client node to call them."""

    def __init__(self, *nodes_factories):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        # Threads enough for a solve, an analysis waiting on model queries and the queries themselves.
        self.executor = MultiThreadedExecutor(num_threads=8, context=self.context)
        self.nodes = [make(context=self.context) for make in nodes_factories]
        self.client = Node("test_client", context=self.context)
        for node in [*self.nodes, self.client]:
            self.executor.add_node(node)
        self.thread = spin_in_background(self.executor)

    def call(self, srv_type, name, request, timeout=30.0):
        return call(self.client, srv_type, name, request, timeout)

    def close(self):
        self.executor.shutdown()
        for node in [*self.nodes, self.client]:
            node.destroy_node()
        rclpy.shutdown(context=self.context)
        self.thread.join(timeout=5)


class AnalysisGraph(RosGraph):
    """Model node + analysis node, and a client that publishes trajectories and collects results."""

    def __init__(self, *factories):
        super().__init__(*factories)
        self.results, self.arrived = {}, threading.Condition()
        self.publisher = self.client.create_publisher(PitchTrajectory, "/pitch/trajectory", LATCHED)
        self.client.create_subscription(UclLoad, "/pitch/ucl_load", self._on_result, LATCHED)

    def _on_result(self, msg):
        with self.arrived:
            self.results[msg.run_id] = msg
            self.arrived.notify_all()

    def analyse(self, msg: PitchTrajectory, timeout: float = 30.0) -> UclLoad:
        with self.arrived:
            self.results.pop(msg.run_id, None)
        self.publisher.publish(msg)
        with self.arrived:
            assert self.arrived.wait_for(lambda: msg.run_id in self.results, timeout), f"no result for {msg.run_id}"
            return self.results[msg.run_id]


def analysis_node(**parameters):
    """A factory of PitchAnalysisNode with these parameters, for RosGraph."""
    from pitch_analysis.node.analysis_node import PitchAnalysisNode

    overrides = [Parameter(k, value=v) for k, v in parameters.items()]
    return lambda context: PitchAnalysisNode(context=context, parameter_overrides=overrides)


def smooth_arm_motion(pitcher, muscles, node, intervals: int, amplitude: float = 0.3, duration: float = 0.3):
    """(t, q, v, a, u, e, act, lam), [points, rows] SI: the 7 arm coordinates swinging as one sine
    period of ``amplitude`` (rad) over ``duration`` (s) from the initial pose, the rest held; every
    actuator's control is what the dynamics need at each mesh point of ``node``
    (pitch_optimizer core.node_model.node_function), the muscles off."""
    t = np.linspace(0.0, duration, intervals + 1)
    arm = [pitcher.names.index(n) for n in pitcher.pitcher.reserve_coordinates]
    w = 2 * np.pi / duration
    q = np.tile(pitcher.initial_pose, (len(t), 1))
    v, a = np.zeros_like(q), np.zeros_like(q)
    q[:, arm] += amplitude * np.sin(w * t)[:, None]
    v[:, arm] = amplitude * w * np.cos(w * t)[:, None]
    a[:, arm] = -amplitude * w ** 2 * np.sin(w * t)[:, None]
    e = act = np.zeros((len(t), len(muscles.names)))
    lam, u = np.zeros((len(t), 3)), np.zeros_like(q)
    unforced = np.array(node.map(len(t))(q=q.T, v=v.T, a=a.T, u=u.T, e=e.T, act=act.T, lam=lam.T)["dyn"]).T
    u = unforced * pitcher.peak_torques / Actuators.of(pitcher).peak_torques
    return t, q, v, a, u, e, act, lam
