"""The follow-through formulation: the mesh continued past release at the same step, the release
conditions at the inner release point, the guess continued from step 1, the published motion cut
at release, and the pelvis no longer descending at the end."""
import casadi as ca
import numpy as np
import pytest

from pitch_model.core.muscles import MuscleSet
from pitch_optimizer.core.cases import resolve
from pitch_optimizer.core.pipeline import solve_case
from pitch_optimizer.core.problem import declare
from pitch_optimizer.core.terms import BallSpeed, LeadFootPlanted, MeshPoints
from pitch_optimizer.core.transcription import Transcription

pytestmark = pytest.mark.compute

LIMITS = {"mesh_intervals": 5, "max_iterations": 10, "max_wall_time": 10.0}


@pytest.fixture(scope="module")
def steps(pitcher):
    muscles = MuscleSet.build(pitcher)
    values = {**resolve(1, {"formulation": "follow_through"}, LIMITS).values(), "valgus_reference": 1.0,
              "reference_time": np.array([0.0, 0.7]), "reference_q": np.tile(pitcher.initial_pose, (2, 1)),
              "reference_duration": 0.7}
    tracking = Transcription(pitcher, muscles, declare("tracking", values, "follow_through"), 4)
    predictive = Transcription(pitcher, muscles, declare("predictive", values, "follow_through"), 4)
    return tracking, predictive, values


def test_the_mesh_continues_past_release_at_the_same_step(steps):
    tracking, predictive, values = steps
    assert values["follow_through_share"] == 0.5
    assert (tracking.M, tracking.release) == (5, 4)
    assert (predictive.M, predictive.release) == (7, 4)           # 2 more intervals of tf/4
    solution = predictive.unpack(predictive.static_guess(0.8))
    assert solution["time"] == pytest.approx(np.linspace(0.0, 1.2, 7))
    cut = predictive.until_release(solution)
    assert cut["time"][-1] == pytest.approx(0.8) and cut["q"].shape == (5, 34)
    assert cut["contact"].shape == (10, 3) and cut["tf"] == solution["tf"]


def test_step_1_continues_into_the_follow_through_at_its_release_pose(steps, pitcher):
    tracking, predictive, _ = steps
    first = tracking.unpack(tracking.static_guess(0.7))
    first["v"][-1] = 1.0                                       # moving at release
    guess = predictive.unpack(predictive.continued(first))
    assert guess["tf"] == pytest.approx(0.7)
    assert guess["q"][:5] == pytest.approx(first["q"]) and np.all(guess["q"][5:] == first["q"][-1])
    assert np.all(guess["v"][5:] == 0.0) and guess["v"][4] == pytest.approx(first["v"][4])
    assert np.all(guess["lam"][5:] == first["lam"][-1])


def test_the_release_conditions_read_the_release_point_not_the_last(pitcher):
    muscles = MuscleSet.build(pitcher)
    ball = np.zeros((3, 7))
    ball[0, 4], ball[0, 6] = 40.0, 5.0
    contact = np.zeros((3, 14))
    contact[2, 8:10] = [100.0, 200.0]                         # the release point's two spheres
    pts = MeshPoints(pitcher, muscles, 6, 0.8, {}, {"ball_vel": ca.DM(ball), "contact": ca.DM(contact)}, {},
                     release=4)
    assert float(pts.h) == pytest.approx(0.2)
    assert float(BallSpeed(target=40.0, tolerance=0.1).rows(pts)) == pytest.approx(0.0, abs=1e-6)
    assert float(LeadFootPlanted().rows(pts)) == pytest.approx(300.0)


def test_the_pelvis_no_longer_descends_at_the_end(steps, pitcher):
    _, predictive, _ = steps
    row = pitcher.names.index("pelvis_ty")
    start = predictive.slices["v"][0]
    lower = predictive.lbx[start:start + 34 * predictive.M].reshape(predictive.M, 34)
    assert lower[-1, row] == 0.0 and np.isinf(lower[-2, row])


def test_a_follow_through_solve_publishes_the_pitch_to_release(pitcher):
    """Both steps on a 5-interval mesh (2 more past release): step 2 starts from step 1 continued,
    meets the release conditions at the inner point, and its solution ends there."""
    muscles = MuscleSet.build(pitcher)
    spec = resolve(1, {"formulation": "follow_through"}, {**LIMITS, "max_iterations": 1500, "max_wall_time": 600.0})
    result = solve_case(pitcher, muscles, spec, tolerance=1e-4)
    assert result.converged, result.status
    assert result.transcription.M == 8 and result.transcription.release == 5
    solution = result.solution
    assert solution["q"].shape == (6, 34) and solution["time"][-1] == pytest.approx(solution["tf"])
    speed = np.linalg.norm(solution["ball_vel"][-1])
    assert speed == pytest.approx(spec.target_ball_speed, abs=2e-3)
