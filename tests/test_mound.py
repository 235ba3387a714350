"""The mound in the node function: the lead foot's spheres meet the regulation slope instead of
flat ground, exactly as the contact law on the slope gives (pitch_model core.contact)."""
import numpy as np
import pytest

from pitch_model.core.contact import sphere_mound_force
from pitch_model.core.dynamics import forward_kinematics
from pitch_model.core.muscles import MuscleSet
from pitch_optimizer.core.node_model import LEAD_SPHERES, node_function
from pitch_optimizer.core.reference import default_reference

pytestmark = pytest.mark.compute


def contact(node, model, muscles, q):
    zero = np.zeros(model.nq)
    out = node(q=q, v=zero, a=zero, u=zero, e=np.zeros(len(muscles.names)), act=np.zeros(len(muscles.names)),
               lam=np.zeros(3))
    return np.array(out["contact"])                     # 3 x 2: heel, toe


def test_the_planted_lead_foot_stands_on_flat_ground_but_above_the_mound(pitcher):
    muscles = MuscleSet.build(pitcher)
    flat, mound = node_function(pitcher, muscles), node_function(pitcher, muscles, mound=True)
    reference = default_reference(pitcher)
    release = reference.at(reference.end)[0]            # the lead foot flat on the ground
    assert contact(flat, pitcher, muscles, release)[2].sum() > 0.02 * pitcher.body_weight
    assert contact(mound, pitcher, muscles, release)[2].sum() < 1e-3   # the slope is lower there
    lowered = release.copy()
    lowered[pitcher.names.index("pelvis_ty")] -= 0.12   # the body lowered onto the slope
    forces = contact(mound, pitcher, muscles, lowered)
    centres = forward_kinematics(pitcher, pitcher.create_data(), lowered[None], [f for f, _ in LEAD_SPHERES])[0][0]
    params = pitcher.pitcher.contact
    start = pitcher.rear_foot_anchor[0] + params["mound_slope_ahead"]
    for k, (_, radius) in enumerate(LEAD_SPHERES):
        expected = sphere_mound_force(centres[k], [0.0] * 3, [0.0] * 3, params[radius], params, start)[0]
        assert forces[:, k] == pytest.approx(expected, rel=1e-9, abs=1e-9)
    assert forces[2].sum() > 0.02 * pitcher.body_weight
