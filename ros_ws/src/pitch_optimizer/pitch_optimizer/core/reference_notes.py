"""What a reference file's reader changed or refused, said once for every reader (no ROS): the
warning class, the clipping of coordinates to Appendix A's bounds, and how a message names a
file's columns."""
from __future__ import annotations

import math

import numpy as np

from .reference_motion import TRANSLATIONS


class ReferenceWarning(UserWarning):
    """A reference file was usable but not as given: columns ignored or filled, values clipped."""


def clip_to_bounds(q: np.ndarray, names, lower, upper) -> tuple[np.ndarray, str | None]:
    """``q`` (``[n, len(names)]``, rad and m) clipped to ``lower`` .. ``upper``, and a note naming
    each clipped coordinate with its worst excess (deg, m) and sample count (None: nothing clipped)."""
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    below, above = q < lower - 1e-12, q > upper + 1e-12
    if not np.any(below | above):
        return q, None
    parts = []
    for i in np.where(np.any(below | above, axis=0))[0]:
        unit, factor = ("m", 1.0) if names[i] in TRANSLATIONS else ("deg", 180.0 / math.pi)
        worst = max(float(np.max(lower[i] - q[:, i])), float(np.max(q[:, i] - upper[i])))
        parts.append(f"{names[i]} (by up to {worst * factor:.3g} {unit}, {int(np.sum(below[:, i] | above[:, i]))} samples)")
    return np.clip(q, lower, upper), "clipped to Appendix A's bounds: " + ", ".join(parts)


def column_names(labels, columns, known=("time",)) -> str:
    """Columns (0-based indices) as messages name them: by number from 1, and by label where the
    reader knows it (``known``, case-insensitive); no other text of a file reaches a message
    (docs/security.md)."""
    lower = {k.lower() for k in known}
    return ", ".join(f"{j + 1} ({labels[j]!r})" if labels[j].lower() in lower else str(j + 1) for j in columns)
