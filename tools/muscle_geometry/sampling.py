"""Configurations to fit and test on: each muscle's range box (Appendix A, narrowed where the
reference is not sane), random draws in it, and the reference's values there."""
from __future__ import annotations

import math

import numpy as np

from .coordinates import APPENDIX_A_DEG, IDX, MUSCLES, OURS
from .reference_model import Reference

# Where the reference's geometry is not sane over all of Appendix A's range, the range a
# muscle is fitted over (deg). FDS3/FDS2 (ulnar-head FDS): beyond 66-68 deg of wrist extension
# the carpal-tunnel cylinder wrap flips to the dorsal side (a 7 mm length jump).
RANGE_OVERRIDES_DEG = {
    "FDSM": {"wrist_flexion_r": (-65, 70)},
    "FDSI": {"wrist_flexion_r": (-65, 70)},
}


def fit_box(muscle):
    """(lo, hi) arrays (rad) over all 7 coordinates for this muscle."""
    lo = np.radians([APPENDIX_A_DEG[n][0] for n in OURS])
    hi = np.radians([APPENDIX_A_DEG[n][1] for n in OURS])
    for name, (a, b) in RANGE_OVERRIDES_DEG.get(muscle, {}).items():
        lo[IDX[name]], hi[IDX[name]] = math.radians(a), math.radians(b)
    return lo, hi


def draw(rng, lo, hi, n, face_fraction=0.0):
    X = lo + (hi - lo) * rng.random((n, len(lo)))
    n_face = int(face_fraction * n)
    if n_face:
        pick = rng.random((n_face, len(lo))) < 0.25
        ends = np.where(rng.random((n_face, len(lo))) < 0.5, lo, hi)
        X[:n_face] = np.where(pick, ends, X[:n_face])
    return X


class Samples:
    """Lengths, moment arms (ours) and lines of action of all 15 muscles at configurations X."""

    def __init__(self, ref: Reference, X):
        self.X = X
        n = len(X)
        self.L = {k: np.empty(n) for k in MUSCLES}
        self.R = {k: np.empty((n, 7)) for k in MUSCLES}
        self.U = {k: np.full((n, 3), np.nan) for k in MUSCLES}
        self.P = {k: np.full((n, 3), np.nan) for k in MUSCLES}
        for i, x in enumerate(X):
            ref.pose(x)
            r = ref.moment_arms()
            L = ref.lengths()
            for k in MUSCLES:
                a = ref.act[k]
                self.L[k][i] = L[a]
                self.R[k][i] = r[a]
                up = ref.line_of_action(k)
                if up is not None:
                    self.U[k][i], self.P[k][i] = up


def range_boxes(muscles):
    """Muscles grouped by their fit box: {override key: [muscles]}."""
    boxes = {}
    for mu in muscles:
        boxes.setdefault(tuple(sorted(RANGE_OVERRIDES_DEG.get(mu, {}).items())), []).append(mu)
    return boxes
