"""The default tracking reference of step 1 (no ROS): a four-seam fastball from peak lead-knee
height (Appendix A's initial pose, t = 0) to ball release, built from the published values in
``data/reference_pitch.yaml``.

Joint-angle targets are applied as they are; pelvis and trunk orientations, the rear-foot point
constraint, the stride and the planted lead foot are turned into coordinates by weighted inverse
kinematics (:mod:`.inverse_kinematics`) on the model, at the events and at extra knots in between,
so that the feet stay where they should between the events too.
"""
from __future__ import annotations

import math
import pathlib

import numpy as np
import yaml

from pitch_model.core.dynamics import forward_kinematics
from pitch_model.core.share import package_data_file

from .inverse_kinematics import KeyframeSolver
from .reference_motion import TRANSLATIONS, ReferenceMotion

EVENTS = ("mkh", "fc", "mer", "br")


def default_data_file() -> pathlib.Path:
    """The installed reference_pitch.yaml, or the source tree's when running from a checkout."""
    return package_data_file("pitch_optimizer", "reference_pitch.yaml", __file__)


def load_spec(path: pathlib.Path | str | None = None) -> dict:
    """The reference data file as a dict."""
    with open(path or default_data_file(), encoding="utf-8") as stream:
        return yaml.safe_load(stream)


