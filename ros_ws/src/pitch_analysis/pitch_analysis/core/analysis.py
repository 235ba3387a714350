"""The elbow loads of a solved pitch and the descriptors Section 3 discusses (ROS-free).

Eq. (2) of Attias et al.: M_UCL(t) = T(t) - M_Art(t), with T the shoulder-rotation reserve
torque (control times its peak torque, Section 2.3) and M_Art = F_JC d_Art the varus moment of
the joint compression F_JC. The ligament carries tension only: ``ucl_load = max(M_UCL, 0)``.

F_JC comes from the pitcher model's elbow reaction with the muscle forces (pitch_model's
``elbow_loads``); :func:`analyse` takes it from a callable so that the node can ask the model
node's ``inverse_dynamics`` service and a notebook can compute it in-process
(:func:`in_process_elbow`). The elbow reaction depends only on the chain distal to the elbow,
so the feet's contact forces are not needed for it.

Table 2's peak activations are taken during arm acceleration, from maximum shoulder external
rotation to release (the usual phase definition, e.g. Fleisig et al. 1995, Am J Sports Med
23:233), located on this motion's own kinematics.

Reserve actuators are reported as in Appendix F: torque in % of the joint's peak torque
(Appendix A, from the peak inverse-dynamics torques), i.e. 100 x the control.

Units: s, %, N, N m, m/s, deg. World frame: REP 103 (Z up, +X toward home plate, +Y to the
right-handed pitcher's glove side).
"""
from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np
import yaml

from pitch_model.core.pitcher_data import load_spec, scale_pitcher
from pitch_model.core.share import package_data_file

from pitch_model.core.trajectory import Trajectory, TrajectoryError

SHOULDER_ROTATION = "shoulder_rotation_r"
# The fields of pitch_interfaces/msg/UclLoad that carry PitchAnalysis attributes of the same name.
UCL_LOAD_SERIES = ("time", "throw_progress", "shoulder_rotation_torque", "joint_compression", "articulation_moment",
                   "ucl_moment", "ucl_load")
UCL_LOAD_SCALARS = ("d_art", "peak_ucl_load", "peak_ucl_progress", "peak_joint_compression", "ball_speed_release",
                    "lead_foot_air_share", "shoulder_external_rotation_range", "trunk_tilt_release", "arm_slot_release",
                    "arm_acceleration_start")


@dataclasses.dataclass(frozen=True)
class ElbowSeries:
    """What the model gives the analysis per sample: F_JC (N), d_Art (m) and segment
    positions for the descriptors."""

    joint_compression: np.ndarray
    d_art: float
    frame_positions: dict               # name -> [n, 3] world positions (m)
    body_weight: float                  # N, the model's (PitcherModel.body_weight)


ElbowSource = Callable[[Trajectory], ElbowSeries]
DESCRIPTOR_FRAMES = ("humerus_r", "ball", "pelvis", "upper_torso")


@dataclasses.dataclass(frozen=True)
class AnalysisSettings:
    """The analysis's constants (analysis.yaml) and the pitcher model's contact threshold
    (share of body weight) that it uses."""

    reserve_excursion_percent: float
    ground_contact_threshold_bw: float

    @classmethod
    def load(cls, path=None, model=None) -> "AnalysisSettings":
        """analysis.yaml (or ``path``), and the threshold of ``model`` (a PitcherModel; default:
        the installed pitcher.yaml's)."""
        path = path or package_data_file("pitch_analysis", "analysis.yaml", __file__)
        with open(path, encoding="utf-8") as stream:
            data = yaml.safe_load(stream)
        if data["throw_progress_start"] != "motion_start":
            raise ValueError(f"throw_progress_start {data['throw_progress_start']!r}: only motion_start is defined")
        pitcher = model.pitcher if model is not None else scale_pitcher(load_spec())
        return cls(data["reserve_excursion_percent"], pitcher.contact["ground_contact_threshold_bw"])


@dataclasses.dataclass(frozen=True)
class ReserveExcursion:
    coordinate: str
    peak_percent: float       # signed, % of the joint's peak torque (Appendix A)
    progress: float           # % at the peak


