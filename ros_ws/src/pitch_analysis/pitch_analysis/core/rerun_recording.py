"""The Rerun recording (``.rrd``) of an analysed pitch (ROS-free).

:func:`write_rerun` writes one file, under a temporary name renamed when complete, with its
blueprint (3D view, UCL, compression, activations, reserves, ball speed, status) so that
``rerun pitch.rrd`` opens laid out. Given a viewer, it streams the same recording live to it
*in addition to* the file (the file is written first and never depends on the viewer).

Timelines (every temporal entity is on both, one row per trajectory sample):
    sim_time         duration, s from the start of the motion (logged in ns, rounded)
    throw_progress   sequence in 0.01 % (Rerun timelines are integers): 0 = motion start,
                     10000 = ball release; ``round(100 * analysis.throw_progress)``

Entity paths (a contract: tests and tools read them back). World frame REP 103 (Z up, +X
toward home plate), m:
    world                          ViewCoordinates RIGHT_HAND_Z_UP (static)
    world/ground                   Boxes3D, the ground plane z = 0 (static)
    world/pitcher/segments         LineStrips3D, one 2-point strip per entry of BONES, in that
                                   order, between Pinocchio frame origins; labels, colours static
    world/pitcher/joints           Points3D, the frame origins of JOINT_FRAMES, in that order
    world/ball                     Points3D, trajectory.ball_position (radius static)
    world/ball_path                LineStrips3D, the whole ball path (static)
    world/grf/<contact>            Arrows3D from the contact frame's origin, the ground reaction
                                   analysis.grf_percent_bw / 100 * GRF_SCALE (1 m per body
                                   weight); <contact> in analysis.contact_names
Time series (Scalars, one value per row; names and colours static, SeriesLines):
    elbow/ucl_moment               M_UCL, N m (Eq. (2), signed)
    elbow/ucl_load                 max(M_UCL, 0), N m
    elbow/shoulder_rotation_torque T, N m
    elbow/articulation_moment      M_Art, N m
    elbow/joint_compression        F_JC, N
    ball_speed                     m/s
    activations/<muscle>           0..1, <muscle> in analysis.muscle_names (15)
    reserves/<coordinate>          % of the joint's peak |net torque|, analysis.reserve_coordinates (7)
    status                         TextDocument (markdown, static): the headline numbers; its
                                   first line is NOT_CONVERGED when the solve did not converge
The recording's name is the run id, prefixed with NOT_CONVERGED when the solve did not converge.
"""
from __future__ import annotations

import logging
import pathlib
import socket
import uuid
import warnings
from urllib.parse import urlsplit

import numpy as np

from .rerun_analytics import opt_out

opt_out()   # before the SDK starts: no usage analytics from athlete data's tools
import rerun as rr  # noqa: E402
import rerun.blueprint as rrb  # noqa: E402
from rerun.chunk import RrdReader  # noqa: E402
from rerun.error_utils import RerunWarning, catch_and_log_exceptions  # noqa: E402

from pitch_model.core.dynamics import forward_kinematics
from pitch_model.core.files import replacing

from .analysis import NO_MOTION, PitchAnalysis
from pitch_model.core.trajectory import Trajectory

APPLICATION_ID = "pitch_sim"
NOT_CONVERGED = "NOT CONVERGED: not a valid pitch"
PROGRESS_STEPS_PER_PERCENT = 100       # throw_progress sequence units per %
GRF_SCALE = 1.0                        # m of arrow per body weight
LIVE_TIMEOUT = 5.0                     # s to reach and drain a live viewer

# (segment, proximal frame, distal frame): the stick figure, between frame origins.
BONES = (
    ("pelvis", "hip_r", "hip_l"), ("pelvis", "hip_r", "lumbar"), ("pelvis", "hip_l", "lumbar"),
    ("torso", "lumbar", "upper_torso"), ("torso", "upper_torso", "head"), ("torso", "shoulder_r", "shoulder_l"),
    ("head", "head", "head_vertex"),
    ("femur_r", "hip_r", "knee_r"), ("tibia_r", "knee_r", "ankle_r"),
    ("foot_r", "ankle_r", "heel_r"), ("foot_r", "heel_r", "toe_tip_r"), ("foot_r", "toe_tip_r", "ankle_r"),
    ("femur_l", "hip_l", "knee_l"), ("tibia_l", "knee_l", "ankle_l"),
    ("foot_l", "ankle_l", "heel_l"), ("foot_l", "heel_l", "toe_tip_l"), ("foot_l", "toe_tip_l", "ankle_l"),
    ("humerus_r", "shoulder_r", "elbow_r"), ("forearm_r", "elbow_r", "wrist_r"), ("hand_r", "wrist_r", "met3_r"),
    ("humerus_l", "shoulder_l", "elbow_l"), ("forearm_l", "elbow_l", "wrist_l"), ("hand_l", "wrist_l", "met3_l"),
)
JOINT_FRAMES = tuple(dict.fromkeys(frame for _, *ends in BONES for frame in ends))
THROWING_ARM = ("humerus_r", "forearm_r", "hand_r")

