"""The trajectory record: one solved pitch, checked, with one mapping each to and from the
``pitch_interfaces/msg/PitchTrajectory`` message (:meth:`Trajectory.message_fields`,
:meth:`Trajectory.from_message`), the optimizer's ``solution.npz`` (:meth:`Trajectory.save`,
:meth:`Trajectory.load`) and, through the message, the MCAP recordings. ROS-free.

Every name, shape, unit and frame: docs/trajectory-record.md.
"""
from __future__ import annotations

import dataclasses
import json
import pathlib

import numpy as np

from .files import write_atomically
from .pitcher_identity import PitcherIdentity

WORLD = "world"         # REP 103: Z up, +X toward home plate
NAMES = ("coordinate_names", "actuator_names", "muscle_names", "contact_names")
SCALARS = ("run_id", "converged", "solver_status", "objective", "iterations", "wall_time", "played_ball_speed",
           "request_yaml", "case_yaml")
NOT_PLAYED = float("nan")   # played_ball_speed of a motion not played forward (measured, imported, older)
_POINT_FIELDS = {"q": "positions", "v": "velocities", "a": "accelerations", "effort": "effort"}


class TrajectoryError(ValueError):
    """The trajectory cannot be used (wrong sizes, NaN, unknown names); the reason says why."""


