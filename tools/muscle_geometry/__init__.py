"""Fit the musculotendon geometry of the right arm's 15 muscles against MyoSuite's MyoArm.

What it makes: ``ros_ws/src/pitch_model/data/muscle_geometry.yaml``. For each muscle, a polynomial
L(q) of the coordinates the muscle crosses (our Appendix A coordinates, rad) whose negative
gradient is the moment arm (r_j = -dL/dq_j, exact by construction), and, for the muscles that
cross the elbow, polynomials of the line of action of the muscle force on the forearm (direction,
normalised after evaluation) and of the point where it acts (the path's entry into the forearm,
from the elbow centre), both in the humerus frame.

The reference (:mod:`.reference_model`): MyoSuite's ``myoarm.xml`` (MoBL-ARMS, Holzbaur et al.
2005, converted to MuJoCo), repaired where its paths are discontinuous or degenerate
(:mod:`.repairs`). Frames: the reference's thorax, humerus, ulna, radius and hand frames coincide
with OpenSim's (X anterior, Y superior, Z right) in the zero pose (arm hanging, forearm neutral),
like ours.

Steps:
  1. Sign and mapping checks, and a continuity scan of the lengths (:mod:`.checks`).
  2. Per muscle (:mod:`.fitting`): the coordinates it crosses and how they group; L is a sum of
     one polynomial per group, fitted by weighted least squares on [L; r_1 .. r_n]
     (:mod:`.polynomials`) over random samples (:mod:`.sampling`), each group's degree raised
     until the validation targets are met or the monomial cap is reached; errors on a held-out
     sample over all 7 arm coordinates.
  3. The YAML is written, read back and re-evaluated against the fit (:mod:`.writing`).
  --verify (:mod:`.verification`) checks a written file on its own against the reference.
"""
