"""The command line of tools/fit_muscle_geometry.py: fit (default), --check or --verify."""
from __future__ import annotations

import argparse
import time

import numpy as np

from . import __doc__ as PACKAGE_DOC
from .checks import JUMP_TOL, check_mapping, continuity_scan
from .coordinates import COORDINATE_MAP, DATA_DIR, MUSCLES, OURS, SHORT
from .fitting import (
    MAX_MONOMIALS,
    angle_errors_deg,
    coordinate_groups,
    crossed_coordinates,
    fit_entry,
    fit_loa,
    fit_muscle,
    loa_coordinates,
)
from .polynomials import eval_length, monomials, rms
from .reference_model import Reference, reference_segments
from .sampling import Samples, draw, fit_box, range_boxes
from .verification import VERIFY_N, VERIFY_SEED, verify_file
from .writing import verify_written, write_yaml

DEFAULT_OUT = DATA_DIR / "muscle_geometry.yaml"


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=PACKAGE_DOC.split("\n\n")[0])
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output YAML (default: %(default)s)")
    ap.add_argument("--check", action="store_true", help="run the mapping and continuity checks only")
    ap.add_argument("--verify", nargs="?", const=str(DEFAULT_OUT), default=None, metavar="FILE",
                    help="evaluate a written file against the reference on a fresh sample, no fit "
                         "(default FILE: %(const)s); exit 1 if a length or moment-arm RMS error is 2 mm or more")
    ap.add_argument("--verify-seed", type=int, default=VERIFY_SEED,
                    help="--verify: seed of the fresh sample (not the fit's; default: %(default)s)")
    ap.add_argument("--verify-n", type=int, default=VERIFY_N,
                    help="--verify: samples per range box (default: %(default)s)")
    ap.add_argument("--unpatched", action="store_true",
                    help="use MyoArm exactly as shipped (no side-site or XML repairs; for comparison)")
    ap.add_argument("--strict", action="store_true", help="exit 1 if a muscle misses the 2 mm RMS targets")
    ap.add_argument("--max-monomials", type=int, default=MAX_MONOMIALS,
                    help="cap on the monomials of one length polynomial (default: %(default)s)")
    ap.add_argument("--seed", type=int, default=20240601)
    ap.add_argument("--n-train", type=int, default=3000)
    ap.add_argument("--n-val", type=int, default=1000)
    ap.add_argument("--n-test", type=int, default=2000)
    ap.add_argument("--select-mm", type=float, default=1.0,
                    help="degree selection: validation RMS target for L and each r (mm)")
    ap.add_argument("--select-deg", type=float, default=0.5,
                    help="degree selection: validation RMS target for the line of action (deg)")
    ap.add_argument("--select-entry-mm", type=float, default=0.2,
                    help="degree selection: validation RMS target for the entry point (mm)")
    return ap.parse_args(argv)


def describe(ref: Reference) -> None:
    """Print the reference's versions, the coordinate map and the repairs applied."""
    print(f"reference: {ref.model_name}, MyoSuite {ref.versions['myosuite']}, myo_sim {ref.versions['myo_sim']}, "
          f"MuJoCo {ref.versions['mujoco']}: {ref.m.njnt} joints, {ref.m.nu} actuators")
    print("coordinate map (ours -> reference):")
    for name in OURS:
        refj, sign, off, plus = COORDINATE_MAP[name]
        print(f"  {name:22s} -> {refj:14s} sign {sign:+d} offset {off}" + (f" plus {plus}" if plus else ""))
    print("reference repairs: " + ("; ".join(ref.repairs) or "none (--unpatched)"))


def print_continuity(cont, muscles) -> list[str]:
    """Print the continuity scan per muscle; the muscles with a length jump."""
    bad = []
    for mu in muscles:
        v, where = cont[mu]
        flag = "" if v < JUMP_TOL else "   <-- JUMP"
        if v >= JUMP_TOL:
            bad.append(mu)
        print(f"  {mu:9s} {v * 1000:7.3f}" + (f"  at {where[0]} in {where[1].tolist()}" if v > 1e-4 else "") + flag)
    return bad


