"""Which pitcher a model, a trajectory or an analysis belongs to (pitch_interfaces/msg/PitcherIdentity).

Height (m) and body mass (kg, without the ball) as the model was built, and a SHA-256 digest
of the data files it was built from: ``pitcher.yaml`` (or the model node's ``data_file``),
``muscles.yaml`` and ``muscle_geometry.yaml``. Two runs with equal identities were computed for
the same pitcher.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import pathlib

from .pitcher_data import default_data_file

MUSCLE_DATA_FILES = ("muscles.yaml", "muscle_geometry.yaml")   # read beside the installed pitcher.yaml


def data_digest(data_file=None) -> str:
    """Hex SHA-256 over the pitcher's data files (``data_file`` or the installed pitcher.yaml,
    then the muscle data), each as its name and bytes."""
    digest = hashlib.sha256()
    default = default_data_file()
    for path in (pathlib.Path(data_file or default), *(default.with_name(n) for n in MUSCLE_DATA_FILES)):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


@dataclasses.dataclass(frozen=True)
class PitcherIdentity:
    height: float          # m
    body_mass: float       # kg, without the ball
    data_digest: str       # hex SHA-256 of the data files (see data_digest)

    @classmethod
    def of(cls, model, data_file=None) -> "PitcherIdentity":
        """The identity of a PitcherModel built from ``data_file`` (None: the installed one)."""
        return cls(float(model.pitcher.height), float(model.pitcher.body_mass), data_digest(data_file))

    @classmethod
    def from_fields(cls, fields) -> "PitcherIdentity":
        """From a PitcherIdentity message, rclpy's or a decoded recording's (attributes), or a dict."""
        get = fields.get if isinstance(fields, dict) else lambda name: getattr(fields, name)
        return cls(float(get("height")), float(get("body_mass")), str(get("data_digest")))

    def fields(self) -> dict:
        """The PitcherIdentity message's fields."""
        return dataclasses.asdict(self)

    def same_as(self, other: "PitcherIdentity") -> bool:
        """Same data files, height and body mass (to 1e-9 relative: float64 round trips)."""
        return (self.data_digest == other.data_digest and math.isclose(self.height, other.height, rel_tol=1e-9)
                and math.isclose(self.body_mass, other.body_mass, rel_tol=1e-9))

    def __str__(self) -> str:
        return f"{self.height:.4g} m, {self.body_mass:.4g} kg, data {self.data_digest[:12] or '(none)'}"
