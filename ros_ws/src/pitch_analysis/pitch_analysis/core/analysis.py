"""The elbow loads of a solved pitch and the descriptors Section 3 discusses (ROS-free).

Eq. (2) of Attias et al.: M_UCL(t) = T(t) - M_Art(t), with T the shoulder-rotation reserve
torque (control times its peak torque, Section 2.3) and M_Art = F_JC d_Art the varus moment of
the joint compression F_JC. The ligament carries tension only: ``ucl_load = max(M_UCL, 0)``.

F_JC comes from the pitcher model's elbow reaction with the muscle forces (pitch_model's
``elbow_loads``); :func:`analyse` takes it from a callable so that the node can ask the model
node's ``inverse_dynamics`` and ``forward_kinematics`` services and a notebook can compute it
in-process (:func:`in_process_elbow`). The same callable gives what the real-pitch measures
(:mod:`.pitch_measures`) need: the net elbow reaction and shoulder-rotation moment (inverse
dynamics without muscle forces) and landmark positions and velocities. The elbow and shoulder
loads depend only on the chain distal to the joint, so the feet's contact forces are not needed.

Table 2's peak activations are taken during arm acceleration, from maximum shoulder external
rotation to release (the usual phase definition, e.g. Fleisig et al. 1995, Am J Sports Med
23:233), located on this motion's own kinematics.

A record without ground forces or without muscle forces (a measured pitch's kinematics:
``Trajectory.has_ground_forces``, ``has_muscle_forces``) gives NaN for what needs them: the
lead foot's air share and first contact, Table 2; the headline says what the record lacks.

Reserve actuators are reported as in Appendix F: torque in % of the joint's peak torque
(Appendix A, from the peak inverse-dynamics torques), i.e. 100 x the control.

Units: s, %, N, N m, m/s, deg. World frame: REP 103 (Z up, +X toward home plate, +Y to the
right-handed pitcher's glove side).
"""
from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np

from pitch_model.core.trajectory import Trajectory, TrajectoryError

from .pitch_measures import (MEASURE_FRAMES, NET_REACTION_AXES, NET_REACTION_JOINT, SHOULDER_ROTATION, Measure,
                             lead_vertical_force, measures)
from .published_ranges import PublishedRanges, Verdict, band_count, band_verdicts
from .settings import LEAD_CONTACTS, AnalysisSettings
from .units import BodyScale

NO_MOTION = "NO MOTION OF THE MODEL"   # the verdict on a solution its own controls do not reproduce

# The fields of pitch_interfaces/msg/UclLoad that carry PitchAnalysis attributes of the same name.
UCL_LOAD_SERIES = ("time", "throw_progress", "shoulder_rotation_torque", "joint_compression", "articulation_moment",
                   "ucl_moment", "ucl_load")
UCL_LOAD_SCALARS = ("d_art", "peak_ucl_load", "peak_ucl_progress", "peak_joint_compression", "ball_speed_release",
                    "lead_foot_air_share", "shoulder_external_rotation_range", "arm_acceleration_start")
# The record's forces some outputs need: PitchAnalysis attribute -> what the outputs say in their
# place for a record without them (a measured pitch).
MISSING_FORCE_NOTES = {"has_ground_forces": "no ground forces in this record",
                       "has_muscle_forces": "no muscle forces in this record"}