@dataclasses.dataclass(frozen=True)
class Trajectory:
    run_id: str
    converged: bool                 # false: the solve did not converge, not a valid pitch
    solver_status: str              # IPOPT's return status
    objective: float
    iterations: int
    wall_time: float                # s
    played_ball_speed: float        # m/s: the ball at release, the last interval played forward; NaN: not played
    request_yaml: str               # the SolveCase request, as YAML
    case_yaml: str                  # the resolved case solved (CaseSpec and reference), as YAML
    pitcher: PitcherIdentity
    coordinate_names: tuple[str, ...]
    time: np.ndarray                # [n], s, 0 = start of the motion, last = ball release
    q: np.ndarray                   # [n, 34], rad or m, Appendix A order
    v: np.ndarray                   # [n, 34], rad/s or m/s
    a: np.ndarray                   # [n, 34], rad/s^2 or m/s^2
    effort: np.ndarray              # [n, 34], actuator torques, N m or N
    actuator_names: tuple[str, ...]
    actuator_controls: np.ndarray   # [n, 34], in [-1, 1]
    muscle_names: tuple[str, ...]
    excitations: np.ndarray         # [n, 15], in [0, 1]
    activations: np.ndarray         # [n, 15], in [0, 1]
    muscle_forces: np.ndarray       # [n, 15], tendon forces, N
    contact_names: tuple[str, ...]  # lead_heel, lead_toe, rear_foot
    contact_forces: np.ndarray      # [n, k, 3], N, world frame
    ball_position: np.ndarray       # [n, 3], m, world frame
    ball_velocity: np.ndarray       # [n, 3], m/s, world frame

    @property
    def n_samples(self) -> int:
        return int(self.time.shape[0])

    @property
    def ball_speed(self) -> np.ndarray:
        """[n], m/s."""
        return np.linalg.norm(self.ball_velocity, axis=1)

    @property
    def has_ground_forces(self) -> bool:
        """False for contact forces all zero: a record without ground forces (a measured pitch's
        kinematics; a predicted pitch always stands on the ground)."""
        return bool(np.any(self.contact_forces != 0.0))

    @property
    def has_muscle_forces(self) -> bool:
        """False for muscle forces all zero: a record without muscles (a measured pitch's net
        joint moments)."""
        return bool(np.any(self.muscle_forces != 0.0))

    # --- checked construction -----------------------------------------------------------
    @classmethod
    def from_flat(cls, **fields) -> "Trajectory":
        """Build from every field, arrays flat (row-major, as a message carries them) or shaped;
        ``pitcher`` a PitcherIdentity, its message or a dict. Checks every size, finiteness and
        the time axis; raises :class:`TrajectoryError`."""
        n = len(fields["time"])
        if n < 2:
            raise TrajectoryError(f"a trajectory needs at least 2 samples, got {n}")
        nq, nu, nm = (len(fields[k]) for k in ("coordinate_names", "actuator_names", "muscle_names"))
        shapes = {"q": (n, nq), "v": (n, nq), "a": (n, nq), "effort": (n, nq), "actuator_controls": (n, nu),
                  "excitations": (n, nm), "activations": (n, nm), "muscle_forces": (n, nm),
                  "contact_forces": (n, len(fields["contact_names"]), 3), "ball_position": (n, 3), "ball_velocity": (n, 3)}
        arrays = {"time": np.asarray(fields["time"], dtype=float).reshape(n)}
        for name, shape in shapes.items():
            values = np.asarray(fields[name], dtype=float)
            if values.size != int(np.prod(shape)):
                raise TrajectoryError(f"{name} has {values.size} values, expected {' x '.join(map(str, shape))}")
            arrays[name] = values.reshape(shape)
        for name, values in arrays.items():
            if not np.all(np.isfinite(values)):
                raise TrajectoryError(f"{name} contains NaN or inf")
        if np.any(np.diff(arrays["time"]) <= 0.0):
            raise TrajectoryError("time is not strictly increasing")
        names = {k: tuple(str(x) for x in fields[k]) for k in NAMES}
        pitcher = fields["pitcher"]
        if not isinstance(pitcher, PitcherIdentity):
            pitcher = PitcherIdentity.from_fields(pitcher)
        scalars = {k: fields[k] for k in SCALARS if k != "played_ball_speed"}
        scalars["played_ball_speed"] = fields.get("played_ball_speed", NOT_PLAYED)
        scalars.update(converged=bool(scalars["converged"]), objective=float(scalars["objective"]),
                       iterations=int(scalars["iterations"]), wall_time=float(scalars["wall_time"]),
                       played_ball_speed=float(scalars["played_ball_speed"]))
        return cls(**scalars, pitcher=pitcher, **names, **arrays)

    # --- the PitchTrajectory message ------------------------------------------------------
    @classmethod
    def from_message(cls, msg) -> "Trajectory":
        """From a PitchTrajectory message, rclpy's or a decoded recording's (only attributes are
        read); time from each point's Duration, sec + 1e-9 nanosec."""
        points = msg.joints.points
        if not points:
            raise TrajectoryError("the trajectory has no points")
        nq = len(msg.joints.joint_names)
        per_point = {}
        for name, field in _POINT_FIELDS.items():
            sizes = {len(getattr(p, field)) for p in points}
            if sizes != {nq}:
                raise TrajectoryError(f"joints.points[].{field} sizes {sorted(sizes)}, expected {nq} (joint_names)")
            per_point[name] = [getattr(p, field) for p in points]
        if not hasattr(msg, "pitcher"):
            raise TrajectoryError("the trajectory carries no pitcher identity (a message of an older PitchTrajectory)")
        flat = {k: getattr(msg, k) for k in (*SCALARS, *NAMES[1:], "actuator_controls", "excitations", "activations",
                                             "muscle_forces", "contact_forces", "ball_position", "ball_velocity", "pitcher")
                if k != "played_ball_speed"}
        flat["played_ball_speed"] = getattr(msg, "played_ball_speed", NOT_PLAYED)   # absent before 2026-12-24
        return cls.from_flat(**flat, **per_point, coordinate_names=msg.joints.joint_names,
                             time=[p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in points])

    def message_fields(self, stamp_ns: int) -> dict:
        """The PitchTrajectory message as a plain nested dict (headers stamped ``stamp_ns``, ns
        since the epoch, frame ``world``; time as each point's Duration)."""
        header = {"stamp": time_fields(stamp_ns), "frame_id": WORLD}
        points = [{**{field: flat_floats(getattr(self, name)[k]) for name, field in _POINT_FIELDS.items()},
                   "time_from_start": time_fields(round(float(t) * 1e9))} for k, t in enumerate(self.time)]
        return {
            "header": header, **{k: getattr(self, k) for k in SCALARS}, "pitcher": self.pitcher.fields(),
            "joints": {"header": header, "joint_names": list(self.coordinate_names), "points": points},
            **{k: list(getattr(self, k)) for k in NAMES[1:]},
            **{k: flat_floats(getattr(self, k)) for k in ("actuator_controls", "excitations", "activations", "muscle_forces",
                                                      "contact_forces", "ball_position", "ball_velocity")},
        }

    # --- solution.npz ---------------------------------------------------------------------
    def save(self, path) -> pathlib.Path:
        """Write the record as ``.npz`` atomically: every array and name list under its field
        name, the scalars and the pitcher as JSON under ``summary``. Returns ``path``."""
        summary = {**{k: getattr(self, k) for k in SCALARS}, "pitcher": self.pitcher.fields()}
        arrays = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name not in (*SCALARS, "pitcher")}
        arrays.update({k: np.array(getattr(self, k), dtype=str) for k in NAMES})
        return write_atomically(path, lambda stream: np.savez(stream, summary=json.dumps(summary), **arrays))

    @classmethod
    def load(cls, path) -> "Trajectory":
        """Read a record written by :meth:`save` (checked as any other)."""
        with np.load(path, allow_pickle=False) as npz:
            summary = json.loads(str(npz["summary"]))
            return cls.from_flat(**summary, **{k: npz[k] for k in npz.files if k != "summary"})


def time_fields(ns: int) -> dict:
    """builtin_interfaces Time or Duration fields of a nanosecond count."""
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return {"sec": sec, "nanosec": nanosec}


def flat_floats(values) -> list:
    """A float64 array, row-major, as a flat list (values unchanged)."""
    return np.asarray(values, dtype=np.float64).ravel().tolist()
