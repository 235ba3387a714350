"""Exact first and second derivatives of a transcription's NLP, assembled from one mesh point.

The NLP (core.transcription) is f(x), g(x) = O(x, Y) with Y = [y(z_0) ... y(z_{M-1})]: the
node function's stacked outputs y at every mesh point, whose inputs z_k = (D x)_k are a scaled
selection of x, and an outer function O that is cheap (the defects, the quadrature, the release
conditions). By the chain rule, with the Lagrangian L = sigma f + lambda^T g,

    dg/dx    = O_x + O_Y J D,                           J = blockdiag_k dy/dz (z_k)
    d2L/dx2  = L_xx + L_xY J D + (L_xY J D)^T + (J D)^T L_YY (J D) + D^T blockdiag_k H_k D,
               H_k = d2/dz2 (mu_k^T y(z_k)),  mu_k = dL/dY_k,

so the node function is differentiated once, for one point (its Jacobian and the Hessian of
mu^T y, mapped over the mesh), and the outer function on its own: the same derivatives CasADi
would generate from the expanded NLP (tests/test_derivatives.py compares them), built and held
at a fraction of the expanded NLP's time and memory (docs/decisions.md).
"""
from __future__ import annotations

import pathlib

import casadi as ca
import numpy as np

from .cases import load_cases
from .compiled import compiled, missing
from .node_model import node_function, stacked_outputs
from .problem import formulation_outputs


def point_functions(node_outputs: ca.Function) -> list[ca.Function]:
    """One mesh point's y(z), dy/dz, d2(mu^T y)/dz2 and (dy/dz)^T mu, with z the node's inputs
    stacked (``node_outputs``: core.node_model.stacked_outputs; SX)."""
    z = ca.SX.sym("z", sum(node_outputs.size1_in(i) for i in range(node_outputs.n_in())))
    parts, row = [], 0
    for i in range(node_outputs.n_in()):
        parts.append(z[row:row + node_outputs.size1_in(i)])
        row += node_outputs.size1_in(i)
    y = node_outputs(*parts)
    mu = ca.SX.sym("mu", y.shape[0])
    return [ca.Function("point_y", [z], [y]), ca.Function("point_jac", [z], [ca.jacobian(y, z)]),
            ca.Function("point_hess", [z, mu], [ca.hessian(ca.dot(mu, y), z)[0]]),
            ca.Function("point_vjp", [z, mu], [ca.jtimes(y, z, mu, True)])]


def uncompiled(model, muscles, directory: pathlib.Path, outputs=None) -> list[str]:
    """The point functions of ``model`` and ``muscles`` stacking the node ``outputs`` (names; None:
    those of the default formulation) that are not compiled in ``directory`` yet."""
    if outputs is None:
        cases = load_cases()
        outputs = formulation_outputs(cases["formulations"][cases["defaults"]["formulation"]])
    node = node_function(model, muscles)
    return missing(point_functions(stacked_outputs(node, [n for n in node.name_out() if n in outputs])), directory)


def _blockdiag(mapped: ca.MX, block: ca.Sparsity, count: int) -> ca.MX:
    """``count`` blocks side by side (a map's output, rows x cols*count) as a block diagonal."""
    return ca.MX(ca.diagcat(*[block] * count), mapped.nz[:])


