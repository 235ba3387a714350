"""An OpenSim Moco solution of the exported pitcher (pitch_model's ``export_opensim``) as a
trajectory record (ROS-free), for the standard analysis (:mod:`.analysis`) to analyse like a
predicted pitch. Plain text: no ``opensim`` import.

The file: a ``MocoTrajectory``/``MocoSolution`` ``.sto`` (``write``), read by pitch_optimizer's
``motion_files.read_table``. Its columns carry the export's names (joints as
``motion_files.opensim_paths`` gives them, Appendix A's coordinates,
:class:`~pitch_model.core.actuators.Actuators`, :class:`~pitch_model.core.muscles.MuscleSet`):

- ``time`` (s);
- states ``/jointset/<joint>/<coordinate>/value`` (rad, m for the pelvis translations; every
  coordinate) and ``/speed`` (rad/s, m/s; all or none), ``/forceset/<muscle>/activation``;
- controls ``/forceset/<actuator>`` (every actuator, in [-1, 1]) and ``/forceset/<muscle>``
  (excitation, in [0, 1]); the muscles' activations and excitations come all or none;
- derivatives ``/jointset/<joint>/<coordinate>/accel`` (rad/s^2, m/s^2; Moco's implicit
  multibody dynamics; all or none);
- not read, listed in ``case_yaml``: multipliers (``lambda_*``: the rear-foot PointConstraint's
  force) and slacks (``gamma_*``).

Refused with a ValueError naming the column: a joint, coordinate (in its joint), actuator or
muscle the pitcher does not have, a block with some of its columns missing, NaN in a column read,
a Moco parameter (``<component>|<property>``: the solution changes the model, while the analysis
uses our values).

The record:
- time from 0 at the file's first sample (the file's start is kept in ``case_yaml``); the last
  sample is ball release, as in a predicted run;
- q, v and a from the file; without ``/accel`` columns a = ``np.gradient`` of v over the file's
  times (second order); without ``/speed`` columns either, v and a from q by measured_loads'
  :func:`~.measured_loads.derivatives` (evenly spaced samples only);
- ``actuator_controls`` from the file, ``effort`` = control x peak torque (Appendix A);
- with muscle columns: excitations and activations from the file, ``muscle_forces`` the tendon
  forces of the activations at (q, v) with rigid tendons (:meth:`MuscleSet.rigid_tendon_forces`;
  the exported muscles ignore tendon compliance), so F_JC carries the muscles' share and Table 2
  their peaks. Without (a torque-driven solution): all zero, so ``Trajectory.has_muscle_forces``
  is false, F_JC is the elbow reaction without muscle forces and the analysis says so;
- contact forces zero (the file has the lead foot's contact only through q and v, the rear foot's
  force only as multipliers): ``has_ground_forces`` is false; the arm's loads need none;
- the ball from forward kinematics;
- ``converged``, ``solver_status``, ``objective``, ``iterations`` and ``wall_time`` from a
  MocoSolution's header (``success``, ``status``, ``objective``, ``num_iterations``,
  ``solver_duration``); a MocoTrajectory has none: converged, status :data:`NO_SOLVER_STATUS`.
"""
from __future__ import annotations

import datetime

import numpy as np
import yaml

from pitch_model.core.actuators import Actuators
from pitch_model.core.dynamics import forward_kinematics
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_model.core.trajectory import Trajectory
from pitch_optimizer.core.motion_files import opensim_paths, read_table
from pitch_optimizer.core.reference_motion import TRANSLATIONS
from pitch_optimizer.core.results import CONTACT_NAMES

from .measured_loads import derivatives

NO_SOLVER_STATUS = "OpenSim trajectory (no solver status in the file)"   # a MocoTrajectory, not a MocoSolution


def _header_number(table, key: str, default: float) -> float:
    text = table.header.get(key)
    if text is None:
        return default
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"{table.path}: header {key}={text!r} is not a number") from None


def _columns(table, model, paths, actuators, muscles) -> tuple[dict, list]:
    """kind -> {position in our order: column} for kinds value, speed, accel (Appendix A order;
    ``paths``: motion_files.opensim_paths), control (actuators), excitation, activation (muscles);
    and the labels not read."""
    forceset = {f"/forceset/{a}": ("control", k) for k, a in enumerate(actuators.names)}
    forceset.update({f"/forceset/{m}": ("excitation", k) for k, m in enumerate(muscles.names)})
    forceset.update({f"/forceset/{m}/activation": ("activation", k) for k, m in enumerate(muscles.names)})
    columns = {kind: {} for kind in ("value", "speed", "accel", "control", "excitation", "activation")}
    ignored = []
    for j, label in enumerate(table.labels):
        if label in paths:
            coordinate, kind = paths[label]
            columns[kind][model.names.index(coordinate)] = j
        elif label in forceset:
            columns[forceset[label][0]][forceset[label][1]] = j
        elif "|" in label:
            raise ValueError(f"{table.path}: column {label!r} is a Moco parameter: the solution changes the model, "
                             "whose own values the analysis uses")
        elif label.startswith("/forceset/") and label.endswith("/activation"):
            raise ValueError(f"{table.path}: column {label!r}: {label.split('/')[2]!r} is not a muscle of the pitcher "
                             f"(muscles: {list(muscles.names)})")
        elif label.startswith("/"):
            raise ValueError(f"{table.path}: column {label!r} is not a state, control or derivative of the exported "
                             "pitcher (/jointset/<joint>/<coordinate>/value|speed|accel, /forceset/<actuator or muscle>)")
        elif label.lower() != "time":
            ignored.append(label)
    return columns, ignored


