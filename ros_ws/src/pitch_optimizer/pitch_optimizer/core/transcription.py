"""Direct collocation of the pitching optimal control problem (trapezoidal rule).

Why trapezoidal: the implicit dynamics residual is enforced at every mesh point and the
quadrature of the effort integrand uses the same points, so one mapped node function serves
the whole NLP (and its derivatives, core.derivatives); Hermite-Simpson would double the
evaluations per interval for a smoothness the piecewise-linear controls of the paper (Section
2.2) do not have.

Mesh over normalized time [0, 1] with the duration tf a variable (free final time). Variables
per mesh point: q, v, a (accelerations: implicit dynamics), u (actuator controls), e
(excitations), act (activations), lam (rear-foot constraint force); all scaled to order one.
The rear foot is held at position, velocity and acceleration level at every point (no drift,
and no spurious alternating accelerations balanced by the constraint force, which the
trapezoidal rule would otherwise allow); the levels together over-determine the trapezoidal
defects, so the position defects carry Posa et al.'s velocity correction J(q_{k+1})^T gamma_k
(Posa, Kuindersma, Tedrake 2016, ICRA; as Moco does), which vanishes at a consistent solution.
Units SI.
"""
from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet

from .cache import digest
from .node_model import USED_OUTPUTS, node_function, stacked_outputs, unstack

# Variable blocks: name -> (rows, scale). Physical value = scale * NLP variable.
BLOCKS = (("q", 34, 1.0), ("v", 34, 10.0), ("a", 34, 100.0), ("u", 34, 1.0), ("e", 15, 1.0), ("act", 15, 1.0),
          ("lam", 3, 1000.0), ("gamma", 3, 0.01))
# Parameters of the predictive NLP (its vector p): a built solver serves every value of them.
PARAMETERS = ("target_ball_speed", "w1_ball_speed", "w2_foot_speed", "w3_valgus", "valgus_reference")


@dataclasses.dataclass(frozen=True)
class Weights:
    """Effort weights C_i per actuator (34) and per muscle excitation (15)."""

    actuators: np.ndarray
    muscles: np.ndarray


@dataclasses.dataclass(frozen=True)
class Goal:
    """What the solve asks for: predictive (Eq. 1 or 3) or tracking (step 1)."""

    kind: str                                  # "predictive" or "tracking"
    target_ball_speed: float = 0.0             # m/s
    w1_ball_speed: float = 15.0
    w2_foot_speed: float = 5.0
    w3_valgus: float = 0.0
    valgus_reference: float = 1.0              # N m, M_ref of Eq. (3)
    valgus_smoothing: float = 1.0              # N m
    foot_speed_reference: float = 1.0          # m/s
    ball_speed_tolerance: float = 1e-4         # m/s
    foot_speed_tolerance: float = 1e-4         # m/s
    duration_bounds: tuple[float, float] = (0.4, 1.0)
    release_cone: float = np.radians(10.0)     # rad, half-angle about +X (home plate) of the release velocity
    release_lead_foot_load: float = 0.0        # N, least vertical lead-foot ground reaction at release (planted)
    support_points: int = 0                    # the last mesh points where the feet carry support_load (0: none)
    support_load: float = 0.0                  # N, least vertical ground reaction of both feet together there
    elbow_speed_limit: float = np.radians(3000.0)   # rad/s
    reference_time: np.ndarray | None = None   # tracking: s, and q at those times [n, 34]
    reference_q: np.ndarray | None = None