def sample_sets(ref: Reference, rng, args, muscles) -> dict:
    """Training, validation and held-out samples per range box (muscles with the same box share
    them): {muscle: (train, validation, held-out, lo, hi)}."""
    sets = {}
    for group in range_boxes(muscles).values():
        lo, hi = fit_box(group[0])
        St = Samples(ref, draw(rng, lo, hi, args.n_train, face_fraction=0.15))
        Sv = Samples(ref, draw(rng, lo, hi, args.n_val))
        Se = Samples(ref, draw(rng, lo, hi, args.n_test))
        for mu in group:
            sets[mu] = (St, Sv, Se, lo, hi)
    return sets


def fit_one(ref: Reference, mu, sets, rng, args) -> dict:
    """Fit muscle ``mu``, print its summary; its result with the held-out errors (mm, deg)."""
    St, Sv, Se, lo, hi = sets[mu]
    coords, mx = crossed_coordinates(St, mu)
    groups = coordinate_groups(ref, mu, coords, rng, lo, hi)
    E, c, degrees = fit_muscle(mu, St, Sv, coords, groups, args.select_mm, args.max_monomials)
    Lf, Rf = eval_length(Se.X[:, coords], E, c)
    eL = (Lf - Se.L[mu]) * 1000
    eR = (Rf - Se.R[mu][:, coords]) * 1000
    # Moment arms about coordinates left out: the reference's, as error (should be ~0).
    left_out = [j for j in range(7) if j not in coords]
    out_max = float(np.abs(Se.R[mu][:, left_out]).max() * 1000) if left_out else 0.0
    errors = {
        "length_rms_mm": rms(eL), "length_max_mm": float(np.abs(eL).max()),
        "moment_arm_rms_mm": {OURS[j]: rms(eR[:, k]) for k, j in enumerate(coords)},
        "moment_arm_max_mm": {OURS[j]: float(np.abs(eR[:, k]).max()) for k, j in enumerate(coords)},
        "line_of_action_rms_deg": None, "line_of_action_max_deg": None,
        "entry_point_rms_mm": None, "entry_point_max_mm": None,
    }
    loa = entry = None
    if not np.isnan(St.U[mu][0, 0]):
        lcoords = loa_coordinates(ref, mu, coords, rng, lo, hi)
        lE, lc, lD = fit_loa(mu, St, Sv, lcoords, args.select_deg)
        ang = angle_errors_deg(monomials(Se.X[:, lcoords], lE) @ lc, Se.U[mu])
        errors["line_of_action_rms_deg"] = rms(ang)
        errors["line_of_action_max_deg"] = float(ang.max())
        loa = (lE, lc, lcoords)
        pE, pc, pD = fit_entry(mu, St, Sv, lcoords, args.select_entry_mm)
        perr = np.linalg.norm(monomials(Se.X[:, lcoords], pE) @ pc - Se.P[mu], axis=1) * 1000
        errors["entry_point_rms_mm"] = rms(perr)
        errors["entry_point_max_mm"] = float(perr.max())
        entry = (pE, pc, lcoords)
    print(f"{mu:9s} crosses {[OURS[j] for j in coords]} (max |r| mm: "
          f"{', '.join(f'{OURS[j]} {mx[j] * 1000:.1f}' for j in coords)}; left out max {out_max:.3f})")
    print(f"          groups {[[OURS[j] for j in g] for g in groups]}, degrees {degrees}, {len(c)} monomials")
    print(f"          length RMS/max {errors['length_rms_mm']:.3f}/{errors['length_max_mm']:.3f} mm; moment arms RMS/max mm: "
          + ", ".join(f"{OURS[j]} {errors['moment_arm_rms_mm'][OURS[j]]:.3f}/{errors['moment_arm_max_mm'][OURS[j]]:.3f}" for j in coords))
    if loa is not None:
        print(f"          line of action in {[OURS[j] for j in loa[2]]}, degree {lD}, {len(loa[1])} monomials: "
              f"RMS/max {errors['line_of_action_rms_deg']:.3f}/{errors['line_of_action_max_deg']:.3f} deg; "
              f"entry point degree {pD}: RMS/max {errors['entry_point_rms_mm']:.3f}/{errors['entry_point_max_mm']:.3f} mm")
    else:
        print("          line of action: none (path does not cross the elbow)")
    return {"coords": coords, "lo": lo, "hi": hi, "E": E, "c": c, "loa": loa, "entry": entry, "errors": errors}


