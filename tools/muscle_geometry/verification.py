"""--verify: a written file against the reference on a fresh sample, evaluated with plain numpy
from the file alone (not with the fit's code)."""
from __future__ import annotations

import pathlib
import time

import numpy as np

from .coordinates import APPENDIX_A_DEG, COORDINATE_MAP, IDX, MUSCLES, OURS, SHORT
from .polynomials import rms
from .reference_model import Reference
from .sampling import Samples, fit_box

VERIFY_SEED = 20251017    # the default fresh sample; must differ from the fit's seed
VERIFY_N = 1000           # samples per range box
VERIFY_TARGET_MM = 2.0    # RMS target for the length and each moment arm


def _poly_value(X, E, c):
    """sum_k c_k prod_j X_j ** E_kj at each row of X (N x n); c (K,) or (K, m)."""
    T = np.ones((X.shape[0], E.shape[0]))
    for j in range(E.shape[1]):
        T *= X[:, j:j + 1] ** E[None, :, j]
    return T @ c


def _poly_gradient(X, E, c):
    """d/dX_j of sum_k c_k prod_i X_i ** E_ki: (N x n), from the exponents (analytically)."""
    N, n = X.shape
    G = np.empty((N, n))
    for j in range(n):
        T = np.ones((N, E.shape[0]))
        for i in range(n):
            if i == j:
                T *= E[None, :, j] * X[:, i:i + 1] ** np.maximum(E[None, :, j] - 1, 0)
            else:
                T *= X[:, i:i + 1] ** E[None, :, i]
        G[:, j] = T @ c
    return G


