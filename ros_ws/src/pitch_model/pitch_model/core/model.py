"""The pitcher as a Pinocchio model: an immutable description and its computation workspace.

Follows Pinocchio's Model/Data split: :class:`PitcherModel` holds what never changes (the
Pinocchio model, the URDF, Appendix A's coordinates and the index maps between Appendix A's
order and Pinocchio's tree order); :meth:`PitcherModel.create_data` makes a
:class:`PitcherData`, the scratch space one thread computes in.

Coordinate vectors in this package are in Appendix A order unless a name says ``_pin``.
World frame: REP 103 (Z up, +X toward home plate).
"""
from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pinocchio as pin

from .pitcher_data import Coordinate, ScaledPitcher, load_spec, scale_pitcher
from .urdf import LANDMARK_FRAMES, to_urdf

# Bodies that carry mass, and the frames the queries accept besides them.
SEGMENT_FRAMES = (
    "pelvis", "torso", "upper_torso", "head",
    "femur_r", "tibia_r", "foot_r", "femur_l", "tibia_l", "foot_l",
    "humerus_r", "ulna_r", "radius_r", "hand_r", "humerus_l", "ulna_l", "radius_l", "hand_l",
    "ball",
)
FRAMES = ("world", "ground") + SEGMENT_FRAMES + LANDMARK_FRAMES


@dataclasses.dataclass
class PitcherData:
    """Per-thread workspace: Pinocchio's Data."""

    pin_data: pin.Data


class PitcherModel:
    """The 34-DOF pitcher of Attias et al. (Appendix A) for one height and body mass.

    Attributes (read-only by convention):
        pitcher: the scaled anthropometry the model was built from.
        urdf: the URDF document Pinocchio loaded.
        pin_model: the ``pinocchio.Model``.
        coordinates: Appendix A's coordinates, in its order.
        names: their names.
        lower, upper: bounds (rad, m); peak_torques: actuator peak torques (N m, N).
        initial_pose: Appendix A's pose at peak lead-knee height, with the pelvis height
            adjusted so the rear-foot point touches the ground (see pelvis_height_adjustment).
        pelvis_height_adjustment: m added to Appendix A's 1.0 m pelvis height for that.
        rear_foot_anchor: the fixed ground point (world, m) of the rear-foot constraint.
        q_index: for each Appendix A coordinate, its index in Pinocchio's q (and v).
        joints: joint name -> Pinocchio joint id of its last coordinate (the one that carries
            the child segment; its reaction is the joint's reaction).
    """

    def __init__(self, pitcher: ScaledPitcher):
        self.pitcher = pitcher
        self.urdf = to_urdf(pitcher)
        self.pin_model = pin.buildModelFromXML(self.urdf)
        self.pin_model.gravity = pin.Motion(np.array([0.0, 0.0, -pitcher.gravity, 0.0, 0.0, 0.0]))
        self.coordinates: tuple[Coordinate, ...] = pitcher.coordinates
        self.names = tuple(c.name for c in self.coordinates)
        self.labels = tuple(c.label for c in self.coordinates)
        self.nq = len(self.coordinates)
        if self.pin_model.nq != self.nq or self.pin_model.nv != self.nq:
            raise RuntimeError(f"model has nq={self.pin_model.nq}, expected {self.nq}")
        self.q_index = np.array([self.pin_model.joints[self.pin_model.getJointId(n)].idx_q for n in self.names])
        self.lower = np.array([c.lower for c in self.coordinates])
        self.upper = np.array([c.upper for c in self.coordinates])
        self.peak_torques = np.array([c.peak_torque for c in self.coordinates])
        self.joints = {j.name: self.pin_model.getJointId(j.coordinates[-1]) for j in pitcher.joints}
        self.frame_ids = {}
        for name in FRAMES:
            if not self.pin_model.existFrame(name):
                raise RuntimeError(f"frame {name} missing from the model")
            self.frame_ids[name] = self.pin_model.getFrameId(name)
        self._ty = self.names.index("pelvis_ty")
        appendix_pose = np.array([c.initial for c in self.coordinates])
        data = self.create_data()
        foot_z = self.frame_position(data, appendix_pose, "rear_foot")[2]
        self.pelvis_height_adjustment = -float(foot_z)
        self.initial_pose = appendix_pose.copy()
        self.initial_pose[self._ty] += self.pelvis_height_adjustment
        self.initial_pose.setflags(write=False)
        self.rear_foot_anchor = self.frame_position(data, self.initial_pose, "rear_foot")
        self.rear_foot_anchor.setflags(write=False)

    # -- construction -------------------------------------------------------------------
    @classmethod
    def build(cls, height: float | None = None, body_mass: float | None = None, data_file=None) -> "PitcherModel":
        """Read the data file and build the pitcher of ``height`` (m) and ``body_mass`` (kg);
        the defaults are the data file's (1.905 m, 97.5 kg)."""
        return cls(scale_pitcher(load_spec(data_file), height, body_mass))

    def create_data(self) -> PitcherData:
        """A fresh workspace for this model (one per thread)."""
        return PitcherData(self.pin_model.createData())

    # -- order conversion ---------------------------------------------------------------
    def to_pin(self, x: np.ndarray) -> np.ndarray:
        """Appendix A order -> Pinocchio order, on the last axis."""
        out = np.empty_like(x)
        out[..., self.q_index] = x
        return out

    def from_pin(self, x_pin: np.ndarray) -> np.ndarray:
        """Pinocchio order -> Appendix A order, on the last axis."""
        return x_pin[..., self.q_index]

    # -- small single-sample helpers ----------------------------------------------------
    def frame_position(self, data: PitcherData, q: np.ndarray, frame: str) -> np.ndarray:
        """World position (m) of ``frame`` at configuration ``q``."""
        pin.forwardKinematics(self.pin_model, data.pin_data, self.to_pin(np.asarray(q, dtype=float)))
        return pin.updateFramePlacement(self.pin_model, data.pin_data, self.frame_ids[frame]).translation.copy()

    @functools.cached_property
    def total_mass(self) -> float:
        """kg, ball included."""
        return float(sum(inertia.mass for inertia in self.pin_model.inertias))

    @property
    def body_weight(self) -> float:
        """BW (N): the pitcher's body mass, the ball excluded, times gravity (pitcher.yaml's
        definition, after Attias et al. Fig. E3 and Fleisig et al. 1995); the unit of ground
        reactions, support loads and contact thresholds."""
        return self.pitcher.body_mass * self.pitcher.gravity

    def standing_height(self) -> float:
        """Vertex height above the soles (m) in the neutral pose (all coordinates zero)."""
        data = self.create_data()
        q = np.zeros(self.nq)
        return float(self.frame_position(data, q, "head_vertex")[2] - self.frame_position(data, q, "heel_r")[2])
