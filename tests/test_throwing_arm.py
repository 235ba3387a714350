"""The throwing-arm problem of the Moco side-by-side benchmark (cases.yaml ``throwing_arm``): the
7 right-arm coordinates free, every other joint held, one step that no case can request, and a
solve that reaches the ball speed with the body still."""
import numpy as np
import pytest

from pitch_model.core.muscles import MuscleSet
from pitch_optimizer.core.cases import RequestError, resolve
from pitch_optimizer.core.problem import declare
from pitch_optimizer.core.solver import Solver, SolverOptions
from pitch_optimizer.core.terms import HeldCoordinates
from pitch_optimizer.core.transcription import Transcription

pytestmark = pytest.mark.compute

LIMITS = {"mesh_intervals": 5, "max_iterations": 500, "max_wall_time": 120.0}


@pytest.fixture(scope="module")
def muscles(pitcher):
    return MuscleSet.build(pitcher)


@pytest.fixture(scope="module")
def problem():
    return declare("predictive", {**resolve(1, {}, LIMITS).values(), "start_pose": None}, "throwing_arm")


def test_the_arm_is_free_and_the_rest_held_at_the_initial_pose_at_rest(pitcher, muscles, problem):
    held = next(t for t in problem.bounds if isinstance(t, HeldCoordinates))
    assert set(held.free) == set(pitcher.pitcher.reserve_coordinates)   # the 7 that the muscles cross
    tr = Transcription(pitcher, muscles, problem, 4)
    lower, upper = tr.unpack(tr.lbx), tr.unpack(tr.ubx)
    rest = [k for k, n in enumerate(pitcher.names) if n not in held.free]
    arm = [pitcher.names.index(n) for n in held.free]
    np.testing.assert_array_equal(lower["q"][:, rest], np.tile(pitcher.initial_pose[rest], (5, 1)))
    for block in ("q", "v", "a", "u"):
        np.testing.assert_array_equal(lower[block][:, rest], upper[block][:, rest])
    for block in ("v", "a", "u"):
        assert not np.any(lower[block][:, rest]) and not np.any(upper[block][:, rest])
    for block in ("lam", "gamma"):                                          # the rear foot carries nothing
        assert not np.any(lower[block]) and not np.any(upper[block])
    assert np.all(lower["q"][1:, arm] < upper["q"][1:, arm])                # the arm moves
    dynamics = next(t for t in problem.constraints if t.name == "inverse_dynamics")
    assert dynamics.coordinates == held.free


def test_no_case_can_request_a_one_step_formulation():
    with pytest.raises(RequestError, match="both steps"):
        resolve(1, {"formulation": "throwing_arm"}, LIMITS)


@pytest.mark.solver
def test_the_arm_alone_reaches_its_ball_speed_and_the_body_stays_still(pitcher, muscles, problem):
    tr = Transcription(pitcher, muscles, problem, 4)
    # The virtual machine: a compilation would cost a clean CI machine more than this solve.
    result = Solver(tr, SolverOptions(max_iterations=500, tolerance=1e-4, constraint_tolerance=1e-4, compiled_derivatives=False)).solve(
        tr, tr.static_guess(problem.duration[0]))
    assert result.converged, result.status
    solution = tr.unpack(result.x)
    target = next(t for t in problem.constraints if t.name == "ball_speed").target
    assert np.linalg.norm(solution["ball_vel"][-1]) == pytest.approx(target, abs=1e-3)
    rest = [k for k, n in enumerate(pitcher.names) if n not in pitcher.pitcher.reserve_coordinates]
    assert np.abs(solution["q"][:, rest] - pitcher.initial_pose[rest]).max() < 1e-12
    assert np.abs(solution["u"][:, rest]).max() < 1e-12
    assert np.abs(solution["act"][0] - solution["e"][0]).max() <= 1e-4   # the muscles start in equilibrium
