"""C2 interpolation of sampled curves: piecewise quintic Hermite through the knots (numpy only).

Knot velocities are the shape-preserving (PCHIP, Fritsch-Butland) slopes, so that a knot that is an
extremum stays one and monotone stretches do not overshoot; knot accelerations are the minmod of the
two one-sided cubic curvatures, and zero at both ends. Values, first and second derivatives are
continuous.
"""
from __future__ import annotations

import numpy as np

# Quintic Hermite basis on s in [0, 1] as polynomial coefficients (rows: y0, h v0, h^2 a0, y1,
# h v1, h^2 a1; columns: s^0 .. s^5).
_QUINTIC = np.array([
    [1, 0, 0, -10, 15, -6],
    [0, 1, 0, -6, 8, -3],
    [0, 0, 0.5, -1.5, 1.5, -0.5],
    [0, 0, 0, 10, -15, 6],
    [0, 0, 0, -4, 7, -3],
    [0, 0, 0, 0.5, -1, 0.5],
], dtype=float)


def _pchip_slopes(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Shape-preserving knot slopes ``[n, k]`` (Fritsch-Butland weighted harmonic means inside,
    the three-point one-sided estimate limited as in Fritsch-Carlson at the ends)."""
    h = np.diff(t)
    delta = np.diff(y, axis=0) / h[:, None]
    n = len(t)
    d = np.zeros_like(y)
    if n == 2:
        d[:] = delta[0]
        return d
    w1 = (2 * h[1:] + h[:-1])[:, None]
    w2 = (h[1:] + 2 * h[:-1])[:, None]
    d0, d1 = delta[:-1], delta[1:]
    same = (np.sign(d0) * np.sign(d1)) > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        harmonic = (w1 + w2) / (w1 / d0 + w2 / d1)
    d[1:-1] = np.where(same, harmonic, 0.0)

    def edge(h0, h1, m0, m1):
        e = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
        e = np.where(np.sign(e) != np.sign(m0), 0.0, e)
        return np.where((np.sign(m0) != np.sign(m1)) & (np.abs(e) > 3 * np.abs(m0)), 3 * m0, e)

    d[0] = edge(h[0], h[1], delta[0], delta[1])
    d[-1] = edge(h[-1], h[-2], delta[-1], delta[-2])
    return d


def _knot_accelerations(t: np.ndarray, y: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Knot accelerations: zero at the ends; inside, the minmod of the two adjacent cubic-Hermite
    curvatures (the smaller one if they agree in sign, else zero), so that a short, strongly
    curved interval does not impose its curvature on a long neighbour and each interval stays
    close to its own shape-preserving cubic."""
    h = np.diff(t)[:, None]
    delta = np.diff(y, axis=0) / h
    start = (6 * delta - 4 * d[:-1] - 2 * d[1:]) / h  # y'' at each interval's start
    end = (-6 * delta + 2 * d[:-1] + 4 * d[1:]) / h   # y'' at each interval's end
    left, right = end[:-1], start[1:]
    a = np.zeros_like(y)
    a[1:-1] = np.where(left * right > 0.0, np.sign(left) * np.minimum(np.abs(left), np.abs(right)), 0.0)
    return a


class QuinticHermite:
    """The C2 interpolant of knots ``t`` (``[n]``, strictly increasing, n >= 2) and values ``y``
    (``[n, k]``); callers validate the knots."""

    def __init__(self, t: np.ndarray, y: np.ndarray):
        d = _pchip_slopes(t, y)
        a = _knot_accelerations(t, y, d)
        h = np.diff(t)[:, None]
        # Per-interval polynomial coefficients in s = (t - t_i) / h_i: [n - 1, 6, k].
        data = np.stack([y[:-1], h * d[:-1], h**2 * a[:-1], y[1:], h * d[1:], h**2 * a[1:]], axis=1)
        self.coefficients = np.einsum("jp,ijk->ipk", _QUINTIC, data)
        self.coefficients.setflags(write=False)
        self.t = t

    def __call__(self, ts: np.ndarray):
        """``(y, dy/dt, d2y/dt2)``, each ``[len(ts), k]``, at times ``ts`` (``[m]``, clipped to
        the knots' span)."""
        t = self.t
        ts = np.clip(ts, t[0], t[-1])
        i = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, t.size - 2)
        h = (t[i + 1] - t[i])[:, None]
        s = ((ts - t[i]) / h[:, 0])[:, None]
        c = self.coefficients[i]  # [m, 6, k]
        powers = np.stack([np.ones_like(s), s, s**2, s**3, s**4, s**5], axis=1)  # [m, 6, 1]
        dpowers = np.stack([np.zeros_like(s), np.ones_like(s), 2 * s, 3 * s**2, 4 * s**3, 5 * s**4], axis=1)
        ddpowers = np.stack([np.zeros_like(s), np.zeros_like(s), 2 * np.ones_like(s), 6 * s, 12 * s**2, 20 * s**3], axis=1)
        y = np.sum(c * powers, axis=1)
        dy = np.sum(c * dpowers, axis=1) / h
        ddy = np.sum(c * ddpowers, axis=1) / h**2
        return y, dy, ddy