def _segment_rotation(rotation: float, anterior_tilt: float, lateral_tilt: float) -> np.ndarray:
    """World rotation of an OpenSim segment frame (X anterior, Y superior, Z right) from the
    heading-tilt-tilt angles of the data file (rad): heading 0 = facing third base (-Y), + toward
    home plate (+X); then forward flexion about the segment's left axis; then tilt of its long axis
    toward the glove (left) side."""
    h = rotation - 0.5 * math.pi
    ch, sh = math.cos(h), math.sin(h)
    cp, sp = math.cos(anterior_tilt), math.sin(anterior_tilt)
    cr, sr = math.cos(-lateral_tilt), math.sin(-lateral_tilt)
    rz = np.array([[ch, -sh, 0.0], [sh, ch, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    anterior_left_up = rz @ ry @ rx
    # Segment axes: X = anterior, Y = up, Z = right = -left.
    return anterior_left_up @ np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def segment_angles(rotation_matrix: np.ndarray) -> tuple[float, float, float]:
    """Inverse of the data file's segment convention: (rotation, anterior_tilt, lateral_tilt) in rad
    of a segment whose world rotation (OpenSim axes) is ``rotation_matrix``."""
    R = np.asarray(rotation_matrix, dtype=float)
    anterior, up = R[:, 0], R[:, 1]
    left = -R[:, 2]
    alu = np.column_stack([anterior, left, up])  # = Rz(h) Ry(p) Rx(r)
    pitch = math.asin(max(-1.0, min(1.0, -alu[2, 0])))
    heading = math.atan2(alu[1, 0], alu[0, 0])
    roll = math.atan2(alu[2, 1], alu[2, 2])
    rotation = (heading + 0.5 * math.pi + math.pi) % (2 * math.pi) - math.pi
    return rotation, pitch, -roll


class _ReferenceBuilder:
    """The IK problems of the data file's events and in-between knots for one model, and their
    solution as a :class:`ReferenceMotion`."""

    def __init__(self, model, spec: dict, duration: float | None):
        self.model, self.spec = model, spec
        self.names = model.names
        self.ix = {n: i for i, n in enumerate(self.names)}
        self.translation = np.array([n in TRANSLATIONS for n in self.names])
        self.duration = float(duration if duration is not None else spec["duration"]["value"])
        if not self.duration > 0.0:
            raise ValueError("duration must be positive")
        self.times = {e: float(spec["events"][e]["fraction"]) * self.duration for e in EVENTS}
        solver = spec["solver"]
        margin = np.where(self.translation, 0.005, math.radians(float(solver["bound_margin"])))
        self.lower = np.minimum(model.lower + margin, model.initial_pose)
        self.upper = np.maximum(model.upper - margin, model.initial_pose)
        self.free_sd = np.where(self.translation, float(solver["free_sd_translation"]), math.radians(float(solver["free_sd"])))
        self.tol = float(solver["contact_tolerance"])
        self.solver = KeyframeSolver(model, self.lower, self.upper)
        contact = model.pitcher.contact
        self.r_heel, self.r_toe = float(contact["lead_heel_radius"]), float(contact["lead_toe_radius"])
        self.anchor = np.asarray(model.rear_foot_anchor, dtype=float)
        self.q0 = np.asarray(model.initial_pose, dtype=float)
        self.origin = "reference data"
        # Coordinates that only orient the segments of segment_targets (pelvis, trunk).
        self.oriented = {"pelvis_tilt", "pelvis_list", "pelvis_rotation", "lumbar_extension", "lumbar_bending", "lumbar_rotation"}

    # -- targets from the data file --------------------------------------------------------
    def coordinate_targets(self, event):
        out = {}
        for name, per_event in self.spec["coordinate_targets"].items():
            if name not in self.ix:
                raise ValueError(f"reference data: unknown coordinate {name!r}")
            if event in per_event:
                entry = per_event[event]
                unit = 1.0 if name in TRANSLATIONS else math.pi / 180.0
                value = float(entry["value"]) * unit
                i = self.ix[name]
                out[name] = (float(np.clip(value, self.lower[i], self.upper[i])), float(entry["sd"]) * unit)
        return out

    def segment_terms(self, event):
        terms = []
        for seg, per_event in self.spec["segment_targets"].items():
            if event not in per_event:
                continue
            e = per_event[event]
            angles = [math.radians(float(e[k]["value"])) for k in ("rotation", "anterior_tilt", "lateral_tilt")]
            sds = [math.radians(float(e[k]["sd"])) for k in ("rotation", "anterior_tilt", "lateral_tilt")]
            # log3 components in the segment frame: X (anterior) ~ lateral tilt, Y (up) ~ rotation,
            # Z (right) ~ anterior tilt.
            terms.append((seg, _segment_rotation(*angles), (1.0 / sds[2], 1.0 / sds[0], 1.0 / sds[1])))
        return terms

    # -- problems ----------------------------------------------------------------------------
    def _rear_foot(self, weight):
        return [("equal", "rear_foot", k, float(self.anchor[k]), weight) for k in range(3)]

    def event_problem(self, event, held, lead_foot=None):
        """The IK problem of ``event``: its targets; coordinates without one are pulled (weakly)
        toward ``held``, the previous event's solution, and the pelvis height toward its initial
        value (solver.pelvis_height_sd, an assumption: the sources give no pelvis height)."""
        w = 1.0 / self.tol
        targets = self.coordinate_targets(event)
        coords = []
        for i, name in enumerate(self.names):
            if name in targets:
                value, sd = targets[name]
                coords.append((i, value, 1.0 / sd))
            elif name in self.oriented:
                # Set by the segment targets; only a light regularization here.
                coords.append((i, held[i], 1.0 / math.pi))
            else:
                coords.append((i, held[i], 1.0 / self.free_sd[i]))
        ty = self.ix["pelvis_ty"]
        coords.append((ty, self.q0[ty], 1.0 / float(self.spec["solver"]["pelvis_height_sd"])))
        points = self._rear_foot(w)
        if event == "fc":
            stride = self.spec["contact_targets"]["stride"]
            length = float(stride["length"]["value"]) * float(self.model.pitcher.height)
            points += [
                ("equal", "lead_heel", 2, self.r_heel, w),
                ("equal", "lead_toe", 2, self.r_toe, w),
                ("difference", "ankle_l", "ankle_r", 0, length, w),
                ("difference", "ankle_l", "ankle_r", 1, 0.0, 1.0 / 0.01),
                ("difference", "lead_toe", "lead_heel", 1, float(stride["foot_direction"]["value"]), 1.0 / 0.01),
            ]
        elif lead_foot is not None:
            heel, toe = lead_foot
            points += [("equal", "lead_heel", k, float(heel[k]), w) for k in range(3)]
            points += [("equal", "lead_toe", k, float(toe[k]), w) for k in range(3)]
        return {"coordinates": coords, "segments": self.segment_terms(event), "points": points}

    def knot_problem(self, prior, lead_foot=None, airborne=False):
        """Between events: stay at the interpolated pose, except the legs and the pelvis position,
        which are free to keep the contacts."""
        w = 1.0 / self.tol
        legs = set(TRANSLATIONS) | {n for n in self.names if n.split("_")[0] in ("hip", "knee", "ankle", "subtalar")}
        coords = []
        for i, name in enumerate(self.names):
            sd = self.free_sd[i] if name in legs else (0.001 if self.translation[i] else math.radians(0.5))
            coords.append((i, prior[i], 1.0 / sd))
        points = self._rear_foot(w)
        if airborne:
            points += [("above", "lead_heel", 2, self.r_heel, w), ("above", "lead_toe", 2, self.r_toe, w)]
        if lead_foot is not None:
            heel, toe = lead_foot
            points += [("equal", "lead_heel", k, float(heel[k]), w) for k in range(3)]
            points += [("equal", "lead_toe", k, float(toe[k]), w) for k in range(3)]
        return {"coordinates": coords, "segments": [], "points": points}

    def lead_foot(self, q):
        """World positions (m) of the lead heel and toe at pose ``q``."""
        p, _, _ = forward_kinematics(self.model, self.model.create_data(), np.atleast_2d(q), ["lead_heel", "lead_toe"])
        return p[0, 0].copy(), p[0, 1].copy()

    def initial_guess(self, event, previous):
        guess = previous.copy()
        for name, (value, _) in self.coordinate_targets(event).items():
            guess[self.ix[name]] = value
        if event == "fc":
            stride = float(self.spec["contact_targets"]["stride"]["length"]["value"]) * float(self.model.pitcher.height)
            guess[self.ix["pelvis_tx"]] = max(self.q0[self.ix["pelvis_tx"]], 0.45 * stride)
            guess[self.ix["pelvis_rotation"]] = min(self.q0[self.ix["pelvis_rotation"]] + 0.5, self.upper[self.ix["pelvis_rotation"]])
        return np.clip(guess, self.lower, self.upper)

    # -- build ---------------------------------------------------------------------------------
    def build(self) -> ReferenceMotion:
        solve = self.solver.solve
        events = {"mkh": self.q0.copy()}
        events["fc"], _ = solve(self.initial_guess("fc", self.q0), self.event_problem("fc", self.q0))
        foot = self.lead_foot(events["fc"])
        events["mer"], _ = solve(self.initial_guess("mer", events["fc"]), self.event_problem("mer", events["fc"], foot))
        events["br"], _ = solve(self.initial_guess("br", events["mer"]), self.event_problem("br", events["mer"], foot))

        t_events = np.array([self.times[e] for e in EVENTS])
        q_events = np.array([events[e] for e in EVENTS])
        coarse = ReferenceMotion(self.names, t_events, q_events)
        solver = self.spec["solver"]
        knots = []
        for a, b, count, airborne in (("mkh", "fc", int(solver["stride_knots"]), True),
                                      ("fc", "mer", int(solver["delivery_knots"]), False),
                                      ("mer", "br", int(solver["delivery_knots"]), False)):
            for k in range(1, count + 1):
                t = self.times[a] + (self.times[b] - self.times[a]) * k / (count + 1)
                prior, _, _ = coarse.at(t)
                problem = self.knot_problem(prior, None if airborne else foot, airborne)
                q, _ = solve(prior, problem)
                knots.append((t, q))
        all_t = list(t_events) + [t for t, _ in knots]
        all_q = list(q_events) + [q for _, q in knots]
        order = np.argsort(all_t)
        time = np.array(all_t)[order]
        q = np.array(all_q)[order]
        return ReferenceMotion(self.names, time, q, events=dict(self.times),
                               source=f"default_reference ({self.origin}, duration {self.duration:g} s)")


def default_reference(model, duration: float | None = None, data_file=None) -> ReferenceMotion:
    """The literature fastball of ``data/reference_pitch.yaml`` for ``model`` (a
    :class:`pitch_model.core.model.PitcherModel`), from its initial pose (so the pelvis-height
    adjustment and the model's rear-foot anchor are respected) to ball release after ``duration``
    seconds (default: the data file's duration; the events keep their fractions of it). Knots: the four
    events and the extra knots of the file's ``solver`` block; ``events`` gives the event times."""
    builder = _ReferenceBuilder(model, load_spec(data_file), duration)
    builder.origin = pathlib.Path(data_file or default_data_file()).name
    return builder.build()
