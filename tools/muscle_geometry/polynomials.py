"""Polynomials of the coordinates (rad): monomial bases by group and total degree, their values
and gradients, and the joint least-squares fit of a length and its moment arms (r = -dL/dq)."""
from __future__ import annotations

import itertools

import numpy as np

def group_exponents(n_coords, groups, degrees):
    """Exponent rows: the constant, then every monomial of total degree 1..D_g in each group."""
    rows = [tuple([0] * n_coords)]
    for g, D in zip(groups, degrees):
        for deg in range(1, D + 1):
            for combo in itertools.combinations_with_replacement(g, deg):
                e = [0] * n_coords
                for c in combo:
                    e[c] += 1
                rows.append(tuple(e))
    return np.array(rows, dtype=int)


def total_exponents(n_coords, D):
    return group_exponents(n_coords, [list(range(n_coords))], [D])


def monomials(X, E):
    """Values (N x K) of the monomials with exponents E (K x n) at X (N x n)."""
    return np.prod(X[:, None, :] ** E[None, :, :], axis=2)


def monomial_gradients(X, E):
    """d(monomial_k)/d(x_j): (N x K x n)."""
    N, n = X.shape
    G = np.zeros((N, E.shape[0], n))
    for j in range(n):
        Ej = E.copy()
        c = Ej[:, j].astype(float)
        Ej[:, j] = np.maximum(Ej[:, j] - 1, 0)
        G[:, :, j] = monomials(X, Ej) * c[None, :]
    return G


def lstsq_scaled(A, b):
    s = np.linalg.norm(A, axis=0)
    s[s == 0] = 1.0
    sol, *_ = np.linalg.lstsq(A / s, b, rcond=None)
    return (sol.T / s).T


def fit_length(X, L, R, E, w_moment=1.0):
    """Joint least squares on [L; r] with r = -dL/dx: coefficients (K,)."""
    N, n = X.shape
    P = monomials(X, E)
    G = monomial_gradients(X, E)
    A = np.concatenate([P] + [-w_moment * G[:, :, j] for j in range(n)], axis=0)
    b = np.concatenate([L] + [w_moment * R[:, j] for j in range(n)])
    return lstsq_scaled(A, b)


def eval_length(X, E, c):
    return monomials(X, E) @ c, -np.einsum("nkj,k->nj", monomial_gradients(X, E), c)


def rms(v):
    return float(np.sqrt(np.mean(np.square(v))))
