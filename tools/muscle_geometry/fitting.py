"""The fit of one muscle: the coordinates it crosses and how they group, the length polynomial
(degrees raised until the validation targets are met), and for muscles crossing the elbow the
line of action and the entry point."""
from __future__ import annotations

import math

import numpy as np

from .polynomials import eval_length, fit_length, group_exponents, lstsq_scaled, monomials, rms, total_exponents
from .reference_model import Reference
from .sampling import Samples

CROSS_TOL = 0.5e-3        # m: a muscle crosses a coordinate if |r| exceeds this somewhere
INTERACT_TOL = 1e-6       # m: r_i changing by more than this with q_j couples i and j
LOA_DEP_TOL = 0.05        # deg: the line of action depends on a coordinate above this
ENTRY_DEP_TOL = 1e-5      # m: the entry point depends on a coordinate above this
MAX_DEGREE = 10
MAX_MONOMIALS = 100


def crossed_coordinates(S: Samples, muscle):
    mx = np.abs(S.R[muscle]).max(axis=0)
    return [j for j in range(7) if mx[j] > CROSS_TOL], mx


def coordinate_groups(ref: Reference, muscle, coords, rng, lo, hi, n=40):
    """Connected components of 'r_i changes with q_j'."""
    a = ref.act[muscle]
    inter = np.zeros((7, 7), dtype=bool)
    for _ in range(n):
        x = lo + (hi - lo) * rng.random(7)
        ref.pose(x)
        r0 = ref.moment_arms()[a]
        for j in coords:
            y = x.copy()
            y[j] = lo[j] + (hi[j] - lo[j]) * rng.random()
            ref.pose(y)
            dr = np.abs(ref.moment_arms()[a] - r0)
            for i in coords:
                if i != j and dr[i] > INTERACT_TOL:
                    inter[i, j] = inter[j, i] = True
    groups, seen = [], set()
    for c in coords:
        if c in seen:
            continue
        comp, stack = [], [c]
        while stack:
            u = stack.pop()
            if u in seen:
                continue
            seen.add(u)
            comp.append(u)
            stack.extend(v for v in coords if inter[u, v] and v not in seen)
        groups.append(sorted(comp))
    return groups


def loa_coordinates(ref: Reference, muscle, coords, rng, lo, hi, n=30):
    """The coordinates the line of action or the entry point depends on."""
    dep = set()
    for _ in range(n):
        x = lo + (hi - lo) * rng.random(7)
        ref.pose(x)
        u0, p0 = ref.line_of_action(muscle)
        for j in range(7):
            y = x.copy()
            y[j] = lo[j] + (hi[j] - lo[j]) * rng.random()
            ref.pose(y)
            u, p = ref.line_of_action(muscle)
            if math.degrees(math.acos(min(1.0, float(u @ u0)))) > LOA_DEP_TOL or np.linalg.norm(p - p0) > ENTRY_DEP_TOL:
                dep.add(j)
    return sorted(dep)


def angle_errors_deg(U_fit, U_ref):
    Un = U_fit / np.linalg.norm(U_fit, axis=1, keepdims=True)
    return np.degrees(np.arccos(np.clip(np.sum(Un * U_ref, axis=1), -1, 1)))


def fit_muscle(muscle, S_train, S_val, coords, groups, select_mm, max_monomials):
    """Raise group degrees until, on the validation sample, L and every r_j have an RMS error
    below select_mm and a largest error below 3 select_mm (or the monomial cap is reached)."""
    Xt, Xv = S_train.X[:, coords], S_val.X[:, coords]
    local = [[coords.index(c) for c in g] for g in groups]
    degrees = [1] * len(groups)
    while True:
        E = group_exponents(len(coords), local, degrees)
        c = fit_length(Xt, S_train.L[muscle], S_train.R[muscle][:, coords], E)
        Lf, Rf = eval_length(Xv, E, c)
        eL = rms(Lf - S_val.L[muscle]) * 1000
        dR = np.abs(Rf - S_val.R[muscle][:, coords]) * 1000
        eR = np.sqrt(np.mean(np.square(dR), axis=0))
        mL = float(np.abs(Lf - S_val.L[muscle]).max()) * 1000
        ok_r = (eR < select_mm) & (dR.max(axis=0) < 3 * select_mm)
        if eL < select_mm and mL < 3 * select_mm and np.all(ok_r):
            return E, c, degrees
        # Raise the degree of the group holding the worst moment arm (or the largest group).
        score = np.where(ok_r, 0.0, eR / select_mm + dR.max(axis=0) / (3 * select_mm))
        # Candidate groups, worst first: those holding a failing moment arm, else the largest.
        order = sorted(range(len(local)), key=lambda k: -max(score[i] for i in local[k]))
        if not any(score[i] > 0 for i in range(len(coords))):
            order = sorted(range(len(local)), key=lambda k: -len(local[k]))
        order = [k for k in order if max(score[i] for i in local[k]) > 0] or order
        for g in order:
            trial = list(degrees)
            trial[g] += 1
            if trial[g] <= MAX_DEGREE and len(group_exponents(len(coords), local, trial)) <= max_monomials:
                break
        else:
            print(f"  {muscle}: monomial cap reached at degrees {degrees} "
                  f"(validation RMS: L {eL:.2f} mm, r {np.round(eR, 2)} mm)")
            return E, c, degrees
        degrees = trial


def fit_loa(muscle, S_train, S_val, lcoords, select_deg):
    Xt, Xv = S_train.X[:, lcoords], S_val.X[:, lcoords]
    Ut, Uv = S_train.U[muscle], S_val.U[muscle]
    for D in range(1, MAX_DEGREE + 1):
        E = total_exponents(len(lcoords), D)
        c = lstsq_scaled(monomials(Xt, E), Ut)
        err = angle_errors_deg(monomials(Xv, E) @ c, Uv)
        if rms(err) < select_deg and err.max() < 6 * select_deg:
            break
    return E, c, D


def fit_entry(muscle, S_train, S_val, lcoords, select_mm):
    """Entry point polynomial (3 components): lowest degree with validation RMS < select_mm
    and largest error < 4 select_mm."""
    Xt, Xv = S_train.X[:, lcoords], S_val.X[:, lcoords]
    Pt, Pv = S_train.P[muscle], S_val.P[muscle]
    for D in range(1, MAX_DEGREE + 1):
        E = total_exponents(len(lcoords), D)
        c = lstsq_scaled(monomials(Xt, E), Pt)
        err = np.linalg.norm(monomials(Xv, E) @ c - Pv, axis=1) * 1000
        if rms(err) < select_mm and err.max() < 4 * select_mm:
            break
    return E, c, D
