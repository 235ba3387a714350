"""ROS 2 node ``pitch_optimizer``: solves pitching cases on request and publishes them.

- Service ``/solve_case`` (pitch_interfaces/srv/SolveCase): validates the request (a bad one is
  refused at once, no solve), runs the two-step solve, answers with its summary. One solve at a
  time: a request while busy is answered at once with success=false, "busy" (not queued: a
  queued minutes-long solve would hold its caller's service call open without feedback).
- ``/pitch/trajectory`` (PitchTrajectory; reliable, transient local, depth 1): every finished
  solve, converged or not; ``converged`` false marks a non-converged one as not a valid pitch.
- ``/pitch/solve_progress`` (SolveProgress): one message per IPOPT iteration.
- Step 1 (tracking) depends only on the mesh, the reference, the effort weights and the
  tracking tolerance: the node keeps its converged solutions (TrackingCache) and a later
  request on the same mesh starts at step 2; iterations and wall time are then step 2's. It
  also keeps the built solvers (SolverCache): another target speed or weights on the same mesh
  skip building the NLP and its derivatives.
Parameters (config/pitch_optimizer.yaml): mesh_intervals, max_iterations, max_wall_time,
tolerance and hessian_approximation (step 2), tracking_tolerance and
tracking_hessian_approximation (step 1), output_root, reference_file (a team's own .mot
or .csv tracking reference; empty: the published-kinematics fastball). Each solve's arrays are also written atomically to
``<output_root>/<run_id>/solution.npz``.
"""
from __future__ import annotations

import datetime
import pathlib
import threading

import yaml
from builtin_interfaces.msg import Duration
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from pitch_interfaces.msg import PitchTrajectory, SolveProgress
from pitch_interfaces.srv import SolveCase
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.share import default_output_root
from pitch_model.node.model_node import as_float64
from pitch_model.node.spin import spin
from pitch_optimizer.core.cases import RequestError, resolve
from pitch_optimizer.core.compiled import compiler, default_cache_directory
from pitch_optimizer.core.derivatives import uncompiled
from pitch_optimizer.core.pipeline import SolverCache, TrackingCache, solve_case
from pitch_optimizer.core.reference import default_reference, load_reference
from pitch_optimizer.core.results import save_solution, trajectory_arrays
from pitch_optimizer.core.solver import HESSIAN_APPROXIMATIONS

TRAJECTORY_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
OVERRIDES = ("target_ball_speed", "w1_ball_speed", "w2_foot_speed", "w3_valgus", "c_shoulder_rotation",
             "support_fraction", "mesh_intervals", "max_iterations", "max_wall_time")


