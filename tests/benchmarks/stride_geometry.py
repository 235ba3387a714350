"""Benchmark: how high the pelvis can stay at foot plant for a given stride, on the model's legs,
and how far the default reference lowers it.

Run: `source scripts/setup_env.sh && python tests/benchmarks/stride_geometry.py [--strides 0.6
0.656 0.7 0.762 0.8 0.846] [--lead-knee-flexion 29.8] [--pelvis-height-sd 0.15 0.05 0.02 0.005]`.

Per stride (ankle to ankle toward home plate, in body heights, as pitch_measures defines
``stride_length``) and foot plant: the rear foot on its anchor, the lead heel and toe spheres on
flat ground, the lead ankle in line with the rear one, every joint within Appendix A's bounds;
then again with the lead knee flexed at least ``--lead-knee-flexion`` deg. Two figures bracket
the highest pelvis (its origin's height, m):

- found: inverse kinematics (core.inverse_kinematics) pulling the pelvis up, from the initial
  pose and from the previous stride's pose, the higher kept: a pose that exists;
- bound: no pose is higher. The pelvis origin lies within r_hip + leg of each ankle (r_hip: its
  distance to the hip centre; leg: the hip-to-ankle distance at the knee angle, within its
  bounds, that makes it longest); the lead ankle lies at most its distance from the heel-toe
  line above that line's point nearest to it; the rear ankle at most its distance from the rear-foot
  point above the anchor; the two ankles are ``stride`` apart toward home plate.

Each is compared with issue 18's pelvis target (a drop of at most 0.15 m below the initial pose,
peak knee height). Defaults: 0.656 and 0.762 BH are the lower ends of the published stride bands
(Giordano 2024, 1.41 - 2 x 0.08 m on the 1.905 m pitcher; Kageyama 2015, 84.6 - 2 x 4.2
%height), 0.846 Kageyama 2015's mean; 29.8 deg is Kageyama 2015's lead-knee flexion at foot
contact, 46.8 - 2 x 8.5 deg (pitching-kinetics.md).

Then the default reference (core.reference) built with each ``--pelvis-height-sd`` (its data
file's ``solver.pelvis_height_sd``, m; shipped 0.15): its pelvis's largest drop, and its stride
and lead-knee flexion at foot contact and at release.
"""
from __future__ import annotations

import argparse
import functools
import math
import pathlib
import sys
import tempfile

import numpy as np

from levers import reference_with
from pitch_model.core.model import PitcherModel
from pitch_optimizer.core.inverse_kinematics import KeyframeSolver

PELVIS_DROP_TARGET = 0.15   # m, issue 18
CONTACT = 1e-4              # m, tolerance of the foot terms (their weight is its inverse)
KNEE_SAMPLES = 2001         # knee angles searched for the longest leg


class StrideGeometry:
    """The foot-plant poses of ``model`` with the lead knee's flexion (knee_angle_l: extension +,
    flexion -) at least ``least`` deg (None: its bounds)."""

    def __init__(self, model, least: float | None):
        self.model, self.data = model, model.create_data()
        self.knee = model.names.index("knee_angle_l")
        self.upper = model.upper.copy()
        if least is not None:
            self.upper[self.knee] = min(self.upper[self.knee], -math.radians(least))
        self.solver = KeyframeSolver(model, model.lower, self.upper)

    def at(self, q, frame):
        return self.model.frame_position(self.data, q, frame)

    def found(self, stride: float, guess: np.ndarray) -> tuple[np.ndarray, float]:
        """A pose with the pelvis pulled as high as the feet let it at a stride of ``stride`` m,
        and its largest foot error (m)."""
        model, w = self.model, 1.0 / CONTACT
        contact = model.pitcher.contact
        points = [("equal", "rear_foot", k, float(model.rear_foot_anchor[k]), w) for k in range(3)]
        points += [("equal", "lead_heel", 2, float(contact["lead_heel_radius"]), w),
                   ("equal", "lead_toe", 2, float(contact["lead_toe_radius"]), w),
                   ("difference", "ankle_l", "ankle_r", 0, stride, w),
                   ("difference", "ankle_l", "ankle_r", 1, 0.0, w)]
        ty = model.names.index("pelvis_ty")
        # Every other coordinate barely held (100 rad, 100 m); the pelvis pulled to its upper bound.
        coordinates = [(i, float(guess[i]), 0.01) for i in range(model.nq) if i != ty]
        coordinates.append((ty, float(model.upper[ty]), 10.0))
        q, _ = self.solver.solve(guess, {"coordinates": coordinates, "segments": [], "points": points})
        r, _ = self.solver.residuals(q, {"coordinates": [], "segments": [], "points": points})
        return q, float(np.abs(r).max() * CONTACT)

    def reach(self, side: str, knee: int) -> float:
        """r_hip + the longest hip-to-ankle distance of leg ``side`` (m), over its knee's range."""
        q0 = self.model.initial_pose.copy()
        r_hip = np.linalg.norm(self.at(q0, f"hip_{side}") - self.at(q0, "pelvis"))
        legs = []
        for angle in np.linspace(self.model.lower[knee], self.upper[knee], KNEE_SAMPLES):
            q0[knee] = angle
            legs.append(np.linalg.norm(self.at(q0, f"ankle_{side}") - self.at(q0, f"hip_{side}")))
        return float(r_hip + max(legs))

    @functools.cached_property
    def _highest_ankles_and_reaches(self) -> tuple[float, float, float, float]:
        """The stride-free part of :meth:`bound` (m): the highest lead and rear ankle, and the
        reach of each leg."""
        model, q0 = self.model, self.model.initial_pose
        heel, toe, ankle = (self.at(q0, f) for f in ("lead_heel", "lead_toe", "ankle_l"))
        length = float(np.linalg.norm(toe - heel))
        axis, offset = (toe - heel) / length, ankle - heel
        along = float(offset @ axis)
        contact = model.pitcher.contact
        r_heel, r_toe = float(contact["lead_heel_radius"]), float(contact["lead_toe_radius"])
        lead_ankle = r_heel + along / length * (r_toe - r_heel) + float(np.linalg.norm(offset - along * axis))
        rear_ankle = float(model.rear_foot_anchor[2] + np.linalg.norm(self.at(q0, "ankle_r") - self.at(q0, "rear_foot")))
        return lead_ankle, rear_ankle, self.reach("l", self.knee), self.reach("r", model.names.index("knee_angle_r"))

    def bound(self, stride: float) -> float:
        """No pose at a stride of ``stride`` m has the pelvis origin higher than this (m)."""
        lead_ankle, rear_ankle, lead, rear = self._highest_ankles_and_reaches
        a = np.linspace(0.0, stride, 100001)   # the pelvis's distance ahead of the rear ankle, m
        height = np.minimum(lead_ankle + np.sqrt(np.clip(lead ** 2 - (stride - a) ** 2, 0.0, None)),
                            rear_ankle + np.sqrt(np.clip(rear ** 2 - a ** 2, 0.0, None)))
        return float(height.max())


