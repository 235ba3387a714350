"""Our right-arm coordinates (Appendix A, pitcher.yaml), their map to MyoArm's joints, the muscles
fitted, and our own kinematic chain (pitcher.yaml's axes) for the mapping check."""
from __future__ import annotations

import math
import pathlib

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
DATA_DIR = REPO / "ros_ws" / "src" / "pitch_model" / "data"
PITCHER_YAML = DATA_DIR / "pitcher.yaml"

# Our right-arm coordinates (Appendix A names), in the order used throughout this tool.
OURS = ("shoulder_flexion_r", "shoulder_abduction_r", "shoulder_rotation_r", "elbow_flexion_r",
        "pro_sup_r", "wrist_deviation_r", "wrist_flexion_r")
IDX = {name: k for k, name in enumerate(OURS)}
SHORT = dict(zip(OURS, ("sh_flexion", "sh_abduction", "sh_rotation", "elbow_flexion", "pro_sup", "wr_deviation",
                        "wr_flexion")))  # table headers

# Ours -> reference: q_ref[reference] = sign * q + offset + sum(plus[k] * q[k]) (rad).
# The reference's shoulder is MoBL's: elv_angle (plane of elevation, 0 = abduction plane),
# shoulder_elv, then shoulder1_r2 = -elv_angle (an equality constraint of the XML) and
# shoulder_rot, both about the same humeral axis. So the humerus turns by
# shoulder_rot - elv_angle about its long axis after the elevation, and ISB-style axial
# rotation (ours: Y, -X, Y) is shoulder_rot - elv_angle: shoulder_rot = ours + plane.
# The reference's wrist deviation turns about +Z of the lunate (radial deviation positive);
# ours turns about -Z (ulnar positive): sign -1. All signs are checked in check_mapping().
COORDINATE_MAP = {
    "shoulder_flexion_r":   ("elv_angle",     1, 0.0, {}),
    "shoulder_abduction_r": ("shoulder_elv",  1, 0.0, {}),
    "shoulder_rotation_r":  ("shoulder_rot",  1, 0.0, {"shoulder_flexion_r": 1}),
    "elbow_flexion_r":      ("elbow_flexion", 1, 0.0, {}),
    "pro_sup_r":            ("pro_sup",       1, 0.0, {}),
    "wrist_deviation_r":    ("deviation",    -1, 0.0, {}),
    "wrist_flexion_r":      ("flexion",       1, 0.0, {}),
}

# Our muscle names -> the reference's actuators (MyoSuite names; FDS5 = little finger).
MUSCLES = {
    "PT": "PT", "FCR": "FCR", "FCU": "FCU", "PL": "PL",
    "FDSL": "FDS5", "FDSR": "FDS4", "FDSM": "FDS3", "FDSI": "FDS2",
    "BIClong": "BIClong", "BICshort": "BICshort",
    "TRImed": "TRImed", "TRIlat": "TRIlat", "TRIlong": "TRIlong", "ANC": "ANC", "BRA": "BRA",
}

# Appendix A bounds (deg) of the right arm, as in pitcher.yaml (read and cross-checked there).
APPENDIX_A_DEG = {
    "shoulder_flexion_r": (-40, 90), "shoulder_abduction_r": (0, 180),
    "shoulder_rotation_r": (-180, 20), "elbow_flexion_r": (0, 130), "pro_sup_r": (-90, 90),
    "wrist_deviation_r": (-10, 10), "wrist_flexion_r": (-70, 70),
}


def _rot(axis, angle) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def load_our_axes():
    import yaml

    spec = yaml.safe_load(PITCHER_YAML.read_text())
    coords = {c["name"]: c for c in spec["coordinates"]}
    for name in OURS:
        lo, hi = APPENDIX_A_DEG[name]
        if (coords[name]["lower"], coords[name]["upper"]) != (lo, hi):
            raise SystemExit(f"{name}: pitcher.yaml bounds {coords[name]['lower']}..{coords[name]['upper']} "
                             f"differ from this tool's {lo}..{hi}")
    joints = {j["name"]: j["coordinates"] for j in spec["joints"]}
    expected = {"shoulder_r": list(OURS[:3]), "elbow_r": [OURS[3]], "radioulnar_r": [OURS[4]], "wrist_r": list(OURS[5:])}
    for j, cs in expected.items():
        if joints[j] != cs:
            raise SystemExit(f"pitcher.yaml joint {j} has coordinates {joints[j]}, expected {cs}")
    return {name: coords[name]["axis"] for name in OURS}


def our_orientations(axes, x):
    """Humerus, ulna, radius and hand orientations relative to the torso (our chain)."""
    R = np.eye(3)
    out = {}
    for k, name in enumerate(OURS):
        R = R @ _rot(axes[name], x[k])
        if name == "shoulder_rotation_r":
            out["humerus"] = R.copy()
        elif name == "elbow_flexion_r":
            out["ulna"] = R.copy()
        elif name == "pro_sup_r":
            out["radius"] = R.copy()
    out["hand"] = R
    return out