class PitchOptimizerNode(Node):
    def __init__(self, **kwargs):
        super().__init__("pitch_optimizer", **kwargs)
        self.declare_parameter("mesh_intervals", 50)
        self.declare_parameter("max_iterations", 3000)
        self.declare_parameter("max_wall_time", 1800.0)
        self.declare_parameter("tolerance", 1e-6)
        self.declare_parameter("tracking_tolerance", 1e-2)
        self.declare_parameter("hessian_approximation", "exact")
        self.declare_parameter("tracking_hessian_approximation", "limited-memory")
        self.declare_parameter("output_root", "")
        self.declare_parameter("height", 1.905)
        self.declare_parameter("body_mass", 97.5)
        self.declare_parameter("reference_file", "")
        for name in ("hessian_approximation", "tracking_hessian_approximation"):
            if self.get_parameter(name).value not in HESSIAN_APPROXIMATIONS:
                raise ValueError(f"parameter {name} must be one of {HESSIAN_APPROXIMATIONS}")
        self.model = PitcherModel.build(self.get_parameter("height").value, self.get_parameter("body_mass").value)
        self.muscles = MuscleSet.build(self.model)
        path = self.get_parameter("reference_file").value
        self.reference = load_reference(path, self.model) if path else default_reference(self.model)
        self._busy = threading.Lock()
        self.tracking_cache = TrackingCache()   # step 1 is the same for every case on one mesh
        self.solvers = SolverCache()            # and so are the NLPs, up to their parameters
        self.trajectory_pub = self.create_publisher(PitchTrajectory, "/pitch/trajectory", TRAJECTORY_QOS)
        self.progress_pub = self.create_publisher(SolveProgress, "/pitch/solve_progress", 10)
        self.create_service(SolveCase, "/solve_case", self.on_solve_case, callback_group=ReentrantCallbackGroup())
        directory = default_cache_directory()
        if compiler() is None:
            self.get_logger().info("no C compiler: the NLP's derivatives run in CasADi's virtual machine")
        elif uncompiled(self.model, self.muscles, directory):
            self.get_logger().info(f"the first solve compiles this model's derivatives into {directory} "
                                   "(about a minute on two cores, once)")
        self.get_logger().info("ready: /solve_case")

    def _defaults(self) -> dict:
        return {k: self.get_parameter(k).value for k in ("mesh_intervals", "max_iterations", "max_wall_time")}

    def on_solve_case(self, request, response):
        try:
            spec = resolve(int(request.case_id), {k: getattr(request, k) for k in OVERRIDES}, self._defaults())
        except RequestError as error:
            response.success, response.message = False, f"refused: {error}"
            self.get_logger().warning(response.message)
            return response
        if not self._busy.acquire(blocking=False):
            response.success, response.message = False, "busy: a solve is running; try again when it ends"
            return response
        try:
            return self._solve(spec, request, response)
        finally:
            self._busy.release()

    def _solve(self, spec, request, response):
        run_id = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%S%fZ") + f"-case{spec.case_id}"
        self.get_logger().info(f"{run_id}: case {spec.case_id} ({spec.name}), {spec.target_ball_speed} m/s, "
                               f"{spec.mesh_intervals} intervals")

        def report(progress):
            if not self.context.ok():   # shut down (Ctrl-C) mid-solve: stop IPOPT at this iteration
                return False
            msg = SolveProgress(header=Header(stamp=self.get_clock().now().to_msg()), run_id=run_id, phase=progress.phase,
                                iteration=progress.iteration, objective=progress.objective,
                                primal_infeasibility=progress.primal_infeasibility,
                                dual_infeasibility=progress.dual_infeasibility, elapsed=progress.elapsed)
            self.progress_pub.publish(msg)
            return True

        result = solve_case(
            self.model, self.muscles, spec, self.reference, report, self.get_parameter("tolerance").value,
            cache=self.tracking_cache, tracking_tolerance=self.get_parameter("tracking_tolerance").value,
            tracking_hessian_approximation=self.get_parameter("tracking_hessian_approximation").value,
            hessian_approximation=self.get_parameter("hessian_approximation").value, solvers=self.solvers)
        arrays = trajectory_arrays(self.model, self.muscles, result)
        request_yaml = yaml.safe_dump({"case_id": spec.case_id, **{k: getattr(request, k) for k in OVERRIDES}})
        root = self.get_parameter("output_root").value or default_output_root()
        directory = save_solution(pathlib.Path(root) / run_id, arrays, result, request_yaml)
        if not self.context.ok():
            response.success, response.solver_status = False, result.status
            response.message = f"interrupted ({result.status}): kept, marked not converged, in {directory}"
            self.get_logger().warning(f"{run_id}: {response.message}")
            return response
        header = Header(stamp=self.get_clock().now().to_msg(), frame_id="world")
        self.trajectory_pub.publish(trajectory_message(
            header, run_id, result.converged, result.status, result.solution["objective"], result.iterations,
            result.wall_time, request_yaml, self.model.names, self.muscles.names, arrays))
        response.success = result.converged
        response.solver_status = result.status
        response.achieved_ball_speed = float(arrays["ball_speed"][-1])
        response.motion_duration = float(arrays["time"][-1])
        response.objective = float(result.solution["objective"])
        response.iterations = result.iterations
        response.wall_time = result.wall_time
        response.run_id = run_id
        response.output_directory = str(directory)
        verdict = "converged" if result.converged else "NOT converged: not a valid pitch"
        response.message = f"{verdict} ({result.status}); ball {response.achieved_ball_speed:.2f} m/s in {response.motion_duration:.3f} s"
        if result.tracking_reused:
            response.message += "; step 1 (tracking) reused from an earlier solve on this mesh"
        self.get_logger().info(f"{run_id}: {response.message}")
        return response


def trajectory_message(header: Header, run_id: str, converged: bool, status: str, objective: float, iterations: int,
                       wall_time: float, request_yaml: str, coordinate_names, muscle_names, arrays: dict) -> PitchTrajectory:
    """The PitchTrajectory of a solve's arrays (keys of pitch_optimizer.core.results.trajectory_arrays)."""
    msg = PitchTrajectory(header=header, run_id=run_id, converged=converged, solver_status=status,
                          objective=float(objective), iterations=int(iterations), wall_time=float(wall_time),
                          request_yaml=request_yaml)
    joints = JointTrajectory(joint_names=list(coordinate_names))
    for k, t in enumerate(arrays["time"]):
        sec = int(t)
        joints.points.append(JointTrajectoryPoint(
            positions=as_float64(arrays["q"][k]), velocities=as_float64(arrays["v"][k]),
            accelerations=as_float64(arrays["a"][k]), effort=as_float64(arrays["actuator_torques"][k]),
            time_from_start=Duration(sec=sec, nanosec=int(round((t - sec) * 1e9)))))
    msg.joints = joints
    msg.actuator_names = [str(n) for n in arrays["actuator_names"]]
    msg.actuator_controls = as_float64(arrays["u"])
    msg.muscle_names = list(muscle_names)
    msg.excitations, msg.activations = as_float64(arrays["e"]), as_float64(arrays["act"])
    msg.muscle_forces = as_float64(arrays["muscle_forces"])
    msg.contact_names = [str(n) for n in arrays["contact_names"]]
    msg.contact_forces = as_float64(arrays["contact_forces"])
    msg.ball_position, msg.ball_velocity = as_float64(arrays["ball_position"]), as_float64(arrays["ball_velocity"])
    return msg


def main(args=None):
    spin(PitchOptimizerNode, args, multithreaded=True)  # /solve_case answers "busy" during a solve


if __name__ == "__main__":
    main()