def verify_file(path, ref: Reference, n=VERIFY_N, seed=VERIFY_SEED) -> int:
    """Evaluate the polynomials written in ``path`` (plain yaml + numpy) against the reference on
    a fresh sample: all 7 arm coordinates random in each muscle's fit_range (Appendix A's range
    for the coordinates it does not cross), ``n`` samples per range box. Prints the errors per
    muscle and ``VERIFY <k>/<muscles> passed``; returns 1 if a muscle's length or one of its
    moment arms (about the coordinates of its polynomial, or the others, where the file implies
    zero) has an RMS error of VERIFY_TARGET_MM or more, or its line of action is missing or
    superfluous, else 0."""
    import re

    import yaml

    t0 = time.time()
    text = pathlib.Path(path).read_text()
    doc = yaml.safe_load(text)
    fit_seed = re.search(r"Fit settings: seed (\d+)", text)
    if fit_seed and int(fit_seed.group(1)) == seed:
        raise SystemExit(f"--verify-seed {seed} is the fit's seed: choose another for a fresh sample")
    # The file's coordinate map and reference must be the ones this tool evaluates.
    for name in OURS:
        refj, sign, off, plus = COORDINATE_MAP[name]
        cm = doc["coordinate_map"][name]
        if (cm["reference"], cm["sign"], float(cm["offset"]), cm.get("plus", {})) != (refj, sign, off, plus):
            raise SystemExit(f"{path}: coordinate map of {name} differs from this tool's: {cm}")
    rm = doc["reference_model"]
    for key, have in ref.versions.items():
        if str(rm.get(key)) != have:
            print(f"NOTE: {path} was fitted against {key} {rm.get(key)}; the reference here is {have}")
    if set(doc["muscles"]) != set(MUSCLES):
        raise SystemExit(f"{path}: muscles {sorted(doc['muscles'])} differ from this tool's {sorted(MUSCLES)}")
    print(f"verifying {path} against the reference ({'with the repairs above' if ref.repairs else 'MyoArm as shipped'})")
    # Range boxes: Appendix A, with the file's fit_range for each muscle's own coordinates.
    boxes = {}
    for mu, entry in doc["muscles"].items():
        lo = np.radians([APPENDIX_A_DEG[k][0] for k in OURS])
        hi = np.radians([APPENDIX_A_DEG[k][1] for k in OURS])
        for name, (a, b) in entry["fit_range"].items():
            lo[IDX[name]], hi[IDX[name]] = float(a), float(b)
        tlo, thi = fit_box(mu)
        if np.abs(lo - tlo).max() > 1e-8 or np.abs(hi - thi).max() > 1e-8:
            print(f"NOTE: {mu}: the file's fit_range differs from this tool's")
        boxes.setdefault((tuple(np.round(lo, 9)), tuple(np.round(hi, 9))), []).append(mu)
    rng = np.random.default_rng(seed)
    samples = {}
    for (lo, hi), group in boxes.items():
        lo, hi = np.array(lo), np.array(hi)
        S = Samples(ref, lo + (hi - lo) * rng.random((n, 7)))
        for mu in group:
            samples[mu] = S
    print(f"sample: seed {seed}, {n} configurations per range box ({len(boxes)} boxes), all 7 arm coordinates random; "
          f"reference evaluated in {time.time() - t0:.1f} s")

    def cell(v):
        return f"{rms(v):5.2f}/{np.abs(v).max():5.2f}"

    hdr = (f"{'muscle':9s} {'n':>3s} {'L rms/max':>11s}  " + " ".join(f"{SHORT[k]:>13s}" for k in OURS)
           + f" {'others max':>10s}  {'LoA rms/max deg':>15s} {'entry rms/max mm':>16s}")
    print("\nerrors of the file against the reference (mm; deg): moment arms rms/max per coordinate")
    print(hdr)
    passed = 0
    for mu in MUSCLES:
        entry, S = doc["muscles"][mu], samples[mu]
        cols = [IDX[k] for k in entry["coordinates"]]
        E = np.array(entry["length"]["exponents"], dtype=int)
        c = np.array(entry["length"]["coefficients"], dtype=float)
        X = S.X[:, cols]
        eL = (_poly_value(X, E, c) - S.L[mu]) * 1000
        eR = (-_poly_gradient(X, E, c) - S.R[mu][:, cols]) * 1000
        others = [j for j in range(7) if j not in cols]
        eO = S.R[mu][:, others] * 1000            # the file implies zero moment arm about these
        worst = max([rms(eL)] + [rms(eR[:, k]) for k in range(len(cols))] + [rms(eO[:, k]) for k in range(len(others))])
        ok = worst < VERIFY_TARGET_MM
        cells = [cell(eR[:, cols.index(j)]).rjust(13) if j in cols else f"{'-':>13s}" for j in range(7)]
        has_loa = not np.isnan(S.U[mu][0, 0])
        loa = entry["line_of_action"]
        if (loa is None) != (not has_loa) or (entry["entry_point"] is None) != (not has_loa):
            ok = False
            tail = f"{'LINE OF ACTION ' + ('MISSING' if has_loa else 'SUPERFLUOUS'):>33s}"
        elif loa is None:
            tail = f"{'-':>15s} {'-':>16s}"
        else:
            U = _poly_value(S.X[:, [IDX[k] for k in loa["coordinates"]]], np.array(loa["exponents"], dtype=int),
                            np.array(loa["coefficients"], dtype=float))
            U /= np.linalg.norm(U, axis=1, keepdims=True)
            ang = np.degrees(np.arccos(np.clip(np.sum(U * S.U[mu], axis=1), -1.0, 1.0)))
            ep = entry["entry_point"]
            P = _poly_value(S.X[:, [IDX[k] for k in ep["coordinates"]]], np.array(ep["exponents"], dtype=int),
                            np.array(ep["coefficients"], dtype=float))
            dP = np.linalg.norm(P - S.P[mu], axis=1) * 1000
            tail = f"{rms(ang):7.2f}/{ang.max():7.2f} {rms(dP):8.3f}/{dP.max():7.3f}"
        passed += ok
        omax = f"{np.abs(eO).max():10.3f}" if others else f"{'-':>10s}"
        print(f"{mu:9s} {len(c):3d} {cell(eL):>11s}  " + " ".join(cells) + f" {omax}  {tail}" + ("" if ok else "   <-- FAIL"))
    print(f"\ntarget: RMS < {VERIFY_TARGET_MM} mm for the length and every moment arm; done in {time.time() - t0:.1f} s")
    print(f"VERIFY {passed}/{len(MUSCLES)} passed")
    return 0 if passed == len(MUSCLES) else 1
