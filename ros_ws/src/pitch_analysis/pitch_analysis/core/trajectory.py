"""The trajectory record the analysis reads: :mod:`pitch_model.core.trajectory` (its one home)."""
from pitch_model.core.trajectory import Trajectory, TrajectoryError

__all__ = ["Trajectory", "TrajectoryError"]
