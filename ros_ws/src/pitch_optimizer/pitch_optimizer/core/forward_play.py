"""A solution played forward: does the optimum make the motion it claims?

Its controls, excitations' activations and rear-foot force, linear between mesh points as the
transcription reads them, drive the model's continuous dynamics from one mesh point on: the
accelerations that make the node function's dynamics residual zero, integrated by fourth-order
Runge-Kutta. The lead-foot contacts follow the played motion. A trapezoidal optimum can satisfy
the dynamics at its mesh points and not between them (core.collocation_error); played forward,
such a motion goes elsewhere. Open loop, any motion drifts in time: compare over a few intervals.
"""
from __future__ import annotations

import types

import casadi as ca
import numpy as np

from pitch_model.core.dynamics import forward_kinematics


def residual_in_acceleration(node: ca.Function) -> ca.Function:
    """``(q, v, u, e, act, lam) -> (d dyn / d a, dyn at a = 0)``: the dynamics residual of ``node``
    (core.node_model.node_function) is affine in the accelerations."""
    names = ("q", "v", "a", "u", "e", "act", "lam")
    symbols = {n: ca.SX.sym(n, node.size1_in(n)) for n in names}
    dyn = node(**symbols)["dyn"]
    inputs = [symbols[n] for n in names if n != "a"]
    return ca.Function("dyn_in_a", inputs, [ca.jacobian(dyn, symbols["a"]),
                                            ca.substitute(dyn, symbols["a"], ca.DM.zeros(symbols["a"].shape))])


def played_forward(model, node: ca.Function, record, start: int = 0, free=None, steps: int = 100):
    """(q [points, nq] rad or m, ball speed [points] m/s) at the record's mesh times from point
    ``start`` to its end, played from the record's state there. ``free``: the coordinates that
    move (default: all; the rest are welded at their pose); ``steps``: Runge-Kutta steps per
    interval. ``record``: a trajectory record (pitch_model core.trajectory) or anything with its
    time, q, v, actuator_controls, excitations, activations and contact_forces."""
    rows = np.array([model.names.index(n) for n in (free or model.names)])
    affine = residual_in_acceleration(node)
    t = record.time
    signals = np.concatenate([record.actuator_controls, record.excitations, record.activations,
                              record.contact_forces[:, -1, :]], axis=1)
    cuts = np.cumsum([record.actuator_controls.shape[1], record.excitations.shape[1], record.activations.shape[1]])
    held = record.q[start].copy()

    def state(y):
        q, v = held.copy(), np.zeros(model.nq)
        q[rows], v[rows] = y[:len(rows)], y[len(rows):]
        return q, v

    def rate(time, y):
        q, v = state(y)
        u, e, act, lam = np.split(np.array([np.interp(time, t, s) for s in signals.T]), cuts)
        jac, at_zero = (np.array(x) for x in affine(q, v, u, e, act, lam))
        acc = np.linalg.solve(jac[np.ix_(rows, rows)], -at_zero[rows, 0])
        return np.concatenate([y[len(rows):], acc])

    y = np.concatenate([record.q[start, rows], record.v[start, rows]])
    states = [state(y)]
    for k in range(start, len(t) - 1):
        dt, time = (t[k + 1] - t[k]) / steps, t[k]
        for _ in range(steps):
            k1 = rate(time, y)
            k2 = rate(time + dt / 2, y + dt / 2 * k1)
            k3 = rate(time + dt / 2, y + dt / 2 * k2)
            k4 = rate(time + dt, y + dt * k3)
            y, time = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), time + dt
        states.append(state(y))
    q, v = (np.array(x) for x in zip(*states))
    _, _, ball = forward_kinematics(model, model.create_data(), q, ["ball"], v)
    return q, np.linalg.norm(ball[:, 0], axis=1)


def played_release_speed(model, node: ca.Function, solution: dict, free=None) -> float:
    """m/s: the ball speed at release of a ``Transcription.unpack`` result cut at release, its
    last interval played forward from the point before (``free``: as :func:`played_forward`);
    inf where the played motion diverges (no motion of the model either)."""
    record = types.SimpleNamespace(time=solution["time"], q=solution["q"], v=solution["v"],
                                   actuator_controls=solution["u"], excitations=solution["e"],
                                   activations=solution["act"], contact_forces=solution["lam"][:, None, :])
    try:
        with np.errstate(all="ignore"):
            speed = float(played_forward(model, node, record, start=len(record.time) - 2, free=free)[1][-1])
    except np.linalg.LinAlgError:
        return float("inf")
    return speed if np.isfinite(speed) else float("inf")
