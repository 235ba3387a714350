"""--check: the coordinate map's signs against MyoArm's bodies and muscles, and the continuity
scan of the lengths (a jump is a wrapping artefact)."""
from __future__ import annotations

import math

import numpy as np

from .coordinates import APPENDIX_A_DEG, IDX, OURS, load_our_axes, our_orientations
from .reference_model import Reference
from .sampling import fit_box, range_boxes

JUMP_TOL = 0.3e-3         # m: continuity scan threshold (1 deg steps)


def _angle_deg(Ra, Rb) -> float:
    c = (np.trace(Ra.T @ Rb) - 1) / 2
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def check_mapping(ref: Reference, rng) -> list[str]:
    """Numerical sign checks from body positions; returns report lines, raises on failure."""
    D = math.radians
    lines = []

    def at(**kw):
        x = np.zeros(7)
        for k, v in kw.items():
            x[IDX[k]] = D(v)
        ref.pose(x)

    def check(ok, text):
        lines.append(("PASS " if ok else "FAIL ") + text)
        print("  " + lines[-1], flush=True)
        if not ok:
            raise SystemExit("mapping check failed: " + text)

    # Zero pose: arm hanging, forearm neutral (thumb forward), palm toward the thigh.
    at()
    sh, el, wr = ref.anchor("shoulder_rot"), ref.anchor("elbow_flexion"), ref.anchor("flexion")
    up = (el - sh) / np.linalg.norm(el - sh)
    fa = (wr - el) / np.linalg.norm(wr - el)
    radial = ref.body_pos("secondmc") - ref.body_pos("fifthmc")
    palmar = ref.body_pos("pisiform") - ref.body_pos("lunate")
    check(up[1] < -0.99 and fa[1] < -0.97,
          f"zero pose: upper arm along {np.round(up, 3)}, forearm along {np.round(fa, 3)} (hanging, -Y)")
    check(radial[0] > 0.8 * np.linalg.norm(radial),
          f"zero pose: index-to-little-finger metacarpals {np.round(radial * 1000, 1)} mm: thumb side anterior (+X), forearm neutral")
    check(palmar[2] < 0, f"zero pose: pisiform {np.round(palmar * 1000, 1)} mm from the lunate: palm faces medially (-Z)")
    frames = {b: _angle_deg(np.eye(3), ref.rel_rot(b)) for b in ("humerus", "ulna", "radius", "lunate")}
    check(max(frames.values()) < 1e-6,
          "zero pose: humerus, ulna, radius and hand (lunate) frames parallel to the thorax's (OpenSim axes, as ours)")

    # elbow_flexion_r +: the wrist moves anterior.
    at(elbow_flexion_r=30)
    w30 = ref.anchor("flexion") - ref.anchor("elbow_flexion")
    check(w30[0] > 0.4 * np.linalg.norm(w30), f"elbow_flexion_r +30: wrist centre {np.round(w30 * 1000, 1)} mm from the elbow: anterior (flexion)")
    # pro_sup_r +: from neutral the thumb side turns medially (pronation, right arm).
    at(pro_sup_r=30)
    rad30 = ref.body_pos("secondmc") - ref.body_pos("fifthmc")
    turn = math.degrees(math.atan2(radial[0] * rad30[2] - radial[2] * rad30[0], radial[0] * rad30[0] + radial[2] * rad30[2]))
    check(-40 < turn < -20, f"pro_sup_r +30: index-to-little metacarpals {np.round(radial * 1000, 1)} -> {np.round(rad30 * 1000, 1)} mm: "
          f"turned {turn:.1f} deg toward medial about the vertical (pronation)")
    # wrist_flexion_r +: the hand moves palmar (-Z at neutral).
    at()
    h0 = ref.body_pos("thirdmc") - ref.anchor("flexion")
    at(wrist_flexion_r=30)
    h30 = ref.body_pos("thirdmc") - ref.anchor("flexion")
    check(h30[2] - h0[2] < -0.005, f"wrist_flexion_r +30: 3rd metacarpal moves {np.round((h30 - h0) * 1000, 1)} mm: palmar (flexion)")
    # wrist_deviation_r +: the hand moves toward the little finger (-X at neutral).
    at(wrist_deviation_r=10)
    h10 = ref.body_pos("thirdmc") - ref.anchor("flexion")
    check(h10[0] - h0[0] < -0.003, f"wrist_deviation_r +10: 3rd metacarpal moves {np.round((h10 - h0) * 1000, 1)} mm: ulnar (toward -X)")
    # shoulder_abduction_r +: the elbow rises laterally.
    at(shoulder_abduction_r=30)
    e30 = ref.anchor("elbow_flexion") - ref.anchor("shoulder_rot")
    check(e30[2] > 0.4 * np.linalg.norm(e30) and e30[1] > -0.9 * np.linalg.norm(e30),
          f"shoulder_abduction_r +30: elbow {np.round(e30 * 1000, 1)} mm from the shoulder: lateral (+Z), raised")
    # shoulder_flexion_r + at 90 deg abduction: the elbow moves forward (horizontal flexion).
    at(shoulder_abduction_r=90, shoulder_flexion_r=30)
    e = ref.anchor("elbow_flexion") - ref.anchor("shoulder_rot")
    check(e[0] > 0.4 * np.linalg.norm(e) and abs(e[1]) < 0.1 * np.linalg.norm(e),
          f"shoulder_flexion_r +30 at 90 abduction: elbow {np.round(e * 1000, 1)} mm: horizontal, anterior")
    # shoulder_rotation_r +: with the elbow at 90, the hand swings medially (arm at the side)
    # and down (arm abducted 90): internal rotation.
    at(elbow_flexion_r=90, shoulder_rotation_r=30)
    h = ref.anchor("flexion") - ref.anchor("elbow_flexion")
    check(h[2] < -0.4 * np.linalg.norm(h), f"shoulder_rotation_r +30 (arm at side, elbow 90): forearm {np.round(h * 1000, 1)} mm: medial (internal rotation)")
    at(shoulder_abduction_r=90, elbow_flexion_r=90, shoulder_rotation_r=30)
    h = ref.anchor("flexion") - ref.anchor("elbow_flexion")
    check(h[1] < -0.3 * np.linalg.norm(h), f"shoulder_rotation_r +30 (90 abduction, elbow 90): forearm {np.round(h * 1000, 1)} mm: down (internal rotation)")
    at(shoulder_abduction_r=90, elbow_flexion_r=90, shoulder_rotation_r=-90)
    h = ref.anchor("flexion") - ref.anchor("elbow_flexion")
    check(h[1] > 0.9 * np.linalg.norm(h), f"shoulder_rotation_r -90 (90 abduction, elbow 90): forearm {np.round(h * 1000, 1)} mm: up (the cocked 90/90 position)")
    # The plane-of-elevation/axial-rotation coupling: at zero elevation the plane alone must
    # not turn the humerus, only plane + rotation does (as in our chain).
    at(shoulder_flexion_r=60)
    Rh = ref.rel_rot("humerus")
    at(shoulder_flexion_r=60, shoulder_rotation_r=-60)
    check(_angle_deg(np.eye(3), ref.rel_rot("humerus")) < 0.5 and _angle_deg(np.eye(3), Rh) > 55,
          "at zero abduction, shoulder_flexion_r + shoulder_rotation_r = 0 leaves the humerus in place (ISB-like plane/axial coupling)")

    # Muscle cross-check: moment arm signs at known poses.
    at(elbow_flexion_r=math.degrees(1.0))
    r = ref.moment_arms()
    e = IDX["elbow_flexion_r"]
    vals = {n: r[ref.act[n], e] * 1000 for n in ("BIClong", "BRA", "PT", "TRIlong", "ANC")}
    check(vals["BIClong"] > 20 and vals["BRA"] > 10 and vals["TRIlong"] < -15 and vals["ANC"] < -5,
          "elbow moment arms at 1.0 rad (mm, + = flexor): " + ", ".join(f"{k} {v:.1f}" for k, v in vals.items()))
    at()
    r = ref.moment_arms() * 1000
    dv, fl, ps = IDX["wrist_deviation_r"], IDX["wrist_flexion_r"], IDX["pro_sup_r"]
    check(r[ref.act["FCU"], dv] > 5 and r[ref.act["FCR"], dv] < 0,
          f"deviation moment arms at zero (mm, + = ulnar): FCU {r[ref.act['FCU'], dv]:.1f}, FCR {r[ref.act['FCR'], dv]:.1f}")
    check(r[ref.act["FCR"], fl] > 10 and r[ref.act["FCU"], fl] > 10,
          f"flexion moment arms at zero (mm, + = flexor): FCR {r[ref.act['FCR'], fl]:.1f}, FCU {r[ref.act['FCU'], fl]:.1f}")
    check(r[ref.act["PT"], ps] > 5, f"pronation moment arm of PT at zero: {r[ref.act['PT'], ps]:.1f} mm (+ = pronator)")
    # The long head of biceps (its path is repaired, HEAD_CONTACT): an elbow flexor, a supinator
    # with the forearm in mid-range, a shoulder flexor in the sagittal plane.
    b, ab = ref.act["BIClong"], IDX["shoulder_abduction_r"]
    vals = []
    for el in range(20, 131, 10):
        for pr in (-45, 0, 45):
            at(elbow_flexion_r=el, pro_sup_r=pr)
            vals.append(ref.moment_arms()[b, e] * 1000)
    sup = []
    for pr in range(-45, 46, 15):
        at(elbow_flexion_r=90, pro_sup_r=pr)
        sup.append(ref.moment_arms()[b, ps] * 1000)
    flex = []
    for el in range(0, 91, 15):
        at(shoulder_flexion_r=90, shoulder_abduction_r=el)
        flex.append(ref.moment_arms()[b, ab] * 1000)
    text = (f"BIClong (mm): elbow flexor at 20-130 deg, pro_sup -45..45 (min {min(vals):.1f}); supinator at elbow 90, "
            f"pro_sup -45..45 (max {max(sup):.1f}); shoulder flexor in the sagittal plane (shoulder_flexion_r 90, "
            f"abduction 0-90: moment arm about shoulder_abduction_r min {min(flex):.1f})")
    if ref.patched:
        check(min(vals) > 0 and max(sup) < 0 and min(flex) > 0, text)
    else:  # MyoArm as shipped: its elbow side site makes it an extensor in places (DROP_SIDESITE)
        print("  NOTE (unpatched, not checked) " + text, flush=True)

    # Orientation of humerus, ulna, radius and hand against our chain (pitcher.yaml axes).
    axes = load_our_axes()
    lo = np.radians([APPENDIX_A_DEG[n][0] for n in OURS])
    hi = np.radians([APPENDIX_A_DEG[n][1] for n in OURS])
    errs = {b: [] for b in ("humerus", "ulna", "radius", "hand")}
    for _ in range(300):
        x = lo + (hi - lo) * rng.random(7)
        ref.pose(x)
        ours = our_orientations(axes, x)
        for b, refbody in (("humerus", "humerus"), ("ulna", "ulna"), ("radius", "radius"), ("hand", "lunate")):
            errs[b].append(_angle_deg(ours[b], ref.rel_rot(refbody)))
    worst = max(max(v) for v in errs.values())
    check(worst < 20.0, "orientation, ours vs reference over Appendix A (deg, RMS/max): " + ", ".join(
        f"{b} {math.sqrt(np.mean(np.square(v))):.1f}/{max(v):.1f}" for b, v in errs.items())
        + " (the reference's axes are tilted a few degrees from ours)")
    return lines



