"""Repairs of MyoArm where its muscle paths are discontinuous or degenerate (found by the
continuity scan, or by moment arms no smooth function has). Each is listed in the output's
header; --unpatched fits MyoArm as shipped. The reference checks that every patched element
exists exactly once."""
from __future__ import annotations

# 1. Side sites dropped: the wrap then takes the shorter way round, and only when the straight
#    segment would pass through the obstacle. With the side site, MuJoCo's sphere wrap projects the
#    side site on the plane of the path, and where that projection changes sign the path jumps the
#    long way round (BIClong over the humeral head; the biceps behind the elbow sphere near full
#    extension with pronation).
DROP_SIDESITE = {
    "BIClong": ("BIClong_ellipsoid_BIClong", "Elbow_BIC_BRD_ellipsoid_BIClong"),
    "BICshort": ("Elbow_BIC_BRD_ellipsoid_BICshort",),
}
# 2. XML patches: (file in the arm's assets/, exact text, replacement, why).
#    TRIlong: the humeral site P1b, a few mm from the scapular origin P1 with the arm at the side
#    (a point MoBL-ARMS does not have), sweeps past P1 as the humerus turns and flips the sign of
#    the shoulder-rotation moment arm within a few degrees; without it the path runs P1 ->
#    humeral-head sphere -> P2.
#    BIClong: the via point P2 pins the tendon to the scapula over the moving humeral head, and
#    the groove site P3 passes close to it, which makes L cone-like (|P3 - P2|); the tendon is
#    attached to the scapula only at its origin P1 and lies on the head from there to the groove,
#    so P2 is removed (P1 -> head sphere -> P3) and HEAD_CONTACT keeps the span on the head.
XML_PATCHES = (
    ("myoarm_assets.xml", '            <site site="TRIlong_TRIlong-P1b" />\n', "",
     "TRIlong: synthetic humeral site P1b removed from the path"),
    ("myoarm_assets.xml", '            <site site="BIClong_BIClong-P2"/>\n', "",
     "BIClong: scapular via point P2 removed from the path (origin P1 -> head sphere -> P3)"),
)
# 3. Head contact: the long head of biceps is intra-articular and lies on the humeral head from
#    its origin to the groove. MuJoCo's sphere wrap only acts where the straight span between the
#    sites around it would cut the sphere; elsewhere the path here is the shortest one from the
#    first site to the second that touches the sphere (MuJoCo's "inside" wrap, selected by a side
#    site at the sphere's centre). The XML gets that side site and two auxiliary tendons,
#    <muscle>_headcontact (site -> sphere with the side site -> site) and <muscle>_headspan
#    (site -> site, straight); the muscle's length gains their difference (zero where the span
#    cuts the sphere) and its moment arms the difference of their Jacobians. Both wraps leave the
#    straight span with the same slope, so L stays C1 where they meet. The muscle's own tendon
#    (used for the line of action at the elbow) is not changed.
#    muscle: (wrap geom, site before it, site after it); the muscle's path must run
#    site -> geom -> site there.
HEAD_CONTACT = {
    "BIClong": ("BIClong_ellipsoid_BIClong", "BIClong_BIClong-P1", "BIClong_BIClong-P3"),
}
# Why, for the output's header (written as it is into muscle_geometry.yaml).
HEAD_CONTACT_NOTE = {
    "BIClong": (
        "BIClong, why: in MyoArm the scapular via point P2 and the groove site P3 lie 27.4 and 29.5 mm from",
        "the glenohumeral centre, so P3 passes within 2-8 mm of P2 in 6 % of the range; L was cone-like there",
        "(moment arms swinging 20-50 mm within 15-30 deg; 3.0-4.6 mm RMS fit errors at 98 monomials). The",
        "long-head tendon is attached to the scapula only at its origin (P1, supraglenoid tubercle) and lies",
        "on the humeral head from there to the groove: P2 is removed, and the P1-P3 span is kept on MyoArm's",
        "head sphere (radius 20 mm): MuJoCo's wrap where the straight span cuts the sphere, elsewhere the",
        "shortest path that touches it (MuJoCo's inside wrap, on an auxiliary tendon; L stays C1).",
    ),
}


def head_contact_patches(body_text: str):
    """XML patches (as in XML_PATCHES) that add HEAD_CONTACT's side sites and auxiliary tendons.
    The side site goes right after its sphere's geom element, at the same position (its centre)."""
    import re

    patches, tendons = [], ""
    for muscle, (geom, before, after) in HEAD_CONTACT.items():
        lines = [ln for ln in body_text.splitlines(keepends=True) if "<geom " in ln and f'name="{geom}"' in ln]
        if len(lines) != 1:
            raise SystemExit(f"head contact: geom {geom} not found exactly once in myoarm_body.xml")
        pos = re.search(r'\bpos="([^"]+)"', lines[0])
        if pos is None or 'type="' in lines[0] and 'type="sphere"' not in lines[0]:
            raise SystemExit(f"head contact: {geom} is not a sphere with a position")
        indent = lines[0][: len(lines[0]) - len(lines[0].lstrip())]
        site = f"{muscle}_headcontact_site"
        patches.append(("myoarm_body.xml", lines[0], lines[0] + f'{indent}<site name="{site}" pos="{pos.group(1)}"/>\n',
                        f"{muscle}: side site {site} added at the centre of {geom}"))
        tendons += (f'        <spatial name="{muscle}_headcontact">\n'
                    f'            <site site="{before}"/>\n'
                    f'            <geom geom="{geom}" sidesite="{site}"/>\n'
                    f'            <site site="{after}"/>\n'
                    f'        </spatial>\n'
                    f'        <spatial name="{muscle}_headspan">\n'
                    f'            <site site="{before}"/>\n'
                    f'            <site site="{after}"/>\n'
                    f'        </spatial>\n')
    if tendons:
        patches.append(("myoarm_assets.xml", "    <tendon>\n", "    <tendon>\n" + tendons,
                        "auxiliary tendons " + ", ".join(f"{mu}_headcontact, {mu}_headspan" for mu in HEAD_CONTACT)))
    return patches
