"""ROS 2 node ``pitch_analysis``: the elbow loads of every published pitch, and its run outputs.

- Subscribes ``/pitch/trajectory`` (PitchTrajectory; reliable, transient local, as published).
- Asks the model node (``<model_prefix>/get_model``, ``/inverse_dynamics``,
  ``/forward_kinematics``) for d_Art, the elbow joint compression with the muscle forces, the
  net elbow reaction and joint torques without them, and landmark positions and velocities (for
  the real-pitch measures, published in UclLoad.measures); ``use_model_service: false`` computes the same
  in-process (pitch_model core), for a notebook-like embedded run without the model node.
- Publishes ``/pitch/ucl_load`` (UclLoad; reliable, transient local): the results, or
  ``valid: false`` with the reason for a trajectory it cannot analyse (wrong sizes, NaN, the
  model node not answering, a pitcher identity other than the model node's: both named). A
  non-converged solve is analysed and marked (``converged: false`` in the message and in every
  output) unless ``analyse_non_converged`` is false.
- Writes the run directory (pitch_analysis.core.run_outputs) under ``output_root``; a failure
  there (unwritable, disk full) is reported in the message with ``output_directory`` empty.
Parameters: output_root, model_prefix, use_model_service, service_timeout (s),
analyse_non_converged, write_outputs, rerun_url (stream to a running viewer as well).
"""
from __future__ import annotations

import threading
import traceback

from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.node import Node
from std_msgs.msg import Header

from pitch_analysis.core.analysis import ElbowSeries, analyse, in_process_elbow
from pitch_analysis.core.pitch_measures import MEASURE_FRAMES, NET_REACTION_AXES, NET_REACTION_JOINT
from pitch_analysis.core.settings import AnalysisSettings
from pitch_analysis.core.run_outputs import write_run
from pitch_model.core.trajectory import Trajectory, TrajectoryError
from pitch_analysis.core.ucl_load import ucl_load_fields
from pitch_interfaces.msg import PitchTrajectory, UclLoad
from pitch_interfaces.srv import ForwardKinematics, GetModel, InverseDynamics
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_model.core.share import default_output_root
from pitch_model.node.ros_common import LATCHED, LAUNCH_ONLY, ServiceCallError, as_float64, call_and_wait, set_fields, spin


class ModelServiceError(RuntimeError):
    """The model node did not answer, or refused the query."""