def continuity_scan(ref: Reference, muscles, rng, bases=12, step_deg=1.0):
    """Largest |dL + r_avg dq| over 1-deg line scans along each coordinate (m), per muscle,
    with where it occurred: a length jump (wrapping artefact) shows as a large value."""
    worst = {mu: (0.0, None) for mu in muscles}
    for group in range_boxes(muscles).values():
        lo, hi = fit_box(group[0])
        acts = [ref.act[mu] for mu in group]
        for k in range(7):
            grid = np.arange(lo[k], hi[k] + 1e-9, math.radians(step_deg))
            for _ in range(bases):
                x = lo + (hi - lo) * rng.random(7)
                Ls, Rs = [], []
                for g in grid:
                    x[k] = g
                    ref.pose(x)
                    Ls.append(ref.lengths()[acts])
                    Rs.append(ref.moment_arms()[acts, k])
                Ls, Rs = np.array(Ls), np.array(Rs)
                res = np.abs(np.diff(Ls, axis=0) + 0.5 * (Rs[1:] + Rs[:-1]) * np.diff(grid)[:, None])
                for i, mu in enumerate(group):
                    j = int(np.argmax(res[:, i]))
                    if res[j, i] > worst[mu][0]:
                        y = x.copy()
                        y[k] = grid[j]
                        worst[mu] = (float(res[j, i]), (OURS[k], np.degrees(y).round(0)))
    return worst
