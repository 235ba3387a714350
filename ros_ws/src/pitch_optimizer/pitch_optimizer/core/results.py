"""A solved case as the trajectory record (pitch_model.core.trajectory): the one place the
transcription's block names (q, v, a, u, e, act, tendon, contact, lam) map to the record's.

Per mesh point: time (s), q, v, a (Appendix A order), actuator controls and torques,
excitations, activations, tendon forces (N), contact forces (lead heel, lead toe, rear foot;
N, world) and the ball's position and velocity (world, from the model's kinematics).
"""
from __future__ import annotations

import dataclasses
import json
import pathlib

import numpy as np
import yaml

from pitch_model.core.actuators import Actuators
from pitch_model.core.dynamics import forward_kinematics
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_model.core.trajectory import Trajectory

CONTACT_NAMES = ("lead_heel", "lead_toe", "rear_foot")
DEFAULT_REFERENCE = "published-kinematics fastball"   # the case's reference when no file is given
SOLUTION_FILE = "solution.npz"


def case_yaml(spec, reference: str) -> str:
    """The resolved case as YAML: every CaseSpec field, then ``reference`` (a file path or
    :data:`DEFAULT_REFERENCE`)."""
    plain = json.loads(json.dumps(dataclasses.asdict(spec), default=lambda x: x.tolist() if hasattr(x, "tolist") else str(x)))
    return yaml.safe_dump({**plain, "reference": reference}, sort_keys=False)


def trajectory_record(model: PitcherModel, muscles: MuscleSet, result, run_id: str, request_yaml: str,
                      case: str, pitcher: PitcherIdentity) -> Trajectory:
    """The record of a CaseResult (its last step's iterate, converged or not); ``case``: :func:`case_yaml`."""
    sol = result.solution
    actuators = Actuators.of(model)
    M = sol["q"].shape[0]
    ball_pos, _, ball_vel = forward_kinematics(model, model.create_data(), sol["q"], ["ball"], sol["v"])
    contacts = np.concatenate([sol["contact"].reshape(M, 2, 3), sol["lam"][:, None, :]], axis=1)
    return Trajectory.from_flat(
        run_id=run_id, converged=result.converged, solver_status=result.status, objective=float(sol["objective"]),
        iterations=result.iterations, wall_time=result.wall_time, played_ball_speed=result.played_ball_speed,
        request_yaml=request_yaml, case_yaml=case,
        pitcher=pitcher, coordinate_names=model.names, time=sol["time"], q=sol["q"], v=sol["v"], a=sol["a"],
        effort=actuators.torques(sol["u"]), actuator_names=actuators.names, actuator_controls=sol["u"],
        muscle_names=muscles.names, excitations=sol["e"], activations=sol["act"], muscle_forces=sol["tendon"],
        contact_names=CONTACT_NAMES, contact_forces=contacts, ball_position=ball_pos[:, 0], ball_velocity=ball_vel[:, 0])


def save_solution(directory: pathlib.Path, record: Trajectory) -> pathlib.Path:
    """Create the run directory (it must not exist) and write ``solution.npz`` in it atomically;
    return the directory."""
    directory.mkdir(parents=True, exist_ok=False)
    record.save(directory / SOLUTION_FILE)
    return directory
