"""How far a motion is from the pitcher's own, per body region: the measure the deviation budget
bounds (core.terms DeviationBudget) and every solve reports.

The RMS joint-angle distance (deg) over a region's rotations (cases.yaml ``body_regions``) and
over normalized time, the reference compared at the same normalized time, trapezoidal in time.
"""
from __future__ import annotations

import numpy as np

from .cases import load_cases
from .terms import reference_at


def body_regions(cases: dict | None = None) -> dict[str, tuple[str, ...]]:
    """region -> its coordinates, from cases.yaml."""
    return {region: tuple(names) for region, names in (cases or load_cases())["body_regions"].items()}


def deviation_rms(time: np.ndarray, q: np.ndarray, reference_time: np.ndarray, reference_q: np.ndarray,
                  columns) -> float:
    """deg: the RMS distance over the coordinates ``columns`` of a motion (``time`` s from 0 to
    release, ``q`` [n, 34]) from a reference (``reference_time`` s from 0, ``reference_q``)."""
    t = np.asarray(time) / time[-1] * reference_time[-1]
    ref = reference_at(reference_time, reference_q, t, columns)
    error = np.mean((np.asarray(q)[:, columns] - ref) ** 2, axis=1)
    return float(np.degrees(np.sqrt(np.trapezoid(error, t) / t[-1])))


def largest_deviation(names, time, q, reference_time, reference_q, cases: dict | None = None) -> tuple[str, float]:
    """(coordinate, deg): the one rotation farthest from the reference (its own RMS distance):
    the per-coordinate counterpart of the regional measure, reported beside it."""
    columns = [list(names).index(c) for coordinates in body_regions(cases).values() for c in coordinates]
    rms = {names[j]: deviation_rms(time, q, reference_time, reference_q, [j]) for j in columns}
    name = max(rms, key=rms.get)
    return name, rms[name]


def deviations(names, time, q, reference_time, reference_q, cases: dict | None = None) -> dict[str, float]:
    """region -> deg RMS from the reference (:func:`deviation_rms`); ``names``: q's coordinates."""
    return {region: deviation_rms(time, q, reference_time, reference_q, [list(names).index(c) for c in coordinates])
            for region, coordinates in body_regions(cases).items()}
