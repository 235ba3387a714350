"""The 15 muscles of the throwing arm: parameters, geometry and forces.

:class:`MuscleSet` is immutable, like :class:`~pitch_model.core.model.PitcherModel`. It joins
- ``muscles.yaml``: Holzbaur et al. 2005 parameters and the paper's athlete changes;
- ``muscle_geometry.yaml``: musculotendon length polynomials L(q) fitted to a reference model,
  and the direction of each muscle's pull on the forearm at the elbow (humerus frame);
and scales lengths to the pitcher (optimal fibre, tendon slack and musculotendon lengths, and
moment arms, by the ratio of the pitcher's arm to the reference model's arm).

Moment arms are r = -dL/dq (m), so a muscle's generalized force on a coordinate is r F_T
(N m per N of tendon force). Arrays: q ``[n, 34]`` in Appendix A order (rad), outputs
``[n, n_muscles]`` or ``[n, n_muscles, 34]``.
"""
from __future__ import annotations

import dataclasses
import functools
import logging
import pathlib

import casadi as ca
import numpy as np
import yaml

from . import muscle_model as mm
from .model import PitcherModel
from .pitcher_data import default_data_file
from .polynomial import Polynomial

LOG = logging.getLogger(__name__)


@dataclasses.dataclass(frozen=True)
class MuscleGeometry:
    """One muscle's fitted geometry (reference-model size; :class:`MuscleSet` scales it)."""

    name: str
    coordinates: np.ndarray          # Appendix A indices of the variables of ``length``
    length: Polynomial               # m
    pull_coordinates: np.ndarray     # Appendix A indices of the variables of ``pull``
    # Direction (un-normalized, humerus frame) of the pull on the forearm and the point where
    # it enters the forearm (from the elbow centre, m); None for a muscle that does not cross
    # the elbow (its path starts on the forearm): it puts no net force on the forearm.
    pull: Polynomial | None
    entry: Polynomial | None
    fit_lower: np.ndarray            # rad, per variable of ``length``
    fit_upper: np.ndarray


def _data_file(name: str, path=None) -> pathlib.Path:
    return pathlib.Path(path) if path else default_data_file().with_name(name)