def _block(table, found: dict, labels: list, required: bool, rotational=None, held=None):
    """The columns ``found`` in ``labels``' order ``[n, len(labels)]``, rotational ones (a mask)
    in rad; None if the file has none of them and they are not ``required``. ``held`` (one value
    per label, SI): the value of a column the file lacks (a welded coordinate) instead of an error."""
    if not found and not required:
        return None
    missing = [label for k, label in enumerate(labels) if k not in found]
    if missing and held is None:
        raise ValueError(f"{table.path}: missing columns {missing}"
                         + (f" (the file has {len(found)} of the {len(labels)})" if found else ""))
    values = table.data[:, [found.get(k, 0) for k in range(len(labels))]]
    bad = [labels[k] for k in np.flatnonzero(~np.all(np.isfinite(values), axis=0)) if k in found]
    if bad:
        raise ValueError(f"{table.path}: NaN or inf in columns {bad}")
    if table.in_degrees and rotational is not None:
        values = np.where(rotational, np.radians(values), values)
    if missing:
        lacking = [k for k in range(len(labels)) if k not in found]
        values[:, lacking] = np.asarray(held, dtype=float)[lacking]
    return values


def _derivatives(table, time, q, v, a):
    """(v, a, where each came from): the file's, else differentiated (module docstring)."""
    sources = {"velocities": "the file's /speed columns", "accelerations": "the file's /accel columns"}
    if v is None:
        rate = (time.size - 1) / time[-1]
        if time.size < 4 or not np.allclose(np.diff(time), 1.0 / rate, rtol=1e-6, atol=0.0):
            raise ValueError(f"{table.path}: no /speed columns, and the {time.size} samples are not at least 4 evenly "
                             "spaced ones to differentiate")
        v, a_of_q = derivatives(q, rate)
        sources["velocities"] = "central differences of q (measured_loads.derivatives)"
        if a is None:
            a, sources["accelerations"] = a_of_q, "central differences of q (measured_loads.derivatives)"
    if a is None:
        a = np.gradient(v, time, axis=0, edge_order=2)
        sources["accelerations"] = "np.gradient of the /speed columns over the file's times (second order)"
    return v, a, sources


def read_solution(path, model, muscles, request: dict | None = None, welded: bool = False) -> Trajectory:
    """The trajectory record of the Moco solution ``path`` of ``model``'s exported pitcher with
    ``muscles`` (see the module docstring); ``request``: what the caller asked, as the record's
    ``request_yaml``. ``welded``: the solution is of the pitcher with some joints welded at the
    default pose (OpenSim's ModOpReplaceJointsWithWelds): the coordinates the file lacks are held
    at the model's initial pose, at rest, their actuators off. Raises ValueError."""
    table = read_table(path)
    names, actuators, paths = model.names, Actuators.of(model), opensim_paths(model)
    columns, ignored = _columns(table, model, paths, actuators, muscles)
    rotational = np.array([c not in TRANSLATIONS for c in names])
    held = {"value": np.asarray(model.initial_pose), "speed": np.zeros(model.nq), "accel": np.zeros(model.nq)}
    q, v, a = (_block(table, columns[kind], [p for p, (_, k) in paths.items() if k == kind], kind == "value", rotational,
                      held[kind] if welded else None)
               for kind in ("value", "speed", "accel"))
    u = _block(table, columns["control"], [f"/forceset/{x}" for x in actuators.names], True,
               held=np.zeros(model.nq) if welded else None)
    has_muscles = bool(columns["excitation"] or columns["activation"])
    excitations, activations = (_block(table, columns[kind], [f"/forceset/{m}{tail}" for m in muscles.names], has_muscles)
                                for kind, tail in (("excitation", ""), ("activation", "/activation")))
    time = table.time - table.time[0]
    v, a, sources = _derivatives(table, time, q, v, a)
    n, m = time.size, len(muscles.names)
    if has_muscles:
        forces = muscles.rigid_tendon_forces(activations, q, v)
        muscle_note = "tendon forces of the file's activations, rigid tendons (MuscleSet.rigid_tendon_forces)"
    else:
        excitations = activations = forces = np.zeros((n, m))
        muscle_note = "none: the file has no muscle states or controls"
    ball, _, ball_velocity = forward_kinematics(model, model.create_data(), q, ["ball"], v)
    case = {"opensim_solution": str(table.path), "start_time": float(table.time[0]), **sources, "muscle_forces": muscle_note,
            "welded_coordinates": [n for k, n in enumerate(names) if k not in columns["value"]] if welded else [],
            "ground_forces": "none: a Moco solution carries none; the arm's loads need none", "not_read": ignored}
    run_id = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%S%fZ") + "-opensim"
    solved = "success" in table.header
    return Trajectory.from_flat(
        run_id=run_id, converged=table.header.get("success", "true").lower() == "true",
        solver_status=table.header.get("status", "") if solved else NO_SOLVER_STATUS,
        objective=_header_number(table, "objective", 0.0), iterations=int(_header_number(table, "num_iterations", 0)),
        wall_time=_header_number(table, "solver_duration", 0.0), request_yaml=yaml.safe_dump(request or {}, sort_keys=False),
        case_yaml=yaml.safe_dump(case, sort_keys=False), pitcher=PitcherIdentity.of(model),
        coordinate_names=names, time=time, q=q, v=v, a=a, effort=actuators.torques(u), actuator_names=actuators.names,
        actuator_controls=u, muscle_names=muscles.names, excitations=excitations, activations=activations,
        muscle_forces=forces, contact_names=CONTACT_NAMES, contact_forces=np.zeros((n, len(CONTACT_NAMES), 3)),
        ball_position=ball[:, 0], ball_velocity=ball_velocity[:, 0])