ELBOW_SERIES = (  # (entity under elbow/, PitchAnalysis field, legend, colour)
    ("ucl_moment", "ucl_moment", "M_UCL (N m)", (40, 40, 40)),
    ("ucl_load", "ucl_load", "UCL load (N m)", (220, 30, 30)),
    ("shoulder_rotation_torque", "shoulder_rotation_torque", "T (N m)", (30, 90, 220)),
    ("articulation_moment", "articulation_moment", "M_Art (N m)", (30, 160, 60)),
    ("joint_compression", "joint_compression", "F_JC (N)", (150, 60, 190)),
)
UCL_PLOT = ("ucl_moment", "ucl_load", "shoulder_rotation_torque", "articulation_moment")

_logger = logging.getLogger(__name__)


def write_rerun(path, model, trajectory: Trajectory, analysis: PitchAnalysis, spawn_or_url=None) -> pathlib.Path:
    """Write the recording of ``analysis`` to ``path`` (``.rrd``) and return the path.

    ``spawn_or_url``: None (file only), a gRPC URL (``rerun+http://127.0.0.1:9876/proxy``) of a
    running viewer, or True (spawn a local viewer; needs a display): the recording is then
    streamed there as well, after the file is complete. A viewer that cannot be reached is
    logged as a warning (within about LIVE_TIMEOUT) and never fails the file.
    Raises OSError (unwritable directory, full disk) with no file left under ``path``.
    """
    path = pathlib.Path(path)
    recording_id = str(uuid.uuid4())
    _write_file(path, recording_id, model, trajectory, analysis)
    if spawn_or_url:
        _stream_live(spawn_or_url, recording_id, model, trajectory, analysis, path)
    return path


def recording_name(trajectory: Trajectory) -> str:
    """The name the viewer shows: the run id, marked when the solve did not converge."""
    return trajectory.run_id if trajectory.converged else f"{NOT_CONVERGED} - {trajectory.run_id}"


def _new_stream(recording_id: str) -> rr.RecordingStream:
    """A dedicated stream (never the global one), so that several can be written at once."""
    return rr.RecordingStream(APPLICATION_ID, recording_id=recording_id, send_properties=False)


def _write_file(path: pathlib.Path, recording_id: str, model, trajectory, analysis) -> None:
    """The whole recording under a temporary name in the same directory, checked, then renamed."""
    with replacing(path) as partial:
        rec = _new_stream(recording_id)
        _sink_operation(path, lambda: rec.set_sinks(rr.FileSink(str(partial))))
        _log_pitch(rec, model, trajectory, analysis)
        _sink_operation(path, rec.flush)
        rec.disconnect()
        _check_complete(path, partial)


def _sink_operation(path: pathlib.Path, operation) -> None:
    """Rerun reports file errors as RuntimeError: raise them as OSError naming ``path``."""
    try:
        operation()
    except RuntimeError as error:
        raise OSError(f"cannot write the Rerun recording {path}: {error}") from error