@dataclasses.dataclass(frozen=True)
class ElbowSeries:
    """What the model gives the analysis per sample: F_JC (N, with the muscle forces), d_Art (m);
    from inverse dynamics without muscle forces the net elbow reaction and shoulder-rotation
    moment; world positions and velocities of MEASURE_FRAMES."""

    joint_compression: np.ndarray       # [n], N
    d_art: float                        # m
    elbow_reaction: np.ndarray          # [n, 6]: net elbow_r reaction, force (N) then moment about the centre (N m), humerus_r axes
    shoulder_rotation_moment: np.ndarray   # [n], N m: net generalized force of shoulder_rotation_r (internal +)
    frame_positions: dict               # name -> [n, 3] world positions (m)
    frame_velocities: dict              # name -> [n, 3] world linear velocities (m/s)
    body_weight: float                  # N, the model's (PitcherModel.body_weight)

    @classmethod
    def of_model(cls, n: int, coordinate_names, joint_compression, d_art: float, generalized_forces, elbow_reaction,
                 positions, velocities, body_weight: float) -> "ElbowSeries":
        """From the model's answers, flat (as the services give them) or shaped: F_JC [n], the
        net generalized forces [n, 34] (Appendix A order) and elbow reaction [n, 6] (humerus_r
        axes), positions and velocities [n, len(MEASURE_FRAMES), 3] (world)."""
        tau = np.asarray(generalized_forces, dtype=float).reshape(n, len(coordinate_names))
        pos, vel = (np.asarray(x, dtype=float).reshape(n, len(MEASURE_FRAMES), 3) for x in (positions, velocities))
        return cls(np.asarray(joint_compression, dtype=float).reshape(n), float(d_art),
                   np.asarray(elbow_reaction, dtype=float).reshape(n, 6),
                   tau[:, list(coordinate_names).index(SHOULDER_ROTATION)],
                   {name: pos[:, k] for k, name in enumerate(MEASURE_FRAMES)},
                   {name: vel[:, k] for k, name in enumerate(MEASURE_FRAMES)}, float(body_weight))


ElbowSource = Callable[[Trajectory], ElbowSeries]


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
    has_ground_forces: bool                # false: the record has none (grf_percent_bw zero)
    has_muscle_forces: bool                # false: the record has none (Table 2 NaN)
    lead_foot_air_share: float             # % of the motion (nan: no ground forces)
    lead_foot_contact_progress: float      # % at first lead-foot contact (nan: never, or no ground forces)
    ball_speed: np.ndarray                 # [n], m/s
    ball_speed_release: float              # m/s
    played_ball_speed: float               # m/s, the record's: its last interval played forward (nan: not played)
    motion_check_share: float              # of ball_speed_release (analysis.yaml)
    shoulder_external_rotation_range: float   # deg, max - min of shoulder_rotation_r
    measures: dict                         # name -> Measure: the real-pitch measures (pitch_measures)
    verdicts: dict                         # name -> Verdict against the published ranges

    @property
    def is_motion(self) -> bool | None:
        """Is the solution a motion of the model: its last interval, played forward, throws the
        ball within ``motion_check_share`` of its release speed? None: not played."""
        if np.isnan(self.played_ball_speed):
            return None
        return abs(self.played_ball_speed - self.ball_speed_release) <= self.motion_check_share * self.ball_speed_release

    @property
    def lacks(self) -> tuple[str, ...]:
        """The notes of MISSING_FORCE_NOTES for the forces this record does not carry."""
        return tuple(note for needs, note in MISSING_FORCE_NOTES.items() if not getattr(self, needs))

    def headline(self) -> str:
        """One line: the verdict (a non-converged solve is marked, and one that is no motion of
        the model), peak UCL load, ball speed, and what the record lacks."""
        verdict = "" if self.converged else f"NOT CONVERGED ({self.solver_status}): not a valid pitch; "
        if self.is_motion is False:
            verdict += (f"{NO_MOTION}: its last interval, played forward, throws the ball at "
                        f"{self.played_ball_speed:.2f} m/s; ")
        lacks = "".join(f"; {note}" for note in self.lacks)
        return (f"{verdict}peak UCL load {self.peak_ucl_load:.1f} N m at {self.peak_ucl_progress:.0f} % "
                f"of the throw, ball {self.ball_speed_release:.2f} m/s{lacks}")

    def summary(self) -> dict:
        """The JSON-ready headline numbers (summary.json's ``analysis`` section)."""
        return {
            "converged": self.converged, "solver_status": self.solver_status,
            "peak_ucl_load": self.peak_ucl_load, "peak_ucl_progress": self.peak_ucl_progress,
            "peak_joint_compression": self.peak_joint_compression, "d_art": self.d_art,
            "ball_speed_release": self.ball_speed_release, "motion_duration": float(self.time[-1] - self.time[0]),
            "played_ball_speed": _json_float(self.played_ball_speed), "is_motion": self.is_motion,
            "has_ground_forces": self.has_ground_forces, "has_muscle_forces": self.has_muscle_forces,
            "lead_foot_air_share": _json_float(self.lead_foot_air_share),
            "lead_foot_contact_progress": _json_float(self.lead_foot_contact_progress),
            "shoulder_external_rotation_range": self.shoulder_external_rotation_range,
            "arm_acceleration_start": self.arm_acceleration_start,
            "measures": {name: _measure_summary(m, self.verdicts[name]) for name, m in self.measures.items()},
            "measures_in_band": band_count(self.verdicts).fields(),
            "table_2": [{"muscle": m, "peak_activation": _json_float(a), "progress_at_peak": _json_float(p)}
                        for m, a, p in zip(self.muscle_names, self.peak_activation, self.peak_activation_progress)],
            "reserve_peak_percent": {c: float(self.reserve_percent[np.argmax(np.abs(self.reserve_percent[:, k])), k])
                                     for k, c in enumerate(self.reserve_coordinates)},
            "reserve_excursions": [dataclasses.asdict(e) for e in self.reserve_excursions],
        }