class MuscleSet:
    """The muscles of one pitcher (see the module docstring)."""

    def __init__(self, model: PitcherModel, parameters: dict, geometry: dict):
        self.model = model
        athlete = parameters["athlete"]
        ref = geometry["reference_segments"]
        segments = model.pitcher.landmarks
        ours = abs(segments["elbow_r"][1][1]) + abs(segments["wrist_r"][1][1])
        self.arm_scale = ours / (ref["upper_arm_length"] + ref["forearm_length"])
        self.reference_model = geometry["reference_model"]
        names = list(parameters["muscles"])
        missing = [n for n in names if n not in geometry["muscles"]]
        if missing:
            raise ValueError(f"no geometry for muscles {missing}")
        self.names = tuple(names)
        index = {n: k for k, n in enumerate(model.names)}
        self.parameters = tuple(
            mm.MuscleParameters(
                name=n,
                max_isometric_force=row["max_isometric_force"] * athlete["max_isometric_force_scale"],
                optimal_fiber_length=row["optimal_fiber_length"] * self.arm_scale,
                tendon_slack_length=row["tendon_slack_length"] * self.arm_scale,
                pennation_angle=row["pennation_angle"],
                max_contraction_velocity=athlete["max_contraction_velocity"],
                activation_time_constant=athlete["activation_time_constant"],
                deactivation_time_constant=athlete["deactivation_time_constant"],
                tendon_strain_at_one_norm_force=athlete["tendon_strain_at_one_norm_force"],
                passive_fiber_strain_at_one_norm_force=athlete["passive_fiber_strain_at_one_norm_force"],
            )
            for n, row in parameters["muscles"].items()
        )
        self.activation_smoothing = float(athlete["activation_smoothing"])
        self.geometry = tuple(self._geometry(n, geometry["muscles"][n], index) for n in names)
        self._warned = False

    @staticmethod
    def _geometry(name: str, row: dict, index: dict) -> MuscleGeometry:
        pull, entry = row["line_of_action"], row["entry_point"]
        if (pull is None) != (entry is None) or (pull and entry["coordinates"] != pull["coordinates"]):
            raise ValueError(f"{name}: entry_point and line_of_action must both be given, with the same coordinates")
        pull_coords = pull["coordinates"] if pull else []
        unknown = [c for c in row["coordinates"] + pull_coords if c not in index]
        if unknown:
            raise ValueError(f"{name}: unknown coordinates {unknown}")
        lower = np.array([row["fit_range"][c][0] for c in row["coordinates"]])
        upper = np.array([row["fit_range"][c][1] for c in row["coordinates"]])
        return MuscleGeometry(
            name=name,
            coordinates=np.array([index[c] for c in row["coordinates"]]),
            length=Polynomial.from_dict(row["length"]),
            pull_coordinates=np.array([index[c] for c in pull_coords], dtype=int),
            pull=Polynomial.from_dict(pull) if pull else None,
            entry=Polynomial.from_dict(entry) if entry else None,
            fit_lower=lower,
            fit_upper=upper,
        )

    @classmethod
    def build(cls, model: PitcherModel, muscles_file=None, geometry_file=None) -> "MuscleSet":
        """Read the package's data files (or the given ones) for ``model``'s pitcher."""
        with open(_data_file("muscles.yaml", muscles_file), encoding="utf-8") as stream:
            parameters = yaml.safe_load(stream)
        with open(_data_file("muscle_geometry.yaml", geometry_file), encoding="utf-8") as stream:
            geometry = yaml.safe_load(stream)
        return cls(model, parameters, geometry)

    def index(self, names) -> list[int]:
        """Positions of muscle ``names``; a clear error for unknown ones."""
        unknown = [n for n in names if n not in self.names]
        if unknown:
            raise KeyError(f"unknown muscle(s) {unknown}; known: {list(self.names)}")
        return [self.names.index(n) for n in names]

    # -- numeric (batched): the symbolic expressions, evaluated -------------------------
    def _check_range(self, q: np.ndarray) -> None:
        if self._warned:
            return
        for g in self.geometry:
            x = q[:, g.coordinates]
            if np.any(x < g.fit_lower - 1e-9) or np.any(x > g.fit_upper + 1e-9):
                LOG.warning("muscle geometry extrapolates outside its fitted range (first seen for %s)", g.name)
                self._warned = True
                return

    @functools.cached_property
    def _numeric(self) -> dict[str, tuple[ca.Function, ca.Sparsity]]:
        """The symbolic geometry below as Functions of one configuration, each giving the
        structural nonzeros of its matrix (the numeric methods map them over the samples)."""
        q = ca.SX.sym("q", self.model.nq)
        lengths = self.symbolic_lengths(q)
        outputs = {"lengths": lengths, "moment_arms": -ca.jacobian(lengths, q),
                   "pull_directions": self.symbolic_pull_directions(q).T, "entry_points": self.symbolic_entry_points(q).T}
        return {name: (ca.Function(name, [q], [value[value.sparsity().find()]]), value.sparsity())
                for name, value in outputs.items()}

    def _evaluate(self, name: str, q: np.ndarray) -> np.ndarray:
        """``_numeric[name]`` at each row of ``q`` [n, 34]: [n, rows, cols]."""
        function, sparsity = self._numeric[name]
        rows, cols = sparsity.get_triplet()
        out = np.zeros((q.shape[0], sparsity.size1(), sparsity.size2()))
        out[:, rows, cols] = function.map(q.shape[0])(q.T).full().T   # nonzeros x n, transposed
        return out

    def lengths(self, q: np.ndarray) -> np.ndarray:
        """Musculotendon lengths ``[n, m]`` (m)."""
        q = np.atleast_2d(q)
        self._check_range(q)
        return self._evaluate("lengths", q)[:, :, 0]

    def moment_arms(self, q: np.ndarray) -> np.ndarray:
        """Moment arms ``[n, m, 34]`` (m): -dL/dq."""
        return self._evaluate("moment_arms", np.atleast_2d(q))

    def lengthening_speeds(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """dL/dt ``[n, m]`` (m/s) = -r . v."""
        return -np.einsum("nmq,nq->nm", self.moment_arms(q), np.atleast_2d(v))

    def pull_directions(self, q: np.ndarray) -> np.ndarray:
        """Unit directions ``[n, m, 3]`` (humerus frame) of each muscle's pull on the forearm."""
        return self._evaluate("pull_directions", np.atleast_2d(q))

    def entry_points(self, q: np.ndarray) -> np.ndarray:
        """Points ``[n, m, 3]`` (m, humerus frame, from the elbow centre) where each muscle's
        pull enters the forearm."""
        return self._evaluate("entry_points", np.atleast_2d(q))

    def rigid_tendon_forces(self, activations: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Tendon forces ``[n, m]`` (N) with inextensible tendons."""
        L, dL = self.lengths(q), self.lengthening_speeds(q, v)
        a = np.atleast_2d(activations)
        return np.stack([mm.rigid_tendon_force(p, a[:, k], L[:, k], dL[:, k]) for k, p in enumerate(self.parameters)], axis=1)

    def generalized_forces(self, q: np.ndarray, tendon_forces: np.ndarray) -> np.ndarray:
        """Generalized forces ``[n, 34]`` (N m) of the muscles' tendon forces ``[n, m]``."""
        return np.einsum("nmq,nm->nq", self.moment_arms(q), np.atleast_2d(tendon_forces))

    # -- symbolic (CasADi) ---------------------------------------------------------------
    def symbolic_lengths(self, q):
        """Musculotendon lengths (m) as a CasADi column, of the 34-vector symbol ``q``."""
        return self.arm_scale * ca.vertcat(*[g.length.symbolic([q[int(i)] for i in g.coordinates]) for g in self.geometry])

    def symbolic_pull_directions(self, q):
        """3 x m CasADi matrix of unit pull directions (humerus frame)."""
        cols = []
        for g in self.geometry:
            if g.pull is None:
                cols.append(ca.DM.zeros(3))
            else:
                d = g.pull.symbolic([q[int(i)] for i in g.pull_coordinates])
                cols.append(d / ca.norm_2(d))
        return ca.horzcat(*cols)

    def symbolic_entry_points(self, q):
        """3 x m CasADi matrix of entry points (m, humerus frame, from the elbow centre)."""
        cols = [ca.DM.zeros(3) if g.entry is None else g.entry.symbolic([q[int(i)] for i in g.pull_coordinates]) for g in self.geometry]
        return self.arm_scale * ca.horzcat(*cols)