class PitchAnalysisNode(Node):
    def __init__(self, **kwargs):
        super().__init__("pitch_analysis", **kwargs)
        self.declare_parameter("output_root", "", LAUNCH_ONLY)
        self.declare_parameter("model_prefix", "/pitch_model", LAUNCH_ONLY)
        self.declare_parameter("use_model_service", True, LAUNCH_ONLY)
        self.declare_parameter("service_timeout", 30.0, LAUNCH_ONLY)
        self.declare_parameter("analyse_non_converged", True, LAUNCH_ONLY)
        self.declare_parameter("write_outputs", True, LAUNCH_ONLY)
        self.declare_parameter("rerun_url", "", LAUNCH_ONLY)
        self._queries = ReentrantCallbackGroup()
        self._model_clients = {}
        self._model = None                       # (PitcherModel, MuscleSet, GetModel.Response, PitcherIdentity)
        self._lock = threading.Lock()
        self.publisher = self.create_publisher(UclLoad, "/pitch/ucl_load", LATCHED)
        self.create_subscription(PitchTrajectory, "/pitch/trajectory", self.on_trajectory, LATCHED,
                                 callback_group=MutuallyExclusiveCallbackGroup())
        self.get_logger().info("ready: /pitch/trajectory -> /pitch/ucl_load")

    # --- the model node ---------------------------------------------------------------
    def _call(self, srv_type, name, request):
        prefix = self.get_parameter("model_prefix").value
        client = self._model_clients.get(name) or self.create_client(srv_type, f"{prefix}/{name}", callback_group=self._queries)
        self._model_clients[name] = client
        try:
            answer = call_and_wait(client, request, self.get_parameter("service_timeout").value)
        except ServiceCallError as error:
            raise ModelServiceError(f"model {error}") from error
        if not answer.success:
            raise ModelServiceError(f"model service {prefix}/{name} refused: {answer.message}")
        return answer

    def _pitcher(self):
        """(PitcherModel, MuscleSet, GetModel response or None, PitcherIdentity): the model node's
        pitcher, asked for each trajectory and built here (for the 3D view) when it changed;
        without the model service, the data file's default pitcher."""
        with self._lock:
            if not self.get_parameter("use_model_service").value:
                if self._model is None:
                    model = PitcherModel.build()
                    self._model = (model, MuscleSet.build(model), None, PitcherIdentity.of(model))
                return self._model
            description = self._call(GetModel, "get_model", GetModel.Request())
            identity = PitcherIdentity.from_fields(description)
            if self._model is None or not self._model[3].same_as(identity):
                model = PitcherModel.build(identity.height, identity.body_mass)
                self._model = (model, MuscleSet.build(model), description, identity)
            return self._model

    def _service_elbow(self, tr: Trajectory) -> ElbowSeries:
        """The series from the model node: F_JC with the muscle forces; the net elbow reaction and
        generalized forces without them (with them, the service's elbow reaction is the joint's
        own share); landmark positions and velocities."""
        model, _, description, _ = self._pitcher()
        n = tr.n_samples
        states = dict(n_samples=n, q=as_float64(tr.q), v=as_float64(tr.v), a=as_float64(tr.a))
        loads = self._call(InverseDynamics, "inverse_dynamics", InverseDynamics.Request(
            **states, muscle_names=list(tr.muscle_names), muscle_forces=as_float64(tr.muscle_forces)))
        net = self._call(InverseDynamics, "inverse_dynamics", InverseDynamics.Request(
            **states, reaction_joints=[NET_REACTION_JOINT], expressed_in=NET_REACTION_AXES))
        kinematics = self._call(ForwardKinematics, "forward_kinematics", ForwardKinematics.Request(
            n_samples=n, q=states["q"], v=states["v"], frames=list(MEASURE_FRAMES)))
        return ElbowSeries.of_model(n, tr.coordinate_names, loads.joint_compression, description.articulation_moment_arm,
                                    net.generalized_forces, net.reaction_wrenches, kinematics.positions,
                                    kinematics.linear_velocities, model.body_weight)

    # --- one trajectory ---------------------------------------------------------------
    def on_trajectory(self, msg: PitchTrajectory) -> None:
        header = Header(stamp=self.get_clock().now().to_msg(), frame_id="world")
        try:
            self.publisher.publish(self._analyse(msg, header))
        except (TrajectoryError, ModelServiceError) as error:
            self._reject(msg, header, f"not analysed: {error}")
        except Exception as error:  # a bug must not stop the node serving the next trajectory
            self.get_logger().error(traceback.format_exc())
            self._reject(msg, header, f"not analysed: internal error {type(error).__name__}: {error}")

    def _reject(self, msg: PitchTrajectory, header: Header, message: str) -> None:
        self.get_logger().error(f"{msg.run_id}: {message}")
        self.publisher.publish(UclLoad(header=header, run_id=msg.run_id, valid=False, converged=bool(msg.converged),
                                       message=message))

    def _analyse(self, msg: PitchTrajectory, header: Header) -> UclLoad:
        if not msg.converged and not self.get_parameter("analyse_non_converged").value:
            raise TrajectoryError(f"the solve did not converge ({msg.solver_status}); analyse_non_converged is false")
        tr = Trajectory.from_message(msg)
        model, muscles, description, identity = self._pitcher()
        if not tr.pitcher.same_as(identity):
            raise TrajectoryError(f"the trajectory's pitcher ({tr.pitcher}) is not the model node's ({identity})")
        if description is not None and tuple(description.coordinate_names) != tr.coordinate_names:
            raise TrajectoryError("the trajectory's coordinates are not the model node's (Appendix A order)")
        source = self._service_elbow if description is not None else in_process_elbow(model, muscles)
        peak = dict(zip(model.names, model.peak_torques))
        reserves = [n.removesuffix("_reserve") for n in tr.actuator_names if n.endswith("_reserve")]
        analysis = analyse(tr, source, peak, reserves, AnalysisSettings.load(model=model))
        directory, note = "", ""
        if self.get_parameter("write_outputs").value:
            root = self.get_parameter("output_root").value or default_output_root()
            try:
                outputs = write_run(root, tr, analysis, model, self.get_parameter("rerun_url").value or None)
                directory = str(outputs.directory)
                spent = ", ".join(f"{name} {seconds:.2f} s" for name, seconds in outputs.timings.items())
                self.get_logger().info(f"{tr.run_id}: outputs written ({spent})")
            except (OSError, ValueError) as error:   # unwritable, disk full, a run id that is no file name
                note = f"; outputs NOT written: {error}"
                self.get_logger().error(f"{tr.run_id}: outputs not written under {root}: {error}")
        message = analysis.headline() + note
        self.get_logger().info(f"{tr.run_id}: {message}" + (f" -> {directory}" if directory else ""))
        return set_fields(UclLoad(header=header), ucl_load_fields(analysis, directory, message))


def main(args=None):
    spin(PitchAnalysisNode, args, multithreaded=True)  # service answers arrive while a trajectory is analysed


if __name__ == "__main__":
    main()