class Transcription:
    """The NLP of one goal on a mesh of ``n_intervals``; pack/unpack between arrays and x.

    A predictive goal's target speed, W1-W3 and M_ref are the NLP's parameters ``p``
    (``parameter_values``), not constants: transcriptions of one model with the same
    ``signature`` (mesh, effort weights, everything else of the goal, and whether it has the
    valgus term) share one NLP, hence one built solver."""

    def __init__(self, model: PitcherModel, muscles: MuscleSet, weights: Weights, goal: Goal, n_intervals: int,
                 finite_differences: bool = False):
        self.model, self.muscles, self.goal = model, muscles, goal
        self.N = n_intervals
        M = n_intervals + 1
        self.M = M
        self.finite_differences = finite_differences
        self.node = node_function(model, muscles, finite_differences)
        # Decision vector: tf, then each block as a (rows x M) matrix, column-major.
        self.x = ca.MX.sym("x", 1 + sum(rows for _, rows, _ in BLOCKS) * M)
        offset = 1
        self.slices = {}
        mats = {}
        for name, rows, scale in BLOCKS:
            self.slices[name] = (offset, rows)
            mats[name] = scale * ca.reshape(self.x[offset:offset + rows * M], rows, M)
            offset += rows * M
        predictive = goal.kind == "predictive"
        self.p = ca.MX.sym("p", len(PARAMETERS) if predictive else 0)
        self.parameter_values = np.array([getattr(goal, n) for n in PARAMETERS] if predictive else [], float)
        self.signature = self._signature(weights)
        tf = self.x[0]
        h = tf / n_intervals
        inputs = [mats[name] for name in self.node.name_in()]
        self.node_inputs = ca.vertcat(*inputs)   # z_k in column k: each node's inputs, linear in x
        # The NLP below is written on symbols Y of the node outputs it uses (node_outputs, one
        # column per mesh point), then composed with the mapped node function: the same
        # expressions serve the NLP and its structured derivatives (core.derivatives).
        self.node_outputs = stacked_outputs(self.node, USED_OUTPUTS, black_box=finite_differences)
        Y = ca.MX.sym("Y", self.node_outputs.size1_out(0), M)
        used = dict(zip(USED_OUTPUTS, unstack(self.node, USED_OUTPUTS, Y)))
        dyn, rate, rear_pos, rear_vel, ball_vel, foot_vel, valgus = (used[n] for n in USED_OUTPUTS[:7])
        effort = ca.mtimes(ca.DM(weights.actuators).T, mats["u"] ** 2) + ca.mtimes(ca.DM(weights.muscles).T, mats["e"] ** 2)
        jac_t, rear_acc = used["rear_jac_t"], used["rear_acc"]  # 34 x 3M, 3 x M
        contact = used["contact"][:, -2:]   # lead heel and toe forces at release, 3 x 2

        def trapz(row):
            return h * (ca.sum2(row) - 0.5 * (row[:, 0] + row[:, -1]))

        g, lbg, ubg = [], [], []

        def add(expr, lower=0.0, upper=0.0):
            g.append(ca.vec(expr))
            n = g[-1].shape[0]
            lbg.append(np.full(n, lower))
            ubg.append(np.full(n, upper))

        add(dyn)
        add(rear_pos * 10.0)
        add(rear_vel)
        add(rear_acc / 10.0)
        correction = ca.horzcat(*[jac_t[:, 3 * (k + 1):3 * (k + 2)] @ mats["gamma"][:, k] for k in range(n_intervals)])
        for name, rate_of, scale in (("q", mats["v"], 1.0), ("v", mats["a"], 10.0), ("act", rate, 1.0)):
            X = mats[name]
            defect = X[:, 1:] - X[:, :-1] - 0.5 * h * (rate_of[:, 1:] + rate_of[:, :-1])
            add((defect - correction if name == "q" else defect) / scale)
        cost = trapz(effort)
        if predictive:
            ball_speed = ca.sqrt(ca.sumsqr(ball_vel[:, -1]) + 1e-12)
            foot_speed = ca.sqrt(ca.sumsqr(foot_vel[:, -1]) + 1e-12)
            target, w1, w2, w3, valgus_reference = ca.vertsplit(self.p)
            add(ball_speed - target, -goal.ball_speed_tolerance, goal.ball_speed_tolerance)
            add(ball_vel[0, -1] - np.cos(goal.release_cone) * ball_speed, 0.0, np.inf)   # toward home plate
            add(ca.sum2(contact[2, :]), goal.release_lead_foot_load, np.inf)             # lead foot planted
            add(foot_vel[:, -1], -goal.foot_speed_tolerance, goal.foot_speed_tolerance)
            if goal.support_points:   # beyond the paper: the feet hold the body up at the end
                feet = used["contact"][2, 0::2] + used["contact"][2, 1::2] + mats["lam"][2, :]   # 1 x M, N
                add(feet[:, M - goal.support_points:] / model.body_weight, goal.support_load / model.body_weight, np.inf)
            cost += w1 * ((ball_speed - target) / target) ** 2
            cost += w2 * (foot_speed / goal.foot_speed_reference) ** 2
            if goal.w3_valgus:
                s = goal.valgus_smoothing
                positive = 0.5 * (valgus + ca.sqrt(valgus ** 2 + s ** 2))
                cost += w3 / tf * trapz((positive / valgus_reference) ** 2)
            tf_bounds = goal.duration_bounds
        else:
            ref_q = self._reference_on_mesh(goal)
            err = mats["q"] - ca.DM(ref_q.T)
            cost += trapz(ca.sum1(err ** 2)) / tf
            tf_bounds = (float(goal.reference_time[-1]),) * 2
        self.outer = ca.Function("outer", [self.x, self.p, Y], [cost, ca.vertcat(*g)], ["x", "p", "Y"], ["f", "g"])
        f, g_all = self.outer(self.x, self.p, self.node_outputs.map(M)(*inputs))
        self.nlp = {"x": self.x, "p": self.p, "f": f, "g": g_all}
        self.lbg, self.ubg = np.concatenate(lbg), np.concatenate(ubg)
        self.lbx, self.ubx = self._bounds(tf_bounds)
        out = self.node.map(M)(*inputs)
        self.outputs = ca.Function("outputs", [self.x, self.p], [tf, *[mats[n] for n, _, _ in BLOCKS], *out, f])

    def _signature(self, weights: Weights) -> str:
        """Digest of everything the NLP's expressions hold as constants (not its parameters,
        not its bounds): a built solver of one transcription serves another of equal signature."""
        goal = self.goal
        parts = [self.N, self.finite_differences, weights.actuators, weights.muscles, goal.kind == "predictive"]
        if goal.kind == "predictive":
            parts += [goal.w3_valgus > 0, goal.valgus_smoothing, goal.foot_speed_reference, goal.release_cone,
                      goal.support_points]
        else:
            parts += [goal.reference_time, goal.reference_q]
        return digest(*parts)

    def _reference_on_mesh(self, goal: Goal) -> np.ndarray:
        t = np.linspace(0.0, goal.reference_time[-1], self.M)
        return np.stack([np.interp(t, goal.reference_time, goal.reference_q[:, j]) for j in range(34)], axis=1)

    def _bounds(self, tf_bounds):
        m, M = self.model, self.M
        lower = {"q": np.tile(m.lower[:, None], M), "v": np.full((34, M), -np.inf), "a": np.full((34, M), -np.inf),
                 "u": np.full((34, M), -1.0), "e": np.zeros((15, M)), "act": np.zeros((15, M)), "lam": np.full((3, M), -np.inf),
                 "gamma": np.full((3, M), -np.inf)}
        upper = {"q": np.tile(m.upper[:, None], M), "v": np.full((34, M), np.inf), "a": np.full((34, M), np.inf),
                 "u": np.ones((34, M)), "e": np.ones((15, M)), "act": np.ones((15, M)), "lam": np.full((3, M), np.inf),
                 "gamma": np.full((3, M), np.inf)}
        lower["lam"][2] = 0.0   # the ground pushes the rear foot up, never pulls it down
        lower["gamma"][:, -1] = upper["gamma"][:, -1] = 0.0  # one correction per interval: the last column is unused
        elbow = m.names.index("elbow_flexion_r")
        lower["v"][elbow], upper["v"][elbow] = -self.goal.elbow_speed_limit, self.goal.elbow_speed_limit
        lower["q"][:, 0] = upper["q"][:, 0] = m.initial_pose     # peak lead-knee height
        lower["v"][:, 0] = upper["v"][:, 0] = 0.0
        return self.pack(tf_bounds[0], lower), self.pack(tf_bounds[1], upper)

    def static_guess(self, tf: float) -> np.ndarray:
        """The pitcher held still at the initial pose for ``tf`` s (see :meth:`motion_guess`)."""
        q = np.tile(self.model.initial_pose, (self.M, 1))
        zero = np.zeros_like(q)
        return self.motion_guess(tf, q, zero, zero)

    def motion_guess(self, tf: float, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """A guess that follows a motion given at the mesh points ([M, 34] each): per point, the
        rear-foot force and actuator controls of the inverse dynamics (least squares in
        peak-torque units, controls clipped to [-1, 1]), muscles passive, lead foot unloaded."""
        from pitch_model.core.dynamics import inverse_dynamics

        m, M = self.model, self.M
        data = m.create_data()
        passive = self.muscles.generalized_forces(q, self.muscles.rigid_tendon_forces(np.zeros((M, 15)), q, v))
        tau = inverse_dynamics(m, data, q, v, a)[0] - passive
        W = 1.0 / m.peak_torques
        lam, u = np.empty((M, 3)), np.empty((M, 34))
        for i in range(M):
            unit = np.eye(3)[:, None, None, :]
            J = np.stack([inverse_dynamics(m, data, q[i:i + 1], v[i:i + 1], a[i:i + 1], ["rear_foot"], unit[k])[0][0]
                          for k in range(3)], axis=1) - (tau[i] + passive[i])[:, None]
            lam[i] = np.linalg.lstsq(W[:, None] * J, -W * tau[i], rcond=None)[0]
            u[i] = np.clip((tau[i] + J @ lam[i]) * W, -1.0, 1.0)
        values = {"q": q.T, "v": v.T, "a": a.T, "u": u.T, "e": np.zeros((15, M)), "act": np.zeros((15, M)),
                  "lam": lam.T, "gamma": np.zeros((3, M))}
        return self.pack(tf, values)

    def pack(self, tf: float, values: dict) -> np.ndarray:
        """NLP vector from the duration and physical ``values`` ({block: [rows, M]})."""
        x = np.empty(self.x.shape[0])
        x[0] = tf
        for name, rows, scale in BLOCKS:
            start, _ = self.slices[name]
            x[start:start + rows * self.M] = (np.asarray(values[name], float) / scale).ravel(order="F")
        return x

    def unpack(self, x: np.ndarray) -> dict:
        """Physical arrays of an NLP vector: tf, blocks as [M, rows], node outputs, cost."""
        out = self.outputs(x, self.parameter_values)
        names = ["tf", *[n for n, _, _ in BLOCKS], *self.node.name_out(), "objective"]
        result = {}
        for name, value in zip(names, out):
            arr = np.array(value)
            result[name] = arr.item() if name in ("tf", "objective") else arr.T
        result["time"] = np.linspace(0.0, result["tf"], self.M)
        return result
