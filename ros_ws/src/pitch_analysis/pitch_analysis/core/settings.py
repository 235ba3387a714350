"""The analysis's constants (data/analysis.yaml) and the pitcher model's contact data it uses (ROS-free)."""
from __future__ import annotations

import dataclasses

import yaml

from pitch_model.core.pitcher_data import load_spec, scale_pitcher
from pitch_model.core.share import package_data_file

LEAD_CONTACTS = ("lead_heel", "lead_toe")   # the lead foot's contact spheres (pitcher.yaml, contact)


@dataclasses.dataclass(frozen=True)
class AnalysisSettings:
    """analysis.yaml's constants, and of the pitcher model: the contact threshold (share of body
    weight) and the lead foot's contact-sphere radii (m)."""

    reserve_excursion_percent: float
    motion_check_share: float            # of the release ball speed
    ground_contact_threshold_bw: float
    foot_plant_contact_height: float     # m
    lead_sphere_radii: dict              # LEAD_CONTACTS name -> radius (m)

    @classmethod
    def load(cls, path=None, model=None) -> "AnalysisSettings":
        """analysis.yaml (or ``path``), and the contact data of ``model`` (a PitcherModel; default:
        the installed pitcher.yaml's)."""
        path = path or package_data_file("pitch_analysis", "analysis.yaml", __file__)
        with open(path, encoding="utf-8") as stream:
            data = yaml.safe_load(stream)
        if data["throw_progress_start"] != "motion_start":
            raise ValueError(f"throw_progress_start {data['throw_progress_start']!r}: only motion_start is defined")
        contact = (model.pitcher if model is not None else scale_pitcher(load_spec())).contact
        return cls(float(data["reserve_excursion_percent"]), float(data["motion_check_share"]),
                   float(contact["ground_contact_threshold_bw"]),
                   float(data["foot_plant_contact_height"]),
                   {name: float(contact[f"{name}_radius"]) for name in LEAD_CONTACTS})