def _json_float(x: float):
    return None if not np.isfinite(x) else float(x)


def _measure_summary(m: Measure, v: Verdict) -> dict:
    """summary.json's entry of one measure (NaN as null)."""
    return {"value": _json_float(m.value), "unit": m.unit, "also": {u: _json_float(x) for u, x in m.also.items()},
            "note": m.note, "in_band": v.in_band, "status": v.status, "sources_in_band": list(v.sources_in_band),
            "bands": [{"source": b.label, "level": b.level, "counted": b.counted, "published": b.published,
                       "low": b.low, "high": b.high, "contains": b.contains, "context": b.context} for b in v.bands]}


def throw_progress(time: np.ndarray) -> np.ndarray:
    """% of the motion: 0 at its start (peak lead-knee height, arm cocking begins), 100 at release."""
    return 100.0 * (time - time[0]) / (time[-1] - time[0])


def analyse(trajectory: Trajectory, elbow: ElbowSource, peak_torques: dict, reserve_coordinates,
            settings: AnalysisSettings | None = None, ranges: PublishedRanges | None = None) -> PitchAnalysis:
    """Analyse one trajectory. ``peak_torques``: coordinate -> peak torque (N m, Appendix A);
    ``reserve_coordinates``: the throwing arm's 7; ``ranges``: default the installed
    published_ranges.yaml. Raises :class:`TrajectoryError`."""
    settings = settings or AnalysisSettings.load()
    ranges = ranges or PublishedRanges.load()
    tr = trajectory
    for name in (SHOULDER_ROTATION, *reserve_coordinates):
        if name not in tr.coordinate_names:
            raise TrajectoryError(f"coordinate {name} missing from the trajectory")
    if not set(LEAD_CONTACTS) <= set(tr.contact_names):
        raise TrajectoryError(f"contacts {tr.contact_names} lack {' and '.join(LEAD_CONTACTS)}")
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
    if tr.has_muscle_forces:
        peak_act = mer + np.argmax(tr.activations[mer:], axis=0)
        peak_activation, peak_activation_progress = tr.activations[peak_act, range(len(tr.muscle_names))], progress[peak_act]
    else:
        peak_activation, peak_activation_progress = np.full((2, len(tr.muscle_names)), np.nan)
    columns = [tr.coordinate_names.index(c) for c in reserve_coordinates]
    reserve_percent = 100.0 * tr.effort[:, columns] / np.array([peak_torques[c] for c in reserve_coordinates])
    excursions = []
    for j, name in enumerate(reserve_coordinates):
        k = int(np.argmax(np.abs(reserve_percent[:, j])))
        if abs(reserve_percent[k, j]) > settings.reserve_excursion_percent:
            excursions.append(ReserveExcursion(name, float(reserve_percent[k, j]), float(progress[k])))

    weight = series.body_weight
    grf = 100.0 * tr.contact_forces / weight
    air_share = contact_progress = float("nan")
    if tr.has_ground_forces:
        in_air = lead_vertical_force(tr) / weight < settings.ground_contact_threshold_bw
        air = in_air.astype(float)
        air_share = 100.0 * float(np.sum(np.diff(tr.time) * 0.5 * (air[1:] + air[:-1]))) / float(tr.time[-1] - tr.time[0])
        contact = np.flatnonzero(~in_air)
        contact_progress = float(progress[contact[0]]) if contact.size else float("nan")

    pitch = measures(tr, series, settings)
    ball_speed = np.linalg.norm(tr.ball_velocity, axis=1)
    return PitchAnalysis(
        run_id=tr.run_id, converged=tr.converged, solver_status=tr.solver_status,
        time=tr.time, throw_progress=progress, shoulder_rotation_torque=torque, joint_compression=compression,
        articulation_moment=articulation, ucl_moment=ucl_moment, ucl_load=ucl_load, d_art=float(series.d_art),
        peak_ucl_load=float(ucl_load[peak]), peak_ucl_progress=float(progress[peak]),
        peak_joint_compression=float(np.max(compression)),
        muscle_names=tr.muscle_names, arm_acceleration_start=float(progress[mer]), peak_activation=peak_activation,
        peak_activation_progress=peak_activation_progress, muscle_forces=tr.muscle_forces, activations=tr.activations,
        reserve_coordinates=tuple(reserve_coordinates), reserve_percent=reserve_percent,
        reserve_excursions=tuple(excursions), contact_names=tr.contact_names, grf_percent_bw=grf,
        has_ground_forces=tr.has_ground_forces, has_muscle_forces=tr.has_muscle_forces,
        lead_foot_air_share=air_share, lead_foot_contact_progress=contact_progress,
        ball_speed=ball_speed, ball_speed_release=float(ball_speed[-1]),
        played_ball_speed=tr.played_ball_speed, motion_check_share=settings.motion_check_share,
        shoulder_external_rotation_range=float(rotation.max() - rotation.min()),
        measures=pitch, verdicts=band_verdicts(pitch, ranges, BodyScale.of(tr.pitcher, weight)),
    )