@dataclasses.dataclass(frozen=True)
class PitchAnalysis:
    run_id: str
    converged: bool
    solver_status: str
    time: np.ndarray                       # [n], s
    throw_progress: np.ndarray             # [n], %
    shoulder_rotation_torque: np.ndarray   # T, N m
    joint_compression: np.ndarray          # F_JC, N
    articulation_moment: np.ndarray        # M_Art, N m
    ucl_moment: np.ndarray                 # M_UCL, N m (signed)
    ucl_load: np.ndarray                   # max(M_UCL, 0), N m
    d_art: float                           # m
    peak_ucl_load: float                   # N m
    peak_ucl_progress: float               # %
    peak_joint_compression: float          # N
    muscle_names: tuple[str, ...]
    arm_acceleration_start: float          # %, at maximum shoulder external rotation (arm acceleration: MER to release)
    peak_activation: np.ndarray            # [15], 0..1, during arm acceleration (Table 2)
    peak_activation_progress: np.ndarray   # [15], %
    muscle_forces: np.ndarray              # [n, 15], N
    activations: np.ndarray                # [n, 15]
    reserve_coordinates: tuple[str, ...]
    reserve_percent: np.ndarray            # [n, 7], reserve torque in % of the joint's peak torque
    reserve_excursions: tuple[ReserveExcursion, ...]
    contact_names: tuple[str, ...]
    grf_percent_bw: np.ndarray             # [n, k, 3], % body weight, world axes
    lead_foot_air_share: float             # % of the motion
    lead_foot_contact_progress: float      # % at first lead-foot contact (nan: never)
    ball_speed: np.ndarray                 # [n], m/s
    ball_speed_release: float              # m/s
    shoulder_external_rotation_range: float   # deg, max - min of shoulder_rotation_r
    max_shoulder_external_rotation: float     # deg (external rotation is negative shoulder_rotation_r)
    trunk_tilt_release: float              # deg, + contralateral (toward the glove side)
    arm_slot_release: float                # deg, 0 sidearm, 90 overhead

    def headline(self) -> str:
        """One line: the verdict (a non-converged solve is marked), peak UCL load, ball speed."""
        verdict = "" if self.converged else f"NOT CONVERGED ({self.solver_status}): not a valid pitch; "
        return (f"{verdict}peak UCL load {self.peak_ucl_load:.1f} N m at {self.peak_ucl_progress:.0f} % "
                f"of the throw, ball {self.ball_speed_release:.2f} m/s")

    def summary(self) -> dict:
        """The JSON-ready headline numbers (summary.json's ``analysis`` section)."""
        return {
            "converged": self.converged, "solver_status": self.solver_status,
            "peak_ucl_load": self.peak_ucl_load, "peak_ucl_progress": self.peak_ucl_progress,
            "peak_joint_compression": self.peak_joint_compression, "d_art": self.d_art,
            "ball_speed_release": self.ball_speed_release, "motion_duration": float(self.time[-1] - self.time[0]),
            "lead_foot_air_share": self.lead_foot_air_share, "lead_foot_contact_progress": _json_float(self.lead_foot_contact_progress),
            "shoulder_external_rotation_range": self.shoulder_external_rotation_range,
            "max_shoulder_external_rotation": self.max_shoulder_external_rotation,
            "trunk_tilt_release": self.trunk_tilt_release, "arm_slot_release": self.arm_slot_release,
            "arm_acceleration_start": self.arm_acceleration_start,
            "table_2": [{"muscle": m, "peak_activation": float(a), "progress_at_peak": float(p)}
                        for m, a, p in zip(self.muscle_names, self.peak_activation, self.peak_activation_progress)],
            "reserve_peak_percent": {c: float(self.reserve_percent[np.argmax(np.abs(self.reserve_percent[:, k])), k])
                                     for k, c in enumerate(self.reserve_coordinates)},
            "reserve_excursions": [dataclasses.asdict(e) for e in self.reserve_excursions],
        }


def _json_float(x: float):
    return None if not np.isfinite(x) else float(x)


def throw_progress(time: np.ndarray) -> np.ndarray:
    """% of the motion: 0 at its start (peak lead-knee height, arm cocking begins), 100 at release."""
    return 100.0 * (time - time[0]) / (time[-1] - time[0])


def _angle_deg(y, x) -> float:
    return float(np.degrees(np.arctan2(y, x)))