def _check_complete(path: pathlib.Path, partial: pathlib.Path) -> None:
    """The file must open with its footer (the manifest Rerun writes last): OSError if not."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RerunWarning)
        try:
            RrdReader(partial).store()
        except (RuntimeError, ValueError, RerunWarning) as error:
            raise OSError(f"the Rerun recording {path} is incomplete: {error}") from error


def _stream_live(spawn_or_url, recording_id: str, model, trajectory, analysis, path: pathlib.Path) -> None:
    """The same recording (same recording id) to a live viewer; a warning if it fails."""
    rec = _new_stream(recording_id)
    try:
        if spawn_or_url is True:
            rec.spawn(connect=True)
        else:
            _check_reachable(str(spawn_or_url))
            rec.connect_grpc(str(spawn_or_url))
        _log_pitch(rec, model, trajectory, analysis)
        rec.flush(timeout_sec=LIVE_TIMEOUT)
    except (RuntimeError, OSError, ValueError) as error:
        _logger.warning("Rerun live view at %s failed (%s); the recording is in %s", spawn_or_url, error, path)
    finally:
        rec.disconnect()


def _check_reachable(url: str) -> None:
    """Fail fast (ValueError, OSError) on a malformed URL or when nothing listens there."""
    parts = urlsplit(url)
    if not parts.scheme.startswith("rerun") or parts.path != "/proxy" or not parts.hostname:
        raise ValueError(f"{url!r} is not a Rerun gRPC URL (rerun+http://host:port/proxy)")
    port = parts.port or (80 if parts.scheme == "rerun+http" else 443)
    socket.create_connection((parts.hostname, port), timeout=LIVE_TIMEOUT).close()


def _log_pitch(rec: rr.RecordingStream, model, trajectory: Trajectory, analysis: PitchAnalysis) -> None:
    """Everything, blueprint first; any misuse of the Rerun API raises instead of warning."""
    with catch_and_log_exceptions("write_rerun", strict=True):
        rec.send_recording_name(recording_name(trajectory))
        rec.send_blueprint(blueprint(model, analysis), make_active=True, make_default=True)
        times = timelines(analysis)
        _log_scene(rec, model, trajectory)
        _log_pitcher(rec, model, trajectory, analysis, times)
        _log_series(rec, analysis, times, trajectory.has_muscle_forces)
        rec.log("status", rr.TextDocument(status_markdown(trajectory, analysis), media_type="text/markdown"),
                static=True)


def timelines(analysis: PitchAnalysis) -> list[rr.TimeColumn]:
    """sim_time (ns, rounded) and throw_progress (0.01 %) of every sample."""
    nanoseconds = np.round(analysis.time * 1e9).astype("timedelta64[ns]")
    progress = np.round(analysis.throw_progress * PROGRESS_STEPS_PER_PERCENT).astype(np.int64)
    return [rr.TimeColumn("sim_time", duration=nanoseconds), rr.TimeColumn("throw_progress", sequence=progress)]


def _log_scene(rec: rr.RecordingStream, model, trajectory: Trajectory) -> None:
    """Static: world axes, the ground plane around the rear-foot anchor, the ball's path."""
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    anchor = model.rear_foot_anchor
    rec.log("world/ground", rr.Boxes3D(centers=[[anchor[0] + 1.0, anchor[1], -0.002]], half_sizes=[[2.5, 1.5, 0.002]],
                                       colors=[[120, 150, 100]], fill_mode="solid"), static=True)
    rec.log("world/ball_path", rr.LineStrips3D([trajectory.ball_position], radii=0.004, colors=[[250, 250, 250]]),
            static=True)


def _bone_colour(segment: str) -> tuple[int, int, int]:
    if segment in THROWING_ARM:
        return (240, 130, 20)
    return {"r": (60, 90, 200), "l": (90, 170, 230)}.get(segment[-1], (120, 120, 120))


def _log_pitcher(rec: rr.RecordingStream, model, trajectory: Trajectory, analysis: PitchAnalysis, times) -> None:
    """Per sample: the stick figure and joint centres (Pinocchio frame origins), the ball and
    the ground reaction arrows (none for a record without ground forces)."""
    contacts = analysis.contact_names
    frames = JOINT_FRAMES + tuple(c for c in contacts if c not in JOINT_FRAMES)
    positions, _, _ = forward_kinematics(model, model.create_data(), trajectory.q, frames)
    n = trajectory.n_samples
    ends = np.array([[frames.index(a), frames.index(b)] for _, a, b in BONES])
    rec.log("world/pitcher/segments", rr.LineStrips3D.from_fields(
        labels=[segment for segment, _, _ in BONES], colors=[_bone_colour(s) for s, _, _ in BONES], radii=0.012,
        show_labels=False), static=True)
    rec.send_columns("world/pitcher/segments", indexes=times, columns=rr.LineStrips3D.columns(
        strips=positions[:, ends].reshape(n * len(BONES), 2, 3)).partition(np.full(n, len(BONES))))
    rec.log("world/pitcher/joints", rr.Points3D.from_fields(radii=0.02, colors=[[230, 230, 230]]), static=True)
    rec.send_columns("world/pitcher/joints", indexes=times, columns=rr.Points3D.columns(
        positions=positions[:, :len(JOINT_FRAMES)].reshape(-1, 3)).partition(np.full(n, len(JOINT_FRAMES))))
    rec.log("world/ball", rr.Points3D.from_fields(radii=model.pitcher.ball_radius, colors=[[255, 255, 255]]),
            static=True)
    rec.send_columns("world/ball", indexes=times, columns=rr.Points3D.columns(positions=trajectory.ball_position))
    for k, contact in enumerate(contacts if trajectory.has_ground_forces else ()):
        origin = positions[:, frames.index(contact)]
        vector = analysis.grf_percent_bw[:, k] / 100.0 * GRF_SCALE
        rec.log(f"world/grf/{contact}", rr.Arrows3D.from_fields(colors=[[30, 180, 60]], radii=0.01, labels=[contact]),
                static=True)
        rec.send_columns(f"world/grf/{contact}", indexes=times,
                         columns=rr.Arrows3D.columns(origins=origin, vectors=vector))


