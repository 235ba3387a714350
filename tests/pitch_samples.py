"""A synthetic pitch for tests that need a trajectory but not a solve: the Appendix A pose
moving smoothly, arbitrary in-range controls, activations and forces. Not physically
consistent (no optimizer produced it); the recordings, the node and the figures do not need it
to be."""
import numpy as np

from pitch_analysis.core.analysis import analyse, in_process_elbow
from pitch_model.core.trajectory import Trajectory
from pitch_model.core.actuators import Actuators
from pitch_model.core.pitcher_identity import PitcherIdentity

CONTACTS = ("lead_heel", "lead_toe", "rear_foot")


def synthetic_trajectory(model, muscles, n: int = 40, duration: float = 0.45, run_id: str = "synthetic-case1",
                         converged: bool = True, played_share: float = 0.98) -> Trajectory:
    """``played_share``: its played_ball_speed over its release speed (nan: not played)."""
    t = np.linspace(0.0, duration, n)
    phase = np.sin(np.pi * t / duration)[:, None]
    rng = np.random.default_rng(7)
    span = 0.15 * (model.upper - model.lower)
    q = model.initial_pose + phase * span * rng.uniform(-1, 1, model.nq)
    rotation = model.names.index("shoulder_rotation_r")  # cocking: external rotation peaks at 75 % of the motion
    q[:, rotation] = np.radians(10.0 - 160.0 * np.exp(-((t / duration - 0.75) / 0.12) ** 2))
    v = np.gradient(q, t, axis=0)
    a = np.gradient(v, t, axis=0)
    actuators = Actuators.of(model)
    u = rng.uniform(0.02, 0.3, model.nq) * np.sin(2 * np.pi * t[:, None] / duration + rng.uniform(0, np.pi, model.nq))
    act = 0.5 + 0.4 * np.sin(np.pi * t[:, None] / duration + rng.uniform(0, np.pi, len(muscles.names)))
    forces = act * np.array([p.max_isometric_force for p in muscles.parameters])
    contact = np.zeros((n, 3, 3))
    landing = t > 0.8 * duration
    contact[landing, 0, 2] = 400.0 * np.sin(np.pi * (t[landing] - 0.8 * duration) / (0.2 * duration))
    contact[landing, 1, 2] = 0.5 * contact[landing, 0, 2]
    contact[:, 2] = [50.0, -20.0, 700.0]
    ball = np.column_stack([np.linspace(-0.5, 1.5, n), np.linspace(-0.3, 0.1, n), np.linspace(1.6, 1.9, n)])
    ball_velocity = np.gradient(ball, t, axis=0)
    return Trajectory.from_flat(
        run_id=run_id, converged=converged, solver_status="Solve_Succeeded" if converged else "Maximum_Iterations_Exceeded",
        objective=1.5, iterations=42, wall_time=3.0, played_ball_speed=played_share * np.linalg.norm(ball_velocity[-1]),
        request_yaml="case_id: 1\n",
        case_yaml="case_id: 1\ntarget_ball_speed: 41.6\n", pitcher=PitcherIdentity.of(model), coordinate_names=model.names,
        time=t, q=q, v=v, a=a, effort=actuators.torques(u), actuator_names=actuators.names, actuator_controls=u,
        muscle_names=muscles.names, excitations=act, activations=act, muscle_forces=forces,
        contact_names=CONTACTS, contact_forces=contact, ball_position=ball, ball_velocity=ball_velocity)


def synthetic_analysis(model, muscles, **kwargs):
    """(trajectory, its PitchAnalysis) computed in-process."""
    tr = synthetic_trajectory(model, muscles, **kwargs)
    peak = dict(zip(model.names, model.peak_torques))
    return tr, analyse(tr, in_process_elbow(model, muscles), peak, model.pitcher.reserve_coordinates)


def trajectory_message_of(tr: Trajectory, stamp_ns: int = 0):
    """The PitchTrajectory the optimizer node would publish for ``tr``."""
    from pitch_interfaces.msg import PitchTrajectory
    from pitch_model.node.ros_common import set_fields

    return set_fields(PitchTrajectory(), tr.message_fields(stamp_ns))