def in_process_elbow(model, muscles) -> ElbowSource:
    """The elbow series computed here with pitch_model's core (the embedded, ROS-free route)."""
    from pitch_model.core.dynamics import forward_kinematics, inverse_dynamics
    from pitch_model.core.elbow import articulation_moment_arm, elbow_loads

    def source(tr: Trajectory) -> ElbowSeries:
        if tuple(tr.coordinate_names) != tuple(model.names):
            raise TrajectoryError("the trajectory's coordinates are not this pitcher's (Appendix A order)")
        tendon = np.zeros((tr.n_samples, len(muscles.names)))
        tendon[:, muscles.index(list(tr.muscle_names))] = tr.muscle_forces
        data = model.create_data()
        loads = elbow_loads(model, muscles, data, tr.q, tr.v, tr.a, tendon)
        tau, reaction = inverse_dynamics(model, data, tr.q, tr.v, tr.a, reaction_joints=[NET_REACTION_JOINT],
                                         expressed_in=NET_REACTION_AXES)
        pos, _, vel = forward_kinematics(model, data, tr.q, list(MEASURE_FRAMES), tr.v)
        return ElbowSeries.of_model(tr.n_samples, tr.coordinate_names, loads.joint_compression,
                                    articulation_moment_arm(model), tau, reaction, pos, vel, model.body_weight)

    return source


def analyse_in_process(trajectory: Trajectory, model, muscles) -> PitchAnalysis:
    """:func:`analyse` of ``trajectory`` with everything from ``model`` (a PitcherModel) and its
    ``muscles``, computed here: the elbow series, the peak torques, the reserves, the settings."""
    return analyse(trajectory, in_process_elbow(model, muscles), dict(zip(model.names, model.peak_torques)),
                   model.pitcher.reserve_coordinates, AnalysisSettings.load(model=model))