class NlpDerivatives:
    """``grad_f``, ``jac_g`` and ``hess_lag`` of ``tr.nlp`` as nlpsol expects them (IPOPT's
    options of those names): (x, p) -> (f, grad f), (x, p) -> (g, dg/dx) and
    (x, p, lam_f, lam_g) -> the upper triangle of the Lagrangian's Hessian; and
    ``lagrangian_gradient`` (x, p, lam_g) -> grad (f + lam_g^T g), for progress reports."""

    def __init__(self, tr, compile_directory: pathlib.Path | None = None):
        """``compile_directory``: compile the point functions there (core.compiled), else
        CasADi's virtual machine evaluates them."""
        x, p, M = tr.x, tr.p, tr.M
        nx, ny = x.shape[0], tr.node_outputs.size1_out(0)
        selection = ca.Function("selection", [x], [ca.jacobian(ca.vec(tr.node_inputs), x)])
        D = ca.DM(selection(np.zeros(nx)))                # constant: z = D x
        nz = D.shape[0] // M
        point_y, point_jac, point_hess, point_vjp = point_functions(tr.node_outputs)
        if compile_directory is not None:
            point_y, point_jac, point_hess, point_vjp = compiled([point_y, point_jac, point_hess, point_vjp],
                                                                  compile_directory)

        # The outer function and its derivatives in x and Y (SX: it is cheap to expand).
        xs, ps, Ys = ca.SX.sym("x", nx), ca.SX.sym("p", p.shape[0]), ca.SX.sym("Y", ny, M)
        lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", tr.outer.size1_out(1))
        f, g = tr.outer.expand()(xs, ps, Ys)
        yv = ca.vec(Ys)
        L = lam_f * f + ca.dot(lam_g, g)
        hess_outer = ca.hessian(L, ca.vertcat(xs, yv))[0]
        outer_f = ca.Function("outer_f", [xs, ps, Ys, lam_f, lam_g], [f, ca.gradient(L, xs), ca.gradient(L, yv)])
        outer_g = ca.Function("outer_g", [xs, ps, Ys], [g, ca.jacobian(g, xs), ca.jacobian(g, yv)])
        outer_l = ca.Function("outer_l", [xs, ps, Ys, lam_f, lam_g],
                              [hess_outer[:nx, :nx], hess_outer[:nx, nx:], hess_outer[nx:, nx:], ca.gradient(L, yv)])

        # Assembled over the mesh (MX: mapped point functions, sparse products).
        xm, pm = ca.MX.sym("x", nx), ca.MX.sym("p", p.shape[0])
        lfm, lgm = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", lam_g.shape[0])
        Z = ca.reshape(ca.mtimes(D, xm), nz, M)
        Y = point_y.map(M)(Z)
        JD = ca.mtimes(_blockdiag(point_jac.map(M)(Z), point_jac.sparsity_out(0), M), D)

        def lagrangian_gradient(lf, lg):
            value, L_x, L_Y = outer_f(xm, pm, Y, lf, lg)
            return value, L_x + ca.mtimes(D.T, ca.vec(point_vjp.map(M)(Z, ca.reshape(L_Y, ny, M))))

        g_val, g_x, g_Y = outer_g(xm, pm, Y)
        L_xx, L_xY, L_YY, L_Y = outer_l(xm, pm, Y, lfm, lgm)
        Hb = _blockdiag(point_hess.map(M)(Z, ca.reshape(L_Y, ny, M)), point_hess.sparsity_out(0), M)
        cross = ca.mtimes(L_xY, JD)
        hessian = L_xx + cross + cross.T + ca.mtimes([JD.T, L_YY, JD]) + ca.mtimes([D.T, Hb, D])
        self.grad_f = ca.Function("nlp_grad_f", [xm, pm], [*lagrangian_gradient(1.0, 0.0)], ["x", "p"], ["f", "grad_f_x"])
        self.lagrangian_gradient = ca.Function("lagrangian_gradient", [xm, pm, lgm], [lagrangian_gradient(1.0, lgm)[1]],
                                               ["x", "p", "lam_g"], ["grad_l_x"])
        self.jac_g = ca.Function("nlp_jac_g", [xm, pm], [g_val, g_x + ca.mtimes(g_Y, JD)], ["x", "p"], ["g", "jac_g_x"])
        self.hess_lag = ca.Function("nlp_hess_l", [xm, pm, lfm, lgm], [ca.triu(hessian)],
                                    ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])

    def options(self) -> dict:
        """nlpsol options that make IPOPT use these derivatives."""
        return {"grad_f": self.grad_f, "jac_g": self.jac_g, "hess_lag": self.hess_lag}
