"""The collocation error of a trapezoidal solution: the model's dynamics between mesh points.

The NLP enforces the implicit dynamics at the mesh points only. Between them the trapezoidal rule
implies a motion: q and v quadratic in time, their rates and the controls, activations and
rear-foot force linear (Kelly M, An Introduction to Trajectory Optimization, SIAM Review 59(4):
849-904, 2017, Section 5.3). The residual of the dynamics on that motion at each interval's
midpoint is the generalized force the transcription supplies that no actuator, muscle or contact
does. It is O(h^2) for a smooth motion, and large where the optimum is no motion of the model.
"""
from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np


def midpoint_residuals(node: ca.Function, time, q, v, a, u, e, act, lam) -> np.ndarray:
    """[intervals, 34]: the dynamics residual at each interval's midpoint, as a share of each
    joint's peak torque (the ``dyn`` output of ``node``, core.node_model.node_function). Arrays
    are [points, rows] in SI units; the rear foot's velocity correction (Collocation) is left out."""
    h = np.diff(time)[:, None]
    mid = lambda x: 0.5 * (x[:-1] + x[1:])
    inputs = {"q": q[:-1] + h / 8 * (3 * v[:-1] + v[1:]), "v": v[:-1] + h / 8 * (3 * a[:-1] + a[1:]),
              "a": mid(a), "u": mid(u), "e": mid(e), "act": mid(act), "lam": mid(lam)}
    out = node.map(len(h))(**{name: value.T for name, value in inputs.items()})
    return np.array(out["dyn"]).T


@dataclasses.dataclass(frozen=True)
class CollocationError:
    """The largest midpoint residual (share of peak torque), its interval (from 0) and
    coordinate, and the largest in the last interval (the one that ends at release)."""

    peak: float
    interval: int
    coordinate: str
    release_interval: float

    @classmethod
    def of(cls, residuals: np.ndarray, names) -> "CollocationError":
        """Of ``midpoint_residuals`` output of a motion that ends at release; ``names``: its columns."""
        size = np.abs(residuals)
        k, j = np.unravel_index(int(size.argmax()), size.shape)
        return cls(float(size[k, j]), int(k), names[j], float(size[-1].max()))


def record_error(node: ca.Function, record, names, coordinates=None) -> CollocationError:
    """The collocation error of a trajectory record (pitch_model core.trajectory; ends at release),
    ours or one read from OpenSim (its rear-foot force: contact ``rear_foot``, the last), over
    ``coordinates`` (default: all ``names``; a welded problem's free ones: welds carry the rest)."""
    residuals = midpoint_residuals(node, record.time, record.q, record.v, record.a, record.actuator_controls,
                                   record.excitations, record.activations, record.contact_forces[:, -1, :])
    columns = [list(names).index(c) for c in (coordinates or names)]
    return CollocationError.of(residuals[:, columns], [names[c] for c in columns])