def _scalar_series(rec: rr.RecordingStream, entity: str, values: np.ndarray, times, name: str, colour=None) -> None:
    rec.log(entity, rr.SeriesLines(names=name, colors=colour), static=True)
    rec.send_columns(entity, indexes=times, columns=rr.Scalars.columns(scalars=values))


def _log_series(rec: rr.RecordingStream, analysis: PitchAnalysis, times, muscles: bool) -> None:
    """The elbow loads, ball speed, activations (``muscles``: the record has muscle forces) and
    reserves, one send_columns per series."""
    for entity, field, name, colour in ELBOW_SERIES:
        _scalar_series(rec, f"elbow/{entity}", getattr(analysis, field), times, name, colour)
    _scalar_series(rec, "ball_speed", analysis.ball_speed, times, "ball speed (m/s)", (20, 20, 20))
    for j, muscle in enumerate(analysis.muscle_names if muscles else ()):
        _scalar_series(rec, f"activations/{muscle}", analysis.activations[:, j], times, muscle)
    for j, coordinate in enumerate(analysis.reserve_coordinates):
        _scalar_series(rec, f"reserves/{coordinate}", analysis.reserve_percent[:, j], times, coordinate)


def blueprint(model, analysis: PitchAnalysis) -> rrb.Blueprint:
    """3D view (seen from the throwing-arm side, -Y) and status on the left; the UCL,
    compression, activations, reserves and ball speed plots on the right; played on sim_time
    at a tenth of real time."""
    plots = rrb.Vertical(
        rrb.TimeSeriesView(name="UCL: M_UCL, UCL load, T, M_Art (N m)", origin="elbow",
                           contents=[f"$origin/{entity}" for entity in UCL_PLOT]),
        rrb.TimeSeriesView(name="Joint compression F_JC (N)", origin="elbow", contents="$origin/joint_compression"),
        rrb.TimeSeriesView(name="Activations (0..1)", origin="activations"),
        rrb.TimeSeriesView(name="Reserves (% of peak net torque)", origin="reserves"),
        rrb.TimeSeriesView(name="Ball speed (m/s)", origin="ball_speed"),
    )
    x, y, _ = model.rear_foot_anchor
    eye = rrb.EyeControls3D(position=[x + 1.0, y - 4.5, 1.4], look_target=[x + 0.8, y, 1.0], eye_up=[0.0, 0.0, 1.0])
    scene = rrb.Vertical(rrb.Spatial3DView(name=f"Pitcher {analysis.run_id} (world, Z up)", origin="world",
                                           eye_controls=eye),
                         rrb.TextDocumentView(name="Status", origin="status"), row_shares=[4, 1])
    return rrb.Blueprint(rrb.Horizontal(scene, plots, column_shares=[3, 2]),
                         rrb.TimePanel(timeline="sim_time", playback_speed=0.1))


def status_markdown(trajectory: Trajectory, analysis: PitchAnalysis) -> str:
    """The status document: NOT_CONVERGED and NO_MOTION first when so, the solver and the headline
    numbers."""
    lines = [f"# {NOT_CONVERGED}", ""] if not trajectory.converged else []
    if analysis.is_motion is False:
        lines += [f"# {NO_MOTION}", ""]
    lines += [
        f"## Pitch {trajectory.run_id}", "",
        f"- solver: {trajectory.solver_status}, {trajectory.iterations} iterations, "
        f"objective {trajectory.objective:.6g}",
        f"- peak UCL load: {analysis.peak_ucl_load:.1f} N m at {analysis.peak_ucl_progress:.1f} % of the throw",
        f"- peak joint compression F_JC: {analysis.peak_joint_compression:.0f} N",
        f"- ball speed at release: {analysis.ball_speed_release:.1f} m/s; its last interval played forward: "
        f"{analysis.played_ball_speed:.1f} m/s",
        "",
        "Timelines: `sim_time` (s from the start of the motion); `throw_progress` in 0.01 % "
        "(0 = start, 10000 = ball release). Ground reaction arrows: 1 m per body weight.",
    ]
    return "\n".join(lines)