def analyse(trajectory: Trajectory, elbow: ElbowSource, peak_torques: dict, reserve_coordinates,
            settings: AnalysisSettings | None = None) -> PitchAnalysis:
    """Analyse one trajectory. ``peak_torques``: coordinate -> peak torque (N m, Appendix A);
    ``reserve_coordinates``: the throwing arm's 7. Raises :class:`TrajectoryError`."""
    settings = settings or AnalysisSettings.load()
    tr = trajectory
    for name in (SHOULDER_ROTATION, *reserve_coordinates):
        if name not in tr.coordinate_names:
            raise TrajectoryError(f"coordinate {name} missing from the trajectory")
    if "lead_heel" not in tr.contact_names or "lead_toe" not in tr.contact_names:
        raise TrajectoryError(f"contacts {tr.contact_names} lack lead_heel and lead_toe")
    series = elbow(tr)
    progress = throw_progress(tr.time)
    k_rot = tr.coordinate_names.index(SHOULDER_ROTATION)
    torque = tr.actuator_controls[:, k_rot] * peak_torques[SHOULDER_ROTATION]
    compression = np.asarray(series.joint_compression, dtype=float)
    articulation = compression * series.d_art
    ucl_moment = torque - articulation
    ucl_load = np.maximum(ucl_moment, 0.0)
    peak = int(np.argmax(ucl_load))

    rotation = np.degrees(tr.q[:, k_rot])
    mer = int(np.argmin(rotation))    # maximum external rotation (external = negative rotation)
    peak_act = mer + np.argmax(tr.activations[mer:], axis=0)
    columns = [tr.coordinate_names.index(c) for c in reserve_coordinates]
    reserve_percent = 100.0 * tr.effort[:, columns] / np.array([peak_torques[c] for c in reserve_coordinates])
    excursions = []
    for j, name in enumerate(reserve_coordinates):
        k = int(np.argmax(np.abs(reserve_percent[:, j])))
        if abs(reserve_percent[k, j]) > settings.reserve_excursion_percent:
            excursions.append(ReserveExcursion(name, float(reserve_percent[k, j]), float(progress[k])))

    weight = series.body_weight
    grf = 100.0 * tr.contact_forces / weight
    lead = [tr.contact_names.index("lead_heel"), tr.contact_names.index("lead_toe")]
    lead_vertical = tr.contact_forces[:, lead, 2].sum(axis=1) / weight
    in_air = lead_vertical < settings.ground_contact_threshold_bw
    dt = np.diff(tr.time)
    air = in_air.astype(float)
    air_share = 100.0 * float(np.sum(dt * 0.5 * (air[1:] + air[:-1]))) / float(tr.time[-1] - tr.time[0])
    contact = np.flatnonzero(~in_air)
    contact_progress = float(progress[contact[0]]) if contact.size else float("nan")

    pos = series.frame_positions
    trunk = pos["upper_torso"][-1] - pos["pelvis"][-1]
    arm = pos["ball"][-1] - pos["humerus_r"][-1]
    ball_speed = np.linalg.norm(tr.ball_velocity, axis=1)
    return PitchAnalysis(
        run_id=tr.run_id, converged=tr.converged, solver_status=tr.solver_status,
        time=tr.time, throw_progress=progress, shoulder_rotation_torque=torque, joint_compression=compression,
        articulation_moment=articulation, ucl_moment=ucl_moment, ucl_load=ucl_load, d_art=float(series.d_art),
        peak_ucl_load=float(ucl_load[peak]), peak_ucl_progress=float(progress[peak]),
        peak_joint_compression=float(np.max(compression)),
        muscle_names=tr.muscle_names, arm_acceleration_start=float(progress[mer]), peak_activation=tr.activations[peak_act, range(len(tr.muscle_names))],
        peak_activation_progress=progress[peak_act], muscle_forces=tr.muscle_forces, activations=tr.activations,
        reserve_coordinates=tuple(reserve_coordinates), reserve_percent=reserve_percent,
        reserve_excursions=tuple(excursions), contact_names=tr.contact_names, grf_percent_bw=grf,
        lead_foot_air_share=air_share, lead_foot_contact_progress=contact_progress,
        ball_speed=ball_speed, ball_speed_release=float(ball_speed[-1]),
        shoulder_external_rotation_range=float(rotation.max() - rotation.min()),
        max_shoulder_external_rotation=float(-rotation.min()),
        # Frontal plane (world Y-Z, seen from home plate): lean of the pelvis-to-upper-trunk line
        # toward +Y (glove side) and elevation of the shoulder-to-ball line above the throwing side.
        trunk_tilt_release=_angle_deg(trunk[1], trunk[2]),
        arm_slot_release=_angle_deg(arm[2], -arm[1]),
    )


def in_process_elbow(model, muscles) -> ElbowSource:
    """The elbow series computed here with pitch_model's core (the embedded, ROS-free route)."""
    from pitch_model.core.dynamics import forward_kinematics
    from pitch_model.core.elbow import articulation_moment_arm, elbow_loads

    def source(tr: Trajectory) -> ElbowSeries:
        if tuple(tr.coordinate_names) != tuple(model.names):
            raise TrajectoryError("the trajectory's coordinates are not this pitcher's (Appendix A order)")
        tendon = np.zeros((tr.n_samples, len(muscles.names)))
        tendon[:, muscles.index(list(tr.muscle_names))] = tr.muscle_forces
        data = model.create_data()
        loads = elbow_loads(model, muscles, data, tr.q, tr.v, tr.a, tendon)
        pos, _, _ = forward_kinematics(model, data, tr.q, list(DESCRIPTOR_FRAMES))
        return ElbowSeries(loads.joint_compression, articulation_moment_arm(model),
                           {name: pos[:, k] for k, name in enumerate(DESCRIPTOR_FRAMES)}, model.body_weight)

    return source