def verdict(top: float, z: float) -> str:
    return "meets" if top - z <= PELVIS_DROP_TARGET else "misses"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--strides", nargs="+", type=float, default=[0.6, 0.656, 0.7, 0.762, 0.8, 0.846],
                        help="strides, body heights, ascending")
    parser.add_argument("--lead-knee-flexion", type=float, default=29.8, help="deg: the lead knee's least flexion (second run)")
    parser.add_argument("--pelvis-height-sd", nargs="*", type=float, default=[0.15, 0.05, 0.02, 0.005],
                        help="m: the reference's pull of the pelvis height toward its start")
    options = parser.parse_args(argv)
    model = PitcherModel.build()
    height = float(model.pitcher.height)
    top = float(model.frame_position(model.create_data(), model.initial_pose, "pelvis")[2])
    print(f"pelvis at peak knee height (the initial pose): {top:.3f} m; target: at least {top - PELVIS_DROP_TARGET:.3f} m")
    for least in (None, options.lead_knee_flexion):
        geometry = StrideGeometry(model, least)
        label = "lead knee free" if least is None else f"lead knee flexed >= {least:g} deg"
        start = np.clip(model.initial_pose, model.lower, geometry.upper)
        previous = start
        for bh in options.strides:
            tries = [geometry.found(bh * height, guess) for guess in (start, previous)]
            q, residual = max(tries, key=lambda t: geometry.at(t[0], "pelvis")[2] if t[1] < 1e-3 else -np.inf)
            previous = q
            z, bound = float(geometry.at(q, "pelvis")[2]), geometry.bound(bh * height)
            print(f"{label}: stride {bh:.3f} BH: pelvis found at {z:.3f} m (drop {top - z:.3f}, {verdict(top, z)} the target; "
                  f"lead knee flexed {-math.degrees(q[geometry.knee]):.1f} deg; feet within {residual:.1e} m), "
                  f"bound {bound:.3f} m (drop {top - bound:.3f}, {verdict(top, bound)})", flush=True)
    data, knee = model.create_data(), model.names.index("knee_angle_l")
    for sd in options.pelvis_height_sd:
        with tempfile.TemporaryDirectory() as directory:
            reference = reference_with(model, [f"solver.pelvis_height_sd={sd}"], pathlib.Path(directory) / "reference_pitch.yaml")
        z = np.array([model.frame_position(data, q, "pelvis")[2] for q in reference.q])
        at = {event: reference.at(reference.events[event])[0] for event in ("fc", "br")}
        stride = {event: (model.frame_position(data, q, "ankle_l") - model.frame_position(data, q, "ankle_r"))[0] / height
                  for event, q in at.items()}
        print(f"reference, pelvis_height_sd {sd:g} m: pelvis drop {top - z.min():.3f} m; "
              + "; ".join(f"{event}: stride {stride[event]:.2f} BH, lead knee flexed {-math.degrees(q[knee]):.0f} deg"
                          for event, q in at.items()), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