def print_held_out(results) -> list[str]:
    """Print the held-out error table; the muscles that miss the 2 mm RMS target."""
    print("\nheld-out errors (mm; deg):")
    hdr = f"{'muscle':9s} {'n':>3s} {'L rms':>6s} {'L max':>6s}  " + " ".join(f"{SHORT[n]:>13s}" for n in OURS) + "   LoA rms/max deg  entry rms/max mm"
    print(hdr)
    failed = []
    for mu, res in results.items():
        er = res["errors"]
        cells = []
        for n in OURS:
            if n in er["moment_arm_rms_mm"]:
                cells.append(f"{er['moment_arm_rms_mm'][n]:5.2f}/{er['moment_arm_max_mm'][n]:5.2f}".rjust(13))
            else:
                cells.append(f"{'-':>13s}")
        loa = "-" if er["line_of_action_rms_deg"] is None else \
            f"{er['line_of_action_rms_deg']:.2f}/{er['line_of_action_max_deg']:.2f}      {er['entry_point_rms_mm']:.2f}/{er['entry_point_max_mm']:.2f}"
        print(f"{mu:9s} {len(res['c']):3d} {er['length_rms_mm']:6.3f} {er['length_max_mm']:6.3f}  " + " ".join(cells) + "   " + loa)
        if er["length_rms_mm"] >= 2.0 or max(er["moment_arm_rms_mm"].values()) >= 2.0:
            failed.append(mu)
    return failed


def main(argv=None) -> int:
    args = parse_args(argv)
    t0 = time.time()
    rng = np.random.default_rng(args.seed)

    ref = Reference(patched=not args.unpatched)
    describe(ref)
    if args.verify is not None:
        return verify_file(args.verify, ref, n=args.verify_n, seed=args.verify_seed)
    print("mapping checks:")
    check_mapping(ref, rng)
    segs = reference_segments(ref)
    print(f"reference segments: upper arm {segs['upper_arm_length'] * 1000:.1f} mm, forearm {segs['forearm_length'] * 1000:.1f} mm")

    muscles = list(MUSCLES)
    print("continuity scan (largest |dL - r dq| over 1 deg steps, mm):")
    bad = print_continuity(continuity_scan(ref, muscles, rng), muscles)
    if bad and not args.unpatched:
        raise SystemExit(f"length jumps in the ranges used: {bad}")
    if args.check:
        print(f"checks done in {time.time() - t0:.1f} s")
        return 0

    sets = sample_sets(ref, rng, args, muscles)
    print(f"sampled in {time.time() - t0:.1f} s")
    results = {mu: fit_one(ref, mu, sets, rng, args) for mu in muscles}
    failed = print_held_out(results)
    settings = {"seed": args.seed, "n_train": args.n_train, "n_val": args.n_val, "n_test": args.n_test,
                "select_mm": args.select_mm, "max_monomials": args.max_monomials}
    write_yaml(args.out, ref, segs, results, settings)
    worst = verify_written(args.out, results, sets)
    print(f"\nwrote {args.out} (read back: largest deviation from the fitted values {worst:.1e} m) "
          f"in {time.time() - t0:.1f} s")
    if failed:
        print(f"TARGET MISSED (RMS >= 2 mm): {failed}")
        return 1 if args.strict else 0
    return 0
