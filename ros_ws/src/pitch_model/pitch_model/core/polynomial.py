"""Multivariate polynomials of joint angles, for musculotendon geometry.

A polynomial is ``sum_k c_k prod_j x_j ** e_kj`` with integer exponents ``e`` (rows = monomials,
columns = variables) and coefficients ``c`` (a scalar or a vector per monomial), written as a
CasADi expression of the variables; its derivatives (moment arms, -dL/dq) are CasADi's exact
ones, and numeric values come from evaluating it (pitch_model.core.muscles).
"""
from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np


@dataclasses.dataclass(frozen=True)
class Polynomial:
    exponents: np.ndarray      # [n_terms, n_vars], int
    coefficients: np.ndarray   # [n_terms] or [n_terms, n_out]

    @classmethod
    def from_dict(cls, data: dict) -> "Polynomial":
        exponents = np.asarray(data["exponents"], dtype=int)
        coefficients = np.asarray(data["coefficients"], dtype=float)
        if exponents.ndim != 2 or exponents.shape[0] != coefficients.shape[0]:
            raise ValueError("polynomial exponents and coefficients disagree in their number of terms")
        return cls(exponents, coefficients)

    def symbolic(self, x):
        """The polynomial of the CasADi symbols ``x`` (a list, one per variable)."""
        powers = [[1.0] for _ in x]
        for j, xj in enumerate(x):
            for _ in range(int(self.exponents[:, j].max(initial=0))):
                powers[j].append(powers[j][-1] * xj)
        terms = []
        for row in self.exponents:
            term = 1.0
            for j, e in enumerate(row):
                if e:
                    term = term * powers[j][e]
            terms.append(term)
        monomials = ca.vertcat(*terms)
        return ca.mtimes(ca.DM(np.atleast_2d(self.coefficients.T)), monomials)
