"""The optimal control problem as a declaration: cases.yaml's formulations, read into named terms
that the transcription assembles in order."""
import copy

import casadi as ca
import numpy as np
import pytest

from pitch_model.core.muscles import MuscleSet
from pitch_optimizer.core.cases import RequestError, load_cases, resolve
from pitch_optimizer.core.problem import DeclarationError, declare
from pitch_optimizer.core.terms import Parameter
from pitch_optimizer.core.transcription import Transcription

pytestmark = pytest.mark.compute

LIMITS = {"mesh_intervals": 5, "max_iterations": 10, "max_wall_time": 10.0}
REFERENCE = {"reference_time": np.array([0.0, 0.7]), "reference_duration": 0.7, "valgus_reference": 1.0}


def values(pitcher, case=1, **request):
    return {**resolve(case, request, LIMITS).values(), **REFERENCE, "reference_q": np.tile(pitcher.initial_pose, (2, 1))}


def names(terms):
    return [t.name for t in terms]


def test_the_papers_steps_are_declared_term_by_term(pitcher):
    tracking, predictive = (declare(step, values(pitcher)) for step in ("tracking", "predictive"))
    assert names(tracking.objectives) == ["effort", "joint_angle_tracking"]
    assert names(predictive.objectives) == ["effort", "ball_speed_error", "lead_foot_speed"]   # Eq. (1)
    pinned = ["inverse_dynamics", "rear_foot_position", "rear_foot_velocity", "rear_foot_acceleration", "collocation"]
    assert names(tracking.constraints) == pinned
    assert names(predictive.constraints) == pinned + ["ball_speed", "release_direction", "lead_foot_planted_at_release",
                                                      "lead_foot_still_at_release"]
    assert tracking.duration == (0.7, 0.7) and predictive.duration == (0.4, 1.0)
    assert dict(predictive.parameters)["target_ball_speed"] == 41.6
    ball = predictive.constraints[5]
    assert ball.target == Parameter("target_ball_speed") and ball.tolerance == 1e-4
    effort = predictive.objectives[0]
    assert effort.weight == 0.001 and dict(effort.coordinate_weights) == {"shoulder_rotation_r": 1.0}


def test_an_entry_with_when_is_there_only_where_its_value_is_not_zero(pitcher):
    assert "valgus_load" in names(declare("predictive", values(pitcher, case=3)).objectives)   # Eq. (3)
    supported = declare("predictive", values(pitcher, support_fraction=0.2))
    assert supported.has("support") and not supported.without("support").has("support")
    assert not declare("predictive", values(pitcher)).has("support")
    well_posed = values(pitcher, formulation="well_posed")
    assert declare("predictive", {**well_posed, "muscles_start_at_equilibrium": 1}, "well_posed").has("initial_activation")
    assert not declare("predictive", well_posed, "well_posed").has("initial_activation")


def test_the_key_follows_the_declaration_not_the_parameters_values(pitcher):
    base = declare("predictive", values(pitcher)).key()
    assert declare("predictive", values(pitcher, target_ball_speed=30.0, w1_ball_speed=3.0)).key() == base
    assert declare("predictive", values(pitcher, c_shoulder_rotation=2.0)).key() != base   # an effort weight
    assert declare("predictive", values(pitcher, support_fraction=0.2)).key() != base


def test_one_term_and_one_yaml_entry_add_a_constraint(pitcher):
    """README "Add a constraint": an upper bound on the shoulder's external rotation."""
    cases = copy.deepcopy(load_cases())
    cases["formulations"]["paper"]["predictive"]["constraints"].append(
        {"term": "coordinate_bound", "coordinate": "shoulder_rotation_r", "upper": 150.0})
    muscles = MuscleSet.build(pitcher)
    plain = Transcription(pitcher, muscles, declare("predictive", values(pitcher)), 5)
    bounded = Transcription(pitcher, muscles, declare("predictive", values(pitcher), cases=cases), 5)
    assert bounded.signature != plain.signature
    rows = slice(plain.lbg.size, bounded.lbg.size)
    assert bounded.lbg.size - plain.lbg.size == bounded.M
    assert np.all(bounded.ubg[rows] == np.radians(150.0)) and np.all(bounded.lbg[rows] == -np.inf)
    x = bounded.static_guess(0.7)
    g = np.array(ca.Function("g", [bounded.x, bounded.p], [bounded.nlp["g"]])(x, bounded.parameter_values)).ravel()
    shoulder = pitcher.names.index("shoulder_rotation_r")
    np.testing.assert_array_equal(g[rows], bounded.unpack(x)["q"][:, shoulder])


def test_a_bad_declaration_says_what_is_wrong(pitcher):
    cases = copy.deepcopy(load_cases())
    predictive = cases["formulations"]["paper"]["predictive"]
    predictive["constraints"].append({"term": "no_such_term"})
    with pytest.raises(DeclarationError, match="no term named 'no_such_term'"):
        declare("predictive", values(pitcher), cases=cases)
    predictive["constraints"][-1] = {"term": "ball_speed", "target": "target_ball_speed", "tolerance": "no_such_value"}
    with pytest.raises(DeclarationError, match="no value named 'no_such_value'"):
        declare("predictive", values(pitcher), cases=cases)
    predictive["constraints"][-1] = "effort"
    with pytest.raises(DeclarationError, match="effort is not one of the constraints"):
        declare("predictive", values(pitcher), cases=cases)
    predictive["constraints"][-1] = {"term": "release_direction", "angle": 3.0}
    with pytest.raises(DeclarationError, match="release_direction"):
        declare("predictive", values(pitcher), cases=cases)
    with pytest.raises(RequestError, match="formulation must be one of"):
        resolve(1, {"formulation": "no_such_formulation"}, LIMITS)


def test_the_ground_is_flat_unless_a_step_stands_on_the_mound(pitcher):
    flat = declare("predictive", values(pitcher, formulation="well_posed"), "well_posed")
    mound = declare("predictive", {**values(pitcher, formulation="well_posed"), "lead_ground": "mound"}, "well_posed")
    assert declare("predictive", values(pitcher)).ground == flat.ground == "flat" and mound.ground == "mound"
    assert declare("tracking", {**values(pitcher), "lead_ground": "mound"}, "well_posed").ground == "flat"
    assert mound.key() != flat.key()
    with pytest.raises(DeclarationError, match="ground must be 'flat' or 'mound', not 'ice'"):
        declare("predictive", {**values(pitcher, formulation="well_posed"), "lead_ground": "ice"}, "well_posed")


def test_the_objective_scale_multiplies_the_cost_and_nothing_else(pitcher):
    cases = copy.deepcopy(load_cases())
    cases["formulations"]["paper"]["predictive"]["objective_scale"] = "arm_objective_scale"
    plain = declare("predictive", values(pitcher))
    scaled = declare("predictive", values(pitcher), cases=cases)
    assert plain.objective_scale == 1.0 and scaled.objective_scale == 1e6 and scaled.key() != plain.key()
    muscles = MuscleSet.build(pitcher)
    evaluated = []
    for problem in (plain, scaled):
        tr = Transcription(pitcher, muscles, problem, 5)
        nlp = ca.Function("nlp", [tr.x, tr.p], [tr.nlp["f"], tr.nlp["g"]])
        evaluated.append([np.array(v) for v in nlp(tr.static_guess(0.7), tr.parameter_values)])
    (f, g), (f_scaled, g_scaled) = evaluated
    assert f > 0 and f_scaled == pytest.approx(1e6 * f, rel=1e-12)
    np.testing.assert_array_equal(g_scaled, g)
